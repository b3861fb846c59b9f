// The test suite's trained network (ctest fixture trained_net, host/tests/trained_net.cmake)
// and what the backend and cosim tests share about it.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "carmen/host/backend.h"
#include "carmen/host/quantize.h"

namespace carmen::host::testing_net {

/// The quantised directory (default precision, 4 lanes) and its float weights.
inline std::string dir() { return CARMEN_TRAINED_NET; }
inline std::string weights() {
  return (std::filesystem::path(CARMEN_TRAINED_NET).parent_path() / "carmen.json").string();
}

/// Backends on the build tree's model cache, two RTL instances.
inline BackendOptions options() {
  BackendOptions o;
  o.model_cache = CARMEN_TEST_MODEL_CACHE;
  o.threads = 2;
  return o;
}

/// The same weights at another precision: the default with 13-bit layer-1 weights (every
/// other format the default's), quantised into `out` (its precision file beside it).
inline void quantize_with_wider_w1(const std::filesystem::path& out) {
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out.parent_path());
  const std::filesystem::path p = out.string() + ".yaml";
  std::ofstream(p) << "input: ap_fixed<10,3,AP_RND_CONV,AP_SAT>\n"
                      "w1: ap_fixed<13,auto,AP_RND_CONV,AP_SAT>\n"
                      "act_in: ap_fixed<11,4,AP_RND_CONV,AP_SAT>\n"
                      "act_out: ap_ufixed<7,0,AP_RND_CONV,AP_SAT>\n"
                      "w2: ap_fixed<12,auto,AP_RND_CONV,AP_SAT>\n"
                      "output: ap_fixed<12,14,AP_RND_CONV,AP_SAT>\nacc2: 22\n"
                      "sigmoid: {method: table, size: 256, range_log2: 3}\n";
  QuantizeOptions q;
  q.weights = weights();
  q.precision = p.string();
  q.out_dir = out.string();
  q.lanes = quant::read_network(dir()).lanes;
  q.command = "test";
  run_quantize(q);
}

}  // namespace carmen::host::testing_net
