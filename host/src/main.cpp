// carmen: the command line. Exit codes: 0 success, 2 bad input (configuration, dataset,
// arguments: the message names the file and field), 1 internal failure (and, for cosim, a
// mismatch). Each subcommand is one class below: its options, and what it runs.
#include <pthread.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

#include "carmen/host/config.h"
#include "carmen/host/cosim.h"
#include "carmen/host/dataset.h"
#include "carmen/host/ensemble.h"
#include "carmen/host/errors.h"
#include "carmen/host/evaluate.h"
#include "carmen/host/hwmodel.h"
#include "carmen/host/merge.h"
#include "carmen/host/plots.h"
#include "carmen/host/qstudy.h"
#include "carmen/host/quantize.h"
#include "carmen/host/run.h"
#include "carmen/host/simulate.h"
#include "carmen/host/train.h"
#include "carmen/quant/manifest.h"
#include "carmen/quant/rom.h"
#include "carmen/quant/vectors.h"
#include "carmen/recon/atomic_file.h"
#include "carmen/recon/input_file.h"
#include "carmen/recon/weights_file.h"

namespace {

using namespace carmen::host;

constexpr int kExitBadInput = 2;

/// Hidden neurons a network may have (216 in CANARY's; an ELT's tens of thousands).
constexpr int kMaxHidden = 1 << 17;

/// Refuses a negative value for an unsigned option (CLI11 would wrap "-1" to 2^64 - 1).
const CLI::Validator kNonNegative(
    [](std::string& s) {
      return s.find('-') == std::string::npos ? std::string() : "must be >= 0, got " + s;
    },
    "NONNEGATIVE");

/// The command line as typed, for the provenance of generated files.
std::string g_command;

/// One line for a shard written: which frames, where.
void print_shard(const char* command, const nlohmann::json& shard, const std::string& out) {
  const long first = shard["frames"]["first"].get<long>();
  std::printf("carmen %s: shard %ld/%ld, frames %ld to %ld of %ld per case, in %s\n", command,
              shard["index"].get<long>(), shard["count"].get<long>(), first,
              first + shard["frames"]["count"].get<long>() - 1,
              shard["frames"]["total"].get<long>(), out.c_str());
}

class Subcommand {
 public:
  virtual ~Subcommand() = default;
  virtual int run() = 0;
  bool chosen() const { return app_ != nullptr && app_->parsed(); }

 protected:
  /// --no-plots, for the subcommands that draw PNGs into their output directory.
  void add_plots_flag() {
    app_->add_flag("--no-plots", no_plots_,
                   "no PNG plots (scripts/plot_results.py or plot_quantisation.py DIR draws "
                   "them later)");
  }
  Plots plots(bool quiet) const { return {!no_plots_, quiet}; }

  CLI::App* app_ = nullptr;

 private:
  bool no_plots_ = false;
};

class Run : public Subcommand {
 public:
  explicit Run(CLI::App& top) {
    app_ = top.add_subcommand(
        "run",
        "the whole flow with a report: train CARMEN, quantise it (ROM images), evaluate it "
        "beside LS and L+A with its hardware in the same Monte-Carlo, co-simulate hls/ and rtl/");
    app_->add_option("--config", opt_.config,
                     "run YAML (configs/run/...); default: the embedded default "
                     "(configs/run/default.yaml, a few minutes)")
        ->check(CLI::ExistingFile);
    app_->add_option("--out", opt_.out_dir,
                     "output directory: report.md, run.json, training/, net/, evaluation/, "
                     "cosim/")
        ->capture_default_str();
    seed_opt_ = app_->add_option("--seed", seed_,
                                 "derive every stage's seed from this one (default: the "
                                 "configuration files' seeds)")
                    ->check(kNonNegative);
    app_->add_option("--model-cache", opt_.model_cache,
                     "where carmen keeps the hls and rtl models it builds");
    app_->add_option("--threads", opt_.threads, "worker threads (0: all cores)")
        ->check(CLI::NonNegativeNumber);
    app_->add_flag("--force", opt_.force, "rerun every stage, even one whose inputs are unchanged");
    app_->add_flag("--quiet", opt_.quiet, "no progress and no stage lines");
  }
  int run() override {
    if (*seed_opt_) opt_.seed = seed_;
    opt_.command = g_command;
    const nlohmann::json r = run_flow(opt_);
    if (!opt_.quiet) std::printf("carmen run: %s/report.md\n", opt_.out_dir.c_str());
    if (!r["passed"].get<bool>()) {
      std::fprintf(stderr,
                   "carmen run: the co-simulation found a mismatch (%s/cosim/report.json)\n",
                   opt_.out_dir.c_str());
      return 1;
    }
    return 0;
  }

 private:
  RunOptions opt_;
  std::uint64_t seed_ = 0;
  CLI::Option* seed_opt_;
};

class Simulate : public Subcommand {
 public:
  explicit Simulate(CLI::App& top) {
    app_ = top.add_subcommand("simulate",
                              "Monte-Carlo frames (WFS slopes in arcsec, true on-axis Zernikes "
                              "2-28 in nm) written as a dataset");
    app_->add_option("--config", config_,
                     "scenario YAML (configs/...); default: the embedded default (atm2)")
        ->check(CLI::ExistingFile);
    app_->add_option("--out", opt_.out, "output dataset file")->required();
    frames_opt_ = app_->add_option("--frames", frames_, "frames per atmosphere case");
    seed_opt_ = app_->add_option("--seed", seed_, "random seed (overrides the config)")
                    ->check(kNonNegative);
    app_->add_flag("--noise", opt_.noise,
                   "photon + read noise: diffractive Shack-Hartmann model (config wfs.diffractive)");
    app_->add_option("--threads", opt_.threads, "worker threads (0: all cores)")
        ->check(CLI::NonNegativeNumber);
    app_->add_option("--fits", opt_.fits_dir,
                     "also write FITS of frame 0: layer screens, target OPD, PSF (directory)");
    app_->add_option(
        "--shard", shard_,
        "only shard I of N (1-based): its contiguous slice of the frames, for `carmen merge`");
    app_->add_flag("--quiet", quiet_, "no progress and no summary");
  }
  int run() override {
    if (*frames_opt_) opt_.frames = frames_;
    if (*seed_opt_) opt_.seed = seed_;
    if (!shard_.empty()) opt_.shard = parse_shard(shard_);
    opt_.command = g_command;
    const Scenario sc = config_.empty() ? default_scenario() : load_scenario(config_);
    opt_.progress = progress_style(quiet_);
    const SimulateSummary s = run_simulate(sc, opt_);
    if (!quiet_) print(sc, s);
    return 0;
  }

 private:
  void print(const Scenario& sc, const SimulateSummary& s) const {
    std::printf("carmen simulate: %s (%s)\n", sc.name.c_str(),
                config_.empty() ? "embedded default configuration" : config_.c_str());
    if (opt_.shard)
      std::printf("  shard            %ld/%ld: frames %ld to %ld of %ld\n", opt_.shard->index,
                  opt_.shard->count, s.range.first, s.range.end() - 1, s.total_frames);
    std::printf("  frames           %ld in %zu case(s), seed %llu%s\n", s.frames, s.cases,
                static_cast<unsigned long long>(opt_.seed.value_or(sc.seed)),
                opt_.noise || sc.sim.wfs.noise ? ", photon + read noise" : ", noiseless");
    std::printf(
        "  screens          %d x %d samples of %.4f m\n", s.screen_size, s.screen_size,
        sc.sim.telescope.diameter_m / (sc.sim.telescope.nsub * sc.sim.telescope.pixels_per_subap));
    for (int w = 0; w < s.slope_rms_arcsec.size(); ++w)
      std::printf("  WFS %d slope rms  %.4f arcsec\n", w, s.slope_rms_arcsec(w));
    std::printf("  on-axis WFE      %.1f nm rms uncorrected (von Karman theory %.1f nm%s)\n",
                s.wfe_nm, s.wfe_theory_nm, s.cases > 1 ? " for case 1" : "");
    std::printf("  on-axis modes 2-28 rms %.1f nm (the rest is fitting error)\n",
                s.zernike_rms_nm);
    std::printf("  time             %.2f s on %d thread(s), %.0f frames/s\n", s.seconds,
                s.threads, static_cast<double>(s.frames) / s.seconds);
    std::printf("  wrote            %s (config hash %s)\n", s.out.c_str(), s.config_hash.c_str());
  }
  std::string config_;
  SimulateOptions opt_;
  std::string shard_;
  long frames_ = 0;
  std::uint64_t seed_ = 0;
  bool quiet_ = false;
  CLI::Option* frames_opt_;
  CLI::Option* seed_opt_;
};

class Info : public Subcommand {
 public:
  explicit Info(CLI::App& top) {
    app_ = top.add_subcommand("info", "print a dataset's header");
    app_->add_option("file", path_, "dataset file")->required()->check(CLI::ExistingFile);
    app_->add_flag("--scenario", scenario_only_,
                   "print only the resolved scenario: a config that re-creates the dataset "
                   "byte for byte with `carmen simulate --config`");
  }
  int run() override {
    const DatasetHeader h = read_dataset_header(path_);
    std::cout << (scenario_only_ ? h.meta.at("scenario") : h.meta).dump(2) << "\n";
    return 0;
  }

 private:
  std::string path_;
  bool scenario_only_ = false;
};

class Train : public Subcommand {
 public:
  explicit Train(CLI::App& top) {
    app_ = top.add_subcommand("train",
                              "train the CARMEN network (slopes -> on-axis Zernikes) on a dataset");
    app_->add_option("--data", opt_.data, "training dataset (carmen simulate)")
        ->required()
        ->check(CLI::ExistingFile);
    app_->add_option("--out", opt_.out, "output weights (JSON)")->required();
    app_->add_option("--curve", opt_.curve,
                     "loss curve CSV (default: next to --out, .curve.csv)");
    app_->add_option("--optimizer", optimizer_,
                     "adam (mini-batch Adam) or sgd (the paper's per-sample backpropagation)")
        ->check(CLI::IsMember({"adam", "sgd"}))
        ->capture_default_str();
    batch_opt_ =
        app_->add_option("--batch", opt_.train.batch, "samples per update (default 128; sgd: 1)")
            ->check(CLI::Range(1, 1 << 20));
    lr_opt_ = app_->add_option("--lr", opt_.train.learning_rate,
                               "learning rate (default adam 1e-3, sgd 0.01: the paper's 0.03 "
                               "diverges with our standardised inputs)")
                  ->check(CLI::Range(1e-12, 10.0));
    app_->add_option("--epochs", opt_.train.max_epochs, "maximum epochs")
        ->check(CLI::Range(1, 1000000))
        ->capture_default_str();
    app_->add_option("--patience", opt_.train.patience,
                     "early stopping: epochs without a better validation loss")
        ->check(CLI::Range(1, 1000000))
        ->capture_default_str();
    app_->add_option(
            "--validation", opt_.train.validation_fraction,
            "fraction held out for validation, in (0, 1): of the frames, or of the atmosphere "
            "cases with --validation-by case")
        ->check(CLI::Range(1e-6, 1.0 - 1e-6))
        ->capture_default_str();
    app_->add_option("--validation-by", validation_by_,
                     "frame (a random fraction of the frames) or case (that fraction of the "
                     "dataset's atmosphere cases, whole: profiles the training never saw)")
        ->check(CLI::IsMember({"frame", "case"}))
        ->capture_default_str();
    app_->add_option("--hidden", opt_.hidden, "hidden neurons")
        ->check(CLI::Range(1, kMaxHidden))
        ->capture_default_str();
    app_->add_option("--seed", opt_.train.seed, "initial weights, split, shuffling")
        ->check(kNonNegative)
        ->capture_default_str();
    app_->add_option("--threads", opt_.train.threads,
                     "threads for the gradient (0: all cores; at most the machine's)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    app_->add_flag("--quiet", quiet_, "no per-epoch progress");
  }
  int run() override {
    if (optimizer_ == "sgd") {
      opt_.train.optimizer = carmen::recon::Optimizer::kSgd;
      if (!*batch_opt_) opt_.train.batch = 1;
      if (!*lr_opt_) opt_.train.learning_rate = 0.01;
    }
    opt_.progress = !quiet_;
    opt_.validation_by_case = validation_by_ == "case";
    opt_.command = g_command;
    const TrainSummary s = run_train(opt_);
    if (!quiet_)
      std::printf(
          "carmen train: %zu epochs (best %d) in %.1f s; validation rms error %.2f nm "
          "per mode; wrote %s\n",
          s.result.curve.size(), s.result.best_epoch, s.seconds, s.best_validation_rmse_nm,
          opt_.out.c_str());
    if (!(s.best_validation_rmse_nm < s.no_correction_rmse_nm))
      std::fprintf(stderr,
                   "carmen train: warning: the network's rms error (%.3g nm per mode) is no "
                   "better than no correction (%.3g nm): the training diverged or did not "
                   "learn; try a smaller --lr or more epochs\n",
                   s.best_validation_rmse_nm, s.no_correction_rmse_nm);
    return 0;
  }

 private:
  TrainOptions opt_;
  std::string optimizer_ = "adam";
  std::string validation_by_ = "frame";
  bool quiet_ = false;
  CLI::Option* batch_opt_;
  CLI::Option* lr_opt_;
};

class Ensemble : public Subcommand {
 public:
  explicit Ensemble(CLI::App& top) {
    app_ = top.add_subcommand("ensemble",
                              "merge float networks (carmen train) into one wider network that "
                              "gives the mean of their outputs, exactly: the data path runs it "
                              "as any network of that width");
    app_->add_option("--weights", opt_.members,
                     "a member's weights (carmen train); repeatable, at least two")
        ->required()
        ->check(CLI::ExistingFile);
    app_->add_option("--out", opt_.out, "the merged weights (JSON)")->required();
    app_->add_flag("--quiet", quiet_, "no summary");
  }
  int run() override {
    opt_.command = g_command;
    const EnsembleSummary s = run_ensemble(opt_);
    if (!quiet_)
      std::printf("carmen ensemble: %d networks, %d hidden units in all; wrote %s\n", s.members,
                  s.hidden, opt_.out.c_str());
    return 0;
  }

 private:
  EnsembleOptions opt_;
  bool quiet_ = false;
};

class Evaluate : public Subcommand {
 public:
  explicit Evaluate(CLI::App& top) {
    app_ = top.add_subcommand(
        "evaluate", "compare the reconstructors on the same Monte-Carlo frames (paired)");
    app_->add_option("--config", opt_.config, "evaluation YAML (configs/eval/...)")
        ->required()
        ->check(CLI::ExistingFile);
    app_->add_option("--out", opt_.out_dir,
                     "output directory: results.json/.csv/.md, long-exposure PSFs (FITS)")
        ->required();
    frames_opt_ = app_->add_option("--frames", frames_, "test frames per case");
    seed_opt_ = app_->add_option("--seed", seed_, "test-frame seed")->check(kNonNegative);
    app_->add_option("--weights", opt_.weights, "CARMEN weights (overrides the config)")
        ->check(CLI::ExistingFile);
    app_->add_option("--net", opt_.net,
                     "a quantised network (carmen quantize): overrides every hardware entry's")
        ->check(CLI::ExistingDirectory);
    app_->add_option("--hardware", hardware_,
                     "also run --net through these backends as carmen_<backend> entries "
                     "(comma-separated: fixed, hls, rtl)");
    app_->add_option("--network", opt_.networks,
                     "NAME=WEIGHTS: also run this float network (carmen train) as entry "
                     "net_NAME; repeatable");
    app_->add_option("--linear-prior", opt_.linear_priors,
                     "NAME=DATASET: also the linear MMSE estimator learned on all of this "
                     "dataset's frames (carmen simulate), as entry linear_prior_NAME; repeatable");
    app_->add_option("--paired", opt_.paired,
                     "also give every entry's WFE minus this entry's on the same frames, with "
                     "its paired error (as the file's paired: [...]); repeatable");
    app_->add_option("--model-cache", opt_.model_cache,
                     "where carmen keeps the hls and rtl models it builds");
    app_->add_option("--threads", opt_.threads, "worker threads (0: all cores)")
        ->check(CLI::NonNegativeNumber);
    app_->add_option("--shard", shard_,
                     "only shard I of N (1-based) of every case's test frames: --out gets "
                     "shard.json and shard.bin, `carmen merge` the results");
    app_->add_flag("--quiet", quiet_, "no progress and no table");
    add_plots_flag();
  }
  int run() override {
    if (*frames_opt_) opt_.frames = frames_;
    if (*seed_opt_) opt_.seed = seed_;
    if (!hardware_.empty()) opt_.hardware = parse_backends(hardware_, "--hardware");
    if (!shard_.empty()) opt_.shard = parse_shard(shard_);
    opt_.progress = !quiet_;
    opt_.plots = plots(quiet_);
    opt_.command = g_command;
    const nlohmann::json r = run_evaluate(opt_);
    if (opt_.shard) {
      if (!quiet_) print_shard("evaluate", r["shard"], opt_.out_dir);
      return 0;
    }
    if (!quiet_) {
      std::ifstream md(opt_.out_dir + "/results.md");
      std::cout << md.rdbuf();
    }
    return 0;
  }

 private:
  EvaluateOptions opt_;
  std::string hardware_, shard_;
  long frames_ = 0;
  std::uint64_t seed_ = 0;
  bool quiet_ = false;
  CLI::Option* frames_opt_;
  CLI::Option* seed_opt_;
};

class Quantize : public Subcommand {
 public:
  explicit Quantize(CLI::App& top) {
    app_ = top.add_subcommand(
        "quantize",
        "quantise CARMEN weights: ROM images (.mem .coe .mif .bin), hls/'s carmen_net.h, the "
        "RTL's carmen_core.vc and a manifest");
    app_->add_option("--weights", opt_.weights, "float weights (carmen train)")
        ->required()
        ->check(CLI::ExistingFile);
    app_->add_option("--precision", opt_.precision,
                     "formats YAML (configs/precision/default.yaml)")
        ->required()
        ->check(CLI::ExistingFile);
    app_->add_option("--out", opt_.out_dir, "output directory")->required();
    app_->add_option("--calibration", opt_.calibration,
                     "dataset (carmen simulate) whose ranges set 'auto' input/act_in/output bits")
        ->check(CLI::ExistingFile);
    app_->add_option("--lanes", opt_.lanes,
                     "MAC lanes, shared by both layers (layer 1 split by output neuron, layer 2 "
                     "by input)")
        ->capture_default_str();
  }
  int run() override {
    opt_.command = g_command;
    const nlohmann::json m = run_quantize(opt_);
    std::printf("carmen quantize: %zu images x 4 formats in %s; accumulators %s and %s\n",
                m["images"].size(), opt_.out_dir.c_str(),
                m["formats"]["acc1"].get<std::string>().c_str(),
                m["formats"]["acc2"].get<std::string>().c_str());
    return 0;
  }

 private:
  QuantizeOptions opt_;
};

class Qstudy : public Subcommand {
 public:
  explicit Qstudy(CLI::App& top) {
    app_ = top.add_subcommand(
        "qstudy",
        "quantisation-error study: WFE and Strehl of the quantised network against the float "
        "one on paired frames, per tensor width and sigmoid option; the smallest passing "
        "formats");
    app_->add_option("--config", opt_.config, "study YAML (configs/qstudy/default.yaml)")
        ->required()
        ->check(CLI::ExistingFile);
    app_->add_option("--weights", opt_.weights, "float weights (carmen train)")
        ->required()
        ->check(CLI::ExistingFile);
    app_->add_option("--out", opt_.out_dir,
                     "output directory: quantisation.json, .md, .png, precision_*.yaml")
        ->required();
    frames_opt_ =
        app_->add_option("--frames", frames_, "test frames per case (overrides the config)");
    app_->add_option("--threads", opt_.threads, "worker threads (0: all cores)")
        ->check(CLI::NonNegativeNumber);
    app_->add_option("--shard", shard_,
                     "only simulate shard I of N (1-based) of every case's test and calibration "
                     "frames into --out (shard.json, shard.bin); `carmen merge` runs the study");
    app_->add_flag("--quiet", quiet_, "no progress");
    add_plots_flag();
  }
  int run() override {
    if (*frames_opt_) opt_.frames = frames_;
    if (!shard_.empty()) opt_.shard = parse_shard(shard_);
    opt_.progress = !quiet_;
    opt_.plots = plots(quiet_);
    opt_.command = g_command;
    const nlohmann::json j = run_qstudy(opt_);
    if (opt_.shard) {
      if (!quiet_) print_shard("qstudy", j["shard"], opt_.out_dir);
      return 0;
    }
    if (!quiet_)
      for (const auto& [name, c] : j["choices"].items())
        std::printf("carmen qstudy: %s: %s (worst WFE increase %.3f nm, +2 sigma)\n",
                    c["criterion"].get<std::string>().c_str(),
                    (opt_.out_dir + "/" + c["precision_file"].get<std::string>()).c_str(),
                    c["worst_increase_upper_nm"].get<double>());
    return 0;
  }

 private:
  QstudyOptions opt_;
  std::string shard_;
  long frames_ = 0;
  bool quiet_ = false;
  CLI::Option* frames_opt_;
};

class Merge : public Subcommand {
 public:
  explicit Merge(CLI::App& top) {
    app_ = top.add_subcommand(
        "merge",
        "put the N shards of one `--shard I/N` run together: what the run without --shard "
        "writes (datasets byte for byte; evaluate and qstudy outputs with the same numbers)");
    app_->add_option("shards", opt_.shards,
                     "the shards, in any order: dataset files (carmen simulate) or output "
                     "directories (carmen evaluate, carmen qstudy)")
        ->required();
    app_->add_option("--out", opt_.out,
                     "the merged dataset file, or the output directory (evaluate, qstudy)")
        ->required();
    app_->add_option("--threads", opt_.threads, "qstudy: worker threads (0: all cores)")
        ->check(CLI::NonNegativeNumber);
    app_->add_flag("--quiet", quiet_, "no progress and no summary");
    add_plots_flag();
  }
  int run() override {
    opt_.command = g_command;
    opt_.progress = !quiet_;
    opt_.plots = plots(quiet_);
    const MergeSummary s = run_merge(opt_);
    if (!quiet_)
      std::printf("carmen merge: %ld %s shards (%ld frames%s) into %s\n", s.shards, s.kind.c_str(),
                  s.frames, s.kind == "simulate" ? "" : " per case", opt_.out.c_str());
    return 0;
  }

 private:
  MergeOptions opt_;
  bool quiet_ = false;
};

class Vectors : public Subcommand {
 public:
  explicit Vectors(CLI::App& top) {
    app_ = top.add_subcommand(
        "vectors", "test vectors: input frames and the integer reference's exact outputs");
    app_->add_option("--net", net_, "quantised network directory (carmen quantize)")
        ->required()
        ->check(CLI::ExistingDirectory);
    app_->add_option("--frames", frames_, "frames (the last tenth saturate)")
        ->capture_default_str();
    app_->add_option("--seed", seed_, "random seed")->check(kNonNegative)->capture_default_str();
    app_->add_option("--config", config_, "scenario (default: the embedded default)")
        ->check(CLI::ExistingFile);
    app_->add_option("--out", out_, "output file")->required();
  }
  int run() override {
    const Scenario sc = config_.empty() ? default_scenario() : load_scenario(config_);
    const VectorsSummary v = write_vectors(net_, sc, frames_, seed_, out_, g_command);
    std::printf(
        "carmen vectors: %ld frames in %s (saturations: input %ld, act_in %ld, output %ld)\n",
        v.frames, out_.c_str(), v.saturation.input, v.saturation.act_in, v.saturation.output);
    return 0;
  }

 private:
  std::string net_, out_, config_;
  long frames_ = 1000;
  std::uint64_t seed_ = 1;
};

class Cosim : public Subcommand {
 public:
  explicit Cosim(CLI::App& top) {
    app_ = top.add_subcommand(
        "cosim",
        "co-simulation: a quantised network through the fixed, hls and rtl backends, every "
        "Zernike compared with the integer reference (or a vectors file), the RTL's cycles "
        "with the cycle model");
    app_->add_option("--net", opt_.net, "quantised network directory (carmen quantize)")
        ->required()
        ->check(CLI::ExistingDirectory);
    app_->add_option("--backends", opt_.backends, "comma-separated: fixed, hls, rtl")
        ->capture_default_str();
    auto* frames = app_->add_option("--frames", opt_.frames,
                                    "frames of --config (the last tenth x20, saturating)")
                       ->capture_default_str();
    auto* config = app_->add_option("--config", opt_.config,
                                    "scenario of --frames (default: the embedded default)")
                       ->check(CLI::ExistingFile);
    auto* seed = app_->add_option("--seed", opt_.seed, "seed of --frames")
                     ->check(kNonNegative)
                     ->capture_default_str();
    auto* vectors =
        app_->add_option("--vectors", opt_.vectors, "replay a vectors file (carmen vectors)")
            ->check(CLI::ExistingFile)
            ->excludes(frames)
            ->excludes(config)
            ->excludes(seed);
    app_->add_option("--slopes", opt_.slopes, "run a dataset's slopes (carmen simulate)")
        ->check(CLI::ExistingFile)
        ->excludes(frames)
        ->excludes(config)
        ->excludes(seed)
        ->excludes(vectors);
    add_backend_options(*app_, opt_.backend);
    app_->add_option("--out", opt_.out, "the report (JSON)")->required();
    app_->add_flag("--quiet", quiet_, "no summary");
  }
  int run() override {
    opt_.command = g_command;
    opt_.backend.progress = !quiet_;
    const nlohmann::json r = run_cosim(opt_);
    if (!quiet_) print(r);
    if (!r["first_mismatch"].is_null()) {
      const auto& f = r["first_mismatch"];
      std::fprintf(stderr,
                   "carmen cosim: %s differs from the %s at frame %ld, mode %ld: %s, want %s "
                   "(report: %s)\n",
                   f["backend"].get<std::string>().c_str(),
                   r["reference"] == "vectors" ? "vectors" : "integer reference",
                   f["frame"].get<long>(), f["mode"].get<long>(),
                   f["got"].get<std::string>().c_str(), f["want"].get<std::string>().c_str(),
                   opt_.out.c_str());
    } else if (!r["passed"].get<bool>()) {
      std::fprintf(stderr, "carmen cosim: the RTL's cycles differ from the cycle model (%s)\n",
                   opt_.out.c_str());
    }
    return r["passed"].get<bool>() ? 0 : 1;
  }

  /// The options of the hls and rtl backends' models.
  static void add_backend_options(CLI::App& app, BackendOptions& b) {
    app.add_option("--model-cache", b.model_cache,
                   "where carmen keeps the models it builds (default: $CARMEN_MODEL_CACHE, "
                   "$XDG_CACHE_HOME/carmen/models or ~/.cache/carmen/models)");
    app.add_option("--hls-model", b.hls_model, "a prebuilt HLS model directory")
        ->check(CLI::ExistingDirectory);
    app.add_option("--rtl-model", b.rtl_model, "a prebuilt RTL model directory")
        ->check(CLI::ExistingDirectory);
    app.add_option("--weight-ram", b.weight_ram,
                   "where the RTL keeps its weights: banks (block RAM), spram (an iCE40 SPRAM "
                   "a lane) or spram_pairs (an SPRAM a lane pair, 8-bit W1)")
        ->capture_default_str();
    app.add_option("--threads", b.threads,
                   "RTL model instances side by side (at most the hardware threads)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    auto* fst = app.add_option("--fst", b.fst, "FST waveform of the rtl backend (GTKWave)");
    app.add_option("--fst-frames", b.fst_frames, "frames the waveform holds (at least 2)")
        ->needs(fst)
        ->capture_default_str();
  }

 private:
  void print(const nlohmann::json& r) const {
    std::printf("carmen cosim: %ld frames (%s) through %s\n", r["frames"].get<long>(),
                r["source"].get<std::string>().c_str(), opt_.net.c_str());
    for (const auto& [b, n] : r["mismatches"].items())
      std::printf("  %-5s %ld mismatching Zernikes (max %lld LSB), %.0f frames/s\n", b.c_str(),
                  n.get<long>(), r["max_abs_lsb"][b].get<long long>(),
                  r["frames_per_second"][b].get<double>());
    if (r.contains("rtl_cycles_per_frame"))
      std::printf("  rtl   latency %lld cycles (model %lld), interval %s cycles (model %lld)\n",
                  r["rtl_cycles_per_frame"].get<long long>(),
                  r["model_cycles_per_frame"].get<long long>(),
                  r["rtl_ii_cycles"].is_null() ? "not measured (one frame an instance)"
                                               : r["rtl_ii_cycles"].dump().c_str(),
                  r["model_ii_cycles"].get<long long>());
    std::printf("  wrote %s\n", opt_.out.c_str());
  }
  CosimOptions opt_;
  bool quiet_ = false;
};

class Hwmodel : public Subcommand {
 public:
  explicit Hwmodel(CLI::App& top) {
    app_ = top.add_subcommand(
        "hwmodel",
        "what the data path costs for a system of any size: MACs, cycles and latency (the "
        "cycle model), weight memory in bits and RAM blocks, lanes for a loop rate, DSPs and "
        "logic (scaled from docs/results/hardware.json), and the devices it fits "
        "(configs/devices.yaml). Defaults: CANARY on the UP5K build");
    auto* wfs = app_->add_option("--wfs", size_.nwfs, "wavefront sensors")->capture_default_str();
    auto* subaps = app_->add_option("--subaps", size_.nsub,
                                    "subapertures across each WFS (N for an N x N grid; the "
                                    "valid ones: at least half lit, as the simulator counts)")
                       ->capture_default_str();
    auto* obsc = app_->add_option("--obscuration", size_.obscuration,
                                  "central obscuration, a fraction of the diameter")
                     ->capture_default_str();
    slopes_opt_ = app_->add_option("--slopes", slopes_,
                                   "slopes a frame (instead of 2 x WFS x valid subapertures)")
                      ->excludes(wfs)
                      ->excludes(subaps)
                      ->excludes(obsc);
    hidden_opt_ =
        app_->add_option("--hidden", hidden_, "hidden units (default: as many as slopes)");
    app_->add_option("--modes", size_.modes, "outputs (modes)")->capture_default_str();
    app_->add_option("--lanes", size_.lanes, "MAC lanes, 1 to --hidden")->capture_default_str();
    clock_opt_ =
        app_->add_option("--clock-mhz", clock_mhz_,
                         "data-path clock in MHz (default: the UP5K build's Fmax, hardware.json)");
    app_->add_option("--loop-rate-hz", size_.loop_rate_hz, "AO loop rate in Hz (frames/s)")
        ->capture_default_str();
    app_->add_option("--precision", size_.precision,
                     "formats YAML (default: configs/precision/default.yaml, compiled in)")
        ->check(CLI::ExistingFile);
    app_->add_option("--weight-ram", size_.weight_ram,
                     "where an iCE40 build keeps its weights: spram (an SPRAM a lane), "
                     "spram_pairs (an SPRAM a lane pair: 8-bit W1, even lanes, the odd lanes' W2 "
                     "in EBR) or banks (EBR)")
        ->capture_default_str();
    app_->add_option("--device", device_, "only this device of configs/devices.yaml");
    hidden2_opt_ = app_->add_option("--hidden2", hidden2_,
                                    "also cost a second hidden layer of this many units, which "
                                    "the data path cannot run yet (a proposed schedule)");
    app_->add_flag("--skip", size_.skip,
                   "also cost a linear skip path from the slopes to the outputs, which the data "
                   "path cannot run yet (a proposed schedule)");
    app_->add_flag("--json", json_, "JSON instead of text");
  }
  int run() override {
    if (*slopes_opt_) size_.slopes = slopes_;
    if (*hidden_opt_) size_.hidden = hidden_;
    if (*hidden2_opt_) size_.hidden2 = hidden2_;
    if (*clock_opt_) size_.clock_mhz = clock_mhz_;
    const HwEstimate e = estimate(size_, device_);
    if (json_)
      std::cout << to_json(e).dump(1) << "\n";
    else
      std::cout << to_text(e);
    return 0;
  }

 private:
  SystemSize size_;
  int slopes_ = 0, hidden_ = 0, hidden2_ = 0;  // derived (or absent) unless given
  double clock_mhz_ = 0;
  std::string device_;
  bool json_ = false;
  CLI::Option* slopes_opt_;
  CLI::Option* hidden_opt_;
  CLI::Option* hidden2_opt_;
  CLI::Option* clock_opt_;
};

/// Every subcommand's exceptions become an exit code and one line naming the problem.
int run_guarded(Subcommand& s) {
  try {
    return s.run();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr,
                 "carmen: error: out of memory (%s); the sizes carmen checks before it starts "
                 "were within bounds, so this is a bug: please report it\n",
                 g_command.c_str());
    return 1;
  } catch (const std::exception& e) {
    if (const char* kind = bad_input_kind(e)) {
      std::fprintf(stderr, "carmen: %s: %s\n", kind, e.what());
      return kExitBadInput;
    }
    std::fprintf(stderr, "carmen: error: %s\n", e.what());
    return 1;
  }
}

/// SIGINT, SIGTERM and SIGHUP are taken by one thread (blocked in every other, so they never
/// interrupt a write half way): it removes this process's temporary files and directories
/// (recon::remove_temporaries) and exits as the signal would have (128 + its number).
void handle_signals_in_a_thread() {
  sigset_t set;
  sigemptyset(&set);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&set, s);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set] {
    int sig = 0;
    sigwait(&set, &sig);
    carmen::recon::remove_temporaries();
    std::fprintf(stderr, "carmen: interrupted (signal %d): no output written\n", sig);
    std::_Exit(128 + sig);
  }).detach();
}

}  // namespace

int main(int argc, char** argv) {
  handle_signals_in_a_thread();
  for (int i = 0; i < argc; ++i) g_command += (i ? " " : "") + std::string(argv[i]);
  CLI::App app{
      "carmen: the CARMEN neural-network tomographic reconstructor, from MOAO "
      "simulation to fixed-point hardware"};
  app.require_subcommand(1);
  app.set_version_flag("--version", CARMEN_VERSION);
  std::vector<std::unique_ptr<Subcommand>> commands;
  commands.push_back(std::make_unique<Run>(app));
  commands.push_back(std::make_unique<Simulate>(app));
  commands.push_back(std::make_unique<Info>(app));
  commands.push_back(std::make_unique<Train>(app));
  commands.push_back(std::make_unique<Ensemble>(app));
  commands.push_back(std::make_unique<Evaluate>(app));
  commands.push_back(std::make_unique<Quantize>(app));
  commands.push_back(std::make_unique<Qstudy>(app));
  commands.push_back(std::make_unique<Merge>(app));
  commands.push_back(std::make_unique<Vectors>(app));
  commands.push_back(std::make_unique<Cosim>(app));
  commands.push_back(std::make_unique<Hwmodel>(app));
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  for (const auto& c : commands)
    if (c->chosen()) return run_guarded(*c);
  return kExitBadInput;
}
