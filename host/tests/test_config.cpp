#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "carmen/host/config.h"

namespace carmen::host {
namespace {

namespace fs = std::filesystem;

std::string config_error(const std::string& yaml) {
  try {
    load_scenario_text(yaml, "test.yaml", ".");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

const char* kGood = R"(
name: t
atmosphere:
  r0_m: 0.12
  L0_m: 30
  layers:
    - {altitude_m: 0, fraction: 0.6}
    - {altitude_m: 5000, fraction: 0.4}
)";

TEST(Config, GoodScenarioParses) {
  const Scenario s = load_scenario_text(kGood, "test.yaml", ".");
  ASSERT_EQ(s.cases.size(), 1u);
  EXPECT_EQ(s.cases[0].atmosphere.layers.size(), 2u);
  EXPECT_DOUBLE_EQ(s.cases[0].atmosphere.layers[1].altitude_m, 5000.0);
  EXPECT_EQ(s.sim.asterism.guide_stars.size(), 3u);
}

TEST(Config, EveryShippedConfigLoads) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(CARMEN_CONFIG_DIR)) {
    const auto rel = fs::relative(e.path(), CARMEN_CONFIG_DIR).string();
    // Section files (telescope/, asterism/, wfs/, atmosphere/) are included by scenarios.
    if (e.path().extension() != ".yaml" || rel.find('/') == std::string::npos) continue;
    const std::string dir = rel.substr(0, rel.find('/'));
    if (dir != "sim" && dir != "training") continue;
    EXPECT_NO_THROW(load_scenario(e.path().string())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 8);
  EXPECT_NO_THROW(default_scenario());
}

TEST(Config, TrainingSweepHas155Altitudes) {
  const Scenario s = load_scenario(std::string(CARMEN_CONFIG_DIR) + "/training/carmen_paper.yaml");
  ASSERT_EQ(s.cases.size(), 155u);
  EXPECT_DOUBLE_EQ(s.cases.front().atmosphere.layers[0].altitude_m, 0.0);
  EXPECT_DOUBLE_EQ(s.cases.back().atmosphere.layers[0].altitude_m, 15500.0);
  EXPECT_EQ(s.frames, 1000);
}

struct BadCase {
  const char* label;
  std::string yaml;
  std::string must_contain;  ///< the key path the message must name
};

void PrintTo(const BadCase& b, std::ostream* os) { *os << b.label; }

class ConfigBad : public ::testing::TestWithParam<BadCase> {};

TEST_P(ConfigBad, IsRejectedWithFileAndKey) {
  const std::string msg = config_error(GetParam().yaml);
  ASSERT_FALSE(msg.empty()) << "accepted: " << GetParam().label;
  EXPECT_NE(msg.find("test.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find(GetParam().must_contain), std::string::npos) << msg;
}

std::string with(const std::string& from, const std::string& to) {
  std::string s = kGood;
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos);
  return s.replace(p, from.size(), to);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ConfigBad,
    ::testing::Values(
        BadCase{"unknown_key", with("L0_m: 30", "L0_m: 30\n  l0: 3"), "atmosphere.l0"},
        BadCase{"unknown_top_key", std::string(kGood) + "framez: 3\n", "framez"},
        BadCase{"wrong_type", with("r0_m: 0.12", "r0_m: twelve"), "atmosphere.r0_m"},
        BadCase{"negative_r0", with("r0_m: 0.12", "r0_m: -0.12"), "atmosphere.r0_m"},
        BadCase{"fractions", with("fraction: 0.4", "fraction: 0.5"), "atmosphere.layers"},
        BadCase{"missing_altitude", with("altitude_m: 5000, ", ""), "layers[1].altitude_m"},
        BadCase{"missing_file", with("name: t", "name: t\ntelescope: nowhere.yaml"), "telescope"},
        BadCase{"bad_wfs_model", std::string(kGood) + "wfs: {model: magic}\n", "wfs.model"},
        BadCase{"lgs", std::string(kGood) + "asterism: {guide_stars: [{type: lgs}]}\n",
                "guide_stars[0].type"},
        BadCase{"frames", std::string(kGood) + "frames: 0\n", "frames"}),
    [](const auto& tp) { return std::string(tp.param.label); });

TEST(Config, ErrorsInIncludedFilesNameThatFile) {
  const fs::path dir = fs::temp_directory_path() / "carmen_test_config_include";
  fs::create_directories(dir);
  std::ofstream(dir / "tel.yaml") << "diameter_m: 4.2\nobscuraton: 0.2\n";
  std::ofstream(dir / "main.yaml") << std::string(kGood) << "telescope: tel.yaml\n";
  try {
    load_scenario((dir / "main.yaml").string());
    FAIL() << "accepted a misspelt key";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("tel.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("obscuraton"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(Config, HashChangesWithThePhysics) {
  Scenario a = load_scenario_text(kGood, "test.yaml", ".");
  Scenario b = a;
  EXPECT_EQ(config_hash(a), config_hash(b));
  b.cases[0].atmosphere.r0_m = 0.13;
  EXPECT_NE(config_hash(a), config_hash(b));
}

}  // namespace
}  // namespace carmen::host
