// von Karman screens against theory. Every reference value is an integral of the spectrum
// (tests/theory.h) or a textbook closed form, never a number this code produced before.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "carmen/sim/atmosphere.h"
#include "theory.h"

namespace carmen::sim {
namespace {

constexpr double kNmPerRad = kR0WavelengthNm / (2.0 * kPi);

TEST(Atmosphere, SpectrumConstantIsTheTextbookOne) {
  // 0.023 r0^(-5/3) to the two digits everyone quotes; the exact value is 0.022896.
  EXPECT_NEAR(von_karman_psd(1.0, 1.0, 1e12), 0.0229, 1e-4);
}

TEST(Atmosphere, StructureFunctionClosedFormMatchesSpectrumIntegral) {
  // D(r) = 2 int PSD(f) (1 - J0(2 pi f r)) 2 pi f df.
  for (double r : {0.05, 0.3, 1.0, 4.0, 20.0}) {
    const double integral = theory::filtered_variance(
        0.12, 30.0, [&](double f) { return 2.0 * theory::one_minus_j0(2.0 * kPi * f * r); });
    EXPECT_NEAR(von_karman_structure_function(r, 0.12, 30.0) / integral, 1.0, 1e-3) << r;
  }
  // Kolmogorov limit of the integral: 6.88 (r/r0)^(5/3) for r << L0.
  const double kolmogorov = theory::filtered_variance(
      0.12, 1e12, [](double f) { return 2.0 * theory::one_minus_j0(2.0 * kPi * f * 0.5); });
  EXPECT_NEAR(kolmogorov / (6.8839 * std::pow(0.5 / 0.12, 5.0 / 3.0)), 1.0, 1e-3);
}

TEST(Atmosphere, ScreenStructureFunctionFollowsVonKarman) {
  // 800 screens (400 FFTs) of 512 x 512 at 2.5 cm: the sampling misses power above the
  // 20 1/m Nyquist frequency, which lowers D(0.1 m) by ~1% (0.0867 (f_N r0)^(-5/3) rad^2 of
  // missing variance, twice). The Monte-Carlo error is measured from the screen-to-screen
  // spread and must stay well below the 3% tolerance for the test to mean anything.
  ScreenConfig sc;
  sc.size = 512;
  sc.dx_m = 0.025;
  sc.r0_m = 0.12;
  sc.L0_m = 30.0;
  const PhaseScreenGenerator gen(sc);
  const std::vector<int> lags = {4, 8, 16, 32, 56, 80};  // 0.1 .. 2.0 m
  std::vector<theory::Sample> d_r(lags.size());
  Rng rng(42, 0);
  Map2D a, b;
  const int npairs = 400;
  for (int k = 0; k < npairs; ++k) {
    gen.generate_pair(rng, a, b);
    for (const Map2D* s : {&a, &b}) {
      for (std::size_t il = 0; il < lags.size(); ++il) {
        const int lag = lags[il];
        const int m = sc.size - lag;
        const double dxv =
            ((s->block(0, lag, sc.size, m) - s->block(0, 0, sc.size, m)).square()).mean();
        const double dyv =
            ((s->block(lag, 0, m, sc.size) - s->block(0, 0, m, sc.size)).square()).mean();
        const double d = 0.5 * (dxv + dyv) / (kNmPerRad * kNmPerRad);
        d_r[il].add(d);
      }
    }
  }
  for (std::size_t il = 0; il < lags.size(); ++il) {
    const double r = lags[il] * sc.dx_m;
    const double mean = d_r[il].mean(), err = d_r[il].error();
    const double th = von_karman_structure_function(r, sc.r0_m, sc.L0_m);
    theory::record(
        "structure_function_" + std::to_string(lags[il]),
        "von Karman D(r) at r = " + std::to_string(r).substr(0, 4) + " m (r0 0.12 m, L0 30 m)",
        "rad^2", th, mean, err, 0.03);
    EXPECT_LT(err / th, 0.01) << "Monte-Carlo error too large to test 3% at r=" << r;
    EXPECT_NEAR(mean / th, 1.0, 0.03) << "r = " << r << " m, MC error " << err / th;
  }
}

TEST(Atmosphere, PistonRemovedPupilVarianceMatchesFilteredSpectrum) {
  // Piston-removed variance over the annular pupil (D = 4.2 m, eps = 0.25):
  //   sigma^2 = int PSD(f) [1 - A(f)^2] 2 pi f df,  A = FT of the uniform annulus.
  // This is dominated by tip-tilt, so it tests the low-frequency refinement. 3000 screens: the
  // per-screen variance scatters by ~75%, so the MC error is ~1.4%, checked below 2%.
  const double d = 4.2, eps = 0.25, r0 = 0.12, L0 = 30.0;
  ScreenConfig sc;
  sc.size = 112;  // the simulator's size for atm2: 2 D at 7.5 cm
  sc.dx_m = 0.075;
  sc.r0_m = r0;
  sc.L0_m = L0;
  const PhaseScreenGenerator gen(sc);
  const int n = 56;
  Map2D mask(n, n);
  for (int iy = 0; iy < n; ++iy)
    for (int ix = 0; ix < n; ++ix) {
      const double r = std::hypot((ix + 0.5 - n / 2.0) * sc.dx_m, (iy + 0.5 - n / 2.0) * sc.dx_m);
      mask(iy, ix) = (r <= d / 2 && r >= eps * d / 2) ? 1.0 : 0.0;
    }
  const double npix = mask.sum();
  Rng rng(5, 0);
  Map2D a, b;
  theory::Sample sample;
  const int npairs = 1500;
  const int off = (sc.size - n) / 2;
  for (int k = 0; k < npairs; ++k) {
    gen.generate_pair(rng, a, b);
    for (const Map2D* scr : {&a, &b}) {
      const Map2D p = scr->block(off, off, n, n) / kNmPerRad;
      const double mean = (p * mask).sum() / npix;
      const double var = ((p - mean).square() * mask).sum() / npix;
      sample.add(var);
    }
  }
  const double mean = sample.mean(), err = sample.error();
  const double th =
      theory::filtered_variance(r0, L0, [&](double f) { return theory::piston_filter(f, d, eps); });
  EXPECT_NEAR(von_karman_pupil_variance(d, eps, r0, L0) / th, 1.0, 1e-4);
  theory::record("piston_removed_variance", "piston-removed phase variance, annular pupil", "rad^2",
                 th, mean, err, 0.05);
  EXPECT_LT(err / th, 0.02);
  EXPECT_NEAR(mean / th, 1.0, 0.05) << "MC error " << err / th;
}

TEST(Atmosphere, ValidationNamesTheField) {
  AtmosphereConfig atm;
  atm.r0_m = -0.1;
  try {
    validate(atm);
    FAIL() << "negative r0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("r0_m"), std::string::npos);
  }
  atm = AtmosphereConfig{};
  atm.layers = {{0.0, 0.5, 0, 0}, {1000.0, 0.4, 0, 0}};
  EXPECT_THROW(validate(atm), std::invalid_argument);
}

TEST(Atmosphere, FftFriendlySizes) {
  EXPECT_EQ(fft_friendly_size(109), 112);
  EXPECT_EQ(fft_friendly_size(128), 128);
  EXPECT_EQ(fft_friendly_size(121), 125);
}

}  // namespace
}  // namespace carmen::sim
