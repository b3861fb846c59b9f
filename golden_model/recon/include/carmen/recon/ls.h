// Least-squares tomography with virtual deformable mirrors (Ellerbroek 1994; Fusco et al. 2001):
// zonal virtual DMs at chosen altitudes, an interaction matrix from the simulator's own optics,
// a regularised inverse, and the DM shapes seen along the target direction fitted with the
// Zernike modes. The result is one matrix: slopes (arcsec) -> on-axis Zernikes (nm).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "carmen/recon/linear.h"
#include "carmen/sim/geometry.h"
#include "carmen/sim/pupil.h"
#include "carmen/sim/zernike.h"

namespace carmen::recon {

struct VirtualDm {
  double altitude_m = 0.0;
  double pitch_m = 0.6;  ///< actuator spacing (the subaperture size by default)
};

/// Inverse of the interaction matrix D (slopes x actuators): a_hat = (D^T D + mu I)^-1 D^T s
/// with mu = conditioning * (largest eigenvalue of D^T D) (Tikhonov), or the truncated SVD
/// dropping singular values below sqrt(conditioning) * the largest (TSVD).
enum class Inversion { kTikhonov, kTsvd };

struct LsConfig {
  std::vector<VirtualDm> dms{{0.0, 0.6}, {10000.0, 0.6}};
  double conditioning = 1e-2;
  Inversion inversion = Inversion::kTikhonov;
};

struct LsModel {
  Eigen::MatrixXd interaction;    ///< nslopes x nact, arcsec per nm of actuator stroke
  Eigen::MatrixXd control;        ///< nact x nslopes
  Eigen::MatrixXd projection;     ///< nmodes x nact: target-direction DM shape -> Zernikes
  Eigen::MatrixXd reconstructor;  ///< nmodes x nslopes = projection * control
  std::vector<int> actuators_per_dm;
};

/// Builds the model on the geometric Shack-Hartmann model of `pupil`. Actuators of a DM at
/// altitude h lie on a square grid of the given pitch, centred on the axis, covering the
/// meta-pupil of the guide stars and the target (radius D/2 + h max|theta| + one pitch);
/// influence functions are bilinear tents of half-width one pitch, in nm of OPD per unit.
LsModel build_ls(const sim::PupilGrid& pupil, const sim::ZernikeBasis& zernike,
                 const std::vector<sim::Source>& guide_stars, const sim::Source& target,
                 const LsConfig& cfg);

/// (Re)computes control and reconstructor of a model for another conditioning.
void invert_ls(LsModel& m, double conditioning, Inversion inversion);

/// The affine estimator form of a model (for the Reconstructor interface).
LinearEstimator ls_estimator(const LsModel& m);

/// "Optimised by experimentation" (paper, sec. 4): tries every combination of the candidate
/// altitude sets, pitches and conditionings and keeps the one with the lowest rms Zernike
/// error on the calibration samples (slopes n x N, truth nmodes x N) - never the test frames.
struct LsSearch {
  std::vector<std::vector<double>> altitude_sets{
      {0.0}, {0.0, 5000.0}, {0.0, 10000.0}, {0.0, 4000.0, 12000.0}};
  std::vector<double> pitches_m{0.6, 0.42};
  std::vector<double> conditionings{1e-4, 1e-3, 1e-2, 1e-1};
  Inversion inversion = Inversion::kTikhonov;
};

struct LsTrial {
  LsConfig config;
  double rms_error_nm;  ///< sqrt(mean over samples of the sum over modes of the squared error)
};

struct LsSearchResult {
  LsConfig best;
  LsModel model;
  std::vector<LsTrial> trials;
};

LsSearchResult search_ls(const sim::PupilGrid& pupil, const sim::ZernikeBasis& zernike,
                         const std::vector<sim::Source>& guide_stars, const sim::Source& target,
                         const LsSearch& search, const Eigen::Ref<const Eigen::MatrixXf>& slopes,
                         const Eigen::Ref<const Eigen::MatrixXf>& truth);

std::string describe(const LsConfig& cfg);

}  // namespace carmen::recon
