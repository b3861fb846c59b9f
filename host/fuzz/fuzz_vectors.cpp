// Test vectors (carmen cosim --vectors): read_vectors for the fixture's network.
#include "carmen/quant/manifest.h"
#include "carmen/quant/vectors.h"
#include "fuzz.h"

namespace {

const carmen::quant::QuantizedNetwork& network() {
  static const carmen::quant::QuantizedNetwork q = [] {
    try {
      return carmen::quant::read_network(CARMEN_FUZZ_FIXTURES "/net").q;
    } catch (const std::exception& e) {
      carmen::fuzz::harness_failure(std::string(e.what()) + " (regenerate: scripts/fuzz_seeds.sh)");
    }
  }();
  return q;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace carmen;
  const quant::QuantizedNetwork& q = network();
  const auto path = fuzz::scratch_dir() / "fuzz.vec";
  fuzz::write_file(path, data, size);
  fuzz::expect_bad_input_only([&] { quant::read_vectors(path.string(), q); });
  return 0;
}
