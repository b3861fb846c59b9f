#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <stdexcept>

#include "carmen/sim/pupil.h"
#include "carmen/sim/rng.h"
#include "carmen/sim/zernike.h"

namespace carmen::sim {
namespace {

// ---------------------------------------------------------------------------------------------
// Indexing and the polynomials themselves

TEST(ZernikeNoll, FirstTwentyEightMatchNollTable) {
  // Noll (1976), Table I: (n, m) with m > 0 for the cos and m < 0 for the sin terms.
  const NollIndex table[28] = {{0, 0},  {1, 1},  {1, -1}, {2, 0},  {2, -2}, {2, 2},  {3, -1},
                               {3, 1},  {3, -3}, {3, 3},  {4, 0},  {4, 2},  {4, -2}, {4, 4},
                               {4, -4}, {5, 1},  {5, -1}, {5, 3},  {5, -3}, {5, 5},  {5, -5},
                               {6, 0},  {6, -2}, {6, 2},  {6, -4}, {6, 4},  {6, -6}, {6, 6}};
  for (int j = 1; j <= 28; ++j) {
    const NollIndex nm = noll_to_nm(j);
    EXPECT_EQ(nm.n, table[j - 1].n) << "j = " << j;
    EXPECT_EQ(nm.m, table[j - 1].m) << "j = " << j;
  }
}

TEST(ZernikeNoll, RejectsIndexBelowOne) {
  EXPECT_THROW(noll_to_nm(0), std::invalid_argument);
  EXPECT_THROW(zernike(-3, 0.5, 0.0), std::invalid_argument);
}

TEST(ZernikePolynomial, MatchesNollClosedForms) {
  // Closed forms from Noll's Table I; agreement to rounding (1e-13 on values of order 10).
  for (double rho : {0.0, 0.3, 0.77, 1.0}) {
    for (double t : {0.0, 0.4, 2.1, -1.3}) {
      const double r2 = rho * rho;
      EXPECT_NEAR(zernike(1, rho, t), 1.0, 1e-13);
      EXPECT_NEAR(zernike(2, rho, t), 2.0 * rho * std::cos(t), 1e-13);
      EXPECT_NEAR(zernike(3, rho, t), 2.0 * rho * std::sin(t), 1e-13);
      EXPECT_NEAR(zernike(4, rho, t), std::sqrt(3.0) * (2.0 * r2 - 1.0), 1e-13);
      EXPECT_NEAR(zernike(5, rho, t), std::sqrt(6.0) * r2 * std::sin(2.0 * t), 1e-13);
      EXPECT_NEAR(zernike(7, rho, t), std::sqrt(8.0) * (3.0 * r2 - 2.0) * rho * std::sin(t), 1e-13);
      EXPECT_NEAR(zernike(11, rho, t), std::sqrt(5.0) * (6.0 * r2 * r2 - 6.0 * r2 + 1.0), 1e-13);
      EXPECT_NEAR(zernike(16, rho, t),
                  std::sqrt(12.0) * (10.0 * r2 * r2 - 12.0 * r2 + 3.0) * rho * std::cos(t), 1e-13);
      EXPECT_NEAR(zernike(22, rho, t),
                  std::sqrt(7.0) * (20.0 * r2 * r2 * r2 - 30.0 * r2 * r2 + 12.0 * r2 - 1.0), 1e-13);
      EXPECT_NEAR(zernike(28, rho, t), std::sqrt(14.0) * r2 * r2 * r2 * std::cos(6.0 * t), 1e-13);
    }
  }
}

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton iteration on P_k from the usual
/// cosine guesses); exact for polynomials of degree <= 2k - 1.
void gauss_legendre(int k, Eigen::VectorXd& x, Eigen::VectorXd& w) {
  x.resize(k);
  w.resize(k);
  for (int i = 0; i < k; ++i) {
    double t = std::cos(kPi * (i + 0.75) / (k + 0.5));
    double dp = 1.0;
    for (int iter = 0; iter < 100; ++iter) {
      double p0 = 1.0, p1 = t;
      for (int l = 2; l <= k; ++l) {
        const double p2 = ((2.0 * l - 1.0) * t * p1 - (l - 1.0) * p0) / l;
        p0 = p1;
        p1 = p2;
      }
      dp = k * (t * p1 - p0) / (t * t - 1.0);
      const double step = p1 / dp;
      t -= step;
      if (std::abs(step) < 1e-16) break;
    }
    x(i) = t;
    w(i) = 2.0 / ((1.0 - t * t) * dp * dp);
  }
}

TEST(ZernikePolynomial, OrthonormalOnUnitDiscByQuadrature) {
  // Exact quadrature of the disc mean of Z_j Z_j' for j, j' <= 28: uniform in theta with 64
  // nodes (exact for trigonometric polynomials of degree < 64; here |m| + |m'| <= 12, and
  // pairs of different m or of cos with sin vanish), and Gauss-Legendre in u = rho^2, where
  // rho drho = du / 2 and the surviving products are polynomials of degree <= 6 in u (10 nodes
  // are exact to degree 19). The only error left is rounding: tolerance 1e-13.
  constexpr int kJmax = 28;
  constexpr int kNtheta = 64;
  Eigen::VectorXd xu, wu;
  gauss_legendre(10, xu, wu);
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(kJmax, kJmax);
  Eigen::VectorXd z(kJmax);
  for (int iu = 0; iu < xu.size(); ++iu) {
    const double rho = std::sqrt(0.5 * (xu(iu) + 1.0));
    const double w = wu(iu) / (2.0 * kNtheta);  // (du / 2) (dtheta) / pi, normalised
    for (int it = 0; it < kNtheta; ++it) {
      const double theta = 2.0 * kPi * it / kNtheta;
      for (int j = 1; j <= kJmax; ++j) z(j - 1) = zernike(j, rho, theta);
      gram.noalias() += w * z * z.transpose();
    }
  }
  const double err = (gram - Eigen::MatrixXd::Identity(kJmax, kJmax)).cwiseAbs().maxCoeff();
  EXPECT_LT(err, 1e-13);
}

// ---------------------------------------------------------------------------------------------
// The basis on the sampled pupil

TelescopeConfig unobscured(int nsub, int pixels_per_subap) {
  TelescopeConfig cfg;
  cfg.obscuration = 0.0;
  cfg.nsub = nsub;
  cfg.pixels_per_subap = pixels_per_subap;
  return cfg;
}

class ZernikeGramTest : public ::testing::TestWithParam<int> {};

TEST_P(ZernikeGramTest, CloseToIdentityOnFineUnobscuredPupil) {
  // Pixel-centre sampling of the disc: the interior sum is a midpoint rule (error O(dx^2),
  // ~1e-4 here), so the error is dominated by the jagged rim. The number of pixel centres in
  // a circle of radius R pixels differs from pi R^2 by a lattice-count error of typical size
  // R^(2/3), a relative error ~ R^(2/3) / (pi R^2), and it is weighted by Z^2 at the rim, at
  // most 2 (n + 1) = 14 for radial order 6. Twice that estimate (lattice-count errors
  // fluctuate in size and sign) is the tolerance: 0.035, 0.014 and 0.0054 for n = 128, 256 and
  // 512 samples across, where the measured max |G - I| is 0.012, 0.0034 and 0.0015.
  const int n = GetParam();
  const PupilGrid pupil(unobscured(n / 8, 8));
  const ZernikeBasis basis(pupil, 2, 28);
  const Eigen::MatrixXd gram = basis.modes().transpose() * basis.modes() / basis.npix();
  const double err =
      (gram - Eigen::MatrixXd::Identity(basis.nmode(), basis.nmode())).cwiseAbs().maxCoeff();
  const double radius_px = 0.5 * n;
  const double tolerance =
      2.0 * 14.0 * std::pow(radius_px, 2.0 / 3.0) / (kPi * radius_px * radius_px);
  RecordProperty("max_abs_gram_error", std::to_string(err));
  EXPECT_LT(err, tolerance) << "n = " << n;
}

INSTANTIATE_TEST_SUITE_P(Zernike, ZernikeGramTest, ::testing::Values(128, 256, 512));

/// Default CANARY pupil: D = 4.2 m, obscuration 0.25, 7 x 7 subapertures of 8 samples.
struct DefaultPupil {
  PupilGrid pupil{TelescopeConfig{}};
  ZernikeBasis basis{pupil};
};

Eigen::VectorXd random_coeffs(int nmode, double rms_nm, std::uint64_t stream) {
  Rng rng(20240611, stream);
  Eigen::VectorXd c(nmode);
  for (int i = 0; i < nmode; ++i) c(i) = rms_nm * rng.normal();
  return c;
}

/// Map of the given Zernike coefficients plus a piston inside the pupil and garbage outside,
/// which every method must ignore.
Map2D aberration(const DefaultPupil& p, const Eigen::VectorXd& c, double piston_nm) {
  Map2D phase = p.basis.synthesize(c);
  phase += piston_nm;
  phase = (p.pupil.mask() == 1.0).select(phase, 1e9);
  return phase;
}

TEST(ZernikeBasis, DefaultShape) {
  const DefaultPupil p;
  EXPECT_EQ(p.basis.nmode(), 27);
  EXPECT_EQ(p.basis.jmin(), 2);
  EXPECT_EQ(p.basis.jmax(), 28);
  EXPECT_EQ(p.basis.npix(), p.pupil.npix_pupil());
  EXPECT_EQ(p.basis.modes().rows(), p.pupil.npix_pupil());
  EXPECT_EQ(p.basis.modes().cols(), 27);
}

TEST(ZernikeBasis, FitRecoversInjectedCoefficientsWithLargePiston) {
  // Exact representable data: the only error is rounding in a 27 x ~2000 product, ~1e-13
  // relative, and the projector's rows sum to zero so the 100 um piston does not leak.
  const DefaultPupil p;
  const Eigen::VectorXd c = random_coeffs(p.basis.nmode(), 150.0, 1);
  const Map2D phase = aberration(p, c, 1.0e5);
  const Eigen::VectorXd fitted = p.basis.fit(phase);
  EXPECT_LT((fitted - c).norm() / c.norm(), 1e-9);
  const Eigen::VectorXd gathered = p.basis.fit_gathered(p.basis.gather(phase));
  EXPECT_EQ((gathered - fitted).cwiseAbs().maxCoeff(), 0.0);
}

/// Least squares on the raw modes with no piston term: what a fit that ignores the annulus
/// does. Uses a QR of the raw npix x nmode mode matrix.
Eigen::VectorXd naive_fit(const ZernikeBasis& basis, const Eigen::VectorXd& values) {
  return basis.modes().colPivHouseholderQr().solve(values);
}

TEST(ZernikeBasis, NaiveFitIgnoringPistonIsWrongOnAnnulus) {
  // On the default annulus Z4, Z11 and Z22 have pupil means of 0.116, -0.115 and 0.127, so a
  // constant is partly representable by the modes: the raw-mode least squares fit of a
  // constant 1 is 0.25 Z4 - 0.28 Z11 + 0.28 Z22 (norm 0.46). A fit without piston in the model
  // therefore turns a piston p into a coefficient error of 0.46 p: 460 nm for the 1 um piston
  // used here, small for a turbulent phase screen. ZernikeBasis::fit is exact on the same
  // data.
  const DefaultPupil p;
  const Eigen::VectorXd c = random_coeffs(p.basis.nmode(), 100.0, 2);
  const Map2D phase = aberration(p, c, 1000.0);
  const Eigen::VectorXd values = p.basis.gather(phase);

  const double err_ours = (p.basis.fit_gathered(values) - c).norm();
  const double err_naive = (naive_fit(p.basis, values) - c).norm();
  RecordProperty("naive_error_nm", std::to_string(err_naive));
  EXPECT_LT(err_ours, 1e-9 * c.norm());
  EXPECT_GT(err_naive, 400.0);
}

TEST(ZernikeBasis, NaiveFitOfDemeanedDataIsStillWrong) {
  // Removing only the data mean is not enough: the modes keep their own piston. 500 nm of
  // pure defocus has a pupil mean of 0.116 * 500 = 58 nm; demeaning the data leaves the naive
  // fit to represent -58 nm of piston with the modes, an error of 0.46 * 58 = 27 nm.
  const DefaultPupil p;
  Eigen::VectorXd c = Eigen::VectorXd::Zero(p.basis.nmode());
  c(4 - p.basis.jmin()) = 500.0;
  Eigen::VectorXd values = p.basis.gather(aberration(p, c, 0.0));
  values.array() -= values.mean();
  const double err_ours = (p.basis.fit_gathered(values) - c).norm();
  const double err_naive = (naive_fit(p.basis, values) - c).norm();
  RecordProperty("naive_demeaned_error_nm", std::to_string(err_naive));
  EXPECT_LT(err_ours, 1e-9 * c.norm());
  EXPECT_GT(err_naive, 20.0);
}

TEST(ZernikeBasis, ResidualOfRandomMapIsMeanFreeAndOrthogonalToModes) {
  const DefaultPupil p;
  Rng rng(7, 3);
  Map2D phase(p.pupil.n(), p.pupil.n());
  for (Eigen::Index i = 0; i < phase.size(); ++i) phase.data()[i] = 500.0 + 100.0 * rng.normal();
  const Eigen::VectorXd c = p.basis.fit(phase);
  const Map2D res = p.basis.residual(phase, c);
  const Eigen::VectorXd r = p.basis.gather(res);
  // Normal equations of the piston-in-the-model fit: r is orthogonal to 1 and to every mode.
  // Rounding scale: |r| ~ 100 nm * sqrt(npix) ~ 5e3, so 1e-8 is ~1e-12 relative.
  EXPECT_NEAR(r.sum(), 0.0, 1e-8);
  EXPECT_LT((p.basis.modes().transpose() * r).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT(p.basis.fit_gathered(r).cwiseAbs().maxCoeff(), 1e-10);
  // Zero outside the pupil.
  EXPECT_EQ((p.pupil.mask() == 0.0).select(res, 0.0).cwiseAbs().maxCoeff(), 0.0);
}

TEST(ZernikeBasis, GramGivesTheResidualVarianceOfAnyEstimateWithoutAMap) {
  const DefaultPupil p;
  Rng rng(8, 3);
  Map2D phase(p.pupil.n(), p.pupil.n());
  for (Eigen::Index i = 0; i < phase.size(); ++i) phase.data()[i] = 300.0 + 80.0 * rng.normal();
  phase += p.basis.synthesize(random_coeffs(p.basis.nmode(), 200.0, 5));
  const Eigen::VectorXd t = p.basis.fit(phase);
  const Eigen::MatrixXd g = p.basis.gram();
  auto pupil_var = [&](const Map2D& m) {
    const Eigen::VectorXd v = p.basis.gather(m);
    return (v.array() - v.mean()).square().mean();
  };
  const double fit_var = pupil_var(phase) - t.dot(g * t);
  EXPECT_NEAR(fit_var, pupil_var(p.basis.residual(phase, t)), 1e-9 * pupil_var(phase));
  for (std::uint64_t s = 6; s < 9; ++s) {
    const Eigen::VectorXd c = t + random_coeffs(p.basis.nmode(), 10.0, s);
    const Eigen::VectorXd d = t - c;
    // Rounding of sums of ~3000 samples of variance ~1e5: 1e-9 relative.
    EXPECT_NEAR(pupil_var(phase - p.basis.synthesize(c)), fit_var + d.dot(g * d),
                1e-9 * pupil_var(phase));
  }
}

TEST(ZernikeBasis, ResidualOfModeSumIsZero) {
  const DefaultPupil p;
  const Eigen::VectorXd c = random_coeffs(p.basis.nmode(), 150.0, 4);
  const Map2D phase = aberration(p, c, -3000.0);
  EXPECT_LT(p.basis.residual(phase, c).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ZernikeBasis, SynthesizeIsZeroOutsidePupilAndMatchesModes) {
  const DefaultPupil p;
  const Eigen::VectorXd c = random_coeffs(p.basis.nmode(), 1.0, 5);
  const Map2D map = p.basis.synthesize(c);
  EXPECT_EQ((p.pupil.mask() == 0.0).select(map, 0.0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT((p.basis.gather(map) - p.basis.modes() * c).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(ZernikeBasis, ModesFollowNollConventionOnGrid) {
  // Z2 is x tilt, Z3 y tilt, with radius D/2: at a sample (x, y), Z2 = 2 x / R, Z3 = 2 y / R.
  const DefaultPupil p;
  const ZernikeBasis tilt(p.pupil, 2, 3);
  const double radius = 0.5 * p.pupil.diameter_m();
  Map2D x(p.pupil.n(), p.pupil.n()), y(p.pupil.n(), p.pupil.n());
  for (int iy = 0; iy < p.pupil.n(); ++iy)
    for (int ix = 0; ix < p.pupil.n(); ++ix) {
      x(iy, ix) = 2.0 * p.pupil.coord_m(ix) / radius;
      y(iy, ix) = 2.0 * p.pupil.coord_m(iy) / radius;
    }
  EXPECT_LT((tilt.modes().col(0) - tilt.gather(x)).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((tilt.modes().col(1) - tilt.gather(y)).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(ZernikeBasis, RejectsBadArguments) {
  const PupilGrid pupil{TelescopeConfig{}};
  EXPECT_THROW(ZernikeBasis(pupil, 1, 10), std::invalid_argument);
  EXPECT_THROW(ZernikeBasis(pupil, 5, 4), std::invalid_argument);
  const ZernikeBasis basis(pupil);
  EXPECT_THROW(basis.fit(Map2D::Zero(10, 10)), std::invalid_argument);
  EXPECT_THROW(basis.fit_gathered(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(basis.synthesize(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  // 2 x 2 samples cannot carry 27 modes.
  TelescopeConfig coarse;
  coarse.obscuration = 0.0;
  coarse.nsub = 1;
  coarse.pixels_per_subap = 2;
  EXPECT_THROW(ZernikeBasis(PupilGrid(coarse)), std::invalid_argument);
}

}  // namespace
}  // namespace carmen::sim
