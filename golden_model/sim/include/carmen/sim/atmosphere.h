// von Karman turbulence: spectrum, theory helpers and FFT phase screens with subharmonics.
//
// Conventions: r0 is given at 500 nm; screens carry optical path difference (OPD) in nm, which
// is achromatic, so the same screen serves every wavelength. A layer holding a fraction f of the
// integrated Cn2 has r0_layer = r0 * f^(-3/5).
#pragma once

#include <vector>

#include "carmen/sim/rng.h"
#include "carmen/sim/types.h"

namespace carmen::sim {

/// Reference wavelength of r0.
constexpr double kR0WavelengthNm = 500.0;

struct LayerConfig {
  double altitude_m = 0.0;
  double fraction = 1.0;        ///< fraction of the integrated Cn2 (the fractions sum to 1)
  double wind_speed_mps = 0.0;  ///< kept for the record: frames are independent draws
  double wind_direction_deg = 0.0;
};

struct AtmosphereConfig {
  double r0_m = 0.12;  ///< integrated Fried parameter at 500 nm
  double L0_m = 30.0;  ///< von Karman outer scale
  std::vector<LayerConfig> layers{LayerConfig{}};
};

/// Check physical sanity (r0 > 0, L0 > 0, fractions in [0,1] summing to 1 within 1e-6,
/// altitudes >= 0); throws std::invalid_argument naming the offending field.
void validate(const AtmosphereConfig& atm);

/// von Karman phase power spectral density at 500 nm, rad^2 m^2, at spatial frequency f (1/m):
/// 0.023 r0^(-5/3) (f^2 + 1/L0^2)^(-11/6).
double von_karman_psd(double f_per_m, double r0_m, double L0_m);

/// Phase structure function at 500 nm (rad^2) for separation r, closed form with K_{5/6}:
/// 2 (B(0) - B(r)). Loses digits to cancellation when r/L0 < ~1e-6 (use the Kolmogorov form).
double von_karman_structure_function(double r_m, double r0_m, double L0_m);

/// Phase variance at 500 nm (rad^2), 0.0863 (L0/r0)^(5/3) in the closed form (finite for L0).
double von_karman_variance(double r0_m, double L0_m);

/// Piston-removed phase variance over an annular pupil (outer diameter D, obscuration eps),
/// rad^2 at 500 nm: int PSD(f) [1 - A(f)^2] 2 pi f df, A the annulus' normalised Fourier
/// transform. The uncorrected WFE of a layer stack is its square root (times 500 nm / 2 pi).
double von_karman_pupil_variance(double d_m, double eps, double r0_m, double L0_m);

struct ScreenConfig {
  int size = 128;       ///< FFT size (samples across the square screen)
  double dx_m = 0.075;  ///< sample pitch
  double r0_m = 0.12;   ///< r0 of this layer at 500 nm
  double L0_m = 30.0;
  int subharmonic_levels = 3;  ///< levels of 3x3 low-frequency components (Lane et al. 1992)
};

/// Generates statistically independent von Karman screens of OPD in nm.
///
/// Method: complex white Gaussian noise weighted by sqrt(P_k) and inverse-FFT'd gives two
/// independent real screens (real and imaginary parts), each with covariance
/// sum_k P_k cos(2 pi f_k . dr), P_k = PSD(f_k) df^2 sampled at the cell centre.
/// A periodic FFT screen misses the power below df = 1/(size dx) and samples the steep
/// f^(-11/3) spectrum coarsely near the origin, so the low orders (tip-tilt, large-separation
/// structure function) come out short. The low frequencies are therefore evaluated directly on
/// the grid, not by the FFT:
///  - level 1: the central (2 kRefinedRings + 1)^2 FFT cells are replaced by a grid 3x finer
///    (spacing df/3), without its centre cell;
///  - levels 2..subharmonic_levels: the centre cell of the previous level is split 3x3 again
///    (classic subharmonics, Lane et al. 1992, Johansson & Gavel 1994).
/// Each level is a separable sum, evaluated as (size x K) y-phasors times (K x K) coefficients
/// times (K x size) x-phasors. Integrating the PSD over each cell instead of sampling it was
/// tried and rejected: it keeps the variance but puts a cell's power at its centre frequency,
/// which near f = 0 is far above where the power lies, and inflates the low orders by 10-25%.
///
/// Sample (iy, ix) of a screen sits at ((ix + 0.5 - size/2) dx, (iy + 0.5 - size/2) dx): the
/// same rule as PupilGrid, so that a screen and a pupil of the same parity share samples.
class PhaseScreenGenerator {
 public:
  explicit PhaseScreenGenerator(const ScreenConfig& cfg);
  ~PhaseScreenGenerator();
  PhaseScreenGenerator(const PhaseScreenGenerator&) = delete;
  PhaseScreenGenerator& operator=(const PhaseScreenGenerator&) = delete;

  const ScreenConfig& config() const { return cfg_; }

  /// Two independent screens (OPD, nm) from one FFT. Thread-safe for distinct outputs.
  void generate_pair(Rng& rng, Map2D& a, Map2D& b) const;

  /// FFT rings around f = 0 that level 1 re-samples 3x finer.
  static constexpr int kRefinedRings = 1;

 private:
  /// One level of directly evaluated low frequencies on a K x K frequency grid.
  struct LowLevel {
    Eigen::ArrayXXd amp;  ///< (K x K) sqrt(P) in nm, row = fy index; 0 where not used
    int offset;           ///< first column of this level in ey_ / first row in ex_
  };
  ScreenConfig cfg_;
  Eigen::ArrayXd amp_;  ///< sqrt(P_k) in nm, FFT order, row-major (ky, kx); 0 for refined cells
  std::vector<LowLevel> low_;
  /// Phasors of all levels side by side: ey = exp(i 2 pi fy_k y_i) (size x sum K, real and
  /// imaginary parts), ex = exp(i 2 pi fx_k x_j) (sum K x size).
  Eigen::MatrixXd ey_re_, ey_im_, ex_re_, ex_im_;
  void* plan_ = nullptr;  ///< fftw_plan, kept opaque so fftw3.h stays out of the header
};

/// Smallest FFT-friendly size (2^a 3^b 5^c 7^d) >= n.
int fft_friendly_size(int n);

}  // namespace carmen::sim
