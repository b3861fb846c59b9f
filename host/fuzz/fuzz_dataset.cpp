// Datasets (carmen info, train, quantize --calibration, cosim --slopes): read_dataset.
#include "carmen/host/dataset.h"
#include "fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace carmen;
  const auto path = fuzz::scratch_dir() / "fuzz.ds";
  fuzz::write_file(path, data, size);
  fuzz::expect_bad_input_only([&] { host::read_dataset(path.string()); });
  return 0;
}
