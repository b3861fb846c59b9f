// Zernike polynomials (Noll 1976 ordering and normalisation) and a least-squares modal basis on
// the sampled, possibly obscured, pupil.
//
// Conventions (Noll, J. Opt. Soc. Am. 66, 207 (1976)):
//  - j = 1, 2, 3, ... ; radial order n, azimuthal frequency |m| <= n, n - |m| even.
//  - Within an order n, j increases with |m|; for m != 0 an even j is the cos term (m > 0 here)
//    and an odd j the sin term (m < 0 here).
//  - Z_j(rho, theta) = sqrt(n + 1) R_n^0(rho)                    for m = 0,
//                      sqrt(2 (n + 1)) R_n^|m|(rho) cos(m theta)  for m > 0,
//                      sqrt(2 (n + 1)) R_n^|m|(rho) sin(|m| theta) for m < 0,
//    so that the mean of Z_j^2 over the unit disc is 1.
//  - theta is measured from +x towards +y, so Z2 = 2 x / R (x tilt), Z3 = 2 y / R (y tilt).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "carmen/sim/pupil.h"
#include "carmen/sim/types.h"

namespace carmen::sim {

/// Radial order n and signed azimuthal frequency m of a Noll index (m > 0: cos, m < 0: sin).
struct NollIndex {
  int n;
  int m;
};

/// Noll index j (>= 1) to (n, m). Throws std::invalid_argument for j < 1.
NollIndex noll_to_nm(int j);

/// Zernike polynomial Z_j at polar coordinates (rho, theta) on the unit disc.
/// \param j      Noll index, >= 1 (std::invalid_argument otherwise)
/// \param rho    radius normalised to the disc radius (dimensionless; values > 1 are evaluated
///               from the same polynomial, not clipped)
/// \param theta  azimuth in radians, from +x towards +y
/// \return dimensionless value, normalised so that the unit-disc mean of Z_j^2 is 1.
double zernike(int j, double rho, double theta);

/// Zernike modes Z_jmin .. Z_jmax sampled on a PupilGrid, with a precomputed least-squares
/// projector. Pupil samples are the pixels with mask() == 1, gathered in row-major order
/// (iy outer, ix inner, row 0 lowest y); the normalisation radius is D/2, so on an obscured
/// pupil the modes are neither mean-free nor exactly orthonormal.
///
/// The fit has piston in its model: on an annulus several modes (Z4, Z11, Z22, ...) have a
/// non-zero pupil mean, so the data and every mode column are made mean-free before the least
/// squares solve. The piston of the data is therefore never aliased into the modes, and the
/// returned coefficients are those of the unique (piston + sum c_i Z_i) closest to the data.
///
/// Units follow the input: nm of OPD in, nm of Zernike coefficient out (the coefficient is the
/// rms over the full, unobscured disc of that mode's contribution).
///
/// The object is immutable after construction; all const members are safe to call
/// concurrently from several threads.
class ZernikeBasis {
 public:
  /// \param pupil  sampled pupil; the basis keeps its own copy of what it needs
  /// \param jmin   first Noll index, >= 2 (piston is always handled by mean removal)
  /// \param jmax   last Noll index, >= jmin
  /// Throws std::invalid_argument for bad indices or a pupil with too few samples, and
  /// std::runtime_error if the modes are numerically degenerate on the pupil (the pupil is too
  /// coarsely sampled for jmax).
  explicit ZernikeBasis(const PupilGrid& pupil, int jmin = 2, int jmax = 28);

  int nmode() const { return jmax_ - jmin_ + 1; }  ///< number of modes, jmax - jmin + 1
  int jmin() const { return jmin_; }               ///< Noll index of column 0
  int jmax() const { return jmax_; }               ///< Noll index of the last column
  int n() const { return n_; }                     ///< samples across the pupil map
  int npix() const { return static_cast<int>(index_.size()); }  ///< samples inside the mask

  /// Mode values (dimensionless, Noll-normalised on radius D/2) at the pupil samples:
  /// npix x nmode, row i is the i-th sample inside the mask in row-major order, column k is
  /// Z_{jmin + k}. These are the raw modes, not mean-removed.
  const Eigen::MatrixXd& modes() const { return modes_; }

  /// nmode x nmode: G_kl = pupil mean of (Z_k - <Z_k>)(Z_l - <Z_l>), so that the pupil
  /// variance of sum_k c_k Z_k is c^T G c. As fit() leaves a residual orthogonal to piston and
  /// every mode, the variance of (phase - sum c_k Z_k) is that of the fit's residual plus
  /// d^T G d with d = fit(phase) - c: a residual WFE needs no map.
  Eigen::MatrixXd gram() const;

  /// Samples of an n x n map that lie inside the mask, in row-major order (any unit).
  /// Throws std::invalid_argument if the map is not n x n.
  Eigen::VectorXd gather(const Map2D& map) const;

  /// Least-squares Zernike coefficients (unit of the input, e.g. nm) of an n x n OPD or phase
  /// map, with piston in the model. Values outside the mask are ignored.
  Eigen::VectorXd fit(const Map2D& phase) const;

  /// As fit(), on values already gathered with gather() (length npix()). One nmode x npix
  /// matrix-vector product: this is the hot path.
  Eigen::VectorXd fit_gathered(const Eigen::Ref<const Eigen::VectorXd>& values) const;

  /// n x n map sum_k coeffs[k] Z_{jmin+k} inside the mask, 0 outside (unit of coeffs).
  /// The result is not made mean-free (on an obscured pupil it has the modes' piston).
  Map2D synthesize(const Eigen::Ref<const Eigen::VectorXd>& coeffs) const;

  /// n x n map: phase minus its pupil mean minus the mode sum of coeffs, made mean-free over
  /// the pupil, 0 outside (unit of phase). With coeffs = fit(phase) this is the part of the
  /// phase the modes cannot represent.
  Map2D residual(const Map2D& phase, const Eigen::Ref<const Eigen::VectorXd>& coeffs) const;

 private:
  using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  Map2D scatter(const Eigen::Ref<const Eigen::VectorXd>& values) const;
  void check_coeffs(Eigen::Index size) const;

  int jmin_;
  int jmax_;
  int n_;
  std::vector<int> index_;  ///< flat row-major index (iy * n + ix) of each pupil sample
  Eigen::MatrixXd modes_;   ///< npix x nmode, raw modes
  /// nmode x npix pseudo-inverse of the mean-removed modes, its rows summing to zero; stored
  /// row-major so that fit_gathered is nmode contiguous dot products.
  RowMatrixXd projector_;
};

}  // namespace carmen::sim
