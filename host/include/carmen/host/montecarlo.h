// The Monte-Carlo engine: the test frames of one atmosphere case (a pure function of the
// scenario, the seed and the frame index), every reconstructor run on the same frames (paired),
// and their residuals scored. What `carmen evaluate` and `carmen qstudy` both drive.
//
// Scoring, per frame and reconstructor (estimate c of the true modes t, nm):
//   residual variance over the pupil  e2 = fit + (t - c)^T G (t - c), exact: fit is the part of
//     the target OPD that modes 2..28 cannot represent (its pupil variance minus t^T G t), G the
//     Zernike Gram matrix of the pupil (sim::ZernikeBasis::gram): no residual map is needed;
//   residual per mode  (t - c)^2;
//   long-exposure PSF  the residual map opd - sum c_k Z_k through sim::PsfImager, for the first
//     psf_frames frames.
// WFE = sqrt(mean e2), its Monte-Carlo error by the delta method; a paired difference of two
// reconstructors' WFE on the same frames, sqrt(mean a) - sqrt(mean b), has by the same method
// the error of the mean of a_k / (2 WFE_a) - b_k / (2 WFE_b) over the frames k: far smaller
// than either WFE's own, since a frame's turbulence strength moves a_k and b_k together.
//
// Shards: a run may compute only frames [first, first + count) of its `frames` (McOptions).
// Every sum is exact (carmen/host/exact_sum.h) and every frame is estimated in the same block
// of kBlockFrames frames (aligned on multiples of kBlockFrames from frame 0) as in the whole
// run, so that the sums of the slices, merged, are those of the whole run bit for bit, whatever
// the slices and the thread count.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "carmen/host/config.h"
#include "carmen/host/exact_sum.h"
#include "carmen/recon/reconstructor.h"
#include "carmen/sim/simulator.h"
#include "carmen/sim/types.h"

namespace carmen::host {

/// One reconstructor of a run. recon null: a bound, by name: "uncorrected" (nothing corrected)
/// or "ideal" (the true modes 2..28, only the fitting error left).
struct McEntry {
  std::string name;
  std::shared_ptr<const recon::Reconstructor> recon;
};

struct McOptions {
  long frames = 1000;       ///< test frames
  std::uint64_t seed = 1;   ///< the frames' seed
  int threads = 1;
  long psf_frames = -1;     ///< long-exposure PSF of the first psf_frames frames (-1: all)
  long first = 0;           ///< this run's slice: frames [first, first + count) of `frames`
  long count = -1;          ///< -1: to the last frame
  bool keep_frame_errors = false;  ///< keep every frame's e2 (for paired differences)
  /// Called with (0, frames) before the first test frame, then after each block.
  std::function<void(long done, long total)> progress;
};

/// Running sums of one reconstructor on one case. The doubles are the exact sums rounded.
struct McSums {
  long frames = 0;
  double var_sum = 0.0, var_sum2 = 0.0;  ///< e2 and e2^2 summed, nm^2 and nm^4
  Eigen::VectorXd mode_sum;              ///< (t - c)^2 summed, per mode, nm^2
  sim::Map2D psf_sum;                    ///< PSFs summed (empty without PSF frames)
  long psf_frames = 0;
  std::vector<double> frame_e2;          ///< every frame's e2 in frame order, if kept
  /// What the doubles above are rounded from: what threads, shards and pooled cases add.
  struct Exact {
    ExactSum var, var2;
    ExactSums mode;  ///< per mode
    ExactSums psf;   ///< per pixel, row-major, psf_size^2 (empty without PSF frames)
    int psf_size = 0;
  } exact;
  /// Adds the sums of other frames (o's frame_e2 follows this one's), exactly.
  void merge(const McSums& o);
  /// Sets the doubles from the exact sums.
  void round();
};

/// WFE of a reconstructor: sqrt(mean e2) and its Monte-Carlo standard error.
struct Wfe {
  double nm = 0.0, err_nm = 0.0;
};
Wfe wfe(const McSums& s);

/// WFE(a) - WFE(b) on the same frames and the standard error of that difference (from the
/// frame-by-frame e2, above). Both need their frame errors kept, and a WFE > 0.
Wfe paired_difference(const McSums& a, const McSums& b);
/// The same from the two reconstructors' e2 of every frame.
Wfe paired_difference(const Eigen::Ref<const Eigen::VectorXd>& e2a,
                      const Eigen::Ref<const Eigen::VectorXd>& e2b);

/// A case's results: every entry's sums, in the order the entries were given.
struct McCase {
  std::vector<std::string> order;
  std::vector<McSums> sums;
  double pixel_scale_arcsec = 0.0;  ///< of the PSFs
  double wavelength_nm = 0.0;
  const McSums& at(const std::string& name) const;  ///< throws std::out_of_range
};

/// Frames held in memory for scoring many reconstructors one after another (the quantisation
/// study's search): slopes (arcsec, frames as columns), truth (nm) and each frame's fitting
/// error (nm^2).
struct McFrames {
  Eigen::MatrixXf slopes;
  Eigen::MatrixXd truth;
  Eigen::VectorXd fit_nm2;
};

class MonteCarlo {
 public:
  /// Frames are estimated in blocks of this many, aligned on its multiples from frame 0.
  static constexpr long kBlockFrames = 256;
  /// sc: a one-case scenario (ConfigError otherwise).
  MonteCarlo(const Scenario& sc, const McOptions& opt);
  ~MonteCarlo();
  MonteCarlo(const MonteCarlo&) = delete;
  MonteCarlo& operator=(const MonteCarlo&) = delete;

  int nslopes() const;
  int nmodes() const;
  /// The case's optical system and atmosphere (for reconstructors built on its geometry).
  const sim::MoaoSimulator& simulator() const;

  /// Streams the frames in blocks: simulates each, runs every entry on it, scores. on_block,
  /// if given, sees each block's first frame and every entry's estimates (nm, frames as
  /// columns).
  McCase run(const std::vector<McEntry>& entries,
             const std::function<void(long first, const std::vector<Eigen::MatrixXf>&)>&
                 on_block = {}) const;

  /// Every frame's slopes, truth and fitting error (of the slice), simulated once.
  McFrames frames() const;
  /// e2 of every frame of `f` for the estimates (nm, frames as columns).
  Eigen::VectorXd residual_variance(const McFrames& f, const Eigen::MatrixXd& estimates) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace carmen::host
