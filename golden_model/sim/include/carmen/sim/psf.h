// Focal-plane images (PSF) of the sampled pupil, and image-quality metrics.
//
// Conventions:
//  - PSF maps are Map2D (row-major, (iy, ix), row 0 lowest y) of size x size pixels with the
//    optical axis at pixel (size/2, size/2) (integer division) and a pixel scale of
//    wavelength / (padding * D).
//  - Tilt sign: an OPD W(x, y) = a x (W and x in the same length unit, a in radians) moves the
//    image towards +x by a radians, i.e. by a / pixel_scale pixels towards larger ix; the same
//    for y and iy. The focal field is sum_pupil A exp(i 2 pi W / lambda)
//    exp(-i 2 pi (x alpha_x + y alpha_y) / lambda) at field angle (alpha_x, alpha_y).
//  - Intensities are normalised so that the diffraction-limited PSF of the same pupil has a
//    peak of exactly 1: the peak of any PSF is then its Strehl ratio.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "carmen/sim/pupil.h"
#include "carmen/sim/types.h"

namespace carmen::sim {

struct PsfConfig {
  double wavelength_nm = 1650.0;  ///< imaging wavelength (H band by default)
  /// FFT size over the pupil sample count n. >= 2 samples the PSF at least at Nyquist
  /// (pixel <= lambda / (2 D)), which metrics rely on; values < 2 are rejected.
  int padding = 4;
};

/// FFT imager of the pupil: one FFTW plan made at construction, shared by copies.
/// psf() and accumulate() are const and may be called concurrently from several threads on one
/// object (each call uses its own buffer and FFTW's thread-safe new-array execute).
class PsfImager {
 public:
  /// Throws std::invalid_argument naming the field for padding < 2 or wavelength_nm <= 0.
  PsfImager(const PupilGrid& pupil, const PsfConfig& cfg);

  int size() const { return size_; }  ///< image size in pixels, padding * n
  int n() const { return n_; }        ///< pupil samples across, the expected OPD map size
  const PsfConfig& config() const { return cfg_; }
  /// Image pixel scale in arcsec: wavelength / (padding * D).
  double pixel_scale_arcsec() const { return pixel_scale_arcsec_; }

  /// Instantaneous PSF of the pupil field mask * exp(i 2 pi opd / lambda).
  /// \param opd_nm  n x n OPD map in nm (values outside the mask are ignored)
  /// \return size x size intensity, diffraction-limited peak = 1, optical axis at
  ///         (size/2, size/2). Throws std::invalid_argument if opd_nm is not n x n.
  Map2D psf(const Map2D& opd_nm) const;

  /// Adds psf(opd_nm) into sum (for long exposures). An empty sum (size 0) is first set to
  /// zeros of size x size; any other shape throws std::invalid_argument.
  /// \param opd_nm  n x n OPD map in nm
  /// \param sum     running size x size image, same normalisation as psf()
  void accumulate(const Map2D& opd_nm, Map2D& sum) const;

 private:
  struct Plans;  // FFTW plans; defined in psf.cpp so that fftw3.h stays private

  void image(const Map2D& opd_nm, Map2D& out, bool add) const;

  PsfConfig cfg_;
  int n_;
  int size_;
  int block_;  ///< image columns per stage-2 FFT batch
  double pixel_scale_arcsec_;
  double norm_;                    ///< 1 / (sum of pupil amplitude)^2
  std::vector<int> pupil_index_;   ///< flat row-major index of each pupil sample in the n x n map
  std::vector<int> buffer_index_;  ///< its flat index in the size x size FFT buffer
  std::vector<double> amplitude_;  ///< mask value of each pupil sample
  std::shared_ptr<const Plans> plans_;
};

/// Image-quality metrics of a PSF, about the optical axis pixel (size/2, size/2).
struct PsfMetrics {
  double strehl;       ///< peak pixel value (a Strehl ratio when the PSF is normalised to the
                       ///< diffraction-limited peak, as PsfImager's are)
  double fwhm_arcsec;  ///< twice the radius where the azimuthal average falls to half its
                       ///< central value; NaN if it does not within the image
  double e50d_arcsec;  ///< diameter of the circle about the axis holding 50% of the total
                       ///< image energy; NaN if the largest inscribed circle holds less
  Eigen::VectorXd radius_arcsec;  ///< profile radii: 0, 1, 2, ... pixels, in arcsec
  Eigen::VectorXd profile;        ///< azimuthal mean of the pixels whose centre lies within
                                  ///< half a pixel of each radius (image units)
};

/// Strehl, FWHM, 50% encircled-energy diameter and radial profile of a square image whose
/// optical axis is pixel (size/2, size/2).
///
/// FWHM and e50d are evaluated on the band-limited (trigonometric) interpolant of the image,
/// exactly: the azimuthal average at radius r is sum_k C_k J0(|q_k| r) and the energy within
/// r is sum_k C_k 2 pi r J1(|q_k| r) / |q_k|, where C_k is the image's DFT referred to the
/// axis. An image sampled at or above Nyquist (any PsfImager output, padding >= 2) is exactly
/// this interpolant, so there is no pixelisation or partial-pixel error; the radii are solved
/// to 1e-6 pixel. The profile returned for display is the plain 1-pixel-bin azimuthal mean.
/// Cost: one FFT of the image plus O(size^2 / 8) Bessel terms per radius tried (~10-20 radii);
/// spectral terms below 1e-12 of the image mean are dropped (total effect < 1e-13 of the energy).
///
/// \param psf                 square image (any intensity unit), total > 0
/// \param pixel_scale_arcsec  pixel scale, > 0
/// Throws std::invalid_argument for an empty, non-square or non-positive image or a bad scale.
PsfMetrics measure_psf(const Map2D& psf, double pixel_scale_arcsec);

/// Piston-removed RMS of an OPD map over the samples where mask != 0 (unit of opd_nm, nm).
/// Throws std::invalid_argument if the shapes differ or the mask is empty.
double rms_nm(const Map2D& opd_nm, const Map2D& mask);

}  // namespace carmen::sim
