#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "carmen/quant/rom.h"
#include "carmen/sim/rng.h"

namespace carmen::quant {
namespace {

namespace fs = std::filesystem;

TEST(Sha256, KnownAnswers) {
  // FIPS 180-4 examples.
  EXPECT_EQ(sha256(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

struct RomCase {
  RomFormat format;
  const char* ext;
};

class RomFile : public ::testing::TestWithParam<RomCase> {
 protected:
  void SetUp() override {
    path_ = (fs::temp_directory_path() /
             ("carmen_rom_" + std::to_string(getpid()) + "." + GetParam().ext))
                .string();
  }
  void TearDown() override { fs::remove(path_); }
  std::string path_;
};

TEST_P(RomFile, RoundTripGivesTheSameIntegersForEveryWidth) {
  sim::Rng rng(3, 4);
  for (int width : {1, 7, 16, 18, 33, 64}) {
    for (bool is_signed : {true, false}) {
      RomImage rom;
      rom.width = width;
      for (int i = 0; i < 100; ++i) {
        const std::uint64_t bits = width == 64 ? rng() : rng() & ((std::uint64_t{1} << width) - 1);
        std::int64_t v = static_cast<std::int64_t>(bits);
        if (is_signed && width < 64 && (bits >> (width - 1)) & 1)
          v = static_cast<std::int64_t>(bits | ~((std::uint64_t{1} << width) - 1));
        rom.words.push_back(v);
      }
      write_rom(path_, GetParam().format, rom,
                {"made by a test", "width " + std::to_string(width)});
      const RomImage back = read_rom(path_, GetParam().format, width, 100, is_signed);
      ASSERT_EQ(back.words, rom.words) << "width " << width << (is_signed ? " signed" : "");
    }
  }
}

TEST_P(RomFile, WrongDepthIsRefusedNamingTheFile) {
  RomImage rom;
  rom.width = 12;
  rom.words = {1, 2, 3, -4};
  write_rom(path_, GetParam().format, rom, {"x"});
  try {
    read_rom(path_, GetParam().format, 12, 5, true);
    FAIL() << "accepted 4 words as 5";
  } catch (const RomError& e) {
    EXPECT_NE(std::string(e.what()).find(path_), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, RomFile,
                         ::testing::Values(RomCase{RomFormat::kMem, "mem"},
                                           RomCase{RomFormat::kCoe, "coe"},
                                           RomCase{RomFormat::kMif, "mif"},
                                           RomCase{RomFormat::kBin, "bin"}),
                         [](const auto& tp) { return std::string(tp.param.ext); });

TEST(Rom, MalformedTextImagesAreRefused) {
  const std::string p = (fs::temp_directory_path() / "carmen_rom_bad.mem").string();
  std::ofstream(p) << "// header\n00ff\n0x12\n";
  EXPECT_THROW(read_rom(p, RomFormat::kMem, 16, 2, false), RomError);
  std::ofstream(p) << "1ffff\n0000\n";  // 17 bits in a 16-bit image
  EXPECT_THROW(read_rom(p, RomFormat::kMem, 16, 2, false), RomError);
  RomImage rom;
  rom.width = 8;
  rom.words = {1, 2};
  write_rom(p, RomFormat::kMif, rom, {});
  EXPECT_THROW(read_rom(p, RomFormat::kMif, 16, 2, false), RomError);  // WIDTH=8 in the file
  fs::remove(p);
}

}  // namespace
}  // namespace carmen::quant
