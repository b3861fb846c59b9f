// ROM images of W-bit words in the four formats FPGA flows read, written and read back by one
// module: Verilog $readmemh `.mem`, Xilinx `.coe`, Intel `.mif` and raw little-endian `.bin`.
// Every text image starts with a header comment saying what made it; the `.bin` carries none
// (its manifest entry will). Reading any image back gives the same integers; a wrong depth, a
// word wider than the width or malformed text is refused with a message naming the file.
// sha256_file gives the checksum a manifest records for each image.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace carmen::quant {

enum class RomFormat { kMem, kCoe, kMif, kBin };

/// Every format with its file extension, in the order a manifest lists them.
struct RomFormatSpelling {
  RomFormat format;
  const char* extension;
};
inline constexpr RomFormatSpelling kRomFormats[] = {{RomFormat::kMem, "mem"},
                                                    {RomFormat::kCoe, "coe"},
                                                    {RomFormat::kMif, "mif"},
                                                    {RomFormat::kBin, "bin"}};

/// The file extension of a format ("mem").
constexpr const char* extension(RomFormat f) {
  for (const RomFormatSpelling& s : kRomFormats)
    if (s.format == f) return s.extension;
  return "";
}

/// A user error in a ROM image: names the file and what is wrong.
class RomError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One memory: `width` bits per word (1..64), words as two's-complement raws; the image holds
/// their low `width` bits.
struct RomImage {
  int width = 16;
  std::vector<std::int64_t> words;
};

/// Writes atomically (temporary file, then rename). `header` lines become comments.
void write_rom(const std::string& path, RomFormat format, const RomImage& rom,
               const std::vector<std::string>& header);

/// Reads an image of `depth` words of `width` bits; sign-extends when `is_signed`.
RomImage read_rom(const std::string& path, RomFormat format, int width, std::size_t depth,
                  bool is_signed);

/// The low `width` bits of a raw word as ceil(width / 4) lowercase hex digits (the word
/// spelling of every text image and of the test vectors).
std::string to_hex(std::int64_t raw, int width);

/// SHA-256 of a file's bytes, as 64 lowercase hex digits (FIPS 180-4).
std::string sha256_file(const std::string& path);
/// SHA-256 of a byte string.
std::string sha256(const std::string& bytes);

}  // namespace carmen::quant
