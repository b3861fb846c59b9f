#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "carmen/host/config.h"
#include "carmen/host/quantize.h"
#include "carmen/host/weights.h"
#include "carmen/quant/rom.h"

namespace carmen::host {
namespace {

namespace fs = std::filesystem;

class QuantizeRun : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("carmen_quantize_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    recon::Mlp net(216, 216, 27, 3);
    net.scaling.in_scale.setConstant(5.0f);
    net.scaling.out_scale = 1.0f / 180.0f;
    save_mlp((dir_ / "w.json").string(), net, {});
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(QuantizeRun, ImagesMatchTheirChecksumsAndReadBackAsTheQuantisedWeights) {
  QuantizeOptions opt;
  opt.weights = (dir_ / "w.json").string();
  opt.precision = std::string(CARMEN_CONFIG_DIR) + "/precision/default.yaml";
  opt.out_dir = (dir_ / "q").string();
  opt.lanes = 4;
  const nlohmann::json m = run_quantize(opt);
  ASSERT_TRUE(fs::exists(dir_ / "q" / "manifest.json"));
  EXPECT_EQ(m["lanes"]["layer1"], 4);
  // Layer 1: 4 banks, layer 2: 4 banks, plus b1, b2 and the sigmoid table.
  ASSERT_EQ(m["images"].size(), 11u);
  const quant::QuantizedNetwork q =
      quant::quantize(load_mlp(opt.weights), load_precision(opt.precision));
  const auto banks = quant::weight_banks(q.w1, 4);
  for (const auto& img : m["images"]) {
    for (const auto& [ext, file] : img["files"].items()) {
      const std::string path = (dir_ / "q" / file["file"].get<std::string>()).string();
      EXPECT_EQ(quant::sha256_file(path), file["sha256"]) << path;
    }
    if (img["name"] == "w1_lane2") {
      for (const char* ext : {"mem", "coe", "mif", "bin"}) {
        const quant::RomFormat fmt = std::string(ext) == "mem"   ? quant::RomFormat::kMem
                                     : std::string(ext) == "coe" ? quant::RomFormat::kCoe
                                     : std::string(ext) == "mif" ? quant::RomFormat::kMif
                                                                 : quant::RomFormat::kBin;
        const quant::RomImage back = quant::read_rom(
            (dir_ / "q" / img["files"][ext]["file"].get<std::string>()).string(), fmt,
            img["width"], img["depth"], true);
        ASSERT_EQ(back.words.size(), static_cast<std::size_t>(banks[2].size())) << ext;
        for (std::size_t i = 0; i < back.words.size(); ++i)
          ASSERT_EQ(back.words[i], banks[2](static_cast<Eigen::Index>(i))) << ext << " word " << i;
      }
    }
  }
}

TEST_F(QuantizeRun, BadPrecisionNamesTheFileAndKey) {
  const fs::path p = dir_ / "p.yaml";
  std::ofstream(p) << "input: ap_fixed<16,3,AP_ROUND>\n";
  try {
    load_precision(p.string());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("p.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("input"), std::string::npos) << e.what();
  }
  std::ofstream(p) << "w1: ap_fixed<16,auto>\nw2: ap_fixed<16,4>\n";
  EXPECT_THROW(load_precision(p.string()), ConfigError);
  std::ofstream(p) << "act_in: ap_fixed<16,auto>\n";
  EXPECT_THROW(load_precision(p.string()), ConfigError);
}

}  // namespace
}  // namespace carmen::host
