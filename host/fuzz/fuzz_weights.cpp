// Float weights JSON (carmen quantize, evaluate, qstudy, run with given weights): load_mlp.
#include "carmen/recon/weights_file.h"
#include "fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace carmen;
  const auto path = fuzz::scratch_dir() / "fuzz.json";
  fuzz::write_file(path, data, size);
  fuzz::expect_bad_input_only([&] { recon::load_mlp(path.string()); });
  return 0;
}
