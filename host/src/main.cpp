// carmen: the command line. Exit codes: 0 success, 2 bad input (configuration, dataset,
// arguments: the message names the file and field), 1 internal failure.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>

#include "carmen/host/config.h"
#include "carmen/host/dataset.h"
#include "carmen/host/evaluate.h"
#include "carmen/host/qstudy.h"
#include "carmen/host/quantize.h"
#include "carmen/host/simulate.h"
#include "carmen/host/train.h"
#include "carmen/recon/weights_file.h"
#include "carmen/quant/manifest.h"
#include "carmen/quant/rom.h"
#include "carmen/quant/vectors.h"

namespace {

constexpr int kExitBadInput = 2;

int cmd_simulate(const std::string& config, const carmen::host::SimulateOptions& opt, bool quiet) {
  using namespace carmen::host;
  Scenario sc = config.empty() ? default_scenario() : load_scenario(config);
  SimulateOptions o = opt;
  o.progress = !quiet && isatty(STDERR_FILENO);
  const SimulateSummary s = run_simulate(sc, o);
  if (quiet) return 0;
  std::printf("carmen simulate: %s (%s)\n", sc.name.c_str(),
              config.empty() ? "embedded default configuration" : config.c_str());
  std::printf("  frames           %ld in %zu case(s), seed %llu%s\n", s.frames, s.cases,
              static_cast<unsigned long long>(opt.seed.value_or(sc.seed)),
              opt.noise || sc.sim.wfs.noise ? ", photon + read noise" : ", noiseless");
  std::printf(
      "  screens          %d x %d samples of %.4f m\n", s.screen_size, s.screen_size,
      sc.sim.telescope.diameter_m / (sc.sim.telescope.nsub * sc.sim.telescope.pixels_per_subap));
  for (int w = 0; w < s.slope_rms_arcsec.size(); ++w)
    std::printf("  WFS %d slope rms  %.4f arcsec\n", w, s.slope_rms_arcsec(w));
  std::printf("  on-axis WFE      %.1f nm rms uncorrected (von Karman theory %.1f nm%s)\n",
              s.wfe_nm, s.wfe_theory_nm, s.cases > 1 ? " for case 1" : "");
  std::printf("  on-axis modes 2-28 rms %.1f nm (the rest is fitting error)\n", s.zernike_rms_nm);
  std::printf("  time             %.2f s on %d thread(s), %.0f frames/s\n", s.seconds, s.threads,
              static_cast<double>(s.frames) / s.seconds);
  std::printf("  wrote            %s (config hash %s)\n", s.out.c_str(), s.config_hash.c_str());
  return 0;
}

/// The command line as typed, for the provenance of generated files.
std::string command_line(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) s += (i ? " " : "") + std::string(argv[i]);
  return s;
}

int cmd_info(const std::string& path, bool scenario_only) {
  const auto h = carmen::host::read_dataset_header(path);
  std::cout << (scenario_only ? h.meta.at("scenario") : h.meta).dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "carmen: the CARMEN neural-network tomographic reconstructor, from MOAO "
      "simulation to fixed-point hardware"};
  app.require_subcommand(1);
  app.set_version_flag("--version", CARMEN_VERSION);

  std::string config;
  carmen::host::SimulateOptions sim_opt;
  long frames = 0;
  std::uint64_t seed = 0;
  bool quiet = false;
  CLI::App* sim = app.add_subcommand(
      "simulate",
      "Monte-Carlo frames (WFS slopes in arcsec, true on-axis Zernikes 2-28 in nm) "
      "written as a dataset");
  sim->add_option("--config", config,
                  "scenario YAML (configs/...); default: the embedded default (atm2)")
      ->check(CLI::ExistingFile);
  sim->add_option("--out", sim_opt.out, "output dataset file")->required();
  auto* frames_opt = sim->add_option("--frames", frames, "frames per atmosphere case");
  auto* seed_opt = sim->add_option("--seed", seed, "random seed (overrides the config)");
  sim->add_flag("--noise", sim_opt.noise,
                "photon + read noise: diffractive Shack-Hartmann model (config wfs.diffractive)");
  sim->add_option("--threads", sim_opt.threads, "worker threads (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  sim->add_option("--fits", sim_opt.fits_dir,
                  "also write FITS of frame 0: layer screens, target OPD, PSF (directory)");
  sim->add_flag("--quiet", quiet, "no progress and no summary");

  carmen::host::TrainOptions train_opt;
  std::string optimizer = "adam";
  CLI::App* train = app.add_subcommand(
      "train", "train the CARMEN network (slopes -> on-axis Zernikes) on a dataset");
  train->add_option("--data", train_opt.data, "training dataset (carmen simulate)")
      ->required()
      ->check(CLI::ExistingFile);
  train->add_option("--out", train_opt.out, "output weights (JSON)")->required();
  train->add_option("--curve", train_opt.curve,
                    "loss curve CSV (default: next to --out, .curve.csv)");
  train
      ->add_option("--optimizer", optimizer,
                   "adam (mini-batch Adam) or sgd (the paper's per-sample backpropagation)")
      ->check(CLI::IsMember({"adam", "sgd"}))
      ->capture_default_str();
  auto* batch_opt = train->add_option("--batch", train_opt.train.batch,
                                      "samples per update (default 128; sgd: 1)");
  auto* lr_opt = train->add_option("--lr", train_opt.train.learning_rate,
                                   "learning rate (default adam 1e-3, sgd 0.01: the paper's 0.03 "
                                   "diverges with our standardised inputs)");
  train->add_option("--epochs", train_opt.train.max_epochs, "maximum epochs")
      ->capture_default_str();
  train
      ->add_option("--patience", train_opt.train.patience,
                   "early stopping: epochs without a better validation loss")
      ->capture_default_str();
  train
      ->add_option("--validation", train_opt.train.validation_fraction,
                   "fraction of the frames held out for validation")
      ->capture_default_str();
  train->add_option("--hidden", train_opt.hidden, "hidden neurons")->capture_default_str();
  train->add_option("--seed", train_opt.train.seed, "initial weights, split, shuffling")
      ->capture_default_str();
  train->add_option("--threads", train_opt.train.threads, "threads for the gradient")
      ->capture_default_str();
  bool train_quiet = false;
  train->add_flag("--quiet", train_quiet, "no per-epoch progress");

  carmen::host::EvaluateOptions eval_opt;
  long eval_frames = 0;
  std::uint64_t eval_seed = 0;
  bool eval_quiet = false;
  CLI::App* evaluate = app.add_subcommand(
      "evaluate", "compare the reconstructors on the same Monte-Carlo frames (paired)");
  evaluate->add_option("--config", eval_opt.config, "evaluation YAML (configs/eval/...)")
      ->required()
      ->check(CLI::ExistingFile);
  evaluate
      ->add_option("--out", eval_opt.out_dir,
                   "output directory: results.json/.csv/.md, long-exposure PSFs (FITS)")
      ->required();
  auto* eval_frames_opt = evaluate->add_option("--frames", eval_frames, "test frames per case");
  auto* eval_seed_opt = evaluate->add_option("--seed", eval_seed, "test-frame seed");
  evaluate->add_option("--weights", eval_opt.weights, "CARMEN weights (overrides the config)")
      ->check(CLI::ExistingFile);
  evaluate->add_option("--threads", eval_opt.threads, "worker threads (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  evaluate->add_flag("--quiet", eval_quiet, "no progress and no table");

  carmen::host::QuantizeOptions quant_opt;
  CLI::App* quantize = app.add_subcommand(
      "quantize", "quantise CARMEN weights: ROM images (.mem .coe .mif .bin) and a manifest");
  quantize->add_option("--weights", quant_opt.weights, "float weights (carmen train)")
      ->required()
      ->check(CLI::ExistingFile);
  quantize
      ->add_option("--precision", quant_opt.precision,
                   "formats YAML (configs/precision/default.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  quantize->add_option("--out", quant_opt.out_dir, "output directory")->required();
  quantize
      ->add_option("--calibration", quant_opt.calibration,
                   "dataset (carmen simulate) whose ranges set 'auto' input/act_in/output bits")
      ->check(CLI::ExistingFile);
  quantize->add_option("--lanes", quant_opt.lanes, "MAC lanes, shared by both layers (layer 1 split by output neuron, layer 2 by input)")
      ->capture_default_str();

  carmen::host::QstudyOptions qs_opt;
  long qs_frames = 0;
  bool qs_quiet = false;
  CLI::App* qstudy = app.add_subcommand(
      "qstudy",
      "quantisation-error study: WFE and Strehl of the quantised network against the float one "
      "on paired frames, per tensor width and sigmoid option; the smallest passing formats");
  qstudy->add_option("--config", qs_opt.config, "study YAML (configs/qstudy/default.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  qstudy->add_option("--weights", qs_opt.weights, "float weights (carmen train)")
      ->required()
      ->check(CLI::ExistingFile);
  qstudy
      ->add_option("--out", qs_opt.out_dir,
                   "output directory: quantisation.json, .md, .png, precision_*.yaml")
      ->required();
  CLI::Option* qs_frames_opt =
      qstudy->add_option("--frames", qs_frames, "test frames per case (overrides the config)");
  qstudy->add_option("--threads", qs_opt.threads, "worker threads (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  qstudy->add_flag("--quiet", qs_quiet, "no progress");

  std::string vec_net, vec_out, vec_config;
  long vec_frames = 1000;
  std::uint64_t vec_seed = 1;
  CLI::App* vectors = app.add_subcommand(
      "vectors", "test vectors: input frames and the integer reference's exact outputs");
  vectors->add_option("--net", vec_net, "quantised network directory (carmen quantize)")
      ->required()
      ->check(CLI::ExistingDirectory);
  vectors->add_option("--frames", vec_frames, "frames (the last tenth saturate)")
      ->capture_default_str();
  vectors->add_option("--seed", vec_seed, "random seed")->capture_default_str();
  vectors->add_option("--config", vec_config, "scenario (default: the embedded default)")
      ->check(CLI::ExistingFile);
  vectors->add_option("--out", vec_out, "output file")->required();

  std::string info_path;
  CLI::App* info = app.add_subcommand("info", "print a dataset's header");
  info->add_option("file", info_path, "dataset file")->required()->check(CLI::ExistingFile);
  bool info_scenario = false;
  info->add_flag("--scenario", info_scenario,
                 "print only the resolved scenario: a config that re-creates the dataset "
                 "byte for byte with `carmen simulate --config`");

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
  try {
    if (*sim) {
      if (*frames_opt) sim_opt.frames = frames;
      if (*seed_opt) sim_opt.seed = seed;
      return cmd_simulate(config, sim_opt, quiet);
    }
    if (*info) return cmd_info(info_path, info_scenario);
    if (*evaluate) {
      if (*eval_frames_opt) eval_opt.frames = eval_frames;
      if (*eval_seed_opt) eval_opt.seed = eval_seed;
      eval_opt.progress = !eval_quiet;
      carmen::host::run_evaluate(eval_opt);
      // PNG plots by the project's plot script (matplotlib); a failure there is a warning.
      const std::string plot = std::string(CARMEN_SOURCE_DIR) + "/scripts/plot_results.py";
      const std::string cmd = "/usr/bin/python3 '" + plot + "' '" + eval_opt.out_dir + "'" +
                              (eval_quiet ? " >/dev/null" : " >&2");
      if (std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "carmen: warning: PNG plots not made (%s failed)\n", plot.c_str());
      if (!eval_quiet) {
        std::ifstream md(eval_opt.out_dir + "/results.md");
        std::cout << md.rdbuf();
      }
      return 0;
    }
    if (*quantize) {
      quant_opt.command = command_line(argc, argv);
      const auto m = carmen::host::run_quantize(quant_opt);
      std::printf("carmen quantize: %zu images x 4 formats in %s; accumulators %s and %s\n",
                  m["images"].size(), quant_opt.out_dir.c_str(),
                  m["formats"]["acc1"].get<std::string>().c_str(),
                  m["formats"]["acc2"].get<std::string>().c_str());
      return 0;
    }
    if (*qstudy) {
      if (*qs_frames_opt) qs_opt.frames = qs_frames;
      qs_opt.progress = !qs_quiet;
      qs_opt.command = command_line(argc, argv);
      const auto j = carmen::host::run_qstudy(qs_opt);
      const std::string plot = std::string(CARMEN_SOURCE_DIR) + "/scripts/plot_quantisation.py";
      const std::string cmd = "/usr/bin/python3 '" + plot + "' '" + qs_opt.out_dir + "'" +
                              (qs_quiet ? " >/dev/null" : " >&2");
      if (std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "carmen: warning: PNG plots not made (%s failed)\n", plot.c_str());
      if (!qs_quiet)
        for (const auto& [name, c] : j["choices"].items())
          std::printf("carmen qstudy: %s: %s (worst WFE increase %.3f nm, +2 sigma)\n",
                      c["criterion"].get<std::string>().c_str(),
                      (qs_opt.out_dir + "/" + c["precision_file"].get<std::string>()).c_str(),
                      c["worst_increase_upper_nm"].get<double>());
      return 0;
    }
    if (*vectors) {
      const std::string command = command_line(argc, argv);
      const auto sc = vec_config.empty() ? carmen::host::default_scenario()
                                         : carmen::host::load_scenario(vec_config);
      const auto v =
          carmen::host::write_vectors(vec_net, sc, vec_frames, vec_seed, vec_out, command);
      std::printf(
          "carmen vectors: %ld frames in %s (saturations: input %ld, act_in %ld, "
          "output %ld)\n",
          v.frames, vec_out.c_str(), v.saturation.input, v.saturation.act_in, v.saturation.output);
      return 0;
    }
    if (*train) {
      auto& t = train_opt.train;
      if (optimizer == "sgd") {
        t.optimizer = carmen::recon::Optimizer::kSgd;
        if (!*batch_opt) t.batch = 1;
        if (!*lr_opt) t.learning_rate = 0.01;
      }
      train_opt.progress = !train_quiet;
      train_opt.command = command_line(argc, argv);
      const auto s = carmen::host::run_train(train_opt);
      if (!train_quiet)
        std::printf(
            "carmen train: %zu epochs (best %d) in %.1f s; validation rms error %.2f nm "
            "per mode; wrote %s\n",
            s.result.curve.size(), s.result.best_epoch, s.seconds, s.best_validation_rmse_nm,
            train_opt.out.c_str());
      return 0;
    }
  } catch (const carmen::host::ConfigError& e) {
    std::fprintf(stderr, "carmen: configuration error: %s\n", e.what());
    return kExitBadInput;
  } catch (const carmen::host::DatasetError& e) {
    std::fprintf(stderr, "carmen: dataset error: %s\n", e.what());
    return kExitBadInput;
  } catch (const carmen::quant::RomError& e) {
    std::fprintf(stderr, "carmen: ROM image error: %s\n", e.what());
    return kExitBadInput;
  } catch (const carmen::quant::ManifestError& e) {
    std::fprintf(stderr, "carmen: quantised network error: %s\n", e.what());
    return kExitBadInput;
  } catch (const carmen::quant::VectorsError& e) {
    std::fprintf(stderr, "carmen: test vectors error: %s\n", e.what());
    return kExitBadInput;
  } catch (const carmen::recon::WeightsError& e) {
    std::fprintf(stderr, "carmen: weight file error: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "carmen: invalid input: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "carmen: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
