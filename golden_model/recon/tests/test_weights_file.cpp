#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "carmen/recon/weights_file.h"

namespace carmen::recon {
namespace {

namespace fs = std::filesystem;

class WeightsFile : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (fs::temp_directory_path() / "carmen_test_weights.json").string();
    net_ = Mlp(6, 5, 3, 99);
    net_.b1.setLinSpaced(-0.3f, 0.7f);
    net_.scaling.in_scale.setConstant(3.3333333f);
    net_.scaling.out_scale = 0.0123456789f;
  }
  void TearDown() override { fs::remove(path_); }
  std::string path_;
  Mlp net_;
};

TEST_F(WeightsFile, RoundTripIsExact) {
  save_mlp(path_, net_, {{"training", {{"optimizer", "adam"}}}});
  nlohmann::json record;
  const Mlp back = load_mlp(path_, 6, 3, &record);
  EXPECT_TRUE(back.w1 == net_.w1);
  EXPECT_TRUE(back.b1 == net_.b1);
  EXPECT_TRUE(back.w2 == net_.w2);
  EXPECT_TRUE(back.b2 == net_.b2);
  EXPECT_TRUE(back.scaling.in_scale == net_.scaling.in_scale);
  EXPECT_EQ(back.scaling.out_scale, net_.scaling.out_scale);
  EXPECT_EQ(record["training"]["optimizer"], "adam");
}

TEST_F(WeightsFile, WrongShapesAreRejectedNamingTheField) {
  save_mlp(path_, net_, {});
  nlohmann::json j;
  std::ifstream(path_) >> j;
  j["weights"]["w2"].erase(0);  // 2 rows instead of 3
  std::ofstream(path_) << j.dump();
  try {
    load_mlp(path_);
    FAIL();
  } catch (const WeightsError& e) {
    EXPECT_NE(std::string(e.what()).find("weights.w2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path_), std::string::npos) << e.what();
  }
}

TEST_F(WeightsFile, ArchitectureMustMatchTheData) {
  save_mlp(path_, net_, {});
  try {
    load_mlp(path_, 216, 27);
    FAIL();
  } catch (const WeightsError& e) {
    EXPECT_NE(std::string(e.what()).find("architecture.inputs"), std::string::npos) << e.what();
  }
}

TEST_F(WeightsFile, GarbageIsRejected) {
  std::ofstream(path_) << "{\"format\": \"something else\"}";
  EXPECT_THROW(load_mlp(path_), WeightsError);
  std::ofstream(path_) << "not json";
  EXPECT_THROW(load_mlp(path_), WeightsError);
}

}  // namespace
}  // namespace carmen::recon
