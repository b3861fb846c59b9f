// The test suite's trained network (ctest fixture trained_net, host/tests/trained_net.cmake)
// and what the backend and cosim tests share about it.
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <stdexcept>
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

/// The same weights at another precision: the default (configs/precision/default.yaml) with
/// one more bit in layer 1's weights, quantised into `out` (its precision file beside it).
inline void quantize_with_wider_w1(const std::filesystem::path& out) {
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out.parent_path());
  std::ifstream in(std::string(CARMEN_CONFIG_DIR) + "/precision/default.yaml");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(R"(\nw1:\s*ap_fixed<(\d+),)")))
    throw std::runtime_error("configs/precision/default.yaml: no 'w1: ap_fixed<W,' line");
  const std::filesystem::path p = out.string() + ".yaml";
  std::ofstream(p) << m.prefix() << "\nw1: ap_fixed<" << std::stoi(m[1].str()) + 1 << ","
                   << m.suffix();
  QuantizeOptions q;
  q.weights = weights();
  q.precision = p.string();
  q.out_dir = out.string();
  q.lanes = quant::read_network(dir()).lanes;
  q.command = "test";
  run_quantize(q);
}

}  // namespace carmen::host::testing_net
