#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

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
  EXPECT_EQ(quant::sha256_file((dir_ / "q" / "carmen_weights.h").string()), m["header"]["sha256"]);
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
        const quant::RomImage back =
            quant::read_rom((dir_ / "q" / img["files"][ext]["file"].get<std::string>()).string(),
                            fmt, img["width"], img["depth"], true);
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
      quant::quantize(load_mlp(opt.weights), load_precision(opt.precision));
  const quant::QuantizedNetwork b = load_quantized(opt.out_dir);
  EXPECT_TRUE(a.w1 == b.w1 && a.w2 == b.w2 && a.b1_raw == b.b1_raw && a.b2_raw == b.b2_raw &&
              a.sigmoid == b.sigmoid);
  EXPECT_EQ(a.acc1.name(), b.acc1.name());
  // Test vectors: every line's outputs are the reference's for its inputs.
  const auto v =
      write_vectors(opt.out_dir, default_scenario(), 50, 3, (dir_ / "v.txt").string(), "test");
  EXPECT_GT(v.saturation.input, 0);  // the last 5 frames saturate
  std::ifstream vf(dir_ / "v.txt");
  std::string line;
  int frames = 0;
  auto word = [](const std::string& h, int width) {
    std::uint64_t u = std::stoull(h, nullptr, 16);
    if ((u >> (width - 1)) & 1) u |= ~((std::uint64_t{1} << width) - 1);  // sign-extend
    return static_cast<std::int64_t>(u);
  };
  while (std::getline(vf, line)) {
    if (line.rfind("//", 0) == 0) continue;
    std::istringstream ls(line);
    std::vector<std::int64_t> in(216), want(27), got(27);
    std::string h;
    for (auto& x : in) ls >> h, x = word(h, b.precision.input.width);
    for (auto& x : want) ls >> h, x = word(h, b.precision.output.width);
    quant::reference_frame(b, in.data(), got.data());
    ASSERT_EQ(got, want) << "vector line " << frames;
    ++frames;
  }
  EXPECT_EQ(frames, 50);
  // One changed byte in one image: refused by its checksum.
  {
    std::fstream f(dir_ / "q" / "w1_lane1.bin", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(10);
    f.put('\x5a');
  }
  try {
    load_quantized(opt.out_dir);
    FAIL() << "a damaged image was accepted";
  } catch (const quant::RomError& e) {
    EXPECT_NE(std::string(e.what()).find("w1_lane1.bin"), std::string::npos) << e.what();
  }
}

TEST_F(QuantizeRun, TheGeneratedHeaderCompilesAsCAndCpp14AndHoldsTheWeights) {
  const QuantizeOptions opt = options(1);
  run_quantize(opt);
  const quant::QuantizedNetwork q = load_quantized(opt.out_dir);
  // A program that prints a checksum of the arrays, compiled with the system's compilers.
  std::ofstream(dir_ / "probe.c")
      << "#include <stdio.h>\n#include \"carmen_weights.h\"\nint main(void) {\n"
         "  long long s = 0; int j, i;\n"
         "  for (j = 0; j < CARMEN_HIDDEN; ++j) for (i = 0; i < CARMEN_INPUTS; ++i)\n"
         "    s += carmen_w1[j][i] * (j + 1) + i;\n"
         "  for (j = 0; j < CARMEN_OUTPUTS; ++j) s += carmen_b2[j];\n"
         "  printf(\"%lld\\n\", s); return 0; }\n";
  long long want = 0;
  for (int j = 0; j < q.n_hidden(); ++j)
    for (int i = 0; i < q.n_in(); ++i) want += q.w1(j, i) * (j + 1) + i;
  for (int j = 0; j < q.n_out(); ++j) want += q.b2_raw(j);
  for (const std::string cc : {"cc -std=c99 -x c", "c++ -std=c++14 -x c++"}) {
    const std::string exe = (dir_ / "probe").string();
    const std::string cmd = cc + " -Wall -Werror -I" + opt.out_dir + " " +
                            (dir_ / "probe.c").string() + " -o " + exe + " && " + exe + " > " +
                            (dir_ / "probe.out").string();
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::ifstream out(dir_ / "probe.out");
    long long got = 0;
    out >> got;
    EXPECT_EQ(got, want) << cc;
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
      load_quantized(opt.out_dir);
      ADD_FAILURE() << what << ": accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("manifest.json"), std::string::npos) << e.what();
    }
  };
  nlohmann::json bad = m;
  bad["version"] = 2;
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
  std::ofstream(mf) << "{ not json";
  EXPECT_THROW(load_quantized(opt.out_dir), ConfigError);
}

TEST_F(QuantizeRun, PlanSigmoidNeedsNoTableAndLoadsBack) {
  const fs::path p = dir_ / "p.yaml";
  std::ofstream(p) << "sigmoid: {method: plan}\nacc1: 30\n";
  QuantizeOptions opt = options(2);
  opt.precision = p.string();
  const nlohmann::json m = run_quantize(opt);
  EXPECT_EQ(m["sigmoid"]["entries"], 0);
  for (const auto& img : m["images"]) EXPECT_NE(img["name"], "sigmoid");
  const quant::QuantizedNetwork b = load_quantized(opt.out_dir);
  EXPECT_EQ(b.precision.sigmoid.method, quant::SigmoidMethod::kPlan);
  EXPECT_EQ(b.acc1.width, 30);
  EXPECT_GT(b.acc1_drop, 0);
  const quant::QuantizedNetwork a =
      quant::quantize(load_mlp(opt.weights), load_precision(opt.precision));
  EXPECT_EQ(a.acc1_drop, b.acc1_drop);
  EXPECT_TRUE(a.w1 == b.w1 && a.b1_raw == b.b1_raw);
}

}  // namespace
}  // namespace carmen::host
