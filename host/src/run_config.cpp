// The run file of `carmen run` (carmen/host/run.h), read strictly.
#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "carmen/host/run.h"
#include "yaml_section.h"

namespace carmen::host {

namespace {

namespace fs = std::filesystem;
using detail::Section;

/// A path key, relative to the run file; it must exist.
std::string existing_path(Section& s, const std::string& key, const std::string& base) {
  const std::string p = (fs::path(base) / s.string(key, "")).lexically_normal().string();
  std::error_code ec;
  if (!fs::exists(p, ec))
    s.fail(key, "'" + p + "' " + (ec ? "cannot be read: " + ec.message() : "does not exist"));
  return p;
}

RunConfig::Training read_training(Section s, const std::string& base) {
  s.keys({"weights", "scenario", "frames", "hidden", "optimizer", "batch", "lr", "epochs",
          "patience", "validation", "seed"});
  RunConfig::Training t;
  if (s.has("weights") == s.has("scenario"))
    s.fail("", "give exactly one of 'scenario' (a training set to train on) or 'weights'");
  if (s.has("weights")) {
    t.weights = existing_path(s, "weights", base);
    s.finish();
    return t;
  }
  t.scenario = existing_path(s, "scenario", base);
  if (s.has("frames")) t.frames = s.integer_in("frames", 0, 1, kMaxFrames);
  t.hidden = static_cast<int>(s.integer_in("hidden", t.hidden, 1, kMaxSlopes));
  const std::string optimizer = s.string("optimizer", "adam");
  if (optimizer != "adam" && optimizer != "sgd") s.fail("optimizer", "adam or sgd");
  if (optimizer == "sgd") {
    t.train.optimizer = recon::Optimizer::kSgd;
    t.train.batch = 1;
    t.train.learning_rate = 0.01;
  }
  t.train.batch = static_cast<int>(s.integer_in("batch", t.train.batch, 1, 1 << 20));
  t.train.learning_rate = s.positive("lr", t.train.learning_rate);
  t.train.max_epochs = static_cast<int>(s.integer_in("epochs", t.train.max_epochs, 1, 1000000));
  t.train.patience = static_cast<int>(s.integer_in("patience", t.train.patience, 1, 1000000));
  t.train.validation_fraction = s.number("validation", t.train.validation_fraction);
  if (!(t.train.validation_fraction > 0.0 && t.train.validation_fraction < 1.0))
    s.fail("validation", "a fraction in (0, 1)");
  t.train.seed = static_cast<std::uint64_t>(s.integer_at_least("seed", 1, 0));
  s.finish();
  return t;
}

/// A list of backend names ([fixed, rtl]).
std::vector<BackendKind> backend_list(Section& s, const std::string& key) {
  const YAML::Node n = s.raw(key);
  if (!n.IsSequence() || n.size() == 0) s.fail(key, "expected a list such as [fixed, rtl]");
  std::vector<BackendKind> kinds;
  for (const auto& e : n) {
    if (!e.IsScalar()) s.fail(key, "expected backend names");
    try {
      kinds.push_back(parse_backend(e.Scalar(), s.qualified(key)));
    } catch (const ConfigError& err) {
      s.fail(key, err.what());
    }
  }
  return kinds;
}

std::string joined(const std::vector<BackendKind>& kinds) {
  std::string out;
  for (BackendKind k : kinds) out += (out.empty() ? "" : ",") + to_string(k);
  return out;
}

void read_stages(Section& top, const std::string& base, RunConfig& cfg) {
  if (top.has("quantize")) {
    Section s = top.child("quantize");
    s.keys({"precision", "lanes"});
    cfg.quantize = RunConfig::Quantize{};
    cfg.quantize->precision = existing_path(s, "precision", base);
    cfg.quantize->lanes = static_cast<int>(s.integer_in("lanes", 4, 1, kMaxSlopes));
    s.finish();
  }
  if (top.has("evaluation")) {
    Section s = top.child("evaluation");
    s.keys({"config", "frames", "hardware"});
    cfg.evaluation = RunConfig::Evaluation{};
    cfg.evaluation->config = existing_path(s, "config", base);
    if (s.has("frames")) cfg.evaluation->frames = s.integer_in("frames", 0, 10, kMaxFrames);
    if (s.has("hardware")) cfg.evaluation->hardware = backend_list(s, "hardware");
    for (BackendKind k : cfg.evaluation->hardware)
      if (k == BackendKind::kFloat) s.fail("hardware", "float is CARMEN itself, not hardware");
    if (!cfg.evaluation->hardware.empty() && !cfg.quantize)
      s.fail("hardware", "runs the quantised network: the run needs a quantize stage");
    s.finish();
  }
  if (top.has("cosim")) {
    Section s = top.child("cosim");
    s.keys({"frames", "backends"});
    cfg.cosim = RunConfig::Cosim{};
    cfg.cosim->frames = s.integer_in("frames", cfg.cosim->frames, 10, kMaxCalibrationFrames);
    if (s.has("backends")) cfg.cosim->backends = joined(backend_list(s, "backends"));
    if (!cfg.quantize) s.fail("", "co-simulates the quantised network: add a quantize stage");
    s.finish();
  }
}

}  // namespace

RunConfig load_run_config(const std::string& path) {
  const YAML::Node root = detail::load_yaml_file(path);
  const std::string base = fs::path(path).parent_path().string();
  Section top(root, path, "", base);
  top.keys({"name", "training", "quantize", "evaluation", "cosim"});
  RunConfig cfg;
  cfg.source = path;
  cfg.name = top.string("name", fs::path(path).stem().string());
  if (!top.has("training")) top.fail("training", "missing required key: CARMEN to run");
  cfg.training = read_training(top.child("training"), base);
  read_stages(top, base, cfg);
  top.finish();
  return cfg;
}

}  // namespace carmen::host
