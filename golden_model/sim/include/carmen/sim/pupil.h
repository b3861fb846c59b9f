// Telescope pupil sampling and the Shack-Hartmann valid-subaperture map.
#pragma once

#include <vector>

#include "carmen/sim/types.h"

namespace carmen::sim {

/// Telescope and its sampling. Defaults: the 4.2 m WHT as used by CANARY.
struct TelescopeConfig {
  double diameter_m = 4.2;
  /// Central obscuration as a fraction of the diameter. 0.25 (1.05 m) gives the
  /// 36-subaperture CANARY map with the 0.5 validity rule; any ratio in [0.15, 0.285] does.
  double obscuration = 0.25;
  int nsub = 7;              ///< subapertures across the pupil
  int pixels_per_subap = 8;  ///< phase samples across one subaperture
  /// A subaperture is valid when at least this fraction of its area is illuminated
  /// (computed geometrically on a 64x64 supersampled grid, not from the coarse mask).
  double valid_fraction = 0.5;
};

/// The sampled pupil. Samples sit at pixel centres: x_j = (j + 0.5 - n/2) dx, same for y,
/// so the grid is symmetric about the optical axis and covers exactly [-D/2, D/2].
class PupilGrid {
 public:
  explicit PupilGrid(const TelescopeConfig& cfg);

  const TelescopeConfig& config() const { return cfg_; }
  int n() const { return n_; }           ///< samples across (nsub * pixels_per_subap)
  double dx_m() const { return dx_m_; }  ///< sample pitch
  double diameter_m() const { return cfg_.diameter_m; }
  double coord_m(int j) const { return (j + 0.5 - 0.5 * n_) * dx_m_; }
  /// 1 inside the annulus obscuration*D/2 <= r <= D/2 at the sample centre, else 0.
  const Map2D& mask() const { return mask_; }
  int npix_pupil() const { return npix_pupil_; }

  /// Valid subapertures as (row, col) in the nsub x nsub grid, row-major from the lower-left.
  struct Subap {
    int row;
    int col;
  };
  const std::vector<Subap>& valid_subaps() const { return valid_; }
  int nvalid() const { return static_cast<int>(valid_.size()); }

 private:
  TelescopeConfig cfg_;
  int n_;
  double dx_m_;
  Map2D mask_;
  int npix_pupil_;
  std::vector<Subap> valid_;
};

}  // namespace carmen::sim
