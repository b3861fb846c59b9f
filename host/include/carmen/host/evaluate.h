// `carmen evaluate`: the paper's comparison. Every reconstructor sees the same test frames
// (paired comparison); calibration and training data never include them.
//
// Evaluation config (YAML; paths relative to the file):
//   name: table2
//   frames: 1000          # test frames per case (--frames overrides)
//   seed: 1000            # test-frame seed (--seed overrides); calibration runs use other seeds
//   cases:                # scenario files: each gives one atmosphere on the optical system
//     - ../sim/atm1.yaml
//   reconstructors:       # any subset; the bounds `uncorrected` and `ideal` are always there
//     ls: {calibration_frames: 3000, altitude_sets: [[0], [0, 10000]], pitches_m: [0.6],
//          conditionings: [1e-3, 1e-2], inversion: tikhonov}
//     la: {learn_frames: 10000, regularisation: 1e-6}
//     carmen_linear: {training: ../training/carmen_paper.yaml, frames_per_altitude: 300,
//                     regularisation: 1e-6}
//     carmen: {weights: ../../build/carmen.json}   # --weights overrides
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "carmen/host/config.h"
#include "carmen/recon/ls.h"

namespace carmen::host {

struct LearnApplyConfig {
  long learn_frames = 10000;
  double regularisation = 1e-6;
};

/// LS with virtual DMs, optimised by a search on a calibration run of the case.
struct LsEvalConfig {
  long calibration_frames = 3000;
  recon::LsSearch search;
};

struct CarmenLinearConfig {
  std::string training;           ///< training scenario file
  long frames_per_altitude = 300;  ///< frames per training case
  double regularisation = 1e-6;
};

struct EvaluationConfig {
  std::string name;
  std::string source;
  long frames = 1000;
  std::uint64_t seed = 1000;
  std::vector<Scenario> cases;  ///< one atmosphere case each
  std::optional<LearnApplyConfig> la;
  std::optional<LsEvalConfig> ls;
  std::optional<CarmenLinearConfig> carmen_linear;
  std::string carmen_weights;   ///< empty: no CARMEN
};

EvaluationConfig load_evaluation(const std::string& path);

struct EvaluateOptions {
  std::string config;
  std::string out_dir;
  std::optional<long> frames;
  std::optional<std::uint64_t> seed;
  std::string weights;  ///< overrides the config's carmen weights
  int threads = 0;
  bool progress = false;
};

/// One reconstructor's metrics on one case.
struct Metrics {
  double wfe_nm = 0.0;       ///< sqrt(mean over frames of the residual variance over the pupil)
  double wfe_err_nm = 0.0;   ///< its Monte-Carlo standard error
  double strehl = 0.0;       ///< of the long-exposure PSF
  double fwhm_arcsec = 0.0;
  double e50d_arcsec = 0.0;
  Eigen::VectorXd mode_var_nm2;  ///< residual variance per mode, Noll 2..28
  Eigen::VectorXd radius_arcsec, profile;  ///< azimuthal average of the long-exposure PSF
};

/// Runs the evaluation and writes DIR/results.json, results.csv, results.md and the PSFs.
nlohmann::json run_evaluate(const EvaluateOptions& opt);

}  // namespace carmen::host
