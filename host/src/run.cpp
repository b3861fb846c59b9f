// `carmen run` (carmen/host/run.h): the stages, their records, and the flow.
#include "carmen/host/run.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "carmen/host/config.h"
#include "carmen/host/cosim.h"
#include "carmen/host/evaluate.h"
#include "carmen/host/plots.h"
#include "carmen/host/progress.h"
#include "carmen/host/quantize.h"
#include "carmen/host/simulate.h"
#include "carmen/host/train.h"
#include "carmen/quant/rom.h"
#include "carmen/recon/atomic_file.h"
#include "embedded_files.h"
#include "parallel.h"

namespace carmen::host {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr char kStagesDir[] = "stages";
constexpr char kEmbeddedRun[] = "run/default.yaml";

/// A stage's seed from the run's --seed: SplitMix64 of the seed and the stage's name (FNV-1a),
/// so that the training set, the training and the test frames never share a random stream.
std::uint64_t stage_seed(std::uint64_t seed, const std::string& stage) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : stage) h = (h ^ c) * 1099511628211ull;
  std::uint64_t z = seed ^ h;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return (z ^ (z >> 31)) >> 1;  // below 2^63: every config reader takes it
}

/// The files under `p` (itself if a file), sorted.
std::vector<fs::path> files_under(const fs::path& p) {
  std::vector<fs::path> out;
  if (fs::is_regular_file(p)) return {p};
  if (fs::is_directory(p))
    for (const auto& e : fs::recursive_directory_iterator(p))
      if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

struct StageResult {
  std::vector<fs::path> outputs;  ///< files and directories the stage wrote
  json summary;                   ///< what the report needs of it
};

/// The stages of one run directory: each finished stage's record (stages/<name>.json), reuse
/// of a stage whose inputs and files are unchanged, and a line per stage.
class Stages {
 public:
  Stages(fs::path out, bool force, bool quiet)
      : out_(std::move(out)), force_(force), quiet_(quiet) {
    fs::create_directories(out_ / kStagesDir);
  }

  /// Runs `work` (whose outputs lie under `folder` of the run directory) unless the stage's
  /// record holds `inputs_hash` and every file it lists is intact; returns the record.
  json run(const std::string& name, const std::string& what, const std::string& folder,
           const std::string& inputs_hash, const std::function<StageResult()>& work) {
    const int n = ++count_;
    if (std::optional<json> r = reusable(name, inputs_hash)) {
      say("[" + std::to_string(n) + "] " + name + ": reused (" + what + ", inputs unchanged)");
      (*r)["reused"] = true;
      return *r;
    }
    say("[" + std::to_string(n) + "] " + name + ": " + what);
    fs::remove(record_path(name));
    fs::remove_all(out_ / folder);  // nothing of an earlier run of the stage is left
    fs::create_directories(out_ / folder);
    const auto t0 = std::chrono::steady_clock::now();
    const StageResult res = work();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    json files = json::object();
    for (const fs::path& o : res.outputs)
      for (const fs::path& f : files_under(o))
        files[fs::relative(f, out_).generic_string()] = quant::sha256_file(f.string());
    json r = {{"stage", name},    {"what", what},
              {"folder", folder}, {"inputs_hash", inputs_hash},
              {"files", files},   {"summary", res.summary},
              {"seconds", s},     {"source_revision", CARMEN_SOURCE_REVISION}};
    recon::write_file_atomically(record_path(name), r.dump(1) + "\n");
    say("    " + name + " done in " + seconds_text(s));
    r["reused"] = false;
    return r;
  }

  void say(const std::string& line) const {
    if (!quiet_) std::fprintf(stderr, "carmen run: %s\n", line.c_str());
  }

 private:
  fs::path record_path(const std::string& name) const {
    return out_ / kStagesDir / (name + ".json");
  }
  std::optional<json> reusable(const std::string& name, const std::string& hash) const {
    if (force_ || !fs::exists(record_path(name))) return std::nullopt;
    json r;
    try {
      std::ifstream(record_path(name)) >> r;
    } catch (const json::exception&) {
      return std::nullopt;  // a damaged record: the stage runs again
    }
    if (!r.is_object() || r.value("inputs_hash", "") != hash || !r["files"].is_object())
      return std::nullopt;
    for (const auto& [file, sha] : r["files"].items())
      if (!fs::exists(out_ / file) || quant::sha256_file((out_ / file).string()) != sha)
        return std::nullopt;
    return r;
  }
  static std::string seconds_text(double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f s", s);
    return buf;
  }

  fs::path out_;
  bool force_, quiet_;
  int count_ = 0;
};

/// SHA-256 of the parts of a stage's inputs, one per line, after the stage's name and carmen's
/// source revision.
std::string inputs_hash(const std::string& stage, const std::vector<std::string>& parts) {
  std::string all = stage + "\n" CARMEN_SOURCE_REVISION "\n";
  for (const std::string& p : parts) all += p + "\n";
  return quant::sha256(all);
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// What the weights depend on (not the thread count: training gives the same bits at any).
std::string describe(const recon::TrainConfig& t, int hidden) {
  std::ostringstream s;
  s << "optimizer " << static_cast<int>(t.optimizer) << " batch " << t.batch << " lr "
    << t.learning_rate << " epochs " << t.max_epochs << " patience " << t.patience << " validation "
    << t.validation_fraction << " decay " << t.lr_decay << " seed " << t.seed << " hidden "
    << hidden;
  return s.str();
}

/// Where the run puts each stage's files, and what every stage needs.
struct Flow {
  const RunConfig& cfg;
  const RunOptions& opt;
  fs::path out;
  Stages& stages;
  ProgressStyle style;
  int threads;
};

/// training: the training set simulated, CARMEN trained on it. Returns the record; the
/// weights are training/carmen.json.
json training_stage(const Flow& f) {
  const RunConfig::Training& t = f.cfg.training;
  Scenario sc = load_scenario(t.scenario);
  if (t.frames) sc.frames = *t.frames;
  if (f.opt.seed) sc.seed = stage_seed(*f.opt.seed, "training set");
  recon::TrainConfig tc = t.train;
  if (f.opt.seed) tc.seed = stage_seed(*f.opt.seed, "training");
  tc.threads = f.threads;
  const std::string hash =
      inputs_hash("training", {config_hash(sc), std::to_string(sc.seed), std::to_string(sc.frames),
                               describe(tc, t.hidden)});
  const fs::path dir = f.out / "training";
  return f.stages.run(
      "training", "simulate " + sc.name + " and train CARMEN on it", "training", hash, [&] {
        SimulateOptions so;
        so.out = (dir / "train.ds").string();
        so.threads = f.threads;
        so.progress = f.style;
        run_simulate(sc, so);
        TrainOptions to;
        to.data = so.out;
        to.out = (dir / "carmen.json").string();
        to.hidden = t.hidden;
        to.train = tc;
        to.command = f.opt.command;
        ProgressBar bar("train", "epochs", tc.max_epochs, f.style);
        to.on_epoch = [&bar](const recon::EpochStats& e) { bar.update(e.epoch); };
        const TrainSummary s = run_train(to);
        bar.finish();
        return StageResult{{dir},
                           {{"scenario", sc.name},
                            {"frames", sc.frames * static_cast<long>(sc.cases.size())},
                            {"altitudes", sc.cases.size()},
                            {"epochs", s.result.curve.size()},
                            {"max_epochs", tc.max_epochs},
                            {"best_epoch", s.result.best_epoch},
                            {"validation_rmse_nm", s.best_validation_rmse_nm},
                            {"weights", "training/carmen.json"}}};
      });
}

/// quantize: the ROM image folder net/ (carmen quantize).
json quantize_stage(const Flow& f, const std::string& weights) {
  const RunConfig::Quantize& q = *f.cfg.quantize;
  const std::string hash = inputs_hash(
      "quantize", {quant::sha256_file(weights), file_text(q.precision), std::to_string(q.lanes)});
  return f.stages.run(
      "quantize", "the ROM images at " + q.precision + ", " + std::to_string(q.lanes) + " lanes",
      "net", hash, [&] {
        QuantizeOptions o;
        o.weights = weights;
        o.precision = q.precision;
        o.out_dir = (f.out / "net").string();
        o.lanes = q.lanes;
        o.command = f.opt.command;
        const json m = run_quantize(o);
        return StageResult{{f.out / "net"}, {{"images", m["images"].size()}, {"net", "net"}}};
      });
}

/// The evaluation file and every scenario it reads, for the stage's hash.
std::vector<std::string> evaluation_inputs(const RunConfig::Evaluation& e) {
  const EvaluationConfig c = load_evaluation(e.config);
  std::vector<std::string> parts = {file_text(e.config)};
  for (const auto& cs : c.cases) {
    parts.push_back(config_hash(cs.scenario));
    if (cs.calibrate_on) parts.push_back(config_hash(*cs.calibrate_on));
  }
  for (const LinearPriorConfig& p : c.linear_priors)
    parts.push_back(p.training ? config_hash(*p.training) : file_hash(p.dataset));
  return parts;
}

/// evaluation: every reconstructor of the evaluation file, CARMEN and its hardware on the same
/// frames, into evaluation/ (results, PSFs, plots).
json evaluation_stage(const Flow& f, const std::string& weights, const std::string& net) {
  const RunConfig::Evaluation& e = *f.cfg.evaluation;
  EvaluateOptions o;
  o.config = e.config;
  o.out_dir = (f.out / "evaluation").string();
  o.frames = e.frames;
  if (f.opt.seed) o.seed = stage_seed(*f.opt.seed, "evaluation");
  o.weights = weights;
  o.hardware = e.hardware;
  if (!e.hardware.empty()) o.net = net;
  o.model_cache = f.opt.model_cache;
  o.threads = f.threads;
  o.progress = f.style != ProgressStyle::kNone;
  o.plots = {true, f.style == ProgressStyle::kNone};
  std::vector<std::string> parts = evaluation_inputs(e);
  parts.push_back(quant::sha256_file(weights));
  if (!e.hardware.empty()) parts.push_back(quant::sha256_file(net + "/manifest.json"));
  std::string hw;
  for (BackendKind k : e.hardware) hw += (hw.empty() ? "carmen_" : ", carmen_") + to_string(k);
  parts.insert(parts.end(),
               {hw, std::to_string(e.frames.value_or(0)), std::to_string(o.seed.value_or(0))});
  return f.stages.run("evaluation", "evaluate " + e.config + (hw.empty() ? "" : " with " + hw),
                      "evaluation", inputs_hash("evaluation", parts), [&] {
                        run_evaluate(o);
                        return StageResult{{o.out_dir}, {{"results", "evaluation/results.json"}}};
                      });
}

/// cosim: the quantised network through the bit-exact backends, into cosim/report.json.
json cosim_stage(const Flow& f, const std::string& net) {
  const RunConfig::Cosim& c = *f.cfg.cosim;
  CosimOptions o;
  o.net = net;
  o.backends = c.backends;
  o.frames = c.frames;
  if (f.opt.seed) o.seed = stage_seed(*f.opt.seed, "cosim");
  o.out = (f.out / "cosim" / "report.json").string();
  o.backend.model_cache = f.opt.model_cache;
  o.backend.threads = std::max(1, std::min(f.threads, 2));
  o.backend.progress = f.style != ProgressStyle::kNone;
  o.command = f.opt.command;
  const std::string hash =
      inputs_hash("cosim", {quant::sha256_file(net + "/manifest.json"), c.backends,
                            std::to_string(c.frames), std::to_string(o.seed)});
  return f.stages.run(
      "cosim", std::to_string(c.frames) + " frames through " + c.backends, "cosim", hash, [&] {
        const json r = run_cosim(o);
        return StageResult{{f.out / "cosim"},
                           {{"report", "cosim/report.json"}, {"passed", r["passed"]}}};
      });
}

/// An input of the run (`what` names it) must not lie in --out's stage folders, which a stage
/// empties before it runs (OUT/config/, where the embedded default is written, may hold it).
void check_not_in_out(const std::string& path, const std::string& what, const RunOptions& opt) {
  std::error_code ec;  // a path the system refuses was named by check_out or the reader
  const fs::path rel =
      fs::weakly_canonical(path, ec).lexically_relative(fs::weakly_canonical(opt.out_dir, ec));
  if (!rel.empty() && *rel.begin() != ".." && *rel.begin() != "config")
    throw ConfigError(what + " " + path + " is inside --out " + opt.out_dir +
                      ", which the run rewrites: give another path");
}

/// --out must be new, empty or an earlier run's.
void check_out(const RunOptions& opt) {
  const fs::path out = fs::absolute(opt.out_dir).lexically_normal();
  std::error_code ec;
  const fs::file_status st = fs::status(out, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw ConfigError("--out " + opt.out_dir + ": " + ec.message());
  if (fs::exists(st) && !fs::is_directory(st))
    throw ConfigError("--out " + opt.out_dir + " is a file: give a directory");
  if (fs::is_directory(st) && !fs::is_empty(out) && !fs::exists(out / kStagesDir))
    throw ConfigError("--out " + opt.out_dir +
                      " holds files but no earlier run (no stages/): give a new or empty "
                      "directory");
  if (!opt.config.empty()) check_not_in_out(opt.config, "--config", opt);
}

/// Every file a stage will read, read now: a bad one stops the run before any stage starts;
/// none may lie where a stage writes.
void check_stage_files(const RunConfig& cfg, const RunOptions& opt) {
  if (!cfg.training.scenario.empty()) load_scenario(cfg.training.scenario);
  if (!cfg.training.weights.empty())
    check_not_in_out(cfg.training.weights, cfg.source + ": training.weights", opt);
  if (cfg.quantize) load_precision(cfg.quantize->precision);
  if (cfg.evaluation) load_evaluation(cfg.evaluation->config);
}

/// The stages' records and what each made: run.json.
json run_record(const RunConfig& cfg, const RunOptions& opt, const std::string& config,
                const json& stages) {
  json run = {{"name", cfg.name},
              {"config", config},
              {"embedded_config", opt.config.empty()},
              {"seed", opt.seed ? json(*opt.seed) : json(nullptr)},
              {"command", opt.command},
              {"source_revision", CARMEN_SOURCE_REVISION},
              {"carmen", CARMEN_VERSION},
              {"stages", stages}};
  bool passed = true;
  for (const json& s : stages)
    if (s["stage"] == "cosim") passed = s["summary"]["passed"].get<bool>();
  run["passed"] = passed;
  return run;
}

json read_json(const fs::path& p) {
  json j;
  std::ifstream(p) >> j;
  return j;
}

/// run.json with the documents the report reads (results, manifest, cosim report, the
/// synthesised configurations of docs/results/hardware.json).
json report_input(const json& run, const fs::path& out) {
  json in = run;
  for (const json& s : run["stages"]) {
    if (s["stage"] == "evaluation") in["results"] = read_json(out / "evaluation/results.json");
    if (s["stage"] == "quantize") in["manifest"] = read_json(out / "net/manifest.json");
    if (s["stage"] == "cosim") in["cosim"] = read_json(out / "cosim/report.json");
  }
  in["synthesis"] = json::parse(detail::embedded_file("docs/results/hardware.json"));
  return in;
}

}  // namespace

json run_flow(const RunOptions& opt) {
  check_out(opt);
  const fs::path out(opt.out_dir);
  std::string config = opt.config;
  if (config.empty()) {  // the embedded configs, written out: what ran, runnable again
    detail::write_embedded("configs/", out / "config");
    config = (out / "config" / kEmbeddedRun).string();
  }
  const RunConfig cfg = load_run_config(config);
  check_stage_files(cfg, opt);
  Stages stages(out, opt.force, opt.quiet);
  const Flow f{
      cfg, opt, out, stages, progress_style(opt.quiet), detail::resolve_threads(opt.threads)};
  json records = json::array();
  std::string weights = cfg.training.weights;
  if (weights.empty()) {
    records.push_back(training_stage(f));
    weights = (out / "training" / "carmen.json").string();
  }
  const std::string net = (out / "net").string();
  if (cfg.quantize) records.push_back(quantize_stage(f, weights));
  if (cfg.evaluation) records.push_back(evaluation_stage(f, weights, net));
  if (cfg.cosim) records.push_back(cosim_stage(f, net));
  const json run = run_record(cfg, opt, config, records);
  recon::write_file_atomically(out / "report.md", render_run_report(report_input(run, out)));
  recon::write_file_atomically(out / "run.json", run.dump(1) + "\n");
  stages.say("wrote " + (out / "report.md").string());
  return run;
}

}  // namespace carmen::host
