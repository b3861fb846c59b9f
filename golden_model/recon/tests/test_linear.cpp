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
