#include "carmen/sim/rng.h"

#include <Eigen/Core>

#include "fast_math.h"

namespace carmen::sim {

void Rng::fill_normal(double* out, std::size_t n) {
  constexpr int kBlock = 256;  // pairs per block
  alignas(64) double u1[kBlock], u2[kBlock + 1], sn[kBlock], cs[kBlock];
  std::size_t i = 0;
  while (i + 1 < n) {
    const int pairs = static_cast<int>(std::min<std::size_t>(kBlock, (n - i) / 2));
    // u1 (radius) with 53 bits, as the log tail needs; the angles with 32 bits each, two per
    // draw (2 pi / 2^32 resolution): 1.5 draws a pair instead of 2.
    constexpr double kAngle = 2.0 * kPi * 0x1.0p-32;
    for (int k = 0; k < pairs; ++k) u1[k] = uniform();
    for (int k = 0; k < pairs; k += 2) {
      const std::uint64_t bits = (*this)();
      u2[k] = (static_cast<double>(bits >> 32) + 0.5) * kAngle;
      u2[k + 1] = (static_cast<double>(bits & 0xFFFFFFFFu) + 0.5) * kAngle;
    }
    Eigen::Map<Eigen::ArrayXd> r(u1, pairs);
    r = (-2.0 * r.log()).sqrt();
    detail::sincos_array(u2, sn, cs, pairs);
    for (int k = 0; k < pairs; ++k) {
      out[i + 2 * k] = u1[k] * cs[k];
      out[i + 2 * k + 1] = u1[k] * sn[k];
    }
    i += 2 * static_cast<std::size_t>(pairs);
  }
  if (i < n) out[i] = normal();
}

}  // namespace carmen::sim
