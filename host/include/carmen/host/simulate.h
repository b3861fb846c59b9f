// `carmen simulate`: scenario -> dataset file, in parallel, deterministic.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "carmen/host/config.h"
#include "carmen/host/progress.h"
#include "carmen/host/shard.h"

namespace carmen::host {

struct SimulateOptions {
  std::string out;                    ///< dataset path
  std::optional<long> frames;         ///< overrides the scenario's frames per case
  std::optional<std::uint64_t> seed;  ///< overrides the scenario's seed
  bool noise = false;                 ///< photon + read noise (switches to the diffractive WFS)
  int threads = 0;                    ///< 0: all hardware threads
  ProgressStyle progress = ProgressStyle::kNone;  ///< on stderr
  std::string fits_dir;               ///< if set: FITS of frame 0 (screens, target OPD, PSF)
  std::optional<ShardSpec> shard;     ///< only this shard's frames (carmen/host/shard.h)
  std::string command;                ///< the command line, recorded by a shard
};

struct SimulateSummary {
  std::string out;
  long frames = 0;        ///< written (a shard's)
  long total_frames = 0;  ///< of the whole run
  FrameRange range;       ///< the frames written
  std::size_t cases = 0;
  int threads = 1;
  int screen_size = 0;
  double seconds = 0.0;
  Eigen::VectorXd slope_rms_arcsec;  ///< per WFS, over both axes and all frames
  double zernike_rms_nm = 0.0;       ///< sqrt(mean sum of squares of modes 2..28)
  double wfe_nm = 0.0;               ///< rms piston-removed on-axis OPD (uncorrected WFE)
  double wfe_theory_nm = 0.0;        ///< von Karman theory of it (first case)
  std::string config_hash;
};

/// The simulator of a scenario (all its atmosphere cases).
sim::MoaoSimulator make_simulator(const Scenario& sc);

/// Frames in memory, one per column: slopes (nslopes x N, arcsec), truth (nmodes x N, nm).
/// Frame k is case k / frames_per_case, the same as in a dataset of that scenario and seed.
struct SampleMatrix {
  Eigen::MatrixXf slopes, zernikes;
  Eigen::VectorXd wfe_nm2;  ///< per frame: piston-removed variance of the target OPD, nm^2
};
SampleMatrix simulate_samples(const Scenario& sc, long frames_per_case, std::uint64_t seed,
                              int threads);
/// Frames [range.first, range.end()) of the same (a shard's slice).
SampleMatrix simulate_samples(const Scenario& sc, long frames_per_case, std::uint64_t seed,
                              int threads, const FrameRange& range);

/// Applies the options to the scenario (frames, seed, noise) and writes the dataset (with
/// opt.shard: the shard's frames, the header's "shard" field recording it).
SimulateSummary run_simulate(Scenario scenario, const SimulateOptions& opt);

/// Datasets of the shards of one `carmen simulate --shard` run -> the dataset the run without
/// --shard writes, byte for byte. ConfigError naming the shard and the field if they are not
/// the N shards of one run.
SimulateSummary merge_datasets(const std::vector<std::string>& shards, const std::string& out);

}  // namespace carmen::host
