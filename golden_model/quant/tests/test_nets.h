// Networks and frames the quant tests share.
#pragma once

#include "carmen/recon/mlp.h"
#include "carmen/sim/rng.h"

namespace carmen::quant {

/// A CARMEN-shaped network with realistic scaling: slopes ~0.2 arcsec rms, outputs ~180 nm.
inline recon::Mlp test_network(std::uint64_t seed) {
  recon::Mlp net(216, 216, 27, seed);
  sim::Rng rng(seed, 9);
  for (Eigen::Index i = 0; i < net.b1.size(); ++i)
    net.b1(i) = static_cast<float>(0.3 * rng.normal());
  net.scaling.in_scale.setConstant(5.0f);
  net.scaling.out_scale = 1.0f / 180.0f;
  return net;
}

inline Eigen::MatrixXf slopes(int n, double rms, std::uint64_t seed) {
  sim::Rng rng(seed, 10);
  Eigen::MatrixXf x(216, n);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = static_cast<float>(rms * rng.normal());
  return x;
}

}  // namespace carmen::quant
