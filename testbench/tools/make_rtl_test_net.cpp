// make_rtl_test_net: the float network the RTL benches quantise (at build time, by `carmen
// quantize`). CARMEN-shaped (216-216-27) with the paper's scaling (in_scale 5, out_scale 1/180),
// recon::Mlp's random weights, and everything a trained network has that its initialisation
// lacks: non-zero biases and offsets, and three output rows strong enough that saturating frames
// drive the Zernikes into the output format's limits (so the output saturation path is exercised
// for every precision, not only the input's and act_in's): one in nine, so none for fewer than
// nine outputs.
//
// With `shape`, another shape (the formal proof's tiny network, scripts/formal.py).
//
// With `alt`, the same network changed so that its outputs differ everywhere while every format
// the quantiser derives stays the same (the weight-load bench reloads it into a core verilated
// for the first): W1 and b1 negated, the outputs (rows of W2, b2, out_offset) in reverse order.
// Magnitudes and the accumulator bounds are unchanged, and AP_RND_CONV rounds -x to -round(x).
//
//   make_rtl_test_net OUT.json SEED [alt | shape N_IN N_HIDDEN N_OUT]
#include <cstdint>
#include <cstdio>
#include <exception>
#include <random>
#include <string>

#include "carmen/recon/mlp.h"
#include "carmen/recon/weights_file.h"

namespace {

/// Uniform in [lo, hi) from the raw generator (portable: no std distribution involved).
float uniform(std::mt19937_64& rng, double lo, double hi) {
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return static_cast<float>(lo + (hi - lo) * u);
}

}  // namespace

int main(int argc, char** argv) {
  const bool alt = argc == 4 && std::string(argv[3]) == "alt";
  const bool shaped = argc == 7 && std::string(argv[3]) == "shape";
  if (argc != 3 && !alt && !shaped) {
    std::fprintf(stderr, "usage: %s OUT.json SEED [alt | shape N_IN N_HIDDEN N_OUT]\n", argv[0]);
    return 2;
  }
  int shape[3] = {216, 216, 27};
  for (int k = 0; shaped && k < 3; ++k) {
    const std::string text = argv[4 + k];
    if (text.empty() || text.size() > 4 || text.find_first_not_of("0123456789") != text.npos ||
        std::stoi(text) < 1) {
      std::fprintf(stderr, "%s: shape: '%s' is not a size in [1, 9999]\n", argv[0], argv[4 + k]);
      return 2;
    }
    shape[k] = std::stoi(text);
  }
  try {
    const std::uint64_t seed = std::stoull(argv[2]);
    carmen::recon::Mlp net(shape[0], shape[1], shape[2], seed);
    std::mt19937_64 rng(seed ^ 0x52544cULL);  // "RTL"
    net.scaling.in_scale.setConstant(5.0f);
    net.scaling.out_scale = 1.0f / 180.0f;
    for (Eigen::Index i = 0; i < net.scaling.in_offset.size(); ++i)
      net.scaling.in_offset(i) = uniform(rng, -0.05, 0.05);  // arcsec
    for (Eigen::Index m = 0; m < net.scaling.out_offset.size(); ++m)
      net.scaling.out_offset(m) = uniform(rng, -50.0, 50.0);  // nm
    for (Eigen::Index j = 0; j < net.b1.size(); ++j) net.b1(j) = uniform(rng, -1.0, 1.0);
    for (Eigen::Index m = 0; m < net.b2.size(); ++m) net.b2(m) = uniform(rng, -0.5, 0.5);
    // |z| of several thousand nm once the hidden units saturate
    net.w2.topRows(net.w2.rows() / 9) *= 40.0f;
    if (alt) {
      net.w1 = -net.w1;
      net.b1 = -net.b1;
      net.w2 = net.w2.colwise().reverse().eval();
      net.b2 = net.b2.reverse().eval();
      net.scaling.out_offset = net.scaling.out_offset.reverse().eval();
    }
    nlohmann::json record;
    record["provenance"] = {{"tool", "make_rtl_test_net"},
                            {"seed", seed},
                            {"variant", alt ? "alt" : "base"},
                            {"what", "random CARMEN-shaped network for the RTL benches"}};
    carmen::recon::save_mlp(argv[1], net, record);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_rtl_test_net: %s\n", e.what());
    return 1;
  }
  return 0;
}
