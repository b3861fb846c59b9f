// Noll (1976) residual variances after removing the first J Zernike modes, Kolmogorov limit,
// unobscured pupil: the end-to-end check of screens (incl. subharmonics), pupil and Zernike fit.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "carmen/sim/atmosphere.h"
#include "carmen/sim/zernike.h"
#include "theory.h"

namespace carmen::sim {
namespace {

struct NollCase {
  int j;
  double delta;      ///< Delta_J / (D/r0)^(5/3), rad^2
  double tolerance;  ///< relative, from the issue's acceptance criteria
};

// Noll 1976, Table IV (J <= 21); J = 28 from his asymptotic 0.2944 J^(-sqrt(3)/2) corrected
// by its 1.4% excess at J = 21, as quoted in the issue (0.0162). All five are checked against
// the integral of the spectrum below.
const std::vector<NollCase> kNoll = {{3, 0.134, 0.10},
                                     {6, 0.0648, 0.05},
                                     {10, 0.0401, 0.05},
                                     {21, 0.0208, 0.05},
                                     {28, 0.0162, 0.05}};

int radial_order(int j) {
  int n = 0;
  while ((n + 1) * (n + 2) / 2 < j) ++n;
  return n;
}

/// Delta_J / (D/r0)^(5/3) from the Kolmogorov spectrum: int PSD [1 - A^2 - sum_{j=2..J} Q_j^2],
/// Q_j^2 = (n+1) [2 J_{n+1}(x)/x]^2 (angle-averaged), x = pi D f, all in one integrand so that
/// the large terms cancel pointwise rather than after integration.
double noll_delta_exact(int jmax) {
  return theory::filtered_variance(1.0, 1e12, [&](double f) {
    double h = theory::piston_filter(f, 1.0, 0.0);
    const double x = kPi * f;
    for (int j = 2; j <= jmax; ++j) {
      const int n = radial_order(j);
      // No cut-off at small x: setting q = 0 there leaves the piston filter's x^2/4 without
      // the tilt terms that cancel it, and the Kolmogorov f^(-11/3) turns that into +0.0015.
      const double q = 2.0 * std::cyl_bessel_j(n + 1.0, x) / x;
      h -= (n + 1.0) * q * q;
    }
    return h;
  });
}

TEST(Noll, TableAgreesWithTheSpectrumIntegral) {
  // Delta_1 cross-check: 0.5 <D(|r1 - r2|)> over pairs of pupil points = 3.4419 E[d^(5/3)],
  // d the distance of two random points of a unit disc, E = 0.29995 (quadrature of the
  // disc-distance density, and a 2e7-pair Monte Carlo): 1.0324. Noll prints 1.0299 (0.24% low);
  // his Delta_J for J >= 3 agree with the integral to 0.5%, his mode variances too.
  EXPECT_NEAR(noll_delta_exact(1), 1.0324, 1e-3);
  EXPECT_NEAR(noll_delta_exact(1) - noll_delta_exact(2), 0.448, 1e-3);
  EXPECT_NEAR(noll_delta_exact(3) - noll_delta_exact(4), 0.0232, 2e-4);
  for (const auto& c : kNoll) {
    const double exact = noll_delta_exact(c.j);
    theory::record("noll_exact_" + std::to_string(c.j),
                   "Delta_" + std::to_string(c.j) + ": Noll's table against the spectrum integral",
                   "rad^2", exact, c.delta, 0.0, 0.01);
    EXPECT_NEAR(c.delta / exact, 1.0, 0.01) << "J = " << c.j;
  }
}

TEST(Noll, ResidualVariancesOfSimulatedScreens) {
  // D = 4.2 m, D/r0 = 10, L0 = 100 km (Kolmogorov limit), unobscured pupil sampled 128
  // across (so the power above the screen's Nyquist frequency is < 0.5% of Delta_28), screens
  // of 2 D with 3 subharmonic levels. 1000 screens: the frame-to-frame scatter of the residual
  // variance is 30-60% for these J, so the MC error is < 2% and is checked.
  TelescopeConfig tc;
  tc.diameter_m = 4.2;
  tc.obscuration = 0.0;
  tc.nsub = 1;
  tc.pixels_per_subap = 128;
  const PupilGrid pupil(tc);
  const double r0 = 0.42;
  ScreenConfig sc;
  sc.size = 256;
  sc.dx_m = pupil.dx_m();
  sc.r0_m = r0;
  sc.L0_m = 1e5;
  const PhaseScreenGenerator gen(sc);
  std::vector<ZernikeBasis> bases;
  for (const auto& c : kNoll) bases.emplace_back(pupil, 2, c.j);

  const double nm_per_rad = kR0WavelengthNm / (2.0 * kPi);
  const double scale = std::pow(tc.diameter_m / r0, 5.0 / 3.0);
  const int n = pupil.n(), off = (sc.size - n) / 2;
  const double npix = pupil.mask().sum();
  std::vector<theory::Sample> delta(kNoll.size());
  Rng rng(2012, 0);
  Map2D a, b;
  const int npairs = 500;
  for (int k = 0; k < npairs; ++k) {
    gen.generate_pair(rng, a, b);
    for (const Map2D* scr : {&a, &b}) {
      const Map2D phase = scr->block(off, off, n, n) / nm_per_rad;
      for (std::size_t ic = 0; ic < kNoll.size(); ++ic) {
        const Map2D res = bases[ic].residual(phase, bases[ic].fit(phase));
        const double v = (res.square() * pupil.mask()).sum() / npix / scale;
        delta[ic].add(v);
      }
    }
  }
  for (std::size_t ic = 0; ic < kNoll.size(); ++ic) {
    const double mean = delta[ic].mean(), err = delta[ic].error();
    theory::record("noll_" + std::to_string(kNoll[ic].j),
                   "Noll residual Delta_" + std::to_string(kNoll[ic].j) + " / (D/r0)^(5/3)",
                   "rad^2", kNoll[ic].delta, mean, err, kNoll[ic].tolerance);
    EXPECT_LT(err / kNoll[ic].delta, 0.03) << "MC error too large, J = " << kNoll[ic].j;
    EXPECT_NEAR(mean / kNoll[ic].delta, 1.0, kNoll[ic].tolerance)
        << "J = " << kNoll[ic].j << " simulated " << mean << " +- " << err;
  }
}

}  // namespace
}  // namespace carmen::sim
