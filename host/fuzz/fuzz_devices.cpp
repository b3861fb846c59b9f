// The device table (configs/devices.yaml, carmen hwmodel): device_table on the text.
#include "carmen/host/hwmodel.h"
#include "fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace carmen;
  const std::string text(reinterpret_cast<const char*>(data), size);
  fuzz::expect_bad_input_only([&] { host::device_table(text, "devices.yaml"); });
  return 0;
}
