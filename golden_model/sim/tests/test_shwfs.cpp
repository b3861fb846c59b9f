#include <gtest/gtest.h>

#include <cmath>

#include "carmen/sim/atmosphere.h"
#include "carmen/sim/shwfs.h"
#include "theory.h"

namespace carmen::sim {
namespace {

TEST(GeometricWfs, PureTiltGivesItsAngleInEverySubaperture) {
  const PupilGrid pupil(TelescopeConfig{});
  const GeometricShwfs wfs(pupil);
  const double ax = 0.3 * kArcsecToRad, ay = -0.2 * kArcsecToRad;  // OPD gradient, rad
  Map2D opd(pupil.n(), pupil.n());
  for (int iy = 0; iy < pupil.n(); ++iy)
    for (int ix = 0; ix < pupil.n(); ++ix)
      opd(iy, ix) = 1e9 * (ax * pupil.coord_m(ix) + ay * pupil.coord_m(iy));
  Eigen::VectorXd s(wfs.nslopes());
  wfs.measure(opd, s);
  const int nsa = pupil.nvalid();
  for (int isa = 0; isa < nsa; ++isa) {
    EXPECT_NEAR(s(isa), 0.3, 1e-12);
    EXPECT_NEAR(s(nsa + isa), -0.2, 1e-12);
  }
}

/// Theory of this estimator's one-axis slope variance (arcsec^2): the 2-D integral of the
/// von Karman PSD times |H|^2, H the transfer function of "difference of the mean of the last
/// and first sample columns over (p-1) dx":
///   |H(fx, fy)|^2 = (2 sin(pi fx L) / L)^2 [sin(p pi fy dx) / (p sin(pi fy dx))]^2, L=(p-1)dx.
/// Integrated in polar coordinates up to f_max (band-limited screens: the Nyquist square).
/// `ideal`: instead, the true mean gradient over the d = p dx square (G-tilt),
///   |H|^2 = (2 sin(pi fx d) / d)^2 sinc^2(fy d).
double slope_variance_theory(double r0, double L0, int p, double dx, bool band_limited,
                             bool ideal = false) {
  const double len = ideal ? p * dx : (p - 1) * dx;
  const double fn = 0.5 / dx;
  const double nm_per_rad = kR0WavelengthNm / (2.0 * kPi);
  const double to_arcsec = 1e-9 * kRadToArcsec * nm_per_rad;
  const int nang = 720;
  double total = 0.0;
  for (int ia = 0; ia < nang; ++ia) {
    const double ang = (ia + 0.5) * 2.0 * kPi / nang;
    const double c = std::cos(ang), s = std::sin(ang);
    total += theory::log_integral(
                 [&](double f) {
                   const double fx = f * c, fy = f * s;
                   if (band_limited && (std::fabs(fx) > fn || std::fabs(fy) > fn)) return 0.0;
                   const double hx = 2.0 * std::sin(kPi * fx * len) / len;
                   const double den = ideal ? p * kPi * fy * dx : p * std::sin(kPi * fy * dx);
                   const double hy =
                       std::fabs(den) < 1e-12 ? 1.0 : std::sin(p * kPi * fy * dx) / den;
                   return von_karman_psd(f, r0, L0) * hx * hx * hy * hy * f;
                 },
                 200) *
             2.0 * kPi / nang;
  }
  return total * to_arcsec * to_arcsec;
}

TEST(GeometricWfs, SlopeVarianceMatchesVonKarmanTiltTheory) {
  // 1000 screens of 112 x 112 at 7.5 cm, r0 = 0.12 m, L0 = 30 m, the default 7x7 WFS.
  // Reference: the continuous-atmosphere theory of this estimator, and (tighter) the same
  // integral limited to the band the screens carry. The Monte-Carlo error is measured.
  const PupilGrid pupil(TelescopeConfig{});
  const GeometricShwfs wfs(pupil);
  ScreenConfig sc;
  sc.size = 112;
  sc.dx_m = pupil.dx_m();
  sc.r0_m = 0.12;
  sc.L0_m = 30.0;
  const PhaseScreenGenerator gen(sc);
  const int n = pupil.n(), off = (sc.size - n) / 2;
  Rng rng(11, 0);
  Map2D a, b;
  Eigen::VectorXd s(wfs.nslopes());
  theory::Sample sample;
  const int npairs = 500;
  for (int k = 0; k < npairs; ++k) {
    gen.generate_pair(rng, a, b);
    for (const Map2D* scr : {&a, &b}) {
      wfs.measure(scr->block(off, off, n, n), s);
      const double v = s.squaredNorm() / static_cast<double>(s.size());
      sample.add(v);
    }
  }
  const double mean = sample.mean(), err = sample.error();
  const int p = pupil.config().pixels_per_subap;
  const double th_band = slope_variance_theory(0.12, 30.0, p, pupil.dx_m(), true);
  const double th_full = slope_variance_theory(0.12, 30.0, p, pupil.dx_m(), false);
  theory::record("slope_variance_band", "geometric slope variance, screen band (r0 0.12, L0 30)",
                 "arcsec^2", th_band, mean, err, 3.0 * err / th_band + 0.005);
  theory::record("slope_variance_full", "geometric slope variance, continuous atmosphere",
                 "arcsec^2", th_full, mean, err, 0.05);
  // For reference: the G-tilt of the continuous 0.6 m square, which our point-sampled
  // estimator approximates (its difference is the estimator's, not the screens').
  const double th_gtilt = slope_variance_theory(0.12, 30.0, p, pupil.dx_m(), false, true);
  theory::record("slope_variance_gtilt", "ideal G-tilt of the 0.6 m square (not our estimator)",
                 "arcsec^2", th_gtilt, mean, err, 0.0);
  EXPECT_LT(err / th_band, 0.015);
  EXPECT_NEAR(mean / th_band, 1.0, 3.0 * err / th_band + 0.005) << "MC error " << err;
  EXPECT_NEAR(mean / th_full, 1.0, 0.05) << "band " << th_band << " full " << th_full;
}

}  // namespace
}  // namespace carmen::sim
