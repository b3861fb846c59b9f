// The quantisation study's file (carmen qstudy --config): load_qstudy on a file in a copy of
// configs/qstudy/, so that its cases and base precision reach the shipped files.
#include "carmen/host/qstudy.h"
#include "fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace carmen;
  const auto path = fuzz::configs_copy() / "qstudy" / "fuzz.yaml";
  fuzz::write_file(path, data, size);
  fuzz::expect_bad_input_only([&] { host::load_qstudy(path.string()); });
  return 0;
}
