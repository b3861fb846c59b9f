// A short quantisation study on a small trained CARMEN: the paired measurement, the sweep's
// direction, the chosen formats and their files, and bad study configs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "carmen/host/qstudy.h"
#include "carmen/host/quantize.h"
#include "carmen/host/simulate.h"
#include "carmen/recon/weights_file.h"

namespace carmen::host {
namespace {

namespace fs = std::filesystem;

class ShortStudy : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("carmen_test_qstudy_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    const std::string configs = CARMEN_CONFIG_DIR;
    // A small CARMEN: 16 training altitudes x 100 frames, 20 epochs.
    std::ofstream(*dir_ / "train.yaml")
        << "name: small_training\nseed: 5\ntelescope: " << configs << "/telescope/wht.yaml\n"
        << "atmosphere: {r0_m: 0.12, L0_m: 30, single_layer_sweep: {altitude_start_m: 0, "
           "altitude_stop_m: 15500, count: 16}}\n";
    const SampleMatrix s =
        simulate_samples(load_scenario((*dir_ / "train.yaml").string()), 100, 5, 0);
    recon::Mlp net(216, 216, 27, 1);
    recon::TrainConfig tc;
    tc.max_epochs = 20;
    recon::train(net, s.slopes, s.zernikes, tc);
    recon::save_mlp((*dir_ / "carmen.json").string(), net, {});
    std::ofstream(*dir_ / "study.yaml")
        << "name: short\ncases: [" << configs << "/sim/atm1.yaml, " << configs
        << "/sim/atm3.yaml]\n"
        << "frames: 400\ncalibration_frames: 100\npsf_frames: 40\nseed: 9\n"
        << "base: " << configs << "/precision/study_base.yaml\n"
        << "widths: {input: [5, 8, 12], w2: [5, 9, 13]}\n"
        << "sigmoid: {table: [32, 256], interp: [16], plan: true}\n"
        << "accumulators: [14, 20, 26]\nthresholds: {relative: 0.01, absolute_nm: 0.5}\n"
        << "candidates: [" << configs << "/precision/default.yaml, " << configs
        << "/precision/up5k.yaml]\n";
    QstudyOptions opt;
    opt.config = (*dir_ / "study.yaml").string();
    opt.weights = (*dir_ / "carmen.json").string();
    opt.out_dir = (*dir_ / "out").string();
    opt.command = "test";
    try {
      results_ = new nlohmann::json(run_qstudy(opt));
    } catch (const std::exception& e) {
      setup_error_ = new std::string(e.what());
    }
  }
  void SetUp() override {
    ASSERT_NE(results_, nullptr) << "study failed: " << (setup_error_ ? *setup_error_ : "");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete results_;
    delete setup_error_;
  }
  static const nlohmann::json& point(const std::string& sweep, double value) {
    for (const auto& p : (*results_)["points"])
      if (p["sweep"] == sweep && p["value"] == value) return p;
    throw std::runtime_error("no point " + sweep);
  }
  static fs::path* dir_;
  static nlohmann::json* results_;
  static std::string* setup_error_;
};
fs::path* ShortStudy::dir_ = nullptr;
nlohmann::json* ShortStudy::results_ = nullptr;
std::string* ShortStudy::setup_error_ = nullptr;

TEST_F(ShortStudy, TheWideBaseMatchesTheFloatNetworkAndNarrowFormatsCostMore) {
  const auto& base = point("base", 0.0);
  for (const char* c : {"atm1", "atm3"}) {
    const double wfe = (*results_)["float"][c]["wfe_nm"];
    EXPECT_GT(wfe, 50.0) << c;  // a real residual: the network is far from perfect
    // 20-bit formats: the paired increase is a small fraction of a nanometre.
    EXPECT_LT(std::abs(base["cases"][c]["increase_nm"].get<double>()), 0.05) << c;
    // Narrower is worse, by far more than the Monte-Carlo error.
    for (const char* t : {"input", "w2"}) {
      const auto& narrow = point(t, 5)["cases"][c];
      const auto& wide = point(t, t == std::string("input") ? 12 : 13)["cases"][c];
      EXPECT_GT(narrow["increase_nm"].get<double>(),
                wide["increase_nm"].get<double>() + 5 * narrow["increase_err_nm"].get<double>())
          << t << " " << c;
    }
  }
  // The PLAN sigmoid's 0.019 error costs more than a 256-entry table's 0.002.
  double plan = 0, table = 0;
  for (const auto& p : (*results_)["points"])
    if (p["sweep"] == "sigmoid") {
      if (p["sigmoid"]["method"] == "plan") plan = p["worst_increase_upper_nm"];
      if (p["sigmoid"]["method"] == "table" && p["sigmoid"]["size"] == 256)
        table = p["worst_increase_upper_nm"];
    }
  EXPECT_GT(plan, table);
}

TEST_F(ShortStudy, ChosenFormatsPassTheirThresholdAndTheirFilesQuantiseTheSame) {
  for (const char* name : {"relative", "absolute"}) {
    const auto& c = (*results_)["choices"][name];
    ASSERT_TRUE(c["passes"].get<bool>()) << name << ": " << c["notes"].dump();
    const double limit = std::string(name) == "absolute" ? 0.5 : 0.01;
    EXPECT_LE(c[std::string(name) == "absolute" ? "worst_increase_upper_nm"
                                                : "worst_increase_upper_relative"]
                  .get<double>(),
              limit);
    EXPECT_GT(c["cases"]["atm1"]["strehl_psf"].get<double>(), 0.0);
    // The written precision file gives the same formats when the network is quantised with it.
    const quant::Precision p =
        load_precision((*dir_ / "out" / c["precision_file"].get<std::string>()).string());
    const quant::QuantizedNetwork q =
        quant::quantize(recon::load_mlp((*dir_ / "carmen.json").string()), p);
    EXPECT_EQ(q.precision.input.name(), c["formats"]["input"]);
    EXPECT_EQ(q.precision.w2.name(), c["formats"]["w2"]);
    EXPECT_EQ(q.acc1.width, c["accumulators"][0]);
    EXPECT_EQ(q.acc2.width, c["accumulators"][1]);
  }
  EXPECT_TRUE(fs::exists(*dir_ / "out" / "quantisation.md"));
}

TEST_F(ShortStudy, CandidatesAreMeasuredAsTheirFilesQuantise) {
  const auto& named = (*results_)["candidates"];
  ASSERT_EQ(named.size(), 2u);
  const std::string configs = CARMEN_CONFIG_DIR;
  const auto net = recon::load_mlp((*dir_ / "carmen.json").string());
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& c = named[k];
    const std::string file =
        configs + (k == 0 ? "/precision/default.yaml" : "/precision/up5k.yaml");
    ASSERT_EQ(c["label"], file);
    ASSERT_FALSE(c.contains("infeasible")) << c.dump();
    const quant::QuantizedNetwork q = quant::quantize(net, load_precision(file));
    EXPECT_EQ(c["formats"]["w1"], q.precision.w1.name());
    EXPECT_EQ(c["formats"]["act_in"], q.precision.act_in.name());
    double worst = -INFINITY;
    for (const char* cs : {"atm1", "atm3"}) {
      const auto& m = c["cases"][cs];
      EXPECT_GT(m["increase_err_nm"].get<double>(), 0.0) << cs;  // a paired, finite measurement
      worst =
          std::max(worst, m["increase_nm"].get<double>() + 2 * m["increase_err_nm"].get<double>());
    }
    EXPECT_DOUBLE_EQ(c["worst_increase_upper_nm"].get<double>(), worst);
    EXPECT_EQ(c["passes"]["absolute"].get<bool>(), worst <= 0.5);
  }
  EXPECT_EQ(named[1]["formats"]["w1"].get<std::string>().rfind("ap_fixed<8,", 0), 0u);
  std::ifstream md(*dir_ / "out" / "quantisation.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("## Named precision files"), std::string::npos);
  EXPECT_NE(text.find("up5k.yaml"), std::string::npos);
}

TEST(QstudyConfig, BadStudyFilesNameTheFileAndKey) {
  const fs::path dir =
      fs::temp_directory_path() / ("carmen_test_qstudy_bad_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string configs = CARMEN_CONFIG_DIR;
  const std::string cases = "cases: [" + configs + "/sim/atm1.yaml]\n";
  const std::string base = "base: " + configs + "/precision/study_base.yaml\n";
  const std::pair<std::string, std::string> bad[] = {
      {cases, "base"},
      {cases + base + "widths: {w3: [4]}\n", "w3"},
      {cases + base + "widths: {input: [1]}\n", "input"},
      {cases + base + "sigmoid: {table: [100]}\n", "table"},
      {cases + base + "frames: 500\npsf_frames: 600\n", "psf_frames"},
      {"cases: []\n" + base, "cases"},
      {cases + base + "candidates: " + configs + "/precision/up5k.yaml\n", "candidates"}};
  for (const auto& [text, key] : bad) {
    std::ofstream(dir / "s.yaml") << text;
    try {
      load_qstudy((dir / "s.yaml").string());
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("s.yaml"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace carmen::host
