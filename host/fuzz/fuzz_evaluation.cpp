// The evaluation file (carmen evaluate --config): load_evaluation on a file in a copy of
// configs/eval/, so that its cases reach the shipped scenarios.
#include "carmen/host/evaluate.h"
#include "fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace carmen;
  const auto path = fuzz::configs_copy() / "eval" / "fuzz.yaml";
  fuzz::write_file(path, data, size);
  fuzz::expect_bad_input_only([&] { host::load_evaluation(path.string()); });
  return 0;
}
