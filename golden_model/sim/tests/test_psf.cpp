#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "carmen/sim/psf.h"
#include "carmen/sim/pupil.h"
#include "carmen/sim/rng.h"
#include "carmen/sim/zernike.h"
#include "theory.h"

namespace carmen::sim {
namespace {

TelescopeConfig telescope(double obscuration, int nsub, int pixels_per_subap) {
  TelescopeConfig cfg;
  cfg.obscuration = obscuration;
  cfg.nsub = nsub;
  cfg.pixels_per_subap = pixels_per_subap;
  return cfg;
}

PsfConfig psf_config(int padding, double wavelength_nm = 1650.0) {
  PsfConfig cfg;
  cfg.padding = padding;
  cfg.wavelength_nm = wavelength_nm;
  return cfg;
}

/// lambda / D in arcsec for the imager's wavelength and the pupil's diameter.
double lambda_over_d_arcsec(const PsfImager& imager, const PupilGrid& pupil) {
  return imager.config().wavelength_nm * 1e-9 / pupil.diameter_m() * kRadToArcsec;
}

/// Root of f on [lo, hi] (f(lo), f(hi) of opposite sign) by bisection to 1e-14.
double bisect(const std::function<double(double)>& f, double lo, double hi) {
  const bool lo_negative = f(lo) < 0.0;
  while (hi - lo > 1e-14) {
    const double mid = 0.5 * (lo + hi);
    ((f(mid) < 0.0) == lo_negative ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// Airy pattern of an unobscured circular aperture, in v = pi D alpha / lambda:
/// intensity (2 J1(v) / v)^2 and encircled energy 1 - J0(v)^2 - J1(v)^2.
/// Full width at half maximum, in lambda / D.
double airy_fwhm_lambda_over_d() {
  const double v = bisect(
      [](double x) {
        const double a = 2.0 * std::cyl_bessel_j(1.0, x) / x;
        return a * a - 0.5;
      },
      1.0, 2.0);
  return 2.0 * v / kPi;
}

/// Diameter of the circle holding 50% of the energy, in lambda / D.
double airy_e50d_lambda_over_d() {
  const double v = bisect(
      [](double x) {
        const double j0 = std::cyl_bessel_j(0.0, x);
        const double j1 = std::cyl_bessel_j(1.0, x);
        return 1.0 - j0 * j0 - j1 * j1 - 0.5;
      },
      1.0, 2.0);
  return 2.0 * v / kPi;
}

// ---------------------------------------------------------------------------------------------
// Configuration

TEST(PsfConfig, RejectsPaddingBelowNyquistNamingTheField) {
  const PupilGrid pupil{TelescopeConfig{}};
  try {
    PsfImager imager(pupil, psf_config(1));
    FAIL() << "padding 1 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("padding"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PsfImager(pupil, psf_config(4, 0.0)), std::invalid_argument);
  EXPECT_NO_THROW(PsfImager(pupil, psf_config(2)));
}

TEST(PsfImager, DefaultGeometry) {
  const PupilGrid pupil{TelescopeConfig{}};
  const PsfImager imager(pupil, PsfConfig{});
  EXPECT_EQ(imager.size(), 4 * 56);
  // 1650 nm / (4 * 4.2 m) = 9.821e-8 rad = 0.020258 arcsec.
  EXPECT_NEAR(imager.pixel_scale_arcsec(), 1650e-9 / (4 * 4.2) * kRadToArcsec, 1e-15);
  EXPECT_THROW(imager.psf(Map2D::Zero(10, 10)), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Diffraction limit

class PsfDiffractionLimitTest : public ::testing::TestWithParam<double> {};

TEST_P(PsfDiffractionLimitTest, FlatWavefrontHasUnitPeakOnAxis) {
  // Normalisation by construction: the zero-frequency sum is sum(mask), so the peak is 1 up
  // to the rounding of the FFT (~1e-15).
  const PupilGrid pupil(telescope(GetParam(), 7, 8));
  const PsfImager imager(pupil, PsfConfig{});
  const Map2D img = imager.psf(Map2D::Zero(pupil.n(), pupil.n()));
  const int c = imager.size() / 2;
  Eigen::Index iy = 0, ix = 0;
  EXPECT_NEAR(img.maxCoeff(&iy, &ix), 1.0, 1e-12);
  EXPECT_EQ(iy, c);
  EXPECT_EQ(ix, c);
  EXPECT_NEAR(measure_psf(img, imager.pixel_scale_arcsec()).strehl, 1.0, 1e-12);
  // Parseval: total energy = size^2 * sum|field|^2 / sum(mask)^2 = size^2 / npix.
  EXPECT_NEAR(img.sum(), imager.size() * imager.size() / static_cast<double>(pupil.npix_pupil()),
              1e-9);
}

INSTANTIATE_TEST_SUITE_P(Psf, PsfDiffractionLimitTest, ::testing::Values(0.0, 0.25));

TEST(PsfAiryTheory, BesselSolutions) {
  // Solved above from the Bessel functions (values recorded in the XML output):
  // FWHM = 1.02899 lambda/D (v = 1.6163) and 50%-energy diameter = 1.06966 lambda/D
  // (v = 1.6803), which confirms the 1.029 and 1.070 quoted in the issue to their 4 digits.
  const double fwhm = airy_fwhm_lambda_over_d();
  const double e50d = airy_e50d_lambda_over_d();
  RecordProperty("airy_fwhm_lambda_over_d", std::to_string(fwhm));
  RecordProperty("airy_e50d_lambda_over_d", std::to_string(e50d));
  EXPECT_NEAR(fwhm, 1.029, 5e-4);
  EXPECT_NEAR(e50d, 1.070, 5e-4);
}

struct AirySampling {
  int nsub;
  int pixels_per_subap;
  int padding;
};

class PsfAiryTest : public ::testing::TestWithParam<AirySampling> {};

TEST_P(PsfAiryTest, FwhmAndE50MatchBesselTheoryWithinTwoPercent) {
  // Unobscured pupil of n = nsub * pixels_per_subap samples against the Airy pattern of the
  // continuous disc. Sampling errors:
  //  - the pixelated rim: the sampled aperture differs from the disc at the rim, a relative
  //    ~1/n effect on the core width;
  //  - the discrete pupil's PSF is periodic (period n lambda/D), so the far halo folds back
  //    into the image: no energy is lost (the image total is exact by Parseval), but ~4/(pi^2
  //    n) of it (0.3% at n = 128) is redistributed;
  //  - padding: none. measure_psf is exact on the band-limited image at any padding >= 2.
  // Measured, FWHM and E50 diameter alike: -0.17% at n = 64, -0.09% at n = 128 (the same to
  // 6 digits at padding 2 and 4), +0.08% at n = 65 (odd image size 195). That is at least 10x
  // inside the 2% tolerance, which is what the issue asks for.
  const AirySampling s = GetParam();
  const PupilGrid pupil(telescope(0.0, s.nsub, s.pixels_per_subap));
  const PsfImager imager(pupil, psf_config(s.padding));
  const PsfMetrics m =
      measure_psf(imager.psf(Map2D::Zero(pupil.n(), pupil.n())), imager.pixel_scale_arcsec());
  const double ld = lambda_over_d_arcsec(imager, pupil);
  const double fwhm = m.fwhm_arcsec / ld;
  const double e50d = m.e50d_arcsec / ld;
  const double fwhm_theory = airy_fwhm_lambda_over_d();
  const double e50d_theory = airy_e50d_lambda_over_d();
  const std::string tag = "n" + std::to_string(pupil.n()) + "_pad" + std::to_string(s.padding);
  theory::record(
      "airy_fwhm_" + tag,
      "Airy FWHM, n = " + std::to_string(pupil.n()) + ", padding " + std::to_string(s.padding),
      "lambda/D", fwhm_theory, fwhm, 0.0, 0.02);
  theory::record("airy_e50d_" + tag,
                 "Airy 50% encircled-energy diameter, n = " + std::to_string(pupil.n()) +
                     ", padding " + std::to_string(s.padding),
                 "lambda/D", e50d_theory, e50d, 0.0, 0.02);
  EXPECT_NEAR(m.strehl, 1.0, 1e-12);
  EXPECT_NEAR(fwhm / fwhm_theory, 1.0, 0.02) << "FWHM " << fwhm << " lambda/D";
  EXPECT_NEAR(e50d / e50d_theory, 1.0, 0.02) << "E50 diameter " << e50d << " lambda/D";
}

INSTANTIATE_TEST_SUITE_P(Psf, PsfAiryTest,
                         ::testing::Values(AirySampling{8, 8, 2}, AirySampling{16, 8, 2},
                                           AirySampling{16, 8, 4}, AirySampling{13, 5, 3}));

// ---------------------------------------------------------------------------------------------
// Aberrations

TEST(PsfImager, MatchesDirectFourierSum) {
  // Brute-force focal field E(alpha) = sum A exp(i 2 pi (W - x.alpha) / lambda) at each pixel's
  // field angle alpha = (p - size/2) * pixel scale, on small pupils with even (32) and odd
  // (21) image sizes: checks the FFT, the fftshift, the axis pixel and the sign convention.
  for (const auto& [cfg, padding] :
       {std::pair{telescope(0.25, 2, 4), 4}, std::pair{telescope(0.0, 1, 7), 3}}) {
    const PupilGrid pupil(cfg);
    const PsfImager imager(pupil, psf_config(padding));
    Rng rng(11, 0);
    Map2D opd(pupil.n(), pupil.n());
    for (Eigen::Index i = 0; i < opd.size(); ++i) opd.data()[i] = 300.0 * rng.normal();
    const Map2D img = imager.psf(opd);

    const double lambda_m = imager.config().wavelength_nm * 1e-9;
    const double scale_rad = imager.pixel_scale_arcsec() * kArcsecToRad;
    const int size = imager.size();
    double max_err = 0.0;
    for (int py = 0; py < size; ++py)
      for (int px = 0; px < size; ++px) {
        const double ax = (px - size / 2) * scale_rad;
        const double ay = (py - size / 2) * scale_rad;
        std::complex<double> e = 0.0;
        for (int iy = 0; iy < pupil.n(); ++iy)
          for (int ix = 0; ix < pupil.n(); ++ix) {
            if (pupil.mask()(iy, ix) == 0.0) continue;
            const double path_m =
                opd(iy, ix) * 1e-9 - pupil.coord_m(ix) * ax - pupil.coord_m(iy) * ay;
            e += std::polar(1.0, 2.0 * kPi * path_m / lambda_m);
          }
        const double expected = std::norm(e) / std::pow(pupil.npix_pupil(), 2);
        max_err = std::max(max_err, std::abs(img(py, px) - expected));
      }
    EXPECT_LT(max_err, 1e-12) << "image size " << size;
  }
}

struct TiltCase {
  int shift_x_px;
  int shift_y_px;
};

class PsfTiltTest : public ::testing::TestWithParam<TiltCase> {};

TEST_P(PsfTiltTest, PureTiltShiftsPeakByExpectedPixels) {
  // W = a_x x + a_y y with a = shift * pixel scale (rad) moves the image by exactly `shift`
  // pixels towards +x / +y (the field becomes a pure DFT-bin shift), so the peak stays 1.
  const TiltCase t = GetParam();
  const PupilGrid pupil{TelescopeConfig{}};
  const PsfImager imager(pupil, PsfConfig{});
  const double scale_rad = imager.pixel_scale_arcsec() * kArcsecToRad;
  Map2D opd(pupil.n(), pupil.n());
  for (int iy = 0; iy < pupil.n(); ++iy)
    for (int ix = 0; ix < pupil.n(); ++ix)
      opd(iy, ix) =
          1e9 * scale_rad * (t.shift_x_px * pupil.coord_m(ix) + t.shift_y_px * pupil.coord_m(iy));
  const Map2D img = imager.psf(opd);
  Eigen::Index iy = 0, ix = 0;
  const double peak = img.maxCoeff(&iy, &ix);
  EXPECT_EQ(ix, imager.size() / 2 + t.shift_x_px);
  EXPECT_EQ(iy, imager.size() / 2 + t.shift_y_px);
  EXPECT_NEAR(peak, 1.0, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Psf, PsfTiltTest,
                         ::testing::Values(TiltCase{3, 0}, TiltCase{0, -2}, TiltCase{5, 7},
                                           TiltCase{-11, 4}));

class PsfMarechalTest : public ::testing::TestWithParam<double> {};

TEST_P(PsfMarechalTest, SmallAberrationStrehlMatchesMarechal) {
  // For a mean-free phase phi of rms sigma (rad) the on-axis Strehl is |<exp(i phi)>|^2
  //   = 1 - sigma^2 + sigma^4 / 4 + <phi^4> / 12 + O(phi^6),
  // while exp(-sigma^2) = 1 - sigma^2 + sigma^4 / 2 + O(sigma^6). The next-order term of the
  // difference is (kappa - 3) sigma^4 / 12 with kappa = <phi^4> / sigma^4 the kurtosis of the
  // phase over the pupil (3 for a Gaussian phase, which is why the Marechal form holds so
  // well). The tolerance is that term, computed from the map, plus sigma^6 for the terms
  // after it: 2e-5 to 6e-4 for sigma = 30 to 60 nm at 1650 nm (0.11 to 0.23 rad, kappa 3.7 to
  // 4.9 here). The same expansion also predicts the Strehl itself to within sigma^6.
  const double target_rms_nm = GetParam();
  const PupilGrid pupil{TelescopeConfig{}};
  const PsfImager imager(pupil, PsfConfig{});
  const ZernikeBasis basis(pupil, 4, 15);  // no tilt: the Strehl is the on-axis value
  Rng rng(2024, static_cast<std::uint64_t>(target_rms_nm));
  Eigen::VectorXd c(basis.nmode());
  for (int i = 0; i < c.size(); ++i) c(i) = rng.normal();
  Map2D opd = basis.synthesize(c);
  opd *= target_rms_nm / rms_nm(opd, pupil.mask());

  const double sigma_nm = rms_nm(opd, pupil.mask());
  const double sigma = nm_to_rad(sigma_nm, imager.config().wavelength_nm);
  Eigen::VectorXd phi = basis.gather(opd);
  phi = (phi.array() - phi.mean()) * nm_to_rad(1.0, imager.config().wavelength_nm);
  const double kurtosis = phi.array().square().square().mean() / std::pow(sigma, 4);

  const Map2D img = imager.psf(opd);
  const double strehl = img(imager.size() / 2, imager.size() / 2);
  const double marechal = std::exp(-sigma * sigma);
  const double tolerance =
      std::abs(kurtosis - 3.0) * std::pow(sigma, 4) / 12.0 + std::pow(sigma, 6);
  theory::record("marechal_" + std::to_string(static_cast<int>(target_rms_nm)),
                 "Strehl at 1650 nm for " + std::to_string(static_cast<int>(target_rms_nm)) +
                     " nm rms against exp(-sigma^2)",
                 "", marechal, strehl, 0.0, tolerance / marechal);
  EXPECT_NEAR(sigma_nm, target_rms_nm, 1e-9);
  EXPECT_NEAR(strehl, marechal, tolerance) << "sigma " << sigma << " rad, kurtosis " << kurtosis;
  const double fourth_order = marechal + (kurtosis - 3.0) * std::pow(sigma, 4) / 12.0;
  EXPECT_NEAR(strehl, fourth_order, std::pow(sigma, 6));
  EXPECT_GE(measure_psf(img, imager.pixel_scale_arcsec()).strehl, strehl);
}

INSTANTIATE_TEST_SUITE_P(Psf, PsfMarechalTest, ::testing::Values(30.0, 45.0, 60.0));

// ---------------------------------------------------------------------------------------------
// Long exposures and threads

TEST(PsfImager, AccumulateAddsImages) {
  const PupilGrid pupil{TelescopeConfig{}};
  const PsfImager imager(pupil, PsfConfig{});
  Rng rng(5, 1);
  Map2D a(pupil.n(), pupil.n()), b(pupil.n(), pupil.n());
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    a.data()[i] = 200.0 * rng.normal();
    b.data()[i] = 200.0 * rng.normal();
  }
  Map2D sum;  // empty: initialised by the first call
  imager.accumulate(a, sum);
  imager.accumulate(b, sum);
  EXPECT_LT((sum - imager.psf(a) - imager.psf(b)).cwiseAbs().maxCoeff(), 1e-15);
  Map2D wrong = Map2D::Zero(3, 3);
  EXPECT_THROW(imager.accumulate(a, wrong), std::invalid_argument);
}

TEST(PsfImager, ConcurrentCallsMatchSerial) {
  // One const imager shared by 4 threads, each imaging its own OPDs: results must be
  // bit-identical to the serial ones (same plan, per-call buffers).
  const PupilGrid pupil{TelescopeConfig{}};
  const PsfImager imager(pupil, PsfConfig{});
  constexpr int kThreads = 4;
  constexpr int kPerThread = 8;
  std::vector<Map2D> opds;
  Rng rng(9, 2);
  for (int i = 0; i < kThreads * kPerThread; ++i) {
    Map2D opd(pupil.n(), pupil.n());
    for (Eigen::Index k = 0; k < opd.size(); ++k) opd.data()[k] = 150.0 * rng.normal();
    opds.push_back(opd);
  }
  std::vector<Map2D> parallel(opds.size());
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      for (int i = t; i < kThreads * kPerThread; i += kThreads) parallel[i] = imager.psf(opds[i]);
    });
  for (auto& th : threads) th.join();
  for (std::size_t i = 0; i < opds.size(); ++i)
    EXPECT_TRUE((parallel[i] == imager.psf(opds[i])).all()) << "OPD " << i;
}

// ---------------------------------------------------------------------------------------------
// Metrics

TEST(PsfMetrics, GaussianSpotIsMeasuredExactly) {
  // A Gaussian of sigma = 2.5 px is band-limited to 1e-13 at Nyquist: FWHM = 2 sqrt(2 ln 2)
  // sigma, and the 50% radius is sigma sqrt(2 ln 2), so e50d = FWHM as well. Only the
  // truncation of the tails (exp(-32^2 / (2 * 2.5^2)) ~ 1e-36) and the 1e-6 px solve remain.
  constexpr int kSize = 64;
  constexpr double kSigmaPx = 2.5;
  constexpr double kScale = 0.01;
  Map2D img(kSize, kSize);
  for (int iy = 0; iy < kSize; ++iy)
    for (int ix = 0; ix < kSize; ++ix) {
      const double r2 = std::pow(ix - kSize / 2, 2) + std::pow(iy - kSize / 2, 2);
      img(iy, ix) = 3.0 * std::exp(-r2 / (2.0 * kSigmaPx * kSigmaPx));
    }
  const PsfMetrics m = measure_psf(img, kScale);
  const double fwhm = 2.0 * std::sqrt(2.0 * std::log(2.0)) * kSigmaPx * kScale;
  EXPECT_DOUBLE_EQ(m.strehl, 3.0);
  EXPECT_NEAR(m.fwhm_arcsec, fwhm, 1e-7);
  EXPECT_NEAR(m.e50d_arcsec, fwhm, 1e-7);
  ASSERT_EQ(m.radius_arcsec.size(), m.profile.size());
  EXPECT_DOUBLE_EQ(m.profile(0), 3.0);
  EXPECT_DOUBLE_EQ(m.radius_arcsec(3), 3 * kScale);
}

TEST(PsfMetrics, RejectsBadInput) {
  EXPECT_THROW(measure_psf(Map2D::Zero(0, 0), 0.01), std::invalid_argument);
  EXPECT_THROW(measure_psf(Map2D::Ones(4, 6), 0.01), std::invalid_argument);
  EXPECT_THROW(measure_psf(Map2D::Zero(8, 8), 0.01), std::invalid_argument);
  EXPECT_THROW(measure_psf(Map2D::Ones(8, 8), 0.0), std::invalid_argument);
}

TEST(PsfRms, KnownMap) {
  // Inside a 6 x 6 mask: 100 nm of piston plus a +/-5 nm checkerboard, piston-removed rms 5.
  // Outside: huge values that must be ignored.
  Map2D mask = Map2D::Zero(10, 10);
  mask.block(2, 3, 6, 6) = 1.0;
  Map2D opd = Map2D::Constant(10, 10, 1e12);
  for (int iy = 2; iy < 8; ++iy)
    for (int ix = 3; ix < 9; ++ix) opd(iy, ix) = 100.0 + ((ix + iy) % 2 == 0 ? 5.0 : -5.0);
  EXPECT_NEAR(rms_nm(opd, mask), 5.0, 1e-12);
  // A tilt a x over the default pupil: rms = a * rms(x) over the mask samples.
  const PupilGrid pupil{TelescopeConfig{}};
  Map2D tilt(pupil.n(), pupil.n());
  double sx = 0.0, sxx = 0.0;
  for (int iy = 0; iy < pupil.n(); ++iy)
    for (int ix = 0; ix < pupil.n(); ++ix) {
      tilt(iy, ix) = 40.0 * pupil.coord_m(ix) + 7.0;
      if (pupil.mask()(iy, ix) == 1.0) {
        sx += pupil.coord_m(ix);
        sxx += pupil.coord_m(ix) * pupil.coord_m(ix);
      }
    }
  const double np = pupil.npix_pupil();
  EXPECT_NEAR(rms_nm(tilt, pupil.mask()), 40.0 * std::sqrt(sxx / np - sx * sx / (np * np)), 1e-12);
  EXPECT_THROW(rms_nm(opd, Map2D::Zero(10, 10)), std::invalid_argument);
  EXPECT_THROW(rms_nm(opd, Map2D::Zero(3, 3)), std::invalid_argument);
}

}  // namespace
}  // namespace carmen::sim
