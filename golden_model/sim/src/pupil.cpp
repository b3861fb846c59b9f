#include "carmen/sim/pupil.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace carmen::sim {

namespace {

/// Fraction of the square [x0, x0+d] x [y0, y0+d] inside the annulus, by supersampling.
double illuminated_fraction(double x0, double y0, double d, double r_out, double r_in) {
  constexpr int kSuper = 64;
  int inside = 0;
  for (int iy = 0; iy < kSuper; ++iy) {
    const double y = y0 + (iy + 0.5) * d / kSuper;
    for (int ix = 0; ix < kSuper; ++ix) {
      const double x = x0 + (ix + 0.5) * d / kSuper;
      const double r = std::hypot(x, y);
      inside += (r <= r_out && r >= r_in) ? 1 : 0;
    }
  }
  return static_cast<double>(inside) / (kSuper * kSuper);
}

}  // namespace

PupilGrid::PupilGrid(const TelescopeConfig& cfg) : cfg_(cfg) {
  if (!(cfg.diameter_m > 0.0)) throw std::invalid_argument("telescope diameter must be > 0");
  if (!(cfg.obscuration >= 0.0 && cfg.obscuration < 1.0))
    throw std::invalid_argument("telescope obscuration must be in [0, 1)");
  if (cfg.nsub < 1) throw std::invalid_argument("telescope nsub must be >= 1");
  if (cfg.pixels_per_subap < 2)
    throw std::invalid_argument("telescope pixels_per_subap must be >= 2");
  if (!(cfg.valid_fraction > 0.0 && cfg.valid_fraction <= 1.0))
    throw std::invalid_argument("telescope valid_fraction must be in (0, 1]");

  n_ = cfg.nsub * cfg.pixels_per_subap;
  dx_m_ = cfg.diameter_m / n_;
  const double r_out = 0.5 * cfg.diameter_m;
  const double r_in = cfg.obscuration * r_out;
  mask_ = Map2D::Zero(n_, n_);
  for (int iy = 0; iy < n_; ++iy)
    for (int ix = 0; ix < n_; ++ix) {
      const double r = std::hypot(coord_m(ix), coord_m(iy));
      mask_(iy, ix) = (r <= r_out && r >= r_in) ? 1.0 : 0.0;
    }
  npix_pupil_ = static_cast<int>(mask_.sum());

  const double d = cfg.diameter_m / cfg.nsub;
  for (int row = 0; row < cfg.nsub; ++row)
    for (int col = 0; col < cfg.nsub; ++col) {
      const double f = illuminated_fraction(-r_out + col * d, -r_out + row * d, d, r_out, r_in);
      if (f >= cfg.valid_fraction) valid_.push_back({row, col});
    }
  if (valid_.empty()) throw std::invalid_argument("telescope: no valid subaperture");
}

}  // namespace carmen::sim
