// Independent theory for the physics tests: integrals of the von Karman spectrum through the
// filter of the quantity being tested. Only the PSD formula is shared with the code under test.
#pragma once

#include <cmath>
#include <functional>

#include "carmen/sim/atmosphere.h"

namespace carmen::sim::theory {

/// integral_0^inf g(f) df by the midpoint rule in log f over [1e-12, 1e4] 1/m with `steps`
/// points per decade. At high f the integrands fall like f^(-8/3); at low f a piston-removed
/// Kolmogorov integrand grows like f^(-2/3), whose tail below 1e-12 is < 1e-4 of Delta_1.
inline double log_integral(const std::function<double(double)>& g, int steps_per_decade = 400) {
  const double lo = std::log(1e-12), hi = std::log(1e4);
  const int steps = static_cast<int>(16 * steps_per_decade);
  const double h = (hi - lo) / steps;
  double sum = 0.0;
  for (int i = 0; i < steps; ++i) {
    const double f = std::exp(lo + (i + 0.5) * h);
    sum += g(f) * f * h;
  }
  return sum;
}

/// Radial integral of an isotropic filter: integral PSD(f) H(f) 2 pi f df (rad^2 at 500 nm).
inline double filtered_variance(double r0_m, double L0_m, const std::function<double(double)>& h) {
  return log_integral(
      [&](double f) { return von_karman_psd(f, r0_m, L0_m) * h(f) * 2.0 * kPi * f; });
}

/// Fourier transform of a uniform annulus of outer diameter D and obscuration eps, unit at 0.
inline double annulus_ft(double f, double d_m, double eps) {
  auto airy = [](double x) { return x < 1e-8 ? 1.0 : 2.0 * std::cyl_bessel_j(1.0, x) / x; };
  const double x = kPi * d_m * f;
  return (airy(x) - eps * eps * airy(eps * x)) / (1.0 - eps * eps);
}

/// 1 - J0(y) without cancellation at small y (series y^2/4 - y^4/64 below 1e-3).
inline double one_minus_j0(double y) {
  return y < 1e-3 ? y * y / 4.0 - y * y * y * y / 64.0 : 1.0 - std::cyl_bessel_j(0.0, y);
}

/// Piston-removal filter 1 - A(f)^2 of the annulus, without cancellation at small f
/// (series (1 + eps^2) x^2 / 4 below x = 1e-3, x = pi D f).
inline double piston_filter(double f, double d_m, double eps) {
  const double x = kPi * d_m * f;
  if (x < 1e-3) return (1.0 + eps * eps) * x * x / 4.0;
  const double a = annulus_ft(f, d_m, eps);
  return 1.0 - a * a;
}

}  // namespace carmen::sim::theory

#include <gtest/gtest.h>

#include <sstream>
#include <string>

namespace carmen::sim::theory {

/// Running mean of independent samples and its Monte-Carlo standard error.
class Sample {
 public:
  void add(double v) {
    sum_ += v;
    sum2_ += v * v;
    ++n_;
  }
  double mean() const { return sum_ / n_; }
  double error() const {
    const double m = mean();
    return std::sqrt((sum2_ / n_ - m * m) / (n_ - 1.0));
  }

 private:
  double sum_ = 0.0, sum2_ = 0.0, n_ = 0.0;
};

/// Records one validation for docs/physics.md (scripts/physics_report.py reads the GoogleTest
/// JSON): the quantity, its theory value, the simulated value, its Monte-Carlo standard error
/// (0 when exact) and the relative tolerance the test applies.
inline void record(const std::string& key, const std::string& what, const std::string& unit,
                   double theory_value, double simulated, double mc_error, double tolerance) {
  std::ostringstream os;
  os.precision(6);
  os << "what=" << what << ";unit=" << unit << ";theory=" << theory_value << ";sim=" << simulated
     << ";err=" << mc_error << ";tol=" << tolerance;
  ::testing::Test::RecordProperty(key, os.str());
}

}  // namespace carmen::sim::theory
