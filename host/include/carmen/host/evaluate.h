// `carmen evaluate`: the paper's comparison. Every reconstructor sees the same test frames
// (paired comparison); calibration and training data never include them.
//
// Evaluation config (YAML; paths relative to the file):
//   name: table2
//   frames: 1000          # test frames per case (--frames overrides)
//   seed: 1000            # test-frame seed (--seed overrides); calibration runs use other seeds
//   cases:                # scenario files (one atmosphere each), or mappings:
//     - ../sim/atm1.yaml
//     - {scenario: ../sim/atm2.yaml, name: atm2_r0_0.08, set: {atmosphere.r0_m: 0.08},
//        calibrate_on: ../sim/atm1.yaml}   # LS and L+A calibrated on another profile
//   combined:             # the named cases run in sequence: their frames pooled
//     - {name: sequence, cases: [atm1, atm2, atm3]}
//   reconstructors:       # any subset; the bounds `uncorrected` and `ideal` are always there
//     ls: {calibration_frames: 3000, altitude_sets: [[0], [0, 10000]], pitches_m: [0.6],
//          conditionings: [1e-3, 1e-2], inversion: tikhonov}
//     la: {learn_frames: 10000, regularisation: 1e-6, learn: case,    # case | noiseless | both
//          convergence_frames: [300, 1000, 3000]}                    # extra la_<n> entries
//     carmen_linear: {training: ../training/carmen_paper.yaml, frames_per_altitude: 300,
//                     regularisation: 1e-6}
//     linear_prior:                # linear MMSE estimators learned on training priors
//       - {name: multi, training: ../training/prior_multi.yaml,   # -> linear_prior_multi
//          frames_per_case: 200, seed: 7, regularisation: 1e-6}   # defaults: the scenario's
//                                  # frames, a seed derived from the test seed's, 1e-6
//       - {name: mine, dataset: ../../build/prior.ds}              # learned on its frames
//     carmen: {weights: ../../build/carmen.json}   # --weights overrides
//     networks:                    # more float networks beside it: net_<name>
//       - {name: multi_w216, weights: ../../build/study/nets/multi_w216.json}
//     carmen_fixed: {net: DIR}     # a `carmen quantize` directory through the fixed backend
//     carmen_hls: {net: DIR}       # ... through hls/'s carmen_top in C simulation
//     carmen_rtl: {net: DIR, threads: 2, weight_ram: banks}   # ... through the Verilated RTL
//   paired: [la]          # every entry's WFE minus each of these, on the same frames
//   paired_across:        # one case's entry minus another's, on the same truth frames
//     - {name: noise_cost, a: [atm2_100ph, la], b: [atm2, la]}
// `set` keys: atmosphere.r0_m, atmosphere.L0_m, atmosphere.layers.<i>.altitude_m (layer i from
// 0), wfs.model, wfs.noise, wfs.diffractive.photons_per_subap, wfs.diffractive.read_noise_e.
// A case {scenario: FILE, each_case: true, ...} gives one case per atmosphere case of FILE (a
// prior's profiles, say), named <name>.<case name>, every one with the same set and calibrate_on.
//
// Every case runs on the Monte-Carlo engine (carmen/host/montecarlo.h). The hardware entries
// (carmen_fixed, carmen_hls, carmen_rtl) also get, in results.json, their WFE difference from
// the float `carmen` on the same frames with its paired error, and the count of frames whose
// Zernikes differ from carmen_fixed's (0: the bits are the integer reference's).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "carmen/host/backend.h"
#include "carmen/host/config.h"
#include "carmen/host/plots.h"
#include "carmen/host/shard.h"
#include "carmen/recon/ls.h"

namespace carmen::host {

struct LearnApplyConfig {
  long learn_frames = 10000;
  double regularisation = 1e-6;
  /// case: learned on the case's own WFS model and noise; noiseless: the same WFS model
  /// without noise (the paper's L+A in its noise study); both: `la` noiseless and `la_noisy`.
  enum class Learn { kCase, kNoiseless, kBoth } learn = Learn::kCase;
  /// Also learn on the first n frames of the same calibration run for each n given, as
  /// reconstructors `la_<n>`: how W converges with the learn frames.
  std::vector<long> convergence_frames;
};

/// LS with virtual DMs, optimised by a search on a calibration run of the case.
struct LsEvalConfig {
  long calibration_frames = 3000;
  recon::LsSearch search;
};

/// A linear MMSE estimator learned on the frames of a training prior (recon::LinearEstimator):
/// `carmen_linear` on CARMEN's own training set, `linear_prior_<name>` on any training scenario
/// or dataset. Learned once and shared by every case.
struct LinearPriorConfig {
  std::string entry;  ///< the reconstructor's name
  std::string key;    ///< the configuration key that gave it (for messages)
  /// The training scenario, simulated for frames_per_case frames a case with `seed`...
  std::optional<Scenario> training;
  long frames_per_case = 0;
  std::optional<std::uint64_t> seed;  ///< empty: one derived from the test seed
  std::string dataset;                ///< ... or a `carmen simulate` dataset, all its frames
  double regularisation = 1e-6;
  std::string source() const { return training ? training->source : dataset; }
};

/// A quantised network through a fixed-point backend (carmen_fixed, carmen_hls, carmen_rtl).
struct HardwareEntry {
  BackendKind kind = BackendKind::kFixed;
  std::string net;  ///< the `carmen quantize` directory
  int threads = 2;  ///< rtl: model instances side by side
  std::string weight_ram = "banks";  ///< rtl: banks or spram
  std::string name() const { return "carmen_" + to_string(kind); }
};

struct EvaluationConfig {
  std::string name;
  std::string source;
  long frames = 1000;
  std::uint64_t seed = 1000;
  struct Case {
    std::string name;
    Scenario scenario;                     ///< one atmosphere case, overrides applied
    std::optional<Scenario> calibrate_on;  ///< LS and L+A calibration profile, if not its own
  };
  struct Combined {
    std::string name;
    std::vector<std::string> cases;
  };
  std::vector<Case> cases;
  std::vector<Combined> combined;
  std::optional<LearnApplyConfig> la;
  std::optional<LsEvalConfig> ls;
  std::vector<LinearPriorConfig> linear_priors;  ///< carmen_linear first, if given
  std::string carmen_weights;  ///< empty: no CARMEN
  struct Network {
    std::string entry;    ///< net_<name>
    std::string weights;  ///< a `carmen train` weights file
    std::string key;      ///< the configuration key or flag that gave it (for messages)
  };
  std::vector<Network> networks;
  std::vector<HardwareEntry> hardware;
  std::vector<std::string> paired;  ///< reference entries of the paired differences
  struct CrossPair {
    std::string name;
    std::string case_a, entry_a, case_b, entry_b;  ///< WFE(a) - WFE(b)
  };
  std::vector<CrossPair> paired_across;
};

EvaluationConfig load_evaluation(const std::string& path);

/// What names a linear_prior or network entry (it becomes part of file names):
/// letters, digits and _ + - only.
bool is_entry_name(const std::string& name);

struct EvaluateOptions {
  std::string config;
  std::string out_dir;
  std::optional<long> frames;
  std::optional<std::uint64_t> seed;
  std::string weights;  ///< overrides the config's carmen weights
  std::string net;      ///< overrides every hardware entry's network directory
  /// Entries added to the file's, NAME=FILE each: float networks net_<NAME> (weights files)
  /// and linear MMSE estimators linear_prior_<NAME> learned on all of a dataset's frames.
  std::vector<std::string> networks, linear_priors;
  std::vector<std::string> paired;  ///< more reference entries of the paired differences
  /// Adds carmen_<kind> entries for these backends (fixed, hls, rtl) on `net`.
  std::vector<BackendKind> hardware;
  std::string model_cache;  ///< the hls and rtl models' cache (empty: the default)
  int threads = 0;
  bool progress = false;
  /// Only this shard's test frames of every case: DIR gets shard.json and shard.bin (the exact
  /// sums, the frames' errors), no results; `carmen merge` makes the results from all N.
  std::optional<ShardSpec> shard;
  std::string command;  ///< the command line, recorded by a shard
  Plots plots;          ///< PNGs of the results (scripts/plot_results.py) in out_dir
};

/// The file every evaluation directory holds (its mark for check_paths).
inline constexpr const char kResultsFile[] = "results.json";

/// Runs the evaluation and writes DIR/results.json, results.csv, results.md and the
/// long-exposure PSFs (FITS); per case its resolved atmosphere (r0, L0, layers) and every
/// reconstructor's metrics: WFE (nm rms over the
/// pupil, piston removed, fitting error included) with its Monte-Carlo error, Strehl, FWHM and
/// 50% encircled-energy diameter of the long-exposure PSF, residual variance per mode, radial
/// profile.
/// With opt.shard: writes the shard instead and returns its record.
nlohmann::json run_evaluate(const EvaluateOptions& opt);

/// The shards of one `carmen evaluate --shard` run (checked: carmen/host/shard.h) -> the
/// results the run without --shard writes into out_dir: the same numbers in results.json,
/// the same PSF FITS.
nlohmann::json merge_evaluate(const std::vector<ShardDir>& shards, const std::string& out_dir,
                              const Plots& plots);

}  // namespace carmen::host
