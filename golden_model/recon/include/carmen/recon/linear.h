// Linear minimum-mean-square-error estimator of the on-axis Zernikes from the slopes, learned
// from samples: the Learn & Apply reconstructor (Vidal et al. 2010) when the samples are a
// calibration run of the atmosphere, `carmen_linear` when they are CARMEN's training set.
#pragma once

#include <Eigen/Core>

namespace carmen::recon {

/// y = W (x - x_mean) + y_mean, W = C_yx (C_xx + lambda I)^-1, with the covariances of the
/// learn samples and lambda = regularisation * trace(C_xx) / n_in (Tikhonov, relative to the
/// mean slope variance, so the number means the same whatever the slope units).
class LinearEstimator {
 public:
  LinearEstimator() = default;
  /// x: n_in x N slopes (arcsec), y: n_out x N truth (nm). Throws std::invalid_argument.
  static LinearEstimator learn(const Eigen::Ref<const Eigen::MatrixXf>& x,
                               const Eigen::Ref<const Eigen::MatrixXf>& y, double regularisation);

  /// A given matrix (n_out x n_in) and offset: y = W x + b (e.g. LS's reconstructor).
  static LinearEstimator from_matrix(const Eigen::Ref<const Eigen::MatrixXd>& w,
                                     const Eigen::Ref<const Eigen::VectorXd>& b);

  /// n_out x N estimates (nm) of slopes n_in x N (arcsec).
  Eigen::MatrixXf predict(const Eigen::Ref<const Eigen::MatrixXf>& x) const;

  const Eigen::MatrixXd& matrix() const { return w_; }
  double regularisation() const { return regularisation_; }
  long learn_samples() const { return samples_; }

 private:
  void finalise();  ///< float copies for predict
  Eigen::MatrixXd w_;
  Eigen::VectorXd x_mean_, y_mean_;
  Eigen::MatrixXf wf_;  ///< w_ in float
  Eigen::VectorXf bf_;  ///< y_mean - w x_mean in float
  double regularisation_ = 0.0;
  long samples_ = 0;
};

}  // namespace carmen::recon
