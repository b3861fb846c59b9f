// Tests of the diffractive Shack-Hartmann WFS against diffraction theory and the centre-of-gravity
// noise formulas of Thomas et al. (2006, MNRAS 371, 323, "Comparison of centroid computation
// algorithms in a Shack-Hartmann sensor", section 3):
//   photon noise  var_x = sigma_spot^2 / N_ph            (sigma_spot^2: second central moment of
//                                                        the spot in pixels^2, N_ph: photons in
//                                                        the window)
//   read noise    var_x = sigma_e^2 sum_i (x_i - x_c)^2 / N_ph^2
//                                                       (their sigma_e^2 N_S^4 / (12 N_ph^2) per
//                                                        axis for an N_S x N_S window)
// Both are first-order (small-noise) results for the plain CoG (threshold 0). Monte-Carlo
// tolerances use the relative standard deviation of a variance estimated from K independent
// samples, sqrt(2 / K).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "carmen/sim/shwfs.h"
#include "carmen/sim/shwfs_diffractive.h"
#include "theory.h"

namespace carmen::sim {
namespace {

PupilGrid canary_pupil() { return PupilGrid(TelescopeConfig{}); }

/// OPD (nm) of a pure tilt with mean gradients ax, ay (arcsec): OPD = ax x + ay y.
Map2D tilt_opd(const PupilGrid& pupil, double ax_arcsec, double ay_arcsec) {
  Map2D opd(pupil.n(), pupil.n());
  for (int iy = 0; iy < pupil.n(); ++iy)
    for (int ix = 0; ix < pupil.n(); ++ix)
      opd(iy, ix) =
          1e9 * kArcsecToRad * (ax_arcsec * pupil.coord_m(ix) + ay_arcsec * pupil.coord_m(iy));
  return opd;
}

Map2D flat_opd(const PupilGrid& pupil) { return Map2D::Zero(pupil.n(), pupil.n()); }

/// Valid subapertures whose fine mask is fully inside the annulus.
std::vector<int> full_subaps(const DiffractiveShwfs& wfs) {
  std::vector<int> full;
  for (int isa = 0; isa < wfs.nvalid(); ++isa)
    if (wfs.illuminated_fraction(isa) == 1.0) full.push_back(isa);
  return full;
}

// Plain-loop reductions: Eigen's AVX-512 maxCoeff()/sum() trip a GCC 12 -Wmaybe-uninitialized
// false positive under -march=native.
double max_abs(const double* v, Eigen::Index n) {
  double m = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) m = std::max(m, std::fabs(v[i]));
  return m;
}
double max_abs(const Map2D& a) { return max_abs(a.data(), a.size()); }
double max_abs(const Eigen::VectorXd& v) { return max_abs(v.data(), v.size()); }
double sum_of(const Map2D& a) {
  double s = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) s += a.data()[i];
  return s;
}

void info(const std::string& what) { std::printf("[   INFO   ] %s\n", what.c_str()); }

// ---------------------------------------------------------------------------------------------
// Optics against diffraction theory.

/// Far-field intensity of pf equal, unit samples of a tilted field, at u = nu - beta cycles per
/// sample (nu: frequency, beta: tilt phase step / 2 pi): the Dirichlet kernel
/// |sum_k exp(-2 pi i u k)|^2 = sin^2(pi pf u) / sin^2(pi u).
double dirichlet(double u, int pf) {
  const double den = std::sin(kPi * u);
  if (std::fabs(den) < 1e-300) return static_cast<double>(pf) * pf;
  const double num = std::sin(kPi * pf * u);
  return num * num / (den * den);
}

/// Binned 1-D profile (npix values) of a fully lit subaperture for a tilt (arcsec) along that
/// axis. Window sample w sits at (w + 0.5 - npix * binning / 2) FFT pixels, i.e. at
/// nu = (w + 0.5 - W / 2) / M cycles per fine sample.
std::vector<double> model_profile(const DiffractiveShwfs& wfs, double tilt_arcsec) {
  const DiffractiveWfsConfig& c = wfs.config();
  const int window = c.npix * c.binning;
  const double beta = tilt_arcsec * kArcsecToRad * wfs.fine_dx_m() / (c.wavelength_nm * 1e-9);
  std::vector<double> p(c.npix, 0.0);
  for (int w = 0; w < window; ++w) {
    const double nu = (w + 0.5 - 0.5 * window) / wfs.fft_size();
    p[w / c.binning] += dirichlet(nu - beta, wfs.fine_samples_per_subap());
  }
  return p;
}

TEST(DiffractiveWfs, DefaultsGiveFftSize48) {
  const PupilGrid pupil = canary_pupil();
  const DiffractiveShwfs wfs(pupil, DiffractiveWfsConfig{});
  EXPECT_EQ(wfs.fft_size(), 48);
  EXPECT_EQ(wfs.fine_samples_per_subap(), 24);
  EXPECT_NEAR(wfs.fine_dx_m(), 0.025, 1e-15);
  // binning * lambda / (M dx_fine) = 2 * 700 nm / 1.2 m = lambda / d exactly.
  EXPECT_NEAR(wfs.actual_pixel_scale_arcsec(), 700e-9 / 0.6 * kRadToArcsec, 1e-12);
  EXPECT_NEAR(wfs.actual_pixel_scale_arcsec(), 0.240642, 1e-6);
  EXPECT_EQ(wfs.nvalid(), 36);
  EXPECT_EQ(wfs.nslopes(), 72);
}

/// The expected image of a fully lit subaperture under a tilt is the separable, binned
/// Dirichlet kernel scaled to photons_per_subap / (pf^2 M^2): this checks the interpolation,
/// the centring ramp, the FFT scale, the window, the binning and the photon normalisation.
/// Tolerance 1e-10 of the peak: FFT and sin/cos rounding are ~1e-15.
TEST(DiffractiveWfs, TiltImageMatchesDirichletModel) {
  const PupilGrid pupil = canary_pupil();
  const DiffractiveShwfs wfs(pupil, DiffractiveWfsConfig{});
  const int pf = wfs.fine_samples_per_subap();
  const int m = wfs.fft_size();
  const double scale = wfs.config().photons_per_subap / (static_cast<double>(pf) * pf * m * m);
  const std::vector<int> full = full_subaps(wfs);
  ASSERT_FALSE(full.empty());
  const std::vector<std::pair<double, double>> tilts = {
      {0.0, 0.0}, {0.13, 0.0}, {0.0, -0.27}, {0.35, 0.61}};  // (x, y) arcsec
  for (const auto& [ax, ay] : tilts) {
    const Map2D opd = tilt_opd(pupil, ax, ay);
    const std::vector<double> px = model_profile(wfs, ax);
    const std::vector<double> py = model_profile(wfs, ay);
    for (const int isa : full) {
      const Map2D img = wfs.subap_image(opd, isa);
      double err = 0.0;
      for (int iy = 0; iy < img.rows(); ++iy)
        for (int ix = 0; ix < img.cols(); ++ix)
          err = std::max(err, std::fabs(img(iy, ix) - scale * px[ix] * py[iy]));
      EXPECT_LT(err, 1e-10 * max_abs(img)) << "tilt (" << ax << ", " << ay << ") isa " << isa;
    }
  }
}

/// With the window covering the whole FFT (npix * binning = M = 48), the image holds all the
/// light entering the subaperture (Parseval): photons_per_subap * illuminated fraction, so a
/// vignetted edge subaperture receives proportionally fewer photons.
TEST(DiffractiveWfs, FullFieldImageHoldsTheSubapertureLight) {
  const PupilGrid pupil = canary_pupil();
  DiffractiveWfsConfig cfg;
  cfg.npix = 24;
  const DiffractiveShwfs wfs(pupil, cfg);
  ASSERT_EQ(wfs.fft_size(), cfg.npix * cfg.binning);
  const Map2D opd = tilt_opd(pupil, 0.4, -0.2);
  int vignetted = 0;
  for (int isa = 0; isa < wfs.nvalid(); ++isa) {
    const double frac = wfs.illuminated_fraction(isa);
    EXPECT_GE(frac, 0.5 - 0.05) << isa;  // valid: >= half lit (fine mask vs exact area)
    EXPECT_LE(frac, 1.0) << isa;
    vignetted += frac < 1.0 ? 1 : 0;
    EXPECT_NEAR(sum_of(wfs.subap_image(opd, isa)), cfg.photons_per_subap * frac, 1e-10) << isa;
  }
  EXPECT_GT(vignetted, 0);
}

/// A real (flat) field has a centrosymmetric far field and the window is centred on the axis:
/// every subaperture, vignetted or not, gives exactly zero.
TEST(DiffractiveWfs, FlatWavefrontGivesZeroSlopes) {
  const PupilGrid pupil = canary_pupil();
  const DiffractiveShwfs wfs(pupil, DiffractiveWfsConfig{});
  Eigen::VectorXd s(wfs.nslopes());
  wfs.measure(flat_opd(pupil), nullptr, s);
  EXPECT_LT(max_abs(s), 1e-12);
}

/// A piston of many waves leaves the intensity unchanged; checks the phase range reduction of
/// the fast sin/cos (6e3 rad) and the libm fallback above 1e5 rad (1.3e5 rad).
TEST(DiffractiveWfs, LargePistonLeavesImageUnchanged) {
  const PupilGrid pupil = canary_pupil();
  const DiffractiveShwfs wfs(pupil, DiffractiveWfsConfig{});
  Rng rng(11, 0);
  Map2D opd(pupil.n(), pupil.n());
  for (int i = 0; i < opd.size(); ++i) opd.data()[i] = 300.0 * rng.normal();  // nm
  for (const double waves : {1000.0, 20000.0}) {
    const Map2D shifted = opd + waves * wfs.config().wavelength_nm;
    for (const int isa : {0, 10, 17, 35}) {
      const Map2D a = wfs.subap_image(opd, isa);
      const Map2D b = wfs.subap_image(shifted, isa);
      // OPD rounding at 1.4e7 nm is ~2e-9 nm, i.e. 2e-11 rad of phase.
      EXPECT_LT(max_abs(Map2D(a - b)), 1e-8 * max_abs(a)) << waves << " waves, isa " << isa;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// (a) Small pure tilt: sign and scale agree with the geometric WFS (slope = a).

/// (threshold_fraction, tilt a in arcsec, axis 0: OPD = a x, 1: OPD = a y)
class DiffractiveWfsTilt : public ::testing::TestWithParam<std::tuple<double, double, int>> {};

/// Noiseless slopes of a pure tilt. Fully lit subapertures (their images are identical):
///  - cross axis exactly 0 by symmetry (1e-12);
///  - threshold 0 (plain CoG): gain s/a measured 0.975 .. 1.007 for 0.05 <= |a| <= 0.3 arcsec;
///    it is not 1 because the 20-pixel window truncates the sinc^2 wings (3.3% of the light
///    falls outside it) and the wings shift with the spot. Tolerance |s/a - 1| <= 0.03.
///  - threshold 0.1 (default): the diffraction-limited core is ~1 pixel wide (pixel = lambda/d),
///    so the thresholded CoG has a pixelation error periodic in the spot position (period one
///    pixel, zero at 0 and half-pixel shifts): measured |s - a| <= 0.0183 arcsec (0.076 px)
///    for |a| <= 0.3, gain 0.88 .. 1.33. Tolerance 0.02 arcsec. With a seeing-broadened spot it
///    is ~1% (see DefocusGivesSubapertureTilts).
/// Vignetted subapertures (asymmetric spots): same sign, |s - a| <= 0.025 arcsec (measured
/// <= 0.0178 plain, <= 0.0193 thresholded), cross axis <= 2.5e-3 arcsec (measured <= 2.1e-3).
TEST_P(DiffractiveWfsTilt, SlopeEqualsTilt) {
  const auto [threshold, a, axis] = GetParam();
  const PupilGrid pupil = canary_pupil();
  DiffractiveWfsConfig cfg;
  cfg.threshold_fraction = threshold;
  const DiffractiveShwfs wfs(pupil, cfg);
  const Map2D opd = axis == 0 ? tilt_opd(pupil, a, 0.0) : tilt_opd(pupil, 0.0, a);
  Eigen::VectorXd s(wfs.nslopes());
  wfs.measure(opd, nullptr, s);
  const int nv = wfs.nvalid();
  const int along = axis == 0 ? 0 : nv;
  const int cross = axis == 0 ? nv : 0;
  for (int isa = 0; isa < nv; ++isa) {
    const double sa = s[along + isa];
    const double sc = s[cross + isa];
    EXPECT_GT(sa * a, 0.0) << "wrong sign, isa " << isa;
    if (wfs.illuminated_fraction(isa) == 1.0) {
      EXPECT_LT(std::fabs(sc), 1e-12) << isa;
      if (threshold == 0.0)
        EXPECT_NEAR(sa / a, 1.0, 0.03) << isa;
      else
        EXPECT_NEAR(sa, a, 0.02) << isa;
    } else {
      EXPECT_NEAR(sa, a, 0.025) << isa;
      EXPECT_LT(std::fabs(sc), 2.5e-3) << isa;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    DiffractiveWfs, DiffractiveWfsTilt,
    ::testing::Combine(::testing::Values(0.0, 0.1),
                       ::testing::Values(-0.3, -0.1, 0.05, 0.1, 0.15, 0.2, 0.3),
                       ::testing::Values(0, 1)),
    [](const auto& p) {
      const double threshold = std::get<0>(p.param);
      const double a = std::get<1>(p.param);
      const int axis = std::get<2>(p.param);
      std::string name = threshold == 0.0 ? "PlainCog" : "Threshold10pc";
      name += a < 0 ? "_minus" : "_plus";
      name += std::to_string(static_cast<int>(std::lround(std::fabs(a) * 100))) + "cas";
      name += axis == 0 ? "_x" : "_y";
      return name;
    });

/// Same sign, scale and ordering as the geometric WFS (exact for a pure tilt) for a small
/// oblique tilt (0.2, -0.12) arcsec, every valid subaperture, default (thresholded) centroid.
/// Tolerance: 0.02 arcsec for fully lit subapertures, as in SlopeEqualsTilt; 0.03 for the
/// vignetted ones, whose asymmetric diffraction-limited spots give the thresholded CoG a larger
/// pixelation error under an oblique tilt (measured <= 0.0258 arcsec, for the 67%-lit ones).
TEST(DiffractiveWfs, AgreesWithGeometricWfsForSmallTilt) {
  const PupilGrid pupil = canary_pupil();
  const DiffractiveShwfs wfs(pupil, DiffractiveWfsConfig{});
  const GeometricShwfs geo(pupil);
  ASSERT_EQ(geo.nslopes(), wfs.nslopes());
  const Map2D opd = tilt_opd(pupil, 0.2, -0.12);
  Eigen::VectorXd s_diff(wfs.nslopes());
  Eigen::VectorXd s_geo(geo.nslopes());
  wfs.measure(opd, nullptr, s_diff);
  geo.measure(opd, s_geo);
  for (int i = 0; i < wfs.nslopes(); ++i) {
    const bool full = wfs.illuminated_fraction(i % wfs.nvalid()) == 1.0;
    EXPECT_GT(s_diff[i] * s_geo[i], 0.0) << "slope " << i;
    EXPECT_NEAR(s_diff[i], s_geo[i], full ? 0.02 : 0.03) << "slope " << i;
  }
}

/// Global defocus OPD = c r^2 has the mean gradient 2 c x_c over the subaperture centred on
/// x_c, and broadens each spot (local defocus 360 / 720 nm PV for c = 2000 / 4000 nm/m^2), as
/// seeing does. The thresholded CoG is then linear to ~1% (measured gains 1.0007 .. 1.0126):
/// tolerance 2% of the slope plus 1e-6 arcsec where the slope vanishes.
TEST(DiffractiveWfs, DefocusGivesSubapertureTilts) {
  const PupilGrid pupil = canary_pupil();
  const DiffractiveShwfs wfs(pupil, DiffractiveWfsConfig{});
  const double d = pupil.diameter_m() / pupil.config().nsub;
  for (const double c_nm_m2 : {2000.0, 4000.0}) {
    Map2D opd(pupil.n(), pupil.n());
    for (int iy = 0; iy < pupil.n(); ++iy)
      for (int ix = 0; ix < pupil.n(); ++ix)
        opd(iy, ix) = c_nm_m2 * (std::pow(pupil.coord_m(ix), 2) + std::pow(pupil.coord_m(iy), 2));
    Eigen::VectorXd s(wfs.nslopes());
    wfs.measure(opd, nullptr, s);
    for (const int isa : full_subaps(wfs)) {
      const PupilGrid::Subap sa = pupil.valid_subaps()[isa];
      const double xc = (sa.col + 0.5) * d - 0.5 * pupil.diameter_m();
      const double yc = (sa.row + 0.5) * d - 0.5 * pupil.diameter_m();
      const double ex = 2.0 * c_nm_m2 * xc * 1e-9 * kRadToArcsec;
      const double ey = 2.0 * c_nm_m2 * yc * 1e-9 * kRadToArcsec;
      EXPECT_NEAR(s[isa], ex, 0.02 * std::fabs(ex) + 1e-6) << "c " << c_nm_m2 << " isa " << isa;
      EXPECT_NEAR(s[wfs.nvalid() + isa], ey, 0.02 * std::fabs(ey) + 1e-6)
          << "c " << c_nm_m2 << " isa " << isa;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Centroid on hand-made images.

TEST(DiffractiveWfs, CentroidOfKnownImages) {
  Map2D img = Map2D::Zero(20, 20);
  img(7, 12) = 5.0;  // x = 12 + 0.5 - 10 = 2.5, y = 7 + 0.5 - 10 = -2.5
  Eigen::Vector2d c = DiffractiveShwfs::centroid(img, 0.0);
  EXPECT_DOUBLE_EQ(c.x(), 2.5);
  EXPECT_DOUBLE_EQ(c.y(), -2.5);

  // Threshold 0.1 of the peak 10 is 1: the pixel at 1 counts 0, the 5 counts 4, the 10 counts 9.
  img.setZero();
  img(10, 10) = 10.0;  // (0.5, 0.5)
  img(10, 14) = 5.0;   // (4.5, 0.5)
  img(3, 3) = 1.0;     // (-6.5, -6.5), exactly at the threshold
  img(0, 0) = 0.99;    // below it
  c = DiffractiveShwfs::centroid(img, 0.1);
  EXPECT_NEAR(c.x(), (9.0 * 0.5 + 4.0 * 4.5) / 13.0, 1e-14);
  EXPECT_NEAR(c.y(), 0.5, 1e-14);

  // Plain CoG keeps negative pixels (read noise) unmodified.
  img.setZero();
  img(10, 10) = 2.0;
  img(10, 0) = -1.0;  // x = -9.5
  c = DiffractiveShwfs::centroid(img, 0.0);
  EXPECT_NEAR(c.x(), (2.0 * 0.5 + 9.5) / 1.0, 1e-14);

  // No signal: zero by convention.
  EXPECT_EQ(DiffractiveShwfs::centroid(Map2D::Zero(20, 20), 0.1), Eigen::Vector2d::Zero());
  EXPECT_EQ(DiffractiveShwfs::centroid(Map2D::Constant(20, 20, -1.0), 0.0),
            Eigen::Vector2d::Zero());
  EXPECT_EQ(DiffractiveShwfs::centroid(Map2D::Constant(20, 20, -1.0), 0.1),
            Eigen::Vector2d::Zero());
  EXPECT_THROW(DiffractiveShwfs::centroid(img, 1.0), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// (b), (c) Centroid noise against Thomas et al. (2006).

/// Window moments of the expected image (pixels): N, sum x^2 I / N, sum_i x_i^2 (centred on the
/// window, where the flat-wavefront spot's centroid is, by symmetry).
struct SpotMoments {
  double n_window;
  double m2_x;
  double sum_x2;
};

SpotMoments moments(const Map2D& img) {
  SpotMoments m{0.0, 0.0, 0.0};
  for (int iy = 0; iy < img.rows(); ++iy)
    for (int ix = 0; ix < img.cols(); ++ix) {
      const double x = ix + 0.5 - 0.5 * static_cast<double>(img.cols());
      m.n_window += img(iy, ix);
      m.m2_x += x * x * img(iy, ix);
      m.sum_x2 += x * x;
    }
  m.m2_x /= m.n_window;
  return m;
}

double sample_variance(const std::vector<double>& v) {
  double mean = 0.0;
  for (const double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double var = 0.0;
  for (const double x : v) var += (x - mean) * (x - mean);
  return var / static_cast<double>(v.size() - 1);
}

struct NoiseCase {
  const char* name;
  double photons;
  double read_noise_e;
  int frames;
};

class DiffractiveWfsNoise : public ::testing::TestWithParam<NoiseCase> {};

/// measure() with a flat wavefront (diffraction-limited spot), plain CoG: the x and y slopes of
/// the 12 fully lit subapertures (identical expected images, independent noise) pooled over
/// the frames, against the first-order var1 = m2 / N (photon) + sigma_e^2 sum x^2 / N^2 (read).
/// K = 2 * 12 * 1200 samples: MC relative error sqrt(2 / K) = 0.83%. Tolerance 10% as
/// specified. The ratio X / Y (X = sum x n, Y = sum n = N (1 + delta)) has a second-order
/// correction: var2 = var1 (1 + 3 CV^2) - 2 m2 / N^2, with CV^2 = var(Y) / N^2 =
/// (N + npix^2 sigma_e^2) / N^2 and E[X^2 delta] = m2 (third cumulant of Poisson = mean, 0 for
/// Gaussian read noise). It is +1.0% for 100 photons alone and +3.1% at the paper's values,
/// where the 400 read-noise pixels make the denominator fluctuate by 11%; it is checked to 3%
/// (3.6 MC sigma).
TEST_P(DiffractiveWfsNoise, CentroidVarianceMatchesThomas) {
  const NoiseCase nc = GetParam();
  const PupilGrid pupil = canary_pupil();
  DiffractiveWfsConfig cfg;
  cfg.threshold_fraction = 0.0;
  cfg.photons_per_subap = nc.photons;
  cfg.read_noise_e = nc.read_noise_e;
  const DiffractiveShwfs wfs(pupil, cfg);
  const std::vector<int> full = full_subaps(wfs);
  ASSERT_EQ(full.size(), 12u);
  const Map2D flat = flat_opd(pupil);
  const SpotMoments m = moments(wfs.subap_image(flat, full[0]));
  const double var_photon = m.m2_x / m.n_window;
  const double var_read = std::pow(nc.read_noise_e, 2) * m.sum_x2 / std::pow(m.n_window, 2);
  const double theory_px2 = var_photon + var_read;
  const double npix2 = std::pow(cfg.npix, 2);
  const double cv2 = (m.n_window + npix2 * std::pow(nc.read_noise_e, 2)) / std::pow(m.n_window, 2);
  const double theory2_px2 =
      theory_px2 * (1.0 + 3.0 * cv2) - 2.0 * m.m2_x / std::pow(m.n_window, 2);

  std::vector<double> cx;
  Eigen::VectorXd s(wfs.nslopes());
  for (int f = 0; f < nc.frames; ++f) {
    Rng rng(2024, static_cast<std::uint64_t>(f));
    wfs.measure(flat, &rng, s);
    for (const int isa : full) {
      cx.push_back(s[isa] / wfs.actual_pixel_scale_arcsec());
      cx.push_back(s[wfs.nvalid() + isa] / wfs.actual_pixel_scale_arcsec());
    }
  }
  const double measured = sample_variance(cx);
  info(std::string(nc.name) + ": N_window " + std::to_string(m.n_window) + ", m2 " +
       std::to_string(m.m2_x) + " px^2; var measured " + std::to_string(measured) +
       " px^2, theory " + std::to_string(theory_px2) + " (photon " + std::to_string(var_photon) +
       ", read " + std::to_string(var_read) + "), ratio " + std::to_string(measured / theory_px2) +
       ", second order " + std::to_string(theory2_px2) + ", ratio " +
       std::to_string(measured / theory2_px2) + ", MC rel. error " +
       std::to_string(std::sqrt(2.0 / static_cast<double>(cx.size()))));
  const double mc = measured * std::sqrt(2.0 / static_cast<double>(cx.size()));
  theory::record(std::string("centroid_noise_") + nc.name,
                 std::string("CoG noise variance (first-order Thomas formula), ") + nc.name, "px^2",
                 theory_px2, measured, mc, 0.10);
  theory::record(std::string("centroid_noise2_") + nc.name,
                 std::string("CoG noise variance (with second-order term), ") + nc.name, "px^2",
                 theory2_px2, measured, mc, 0.03);
  EXPECT_NEAR(measured / theory_px2, 1.0, 0.10);
  EXPECT_NEAR(measured / theory2_px2, 1.0, 0.03);
}

INSTANTIATE_TEST_SUITE_P(
    DiffractiveWfs, DiffractiveWfsNoise,
    ::testing::Values(
        // (b) photon noise only, the paper's 100 photons.
        NoiseCase{"PhotonOnly100", 100.0, 0.0, 1200},
        // (c) read-noise dominated: 1e4 photons and 10 e- make the read term ~90x the photon
        // term while the sum fluctuates by only sigma_e * 20 / N ~ 2%, so the first-order
        // formula holds; the photon term (~1%) is included.
        NoiseCase{"ReadDominated1e4ph10e", 1e4, 10.0, 1200},
        // Both at the paper's values (100 photons, 0.2 e-).
        NoiseCase{"Paper100ph02e", 100.0, 0.2, 1200}),
    [](const auto& p) { return std::string(p.param.name); });

/// (c) Read noise alone on a fixed expected image (the paper's 100 photons, 0.2 e-), plain CoG:
/// var = sigma_e^2 sum x^2 / N^2 exactly to first order; the sum fluctuates by
/// 0.2 * 20 / 99 = 4%, so the second-order term 3 CV^2 is 0.5%. K = 2 * 20000 samples: MC relative
/// error 0.7%; tolerance 5% (7 MC sigma), tighter than the 10% asked since nothing else enters.
TEST(DiffractiveWfs, ReadNoiseOnFixedImageMatchesThomas) {
  const PupilGrid pupil = canary_pupil();
  const DiffractiveShwfs wfs(pupil, DiffractiveWfsConfig{});
  const Map2D expected = wfs.subap_image(flat_opd(pupil), full_subaps(wfs).at(0));
  const SpotMoments m = moments(expected);
  const double sigma = 0.2;
  const double theory = sigma * sigma * m.sum_x2 / (m.n_window * m.n_window);
  Rng rng(7, 3);
  Map2D noise(expected.rows(), expected.cols());
  std::vector<double> c;
  for (int k = 0; k < 20000; ++k) {
    rng.fill_normal(noise.data(), static_cast<std::size_t>(noise.size()));
    const Eigen::Vector2d v = DiffractiveShwfs::centroid(expected + sigma * noise, 0.0);
    c.push_back(v.x());
    c.push_back(v.y());
  }
  const double measured = sample_variance(c);
  info("read noise on fixed image: var measured " + std::to_string(measured) + " px^2, theory " +
       std::to_string(theory) + ", ratio " + std::to_string(measured / theory));
  theory::record("centroid_read_noise_fixed_image",
                 "CoG read-noise variance, fixed image, 100 photons, 0.2 e-", "px^2", theory,
                 measured, measured * std::sqrt(2.0 / static_cast<double>(c.size())), 0.05);
  EXPECT_NEAR(measured / theory, 1.0, 0.05);
}

// ---------------------------------------------------------------------------------------------
// (d) The Poisson generator used for photon noise: both branches of Rng::poisson (the
// multiplication method below 30, PTRS above).

class DiffractiveWfsPoisson : public ::testing::TestWithParam<double> {};

/// K = 400000 deviates. Sample mean: std sqrt(lambda / K); sample variance: relative std
/// sqrt((2 + 1 / lambda) / K) (Poisson fourth central moment lambda (1 + 3 lambda)); fraction
/// of zeros: binomial std sqrt(p0 (1 - p0) / K). All within 5 standard deviations (fixed seed).
TEST_P(DiffractiveWfsPoisson, MeanVarianceAndZeroFraction) {
  const double lambda = GetParam();
  constexpr int kK = 400000;
  Rng rng(99, static_cast<std::uint64_t>(lambda * 1000));
  double sum = 0.0;
  double sum2 = 0.0;
  int zeros = 0;
  for (int k = 0; k < kK; ++k) {
    const double v = static_cast<double>(rng.poisson(lambda));
    ASSERT_GE(v, 0.0);
    sum += v;
    sum2 += v * v;
    zeros += v == 0.0 ? 1 : 0;
  }
  const double mean = sum / kK;
  const double var = (sum2 - kK * mean * mean) / (kK - 1);
  EXPECT_NEAR(mean, lambda, 5.0 * std::sqrt(lambda / kK));
  EXPECT_NEAR(var / lambda, 1.0, 5.0 * std::sqrt((2.0 + 1.0 / lambda) / kK));
  const double p0 = std::exp(-lambda);
  EXPECT_NEAR(static_cast<double>(zeros) / kK, p0, 5.0 * std::sqrt(p0 * (1.0 - p0) / kK) + 1e-9);
}

INSTANTIATE_TEST_SUITE_P(DiffractiveWfs, DiffractiveWfsPoisson,
                         ::testing::Values(0.5, 5.0, 29.9, 30.1, 50.0, 500.0), [](const auto& p) {
                           return "Mean" +
                                  std::to_string(static_cast<int>(std::lround(p.param * 10))) +
                                  "tenths";
                         });

TEST(DiffractiveWfs, PoissonOfZeroMeanIsZero) {
  Rng rng(1, 1);
  EXPECT_EQ(rng.poisson(0.0), 0);
  EXPECT_EQ(rng.poisson(-1.0), 0);
}

// ---------------------------------------------------------------------------------------------
// (e) Bad configurations and arguments.

struct BadConfig {
  const char* name;
  std::function<void(DiffractiveWfsConfig&)> mutate;
  std::vector<std::string> message_parts;  // each must appear in the exception message
};

class DiffractiveWfsBadConfig : public ::testing::TestWithParam<BadConfig> {};

TEST_P(DiffractiveWfsBadConfig, IsRejectedNamingTheField) {
  const BadConfig& bc = GetParam();
  const PupilGrid pupil = canary_pupil();
  DiffractiveWfsConfig cfg;
  bc.mutate(cfg);
  try {
    const DiffractiveShwfs wfs(pupil, cfg);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    for (const std::string& part : bc.message_parts)
      EXPECT_NE(what.find(part), std::string::npos) << "'" << part << "' not in: " << what;
  }
}

const double kNaN = std::numeric_limits<double>::quiet_NaN();

INSTANTIATE_TEST_SUITE_P(
    DiffractiveWfs, DiffractiveWfsBadConfig,
    ::testing::Values(
        BadConfig{"WavelengthZero", [](auto& c) { c.wavelength_nm = 0.0; }, {"wavelength_nm"}},
        BadConfig{"WavelengthNaN", [](auto& c) { c.wavelength_nm = kNaN; }, {"wavelength_nm"}},
        BadConfig{"NpixOne", [](auto& c) { c.npix = 1; }, {"npix"}},
        BadConfig{
            "PixelScaleZero", [](auto& c) { c.pixel_scale_arcsec = 0.0; }, {"pixel_scale_arcsec"}},
        BadConfig{
            "PixelScaleTiny", [](auto& c) { c.pixel_scale_arcsec = 1e-6; }, {"pixel_scale_arcsec"}},
        BadConfig{"UpsampleZero", [](auto& c) { c.upsample = 0; }, {"upsample"}},
        BadConfig{"BinningZero", [](auto& c) { c.binning = 0; }, {"binning"}},
        BadConfig{"PhotonsZero", [](auto& c) { c.photons_per_subap = 0.0; }, {"photons_per_subap"}},
        BadConfig{"ReadNoiseNegative", [](auto& c) { c.read_noise_e = -0.1; }, {"read_noise_e"}},
        BadConfig{
            "ThresholdOne", [](auto& c) { c.threshold_fraction = 1.0; }, {"threshold_fraction"}},
        BadConfig{"ThresholdNegative",
                  [](auto& c) { c.threshold_fraction = -0.1; },
                  {"threshold_fraction"}},
        // M = round(48 * 0.24 / 0.25) = 46 < 2 * 24: FFT image under Nyquist; the largest scale
        // at binning 2 is lambda / d = 0.240642.
        BadConfig{"PixelScaleUnderNyquist",
                  [](auto& c) { c.pixel_scale_arcsec = 0.25; },
                  {"pixel_scale_arcsec", "Nyquist", "0.240642"}},
        // npix * binning = 60 > M = 48: the window would wrap around.
        BadConfig{"WindowWiderThanFft", [](auto& c) { c.npix = 30; }, {"npix", "wrap-around"}},
        // upsample 1, binning 1, npix 8: M = round(16.45) = 16 gives 0.120321 arcsec, 2.8% off.
        BadConfig{"PixelScaleNotAchievable",
                  [](auto& c) {
                    c.upsample = 1;
                    c.binning = 1;
                    c.npix = 8;
                    c.pixel_scale_arcsec = 0.117;
                  },
                  {"pixel_scale_arcsec", "2%", "0.120321"}}),
    [](const auto& p) { return std::string(p.param.name); });

TEST(DiffractiveWfs, BadArgumentsAreRejected) {
  const PupilGrid pupil = canary_pupil();
  const DiffractiveShwfs wfs(pupil, DiffractiveWfsConfig{});
  Eigen::VectorXd s(wfs.nslopes());
  EXPECT_THROW(wfs.measure(Map2D::Zero(10, 10), nullptr, s), std::invalid_argument);
  Eigen::VectorXd short_s(wfs.nslopes() - 1);
  EXPECT_THROW(wfs.measure(flat_opd(pupil), nullptr, short_s), std::invalid_argument);
  EXPECT_THROW(wfs.subap_image(flat_opd(pupil), -1), std::out_of_range);
  EXPECT_THROW(wfs.subap_image(flat_opd(pupil), wfs.nvalid()), std::out_of_range);
  Map2D nan_opd = flat_opd(pupil);
  nan_opd(pupil.n() / 2, 3) = kNaN;  // inside a valid subaperture of row 3, column 0
  EXPECT_THROW(wfs.measure(nan_opd, nullptr, s), std::domain_error);
}

// ---------------------------------------------------------------------------------------------
// Thread safety: measure() on one const object from several threads.

/// Each frame f uses Rng(seed, f), so the slopes must not depend on which thread measures it.
/// Bit-exact comparison.
TEST(DiffractiveWfs, ConcurrentMeasureMatchesSerial) {
  const PupilGrid pupil = canary_pupil();
  const DiffractiveShwfs wfs(pupil, DiffractiveWfsConfig{});
  Rng opd_rng(5, 0);
  Map2D opd(pupil.n(), pupil.n());
  for (int i = 0; i < opd.size(); ++i) opd.data()[i] = 200.0 * opd_rng.normal();
  constexpr int kFrames = 32;
  constexpr int kThreads = 4;
  auto run = [&](int f, Eigen::VectorXd& s) {
    Rng rng(77, static_cast<std::uint64_t>(f));
    wfs.measure(opd, &rng, s);
  };
  std::vector<Eigen::VectorXd> serial(kFrames, Eigen::VectorXd(wfs.nslopes()));
  for (int f = 0; f < kFrames; ++f) run(f, serial[f]);
  std::vector<Eigen::VectorXd> parallel(kFrames, Eigen::VectorXd(wfs.nslopes()));
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      for (int f = t; f < kFrames; f += kThreads) run(f, parallel[f]);
    });
  for (auto& th : threads) th.join();
  for (int f = 0; f < kFrames; ++f) EXPECT_EQ(serial[f], parallel[f]) << "frame " << f;
  // A copy shares the plan and gives the same result.
  const DiffractiveShwfs copy = wfs;
  Eigen::VectorXd s(copy.nslopes());
  Rng rng(77, 0);
  copy.measure(opd, &rng, s);
  EXPECT_EQ(s, serial[0]);
}

}  // namespace
}  // namespace carmen::sim
