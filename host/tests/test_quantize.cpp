#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "carmen/host/config.h"
#include "carmen/host/quantize.h"
#include "carmen/recon/weights_file.h"
#include "carmen/quant/rom.h"
#include "carmen/quant/vectors.h"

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
    recon::save_mlp((dir_ / "w.json").string(), net, {});
  }
  void TearDown() override { fs::remove_all(dir_); }
  QuantizeOptions options(int lanes) const {
    QuantizeOptions opt;
    opt.weights = (dir_ / "w.json").string();
    opt.precision = std::string(CARMEN_CONFIG_DIR) + "/precision/default.yaml";
    opt.out_dir = (dir_ / "q").string();
    opt.lanes = lanes;
    return opt;
  }
  fs::path dir_;
};

TEST_F(QuantizeRun, ImagesMatchTheirChecksumsAndReadBackAsTheQuantisedWeights) {
  const QuantizeOptions opt = options(4);
  const nlohmann::json m = run_quantize(opt);
  ASSERT_TRUE(fs::exists(dir_ / "q" / "manifest.json"));
  for (const char* generated : {"hls_header", "rtl_parameters"})
    EXPECT_EQ(quant::sha256_file((dir_ / "q" / m[generated]["file"].get<std::string>()).string()),
              m[generated]["sha256"])
        << generated;
  EXPECT_EQ(m["lanes"], 4);
  // The schedule of 4 lanes: G = 54 groups of 216 layer-1 and 27 layer-2 steps, no bubble
  // (54 > MacDepth + ActDepth), then MAC 3 + tree log2(4) + output 2; 4 divides 216, so the
  // interval is the MAC-bound (216 x 216 + 216 x 27) / 4.
  EXPECT_EQ(m["schedule"]["groups"], 54);
  EXPECT_EQ(m["schedule"]["bubble_cycles"], 0);
  EXPECT_EQ(m["schedule"]["interval_cycles"], 54 * 243);
  EXPECT_EQ(m["schedule"]["mac_bound_cycles"], (216 * 216 + 216 * 27) / 4);
  EXPECT_EQ(m["schedule"]["latency_cycles"], 54 * 243 + 3 + 2 + 2);
  // Layer 1: 4 banks, layer 2: 4 banks, plus b1, b2 and the sigmoid table.
  ASSERT_EQ(m["images"].size(), 11u);
  const quant::QuantizedNetwork q =
      quant::quantize(recon::load_mlp(opt.weights), load_precision(opt.precision));
  const auto banks = quant::weight_banks(q.w1, 4);
  for (const auto& img : m["images"]) {
    for (const auto& [ext, file] : img["files"].items()) {
      const std::string path = (dir_ / "q" / file["file"].get<std::string>()).string();
      EXPECT_EQ(quant::sha256_file(path), file["sha256"]) << path;
    }
    if (img["name"] == "w1_lane2") {
      for (const quant::RomFormatSpelling& r : quant::kRomFormats) {
        const char* ext = r.extension;
        const quant::RomImage back =
            quant::read_rom((dir_ / "q" / img["files"][ext]["file"].get<std::string>()).string(),
                            r.format, img["width"], img["depth"], true);
        ASSERT_EQ(back.words.size(), static_cast<std::size_t>(banks[2].size())) << ext;
        for (std::size_t i = 0; i < back.words.size(); ++i)
          ASSERT_EQ(back.words[i], banks[2](static_cast<Eigen::Index>(i))) << ext << " word " << i;
      }
    }
  }
}

TEST_F(QuantizeRun, LoadsBackTheSameNetworkAndRefusesDamagedImages) {
  const QuantizeOptions opt = options(3);
  run_quantize(opt);
  const quant::QuantizedNetwork a =
      quant::quantize(recon::load_mlp(opt.weights), load_precision(opt.precision));
  const quant::QuantizedNetwork b = quant::read_network(opt.out_dir).q;
  EXPECT_TRUE(a.w1 == b.w1 && a.w2 == b.w2 && a.b1_raw == b.b1_raw && a.b2_raw == b.b2_raw &&
              a.sigmoid == b.sigmoid);
  EXPECT_EQ(a.acc1.name(), b.acc1.name());
  // Test vectors: every line's outputs are the reference's for its inputs.
  const auto v =
      write_vectors(opt.out_dir, default_scenario(), 50, 3, (dir_ / "v.txt").string(), "test");
  EXPECT_GT(v.saturation.input, 0);  // the last 5 frames saturate
  const quant::TestVectors tv = quant::read_vectors((dir_ / "v.txt").string(), b);
  ASSERT_EQ(tv.inputs.cols(), 50);
  for (Eigen::Index k = 0; k < tv.inputs.cols(); ++k) {
    std::vector<std::int64_t> got(tv.outputs.rows());
    quant::reference_frame(b, tv.inputs.col(k).data(), got.data());
    ASSERT_TRUE(Eigen::Map<const quant::RawVector>(got.data(), tv.outputs.rows()) ==
                tv.outputs.col(k))
        << "vector frame " << k;
  }
  // One changed byte in one image: refused by its checksum.
  {
    std::fstream f(dir_ / "q" / "w1_lane1.bin", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(10);
    f.put('\x5a');
  }
  try {
    quant::read_network(opt.out_dir);
    FAIL() << "a damaged image was accepted";
  } catch (const quant::RomError& e) {
    EXPECT_NE(std::string(e.what()).find("w1_lane1.bin"), std::string::npos) << e.what();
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
  for (const char* bad :
       {"act_out: ap_ufixed<16,auto>\n", "acc1: 70\n", "acc2: wide\n", "headroom_bits: 9\n",
        "sigmoid: {method: cubic}\n", "sigmoid: {entries: 12}\n"}) {
    std::ofstream(p) << bad;
    EXPECT_THROW(load_precision(p.string()), ConfigError) << bad;
  }
}

TEST_F(QuantizeRun, AutoDataRangesNeedCalibrationFramesAndWriteNothingWithout) {
  const fs::path p = dir_ / "p.yaml";
  std::ofstream(p) << "act_in: ap_fixed<16,auto,AP_RND_CONV,AP_SAT>\nheadroom_bits: 2\n"
                      "acc2: 24\nsigmoid: {method: interp, size: 256, range_log2: 3}\n";
  const quant::Precision pr = load_precision(p.string());
  EXPECT_TRUE(pr.auto_int.act_in && pr.auto_int.w1 && !pr.auto_int.input);
  EXPECT_EQ(pr.auto_int.headroom_bits, 2);
  EXPECT_EQ(pr.acc2_width, 24);
  EXPECT_EQ(pr.sigmoid.method, quant::SigmoidMethod::kInterp);
  QuantizeOptions opt = options(2);
  opt.precision = p.string();
  try {
    run_quantize(opt);
    FAIL() << "auto act_in without calibration frames was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--calibration"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(opt.out_dir));
}

TEST_F(QuantizeRun, MalformedManifestIsRefusedNamingTheManifest) {
  const QuantizeOptions opt = options(2);
  run_quantize(opt);
  const fs::path mf = dir_ / "q" / "manifest.json";
  nlohmann::json m;
  std::ifstream(mf) >> m;
  auto refused = [&](const nlohmann::json& bad, const std::string& what) {
    std::ofstream(mf) << bad.dump();
    try {
      quant::read_network(opt.out_dir);
      ADD_FAILURE() << what << ": accepted";
    } catch (const quant::ManifestError& e) {
      EXPECT_NE(std::string(e.what()).find("manifest.json"), std::string::npos) << e.what();
    }
  };
  nlohmann::json bad = m;
  bad["version"] = 1;
  refused(bad, "version");
  bad = m;
  bad.erase("lanes");
  refused(bad, "no lanes");
  bad = m;
  bad["architecture"]["inputs"] = 300;  // the banks are too small for it
  refused(bad, "inputs");
  bad = m;
  bad["images"].erase(bad["images"].size() - 1);  // b2 gone
  refused(bad, "missing image");
  bad = m;
  bad["formats"]["w1"] = "ap_fixed<13,4,AP_RND_CONV,AP_SAT>";  // not the images' words
  refused(bad, "format of another width than the images");
  bad = m;
  std::swap(bad["images"][0], bad["images"][1]);
  refused(bad, "images out of the load order");
  std::ofstream(mf) << "{ not json";
  EXPECT_THROW(quant::read_network(opt.out_dir), quant::ManifestError);
}

TEST_F(QuantizeRun, PlanSigmoidNeedsNoTableAndLoadsBack) {
  const fs::path p = dir_ / "p.yaml";
  std::ofstream(p) << "sigmoid: {method: plan}\nacc1: 30\n";
  QuantizeOptions opt = options(2);
  opt.precision = p.string();
  const nlohmann::json m = run_quantize(opt);
  EXPECT_EQ(m["sigmoid"]["entries"], 0);
  for (const auto& img : m["images"]) EXPECT_NE(img["name"], "sigmoid");
  const quant::QuantizedNetwork b = quant::read_network(opt.out_dir).q;
  EXPECT_EQ(b.precision.sigmoid.method, quant::SigmoidMethod::kPlan);
  EXPECT_EQ(b.acc1.width, 30);
  EXPECT_GT(b.acc1_drop, 0);
  const quant::QuantizedNetwork a =
      quant::quantize(recon::load_mlp(opt.weights), load_precision(opt.precision));
  EXPECT_EQ(a.acc1_drop, b.acc1_drop);
  EXPECT_TRUE(a.w1 == b.w1 && a.b1_raw == b.b1_raw);
}

}  // namespace
}  // namespace carmen::host
