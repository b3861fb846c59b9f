#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "carmen/host/config.h"
#include "carmen/host/dataset.h"

namespace carmen::host {
namespace {

namespace fs = std::filesystem;

class DatasetFile : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (fs::temp_directory_path() /
             ("carmen_ds_" +
              std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".ds"))
                .string();
    // A header is its scenario's: one guide star on a one-subaperture pupil, 2 slopes.
    const Scenario sc = load_scenario_text(
        "telescope: {nsub: 1, obscuration: 0}\nasterism: {ring: {count: 1}}\n"
        "atmosphere: {layers: [{altitude_m: 0, fraction: 1}]}\n",
        "tiny", ".");
    header_.frames = 5;
    header_.nslopes = scenario_slopes(sc);
    header_.nmodes = sc.sim.jmax - 1;
    header_.meta["note"] = "test";
    header_.meta["scenario"] = to_json(sc);
    header_.meta["config_hash"] = config_hash(sc);
  }
  void TearDown() override { fs::remove(path_); }
  void write(const std::vector<float>& v) {
    DatasetWriter w(path_, header_);
    w.write(v.data(), header_.frames);
    w.finish();
  }
  std::vector<float> data() const {
    std::vector<float> v(static_cast<std::size_t>(5 * stride()));
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = 0.25f * static_cast<float>(i) - 3.0f;
    return v;
  }
  int stride() const { return header_.nslopes + header_.nmodes; }
  std::string path_;
  DatasetHeader header_;
};

TEST_F(DatasetFile, RoundTripIsExact) {
  const auto v = data();
  write(v);
  const Dataset d = read_dataset(path_);
  EXPECT_EQ(d.header.meta["note"], "test");
  ASSERT_EQ(d.slopes.rows(), 5);
  for (int f = 0; f < 5; ++f) {
    for (int i = 0; i < header_.nslopes; ++i) EXPECT_EQ(d.slopes(f, i), v[f * stride() + i]);
    for (int i = 0; i < header_.nmodes; ++i)
      EXPECT_EQ(d.zernikes(f, i), v[f * stride() + header_.nslopes + i]);
  }
}

TEST_F(DatasetFile, TruncatedFileIsRefused) {
  write(data());
  fs::resize_file(path_, fs::file_size(path_) - 3);
  try {
    read_dataset(path_);
    FAIL();
  } catch (const DatasetError& e) {
    EXPECT_NE(std::string(e.what()).find(path_), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos);
  }
}

TEST_F(DatasetFile, BadMagicIsRefused) {
  std::ofstream(path_) << "this is not a dataset at all, but long enough";
  EXPECT_THROW(read_dataset(path_), DatasetError);
}

TEST_F(DatasetFile, NanSlopeIsRefusedWithItsFrame) {
  auto v = data();
  v[2 * stride() + 1] = std::numeric_limits<float>::quiet_NaN();
  write(v);
  try {
    read_dataset(path_);
    FAIL();
  } catch (const DatasetError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 2"), std::string::npos) << e.what();
  }
}

TEST_F(DatasetFile, UnfinishedWriterLeavesNothing) {
  {
    DatasetWriter w(path_, header_);
    const auto v = data();
    w.write(v.data(), 2);
  }  // destroyed without finish(): as after an exception
  EXPECT_FALSE(fs::exists(path_));
  for (const auto& e : fs::directory_iterator(fs::path(path_).parent_path()))
    EXPECT_EQ(e.path().string().find(fs::path(path_).filename().string() + "."), std::string::npos)
        << "a temporary left: " << e.path();
}

}  // namespace
}  // namespace carmen::host
