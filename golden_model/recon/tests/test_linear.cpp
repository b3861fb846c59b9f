#include <gtest/gtest.h>

#include "carmen/recon/linear.h"
#include "carmen/sim/rng.h"

namespace carmen::recon {
namespace {

Eigen::MatrixXf normal(int rows, int cols, std::uint64_t seed) {
  sim::Rng rng(seed, 2);
  Eigen::MatrixXf m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = static_cast<float>(rng.normal());
  return m;
}

TEST(LinearEstimator, RecoversAnExactAffineMap) {
  const Eigen::MatrixXf x = normal(10, 4000, 1);
  const Eigen::MatrixXf a = normal(3, 10, 2);
  Eigen::MatrixXf y = a * x;
  y.colwise() += Eigen::Vector3f(1.0f, -2.0f, 0.5f);
  const LinearEstimator e = LinearEstimator::learn(x, y, 0.0);
  EXPECT_LT((e.matrix().cast<float>() - a).cwiseAbs().maxCoeff(), 1e-4f);
  EXPECT_LT((e.predict(x) - y).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(LinearEstimator, IsTheMmseEstimatorUnderNoise) {
  // y = x1 + n, n ~ N(0, 1), x = (x1, x2) with x1 ~ N(0, 1): the MMSE weight on x1 is 1
  // and on x2 0 (independent); with y = x1 observed through x = x1 + m, m ~ N(0, 1), the
  // weight is var(x1) / (var(x1) + var(m)) = 0.5. 20000 samples: standard error ~0.007.
  const Eigen::MatrixXf x1 = normal(1, 20000, 3);
  const Eigen::MatrixXf m = normal(1, 20000, 4);
  const Eigen::MatrixXf x = x1 + m;
  const LinearEstimator e = LinearEstimator::learn(x, x1, 0.0);
  EXPECT_NEAR(e.matrix()(0, 0), 0.5, 0.03);
}

TEST(LinearEstimator, RejectsBadInput) {
  EXPECT_THROW(LinearEstimator::learn(normal(3, 10, 5), normal(2, 9, 6), 0.0),
               std::invalid_argument);
  const Eigen::MatrixXf singular = Eigen::MatrixXf::Zero(3, 10);
  EXPECT_THROW(LinearEstimator::learn(singular, normal(2, 10, 6), 0.0), std::runtime_error);
  const LinearEstimator e = LinearEstimator::learn(normal(3, 100, 7), normal(2, 100, 8), 1e-6);
  EXPECT_THROW(e.predict(Eigen::MatrixXf::Zero(4, 2)), std::invalid_argument);
}

}  // namespace
}  // namespace carmen::recon

#include "carmen/sim/simulator.h"

namespace carmen::recon {
namespace {

TEST(LearnApply, ApproachesTheIdealBoundOnAGroundLayerAsLearnFramesGrow) {
  // A ground layer is seen identically by every WFS and the target: L+A's error in modes
  // 2..28 must shrink as the learn set grows (the covariance estimate converges) and end at a
  // small fraction of the uncorrected rms. The remainder is what 7x7 slopes cannot see of the
  // higher modes (aliasing), not a learning error.
  sim::SimConfig sc;
  sim::AtmosphereConfig atm;
  atm.layers = {{0.0, 1.0, 0.0, 0.0}};
  const sim::MoaoSimulator simulator(sc, {atm});
  auto samples = [&](int n, std::uint64_t seed) {
    Eigen::MatrixXf x(simulator.nslopes(), n), y(simulator.nmodes(), n);
    sim::Frame f;
    for (int k = 0; k < n; ++k) {
      simulator.simulate(0, seed, k, f);
      x.col(k) = f.slopes_arcsec.cast<float>();
      y.col(k) = f.zernikes_nm.cast<float>();
    }
    return std::make_pair(x, y);
  };
  const auto test = samples(1000, 99);
  auto error = [&](int learn) {
    const auto l = samples(learn, 7);
    const LinearEstimator e = LinearEstimator::learn(l.first, l.second, 1e-6);
    return std::sqrt((e.predict(test.first) - test.second).squaredNorm() / 1000.0);
  };
  const double uncorrected = std::sqrt(test.second.squaredNorm() / 1000.0);
  const double e300 = error(300), e1000 = error(1000), e5000 = error(5000);
  EXPECT_GT(e300, e1000);
  EXPECT_GT(e1000, e5000);
  EXPECT_LT(e5000, 0.15 * uncorrected) << e300 << " " << e1000 << " " << e5000;
}

}  // namespace
}  // namespace carmen::recon
