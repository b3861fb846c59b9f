// The one reconstructor interface: guide-star slopes in, on-axis Zernike coefficients out.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "carmen/recon/linear.h"
#include "carmen/recon/mlp.h"

namespace carmen::recon {

class Reconstructor {
 public:
  virtual ~Reconstructor() = default;
  /// slopes: nslopes x N (arcsec, carmen slope order) -> nmodes x N (nm, Noll 2..28).
  virtual Eigen::MatrixXf reconstruct(const Eigen::Ref<const Eigen::MatrixXf>& slopes) const = 0;
};

/// Any affine estimator (L+A, carmen_linear, LS's control matrix).
class LinearReconstructor : public Reconstructor {
 public:
  explicit LinearReconstructor(LinearEstimator e) : e_(std::move(e)) {}
  Eigen::MatrixXf reconstruct(const Eigen::Ref<const Eigen::MatrixXf>& slopes) const override {
    return e_.predict(slopes);
  }
  const LinearEstimator& estimator() const { return e_; }

 private:
  LinearEstimator e_;
};

/// The CARMEN network, run with its scaling folded into the weights.
class MlpReconstructor : public Reconstructor {
 public:
  explicit MlpReconstructor(const Mlp& net) : net_(net.folded()) {}
  Eigen::MatrixXf reconstruct(const Eigen::Ref<const Eigen::MatrixXf>& slopes) const override {
    return net_.predict(slopes);
  }
  const Mlp& folded_network() const { return net_; }

 private:
  Mlp net_;
};

}  // namespace carmen::recon
