#include "core_bench.h"

#include <cmath>

namespace carmen::testbench {

double normal(Rng& rng) {
  double u1 = rng.uniform();
  while (u1 <= 0.0) u1 = rng.uniform();
  const double u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

Eigen::MatrixXf bench_slopes(int n_in, long frames, std::uint64_t seed) {
  Rng rng(seed);
  Eigen::MatrixXf x(n_in, frames);
  for (long f = 0; f < frames; ++f) {
    for (int i = 0; i < n_in; ++i) {
      double v;
      if (f < 100) {
        v = 0.02 * normal(rng);  // mild: nothing saturates
      } else if (f == 100) {
        v = 1e3;  // every slope at the input's maximum
      } else if (f == 101) {
        v = -1e3;  // ... minimum
      } else if (f == 102) {
        v = 0.0;
      } else if (f == 103) {
        v = (i % 2) ? 1e3 : -1e3;
      } else {
        v = 0.3 * normal(rng) * (f % 10 == 9 ? 20.0 : 1.0);
      }
      x(i, f) = static_cast<float>(v);
    }
  }
  return x;
}

carmen_tb::PortShape port_shape(const quant::QuantizedNetwork& q) {
  return {q.n_in(), q.n_out(), q.precision.input.width, q.precision.output.width,
          q.precision.output.is_signed};
}

carmen_hls::Shape model_shape(const quant::LaidOutNetwork& net) {
  const quant::FrameShape f = quant::frame_shape(net.q);
  return {f.n_in, f.n_hidden, f.n_out, net.lanes};
}

}  // namespace carmen::testbench
