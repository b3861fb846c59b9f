// Sources (guide stars, target) and the geometric projection of turbulent layers onto the pupil.
#pragma once

#include <limits>
#include <vector>

#include "carmen/sim/pupil.h"
#include "carmen/sim/types.h"

namespace carmen::sim {

/// A point source. Angular position in arcsec on the sky (x, y); height_m is infinite for a
/// natural guide star. A laser guide star (finite height) would see each layer at altitude h
/// through a cone: pupil coordinates scale by (1 - h/H) and the layer is shifted by h*theta.
/// That cone effect is the one place to add in LayerProjection; it is not implemented yet.
struct Source {
  double x_arcsec = 0.0;
  double y_arcsec = 0.0;
  double height_m = std::numeric_limits<double>::infinity();
  bool is_natural() const { return !(height_m < std::numeric_limits<double>::infinity()); }
};

struct Asterism {
  std::vector<Source> guide_stars;
  Source target;  ///< on axis by default
};

/// `count` natural guide stars evenly spaced on a ring of radius `radius_arcsec`, the first at
/// position angle `angle0_deg` (measured from +x towards +y). The paper: 3 stars, 30 arcsec.
Asterism ring_asterism(int count, double radius_arcsec, double angle0_deg);

/// Largest layer shift |h * theta| (m) over the given sources at altitude h.
double max_shift_m(const std::vector<Source>& sources, double altitude_m);

/// Bilinear resampling of one layer screen onto the pupil grid along one source direction.
/// Pupil sample x maps to x + h*theta on the layer (natural guide star); the shift is the same
/// for every sample, so the four bilinear weights are constants.
class LayerProjection {
 public:
  /// Throws std::invalid_argument if the footprint does not fit in a screen of `screen_size`
  /// samples of the pupil pitch, and std::logic_error for a laser guide star (not implemented).
  LayerProjection(const PupilGrid& pupil, int screen_size, double altitude_m, const Source& src);

  /// opd += scale * interpolated screen. `screen` is screen_size x screen_size, `opd` n x n.
  void accumulate(const Map2D& screen, double scale, Map2D& opd) const;

 private:
  int n_;
  int iy0_, ix0_;   ///< screen sample under pupil sample (0, 0), before the fractional part
  double fy_, fx_;  ///< fractional offsets in [0, 1)
};

}  // namespace carmen::sim
