// ROM images, one target per format (CARMEN_FUZZ_ROM_FORMAT: kMem, kCoe, kMif, kBin): read_rom
// as read_network calls it, with the width, signedness and depth a manifest would give taken
// from the input's first 10 bytes (width 1 + byte 0 mod 64, signed if byte 1 is odd, depth the
// little-endian uint64 of bytes 2-9); the rest is the file.
#include "carmen/quant/rom.h"
#include "fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace carmen;
  constexpr std::size_t kPrefix = 10;
  if (size < kPrefix) return 0;
  const int width = 1 + data[0] % 64;
  const bool is_signed = (data[1] & 1) != 0;
  std::uint64_t depth = 0;
  for (int b = 7; b >= 0; --b) depth = (depth << 8) | data[2 + b];
  constexpr quant::RomFormat kFormat = quant::RomFormat::CARMEN_FUZZ_ROM_FORMAT;
  const auto path = fuzz::scratch_dir() / (std::string("fuzz.") + quant::extension(kFormat));
  fuzz::write_file(path, data + kPrefix, size - kPrefix);
  fuzz::expect_bad_input_only([&] {
    quant::read_rom(path.string(), kFormat, width, static_cast<std::size_t>(depth), is_signed);
  });
  return 0;
}
