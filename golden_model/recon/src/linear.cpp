#include "carmen/recon/linear.h"

#include <Eigen/Cholesky>
#include <stdexcept>
#include <string>

namespace carmen::recon {

LinearEstimator LinearEstimator::learn(const Eigen::Ref<const Eigen::MatrixXf>& x,
                                       const Eigen::Ref<const Eigen::MatrixXf>& y,
                                       double regularisation) {
  if (x.cols() != y.cols())
    throw std::invalid_argument("linear estimator: slopes and truth have different sample counts");
  if (x.cols() < 2) throw std::invalid_argument("linear estimator: need at least 2 samples");
  if (!(regularisation >= 0.0))
    throw std::invalid_argument("linear estimator: regularisation must be >= 0");
  LinearEstimator e;
  e.regularisation_ = regularisation;
  e.samples_ = x.cols();
  const double n = static_cast<double>(x.cols());
  e.x_mean_ = x.cast<double>().rowwise().mean();
  e.y_mean_ = y.cast<double>().rowwise().mean();
  // Accumulate in double, in chunks, without a double copy of the whole set.
  Eigen::MatrixXd cxx = Eigen::MatrixXd::Zero(x.rows(), x.rows());
  Eigen::MatrixXd cyx = Eigen::MatrixXd::Zero(y.rows(), x.rows());
  constexpr Eigen::Index kChunk = 8192;
  for (Eigen::Index c0 = 0; c0 < x.cols(); c0 += kChunk) {
    const Eigen::Index m = std::min(kChunk, x.cols() - c0);
    const Eigen::MatrixXd xc = x.middleCols(c0, m).cast<double>().colwise() - e.x_mean_;
    const Eigen::MatrixXd yc = y.middleCols(c0, m).cast<double>().colwise() - e.y_mean_;
    cxx.selfadjointView<Eigen::Lower>().rankUpdate(xc);
    cyx.noalias() += yc * xc.transpose();
  }
  cxx = cxx.selfadjointView<Eigen::Lower>();
  cxx /= n;
  cyx /= n;
  const double lambda = regularisation * cxx.trace() / static_cast<double>(x.rows());
  cxx.diagonal().array() += lambda;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(cxx);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-14))
    throw std::runtime_error("linear estimator: the slope covariance is singular (rcond " +
                             std::to_string(ldlt.rcond()) +
                             "); increase the regularisation or the learn samples");
  // W = C_yx C_xx^-1  <=>  C_xx W^T = C_yx^T (C_xx symmetric).
  e.w_ = ldlt.solve(cyx.transpose()).transpose();
  e.finalise();
  return e;
}

LinearEstimator LinearEstimator::from_matrix(const Eigen::Ref<const Eigen::MatrixXd>& w,
                                             const Eigen::Ref<const Eigen::VectorXd>& b) {
  if (b.size() != w.rows())
    throw std::invalid_argument("linear estimator: offset size does not match the matrix");
  LinearEstimator e;
  e.w_ = w;
  e.x_mean_ = Eigen::VectorXd::Zero(w.cols());
  e.y_mean_ = b;
  e.finalise();
  return e;
}

Eigen::MatrixXf LinearEstimator::predict(const Eigen::Ref<const Eigen::MatrixXf>& x) const {
  if (x.rows() != w_.cols())
    throw std::invalid_argument("linear estimator: " + std::to_string(x.rows()) +
                                " slopes given, it was learned on " + std::to_string(w_.cols()));
  Eigen::MatrixXf y = wf_ * x;
  y.colwise() += bf_;
  return y;
}

void LinearEstimator::finalise() {
  wf_ = w_.cast<float>();
  bf_ = (y_mean_ - w_ * x_mean_).cast<float>();
}

}  // namespace carmen::recon
