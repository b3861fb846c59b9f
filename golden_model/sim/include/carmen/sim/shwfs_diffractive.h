// Diffractive Shack-Hartmann wavefront sensor: per-subaperture FFT images, photon and read
// noise, thresholded centre of gravity.
//
// Conventions (shared with the geometric WFS in shwfs.h):
//  - OPD maps are in nm, sampled on the PupilGrid (Map2D indexed (iy, ix), row 0 lowest y).
//  - A slope is the mean OPD gradient over the subaperture (dOPD/dx, dimensionless, i.e. an
//    angle in rad) converted to arcsec; it is positive when the OPD increases towards +x
//    (resp. +y). For a small pure tilt OPD = a * x the diffractive WFS returns about a, with
//    the sign and scale of the geometric WFS; the centroid is not exactly linear (measured,
//    defaults, diffraction-limited spot, |a| <= 0.3 arcsec, fully lit subaperture): plain CoG
//    gain 0.975 .. 1.007 (the window truncates the sinc^2 wings); 10% thresholded CoG error
//    up to +-0.018 arcsec (0.08 px), periodic in the spot position, because the core is one
//    pixel wide; with a seeing- or defocus-broadened spot the thresholded gain is within ~1%.
//  - The slope vector of one WFS is all x slopes of the valid subapertures, in
//    PupilGrid::valid_subaps() order (row-major from the lower-left), followed by all y slopes:
//    length 2 * nvalid.
//
// Optics. The coarse OPD (pixels_per_subap samples per subaperture) is interpolated bilinearly
// onto a grid `upsample` times finer, whose samples sit at the fine pixel centres (values
// outside the outermost coarse sample centres are clamped to the edge sample). In each
// subaperture the field mask_fine * exp(i 2 pi OPD / lambda) (mask_fine: the telescope annulus
// evaluated at the fine sample centres) is zero-padded to an M x M FFT. An FFT pixel subtends
// lambda / (M dx_fine); the intensity is binned `binning` x `binning` and the central
// npix x npix detector pixels are kept. A phase ramp (half an FFT pixel plus M/2) puts the
// optical axis on the centre of the detector window (a pixel corner for even npix * binning),
// so a flat wavefront gives an exactly centred, symmetric spot and a zero slope. The light in
// a subaperture is proportional to its illuminated fine samples (Parseval), so a vignetted
// edge subaperture receives proportionally fewer photons.
//
// Cost (defaults, 36 valid subapertures, one core): ~0.3 ms noiseless, ~0.8 ms with noise
// (about half of it drawing the 14400 Poisson and 14400 normal deviates).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "carmen/sim/pupil.h"
#include "carmen/sim/rng.h"
#include "carmen/sim/types.h"

namespace carmen::sim {

/// Detector and optics of the diffractive Shack-Hartmann WFS.
///
/// Osborn et al. (2012) give 20 x 20 pixels per subaperture, 100 photons per subaperture per
/// frame, 0.2 e- read noise and a thresholded centre of gravity, but no wavelength or pixel
/// scale. The remaining defaults are chosen as follows (CANARY: d = 4.2 m / 7 = 0.6 m).
///  - wavelength_nm = 700: a visible WFS band like CANARY's.
///  - pixel_scale_arcsec = 0.24 ~ lambda / d = 0.2406 arcsec at 700 nm. The FFT samples the
///    spot at lambda / (2 d) (Nyquist for the intensity, whose bandwidth is d / lambda); 2 x 2
///    binning gives lambda / d per detector pixel, so the diffraction-limited core
///    (FWHM ~ lambda / d) covers about one pixel and the seeing-limited spot (FWHM ~ 1.1 arcsec,
///    ~4.6 pixels, for r0(500 nm) = 0.085 m) is sampled at better than Nyquist.
///  - field of view npix * pixel_scale = 4.8 arcsec (+-2.4 arcsec). For r0(500 nm) = 0.085 m,
///    r0(700 nm) = 0.127 m, d / r0 = 4.7: the seeing-limited spot has FWHM <= 0.98 lambda / r0
///    = 1.1 arcsec (long exposure) and the open-loop subaperture tilt has an rms of
///    sqrt(0.18 (d / r0)^(5/3)) lambda / d ~ 0.37 arcsec per axis (Z-tilt of a d-diameter
///    circle, Kolmogorov, infinite outer scale; less for CANARY's L0 ~ 20-30 m). A 3-sigma
///    excursion plus one FWHM (1.1 + 1.1 arcsec) stays inside the 2.4 arcsec half-field.
///  - threshold_fraction = 0.1: for 100 photons in the seeing-limited spot (Gaussian, sigma
///    ~2 pixels) the peak pixel holds ~4 e-, so T ~ 0.4 e- ~ 2 sigma of the 0.2 e- read noise:
///    ~98% of the empty pixels fall below T, while a Gaussian core keeps (1 - 0.1) = 90% of its
///    light above T. (A diffraction-limited spot has a ~21 e- peak.)
/// With these defaults the fine pupil sample is dx_fine = 0.075 m / 3 = 0.025 m and
/// M = round(2 * 700e-9 / (0.025 * 0.24 arcsec)) = round(48.13) = 48 (actual scale 0.24064
/// arcsec = lambda / d exactly), which is exactly the Nyquist limit M = 2 * 24 fine samples per
/// subaperture. That limit, M dx_fine >= 2 d, reads pixel_scale <= binning * lambda / (2 d)
/// whatever upsample is: pixels coarser than ~0.243 arcsec (lambda / d plus the rounding of M)
/// need binning 3 or a longer wavelength.
struct DiffractiveWfsConfig {
  double wavelength_nm = 700.0;      ///< WFS wavelength (nm), > 0
  int npix = 20;                     ///< detector pixels across one subaperture image, >= 2
  double pixel_scale_arcsec = 0.24;  ///< requested detector pixel scale (arcsec), > 0
  int upsample = 3;                  ///< fine pupil samples per coarse pupil sample, >= 1
  int binning = 2;                   ///< FFT pixels per detector pixel (each axis), >= 1
  double photons_per_subap = 100.0;  ///< photons per frame entering a fully lit subap, > 0
  double read_noise_e = 0.2;         ///< rms read noise per pixel (e-), >= 0
  double threshold_fraction = 0.1;   ///< CoG threshold as a fraction of the peak, [0, 1)
};

/// Diffractive Shack-Hartmann WFS on a PupilGrid. Immutable after construction; measure() and
/// subap_image() may be called concurrently from several threads on one object. Copies share
/// the (immutable) FFT plan.
class DiffractiveShwfs {
 public:
  /// Precomputes the fine masks, interpolation tables, window indices and FFT plan.
  /// Throws std::invalid_argument, naming the field, for a bad config: a non-positive or
  /// out-of-range field, an achievable pixel scale (from the integer FFT size M) more than 2%
  /// from the requested one, M < npix * binning (the window would see FFT wrap-around) or
  /// M < 2 * fine samples per subaperture (FFT image under Nyquist).
  DiffractiveShwfs(const PupilGrid& pupil, const DiffractiveWfsConfig& cfg);

  const DiffractiveWfsConfig& config() const { return cfg_; }
  /// Length of the slope vector: 2 * number of valid subapertures.
  int nslopes() const { return 2 * nvalid_; }
  /// Number of valid subapertures (PupilGrid::nvalid()).
  int nvalid() const { return nvalid_; }
  /// Detector pixel scale actually simulated (arcsec): binning * lambda / (M * dx_fine).
  double actual_pixel_scale_arcsec() const { return actual_scale_arcsec_; }
  /// FFT size M (samples per axis).
  int fft_size() const { return m_; }
  /// Fine pupil samples across one subaperture (pixels_per_subap * upsample).
  int fine_samples_per_subap() const { return pf_; }
  /// Fine pupil sample pitch (m).
  double fine_dx_m() const { return dx_fine_m_; }
  /// Illuminated fraction of valid subaperture isa (fine-mask samples inside the annulus over
  /// all fine samples): 1 for a fully lit subaperture. Scales the light it receives.
  double illuminated_fraction(int isa) const;

  /// Measures the slopes (arcsec, x slopes of all valid subapertures then y slopes) of the OPD
  /// map opd_nm (nm, PupilGrid n x n). Each slope is the thresholded centre of gravity of the
  /// detector image (centroid(), detector pixels from the window centre) times
  /// actual_pixel_scale_arcsec(); a subaperture whose thresholded sum is <= 0 gives 0.
  /// rng == nullptr: noiseless, the expected image is centroided. Otherwise, per subaperture
  /// in valid order, one Poisson deviate per pixel (row-major) is drawn from rng, then, if
  /// read_noise_e > 0, one standard normal per pixel scaled by read_noise_e is added.
  /// slopes_arcsec must have nslopes() entries.
  void measure(const Map2D& opd_nm, Rng* rng, Eigen::Ref<Eigen::VectorXd> slopes_arcsec) const;

  /// Expected photo-electron image (e-, npix x npix, indexed (iy, ix), row 0 lowest y) of valid
  /// subaperture isa (0 <= isa < nvalid()) for the OPD map opd_nm (nm): the light entering the
  /// subaperture, photons_per_subap * illuminated_fraction(isa), spread by diffraction, of
  /// which the window keeps what falls inside it. For tests and FITS output.
  Map2D subap_image(const Map2D& opd_nm, int isa) const;

  /// Thresholded centre of gravity of image (any size ny x nx), in pixels from the window
  /// centre, x then y (pixel (iy, ix) sits at x = ix + 0.5 - nx / 2, y = iy + 0.5 - ny / 2).
  /// threshold_fraction > 0: T = threshold_fraction * max pixel; pixels below T count 0, the
  /// others count (value - T); returns (0, 0) if the max pixel or the thresholded sum is <= 0.
  /// threshold_fraction == 0: the plain CoG of the unmodified pixels (negative read-noise
  /// pixels included, as in Thomas et al. 2006); returns (0, 0) if the sum is <= 0.
  static Eigen::Vector2d centroid(const Map2D& image, double threshold_fraction);

 private:
  struct FftPlan;    // owns the FFTW plan; defined in the .cpp
  struct Workspace;  // per-call FFT buffers (fftw_malloc'd) and fine phase; in the .cpp

  /// Expected image (e-) of valid subaperture isa into image (npix x npix).
  void expected_image(const Map2D& opd_nm, int isa, Workspace& ws, Map2D& image) const;
  void check_opd(const Map2D& opd_nm) const;

  DiffractiveWfsConfig cfg_;
  int n_;       // coarse pupil samples across
  int pf_;      // fine samples per subaperture
  int m_;       // FFT size
  int window_;  // npix * binning: FFT samples across the detector window
  int nvalid_;
  double dx_fine_m_;
  double actual_scale_arcsec_;
  double phase_per_nm_;                 // 2 pi / lambda (rad / nm)
  double photon_scale_;                 // e- per unit |FFT|^2
  std::vector<int> sub_row_, sub_col_;  // valid subaperture (row, col)
  std::vector<double> illum_;           // illuminated fraction per valid subaperture
  // Bilinear tables along one axis of the fine grid (nsub * pf entries): lower coarse index
  // and weight of the upper neighbour.
  std::vector<int> interp_i0_;
  std::vector<double> interp_w_;
  std::vector<double> ramp_;  // centring phase ramp (rad) per fine index along one axis
  int m0_;                    // first FFT row / column of the detector window
  std::vector<double> mask_;  // per valid subaperture, pf*pf fine mask values (0 or 1)
  std::shared_ptr<const FftPlan> plan_;
};

}  // namespace carmen::sim
