#include "carmen/sim/shwfs.h"

#include <stdexcept>

namespace carmen::sim {

GeometricShwfs::GeometricShwfs(const PupilGrid& pupil) : pupil_(pupil), nsa_(pupil.nvalid()) {
  const int p = pupil.config().pixels_per_subap;
  // (sum of p differences) / p / ((p-1) dx) nm/m -> 1e-9 rad -> arcsec.
  scale_ = 1e-9 * kRadToArcsec / (p * (p - 1) * pupil.dx_m());
}

void GeometricShwfs::measure(const Map2D& opd_nm, Eigen::Ref<Eigen::VectorXd> slopes) const {
  if (slopes.size() != nslopes()) throw std::invalid_argument("geometric WFS: wrong slope size");
  const int p = pupil_.config().pixels_per_subap;
  const auto& subaps = pupil_.valid_subaps();
  for (int isa = 0; isa < nsa_; ++isa) {
    const int iy0 = subaps[isa].row * p, ix0 = subaps[isa].col * p;
    const auto block = opd_nm.block(iy0, ix0, p, p);
    slopes(isa) = scale_ * (block.col(p - 1).sum() - block.col(0).sum());
    slopes(nsa_ + isa) = scale_ * (block.row(p - 1).sum() - block.row(0).sum());
  }
}

}  // namespace carmen::sim
