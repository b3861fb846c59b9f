#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "carmen/sim/rng.h"

namespace carmen::sim {
namespace {

TEST(Rng, StreamsAreReproducibleAndDistinct) {
  Rng a(7, 3), b(7, 3), c(7, 4), d(8, 3);
  for (int i = 0; i < 100; ++i) {
    const auto x = a();
    EXPECT_EQ(x, b());
    EXPECT_NE(x, c());
    EXPECT_NE(x, d());
  }
}

TEST(Rng, NormalMomentsMatchStandardNormal) {
  // 1e6 samples: standard errors are 1e-3 on the mean and 1.4e-3 on the variance; 5 sigma.
  Rng rng(1, 0);
  std::vector<double> v(1000000);
  rng.fill_normal(v.data(), v.size());
  double s1 = 0.0, s2 = 0.0, s4 = 0.0;
  for (double x : v) {
    s1 += x;
    s2 += x * x;
    s4 += x * x * x * x;
  }
  const double n = static_cast<double>(v.size());
  EXPECT_NEAR(s1 / n, 0.0, 5e-3);
  EXPECT_NEAR(s2 / n, 1.0, 7e-3);
  EXPECT_NEAR(s4 / n, 3.0, 0.05);  // kurtosis: std error ~ sqrt(96/n) = 0.01
}

}  // namespace
}  // namespace carmen::sim
