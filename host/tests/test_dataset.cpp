#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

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
    header_.frames = 5;
    header_.nslopes = 4;
    header_.nmodes = 2;
    header_.meta["note"] = "test";
  }
  void TearDown() override { fs::remove(path_); }
  void write(const std::vector<float>& v) {
    DatasetWriter w(path_, header_);
    w.write(v.data(), header_.frames);
    w.finish();
  }
  std::vector<float> data() const {
    std::vector<float> v(5 * 6);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = 0.25f * static_cast<float>(i) - 3.0f;
    return v;
  }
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
    for (int i = 0; i < 4; ++i) EXPECT_EQ(d.slopes(f, i), v[f * 6 + i]);
    for (int i = 0; i < 2; ++i) EXPECT_EQ(d.zernikes(f, i), v[f * 6 + 4 + i]);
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
  v[2 * 6 + 1] = std::numeric_limits<float>::quiet_NaN();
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
  EXPECT_FALSE(fs::exists(path_ + ".partial"));
}

}  // namespace
}  // namespace carmen::host
