// Geometric Shack-Hartmann wavefront sensor.
//
// Slope convention, used everywhere in carmen: a slope is the mean OPD gradient over a
// subaperture (dOPD/dx, dimensionless), expressed in arcsec, positive when the OPD increases
// towards +x (+y). One WFS gives all x slopes of its valid subapertures (PupilGrid::
// valid_subaps() order: row-major from the lower-left) followed by all y slopes; a frame
// concatenates the WFSs in asterism order. So frame[iwfs * 2 * nsa + isa] is x and
// frame[iwfs * 2 * nsa + nsa + isa] is y.
#pragma once

#include "carmen/sim/pupil.h"
#include "carmen/sim/types.h"

namespace carmen::sim {

/// Average gradient per subaperture from the phase samples: the difference between the mean of
/// the last and the first sample column (row for y) of the subaperture, divided by their
/// separation (p - 1) dx. The whole square is used (no vignetting weight): the geometric model
/// stands for a perfect centroid of an unvignetted subaperture.
class GeometricShwfs {
 public:
  explicit GeometricShwfs(const PupilGrid& pupil);
  int nslopes() const { return 2 * nsa_; }
  /// opd_nm: n x n OPD map; slopes_arcsec: length nslopes().
  void measure(const Map2D& opd_nm, Eigen::Ref<Eigen::VectorXd> slopes_arcsec) const;

 private:
  const PupilGrid& pupil_;
  int nsa_;
  double scale_;  ///< nm per (p-1) dx -> arcsec, divided by p for the column mean
};

}  // namespace carmen::sim
