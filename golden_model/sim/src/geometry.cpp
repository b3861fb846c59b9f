#include "carmen/sim/geometry.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace carmen::sim {

Asterism ring_asterism(int count, double radius_arcsec, double angle0_deg) {
  if (count < 1) throw std::invalid_argument("asterism ring count must be >= 1");
  Asterism a;
  for (int i = 0; i < count; ++i) {
    const double ang = (angle0_deg + 360.0 * i / count) * kPi / 180.0;
    a.guide_stars.push_back({radius_arcsec * std::cos(ang), radius_arcsec * std::sin(ang)});
  }
  return a;
}

double max_shift_m(const std::vector<Source>& sources, double altitude_m) {
  double s = 0.0;
  for (const auto& src : sources)
    s = std::max(s, altitude_m * std::hypot(src.x_arcsec, src.y_arcsec) * kArcsecToRad);
  return s;
}

LayerProjection::LayerProjection(const PupilGrid& pupil, int screen_size, double altitude_m,
                                 const Source& src)
    : n_(pupil.n()) {
  if (!src.is_natural())
    throw std::logic_error(
        "laser guide stars (cone effect) are not implemented: LayerProjection handles natural "
        "guide stars only");
  // Screen index of pupil sample j: u = j + (M - n)/2 + shift/dx (both grids centred).
  const double dx = pupil.dx_m();
  const double ux = 0.5 * (screen_size - n_) + altitude_m * src.x_arcsec * kArcsecToRad / dx;
  const double uy = 0.5 * (screen_size - n_) + altitude_m * src.y_arcsec * kArcsecToRad / dx;
  ix0_ = static_cast<int>(std::floor(ux));
  iy0_ = static_cast<int>(std::floor(uy));
  fx_ = ux - ix0_;
  fy_ = uy - iy0_;
  if (ix0_ < 0 || iy0_ < 0 || ix0_ + n_ >= screen_size || iy0_ + n_ >= screen_size)
    throw std::invalid_argument("layer footprint at " + std::to_string(altitude_m) +
                                " m does not fit in a screen of " + std::to_string(screen_size) +
                                " samples");
}

void LayerProjection::accumulate(const Map2D& screen, double scale, Map2D& opd) const {
  const double w00 = scale * (1.0 - fy_) * (1.0 - fx_), w01 = scale * (1.0 - fy_) * fx_;
  const double w10 = scale * fy_ * (1.0 - fx_), w11 = scale * fy_ * fx_;
  opd += w00 * screen.block(iy0_, ix0_, n_, n_) + w01 * screen.block(iy0_, ix0_ + 1, n_, n_) +
         w10 * screen.block(iy0_ + 1, ix0_, n_, n_) +
         w11 * screen.block(iy0_ + 1, ix0_ + 1, n_, n_);
}

}  // namespace carmen::sim
