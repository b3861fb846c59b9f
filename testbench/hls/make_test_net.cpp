// Writes a CARMEN-shaped float network for the benches (the weights of a real training run are
// not needed to check bit-exactness): random weights, biases of realistic size and the scaling
// of a trained CARMEN (slopes ~0.2 arcsec rms in, outputs ~180 nm). Usage: make_test_net OUT SEED
#include <cstdio>
#include <cstdlib>
#include <string>

#include "carmen/host/weights.h"
#include "carmen/recon/mlp.h"
#include "carmen/sim/rng.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s OUT.json SEED\n", argv[0]);
    return 2;
  }
  const std::uint64_t seed = std::strtoull(argv[2], nullptr, 10);
  carmen::recon::Mlp net(216, 216, 27, seed);
  carmen::sim::Rng rng(seed, 9);
  for (Eigen::Index i = 0; i < net.b1.size(); ++i)
    net.b1(i) = static_cast<float>(0.3 * rng.normal());
  for (Eigen::Index i = 0; i < net.b2.size(); ++i)
    net.b2(i) = static_cast<float>(0.1 * rng.normal());
  net.scaling.in_scale.setConstant(5.0f);
  net.scaling.out_scale = 1.0f / 180.0f;
  carmen::host::save_mlp(argv[1], net, {});
  return 0;
}
