// The fixed-point backends on a trained network (the test suite's trained_net fixture: CARMEN
// trained on configs/training/reduced.yaml, quantised at the default precision on 4 lanes):
// fixed, hls and rtl agree bit for bit on 2,000 frames, a tenth of them saturating; the rtl
// backend's cycles are the cycle model's; a prebuilt model of another network is refused.
#include <gtest/gtest.h>

#include <filesystem>

#include "carmen/host/backend.h"
#include "carmen/host/config.h"
#include "carmen/host/quantize.h"
#include "trained_net.h"
#include "carmen/quant/rom.h"
#include "carmen_hls/latency.h"

namespace carmen::host {
namespace {

namespace fs = std::filesystem;

using testing_net::options;

/// The first differing word of two raw matrices, in hex, or "" if they agree.
std::string first_mismatch(const quant::RawMatrix& a, const quant::RawMatrix& b, int width) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return "shapes differ";
  for (Eigen::Index k = 0; k < a.cols(); ++k)
    for (Eigen::Index m = 0; m < a.rows(); ++m)
      if (a(m, k) != b(m, k))
        return "frame " + std::to_string(k) + " mode " + std::to_string(m) + ": 0x" +
               quant::to_hex(a(m, k), width) + " vs 0x" + quant::to_hex(b(m, k), width);
  return "";
}

class TrainedNet : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing_net::dir();
    ASSERT_TRUE(fs::exists(fs::path(dir_) / "manifest.json"))
        << dir_ << ": the trained_net fixture did not run";
    fixed_ = open_backend(BackendKind::kFixed, dir_);
    slopes_ = saturating_slopes(default_scenario(), 2000, 31);
    quant::Counters c;
    in_ = quant::quantize_inputs(fixed_->network().q, slopes_, &c);
    want_ = fixed_->run(in_);
    input_saturations_ = c.input;
  }
  std::string dir_;
  std::unique_ptr<FixedPointBackend> fixed_;
  Eigen::MatrixXf slopes_;
  quant::RawMatrix in_, want_;
  long input_saturations_ = 0;
};

TEST_F(TrainedNet, HlsIsBitExactWithTheIntegerReference) {
  // The last tenth of the frames (x20) saturates: at least a tenth of all its inputs do.
  EXPECT_GT(input_saturations_, in_.size() / 100) << "the saturating tenth did not saturate";
  const auto hls = open_backend(BackendKind::kHls, dir_, options());
  const int w = fixed_->network().q.precision.output.width;
  EXPECT_EQ(first_mismatch(hls->run(in_), want_, w), "");
  // Slopes to Zernikes: the contract's conversions around the same bits.
  const Eigen::MatrixXf z = hls->reconstruct(slopes_.leftCols(50));
  EXPECT_TRUE(z == quant::output_nm(fixed_->network().q, want_.leftCols(50)).cast<float>());
}

TEST_F(TrainedNet, RtlIsBitExactAndCycleExact) {
  if (!CARMEN_HAVE_VERILATOR) GTEST_SKIP() << "Verilator was not found when carmen was configured";
  const auto rtl = open_backend(BackendKind::kRtl, dir_, options());
  const int w = fixed_->network().q.precision.output.width;
  EXPECT_EQ(first_mismatch(rtl->run(in_), want_, w), "");
  const quant::FrameShape f = quant::frame_shape(fixed_->network().q);
  const carmen_hls::Shape s{f.n_in, f.n_hidden, f.n_out, fixed_->network().lanes};
  const RtlCycles c = rtl_cycles(*rtl);
  EXPECT_EQ(c.first_latency, carmen_hls::latency_cycles(s, carmen_hls::kRtlDepths));
  EXPECT_EQ(c.interval, carmen_hls::interval_cycles(s, carmen_hls::kRtlDepths));
  EXPECT_EQ(c.frames, 2000);
  EXPECT_TRUE(c.act_sat) << "the saturating frames left act_sat_o low";
}

TEST_F(TrainedNet, APrebuiltModelOfAnotherNetworkIsRefusedNamingTheField) {
  std::vector<BackendKind> kinds = {BackendKind::kHls};
  if (CARMEN_HAVE_VERILATOR) kinds.push_back(BackendKind::kRtl);
  BackendOptions o = options();
  for (BackendKind k : kinds) {
    const std::string model = open_backend(k, dir_, options())->model_dir();
    (k == BackendKind::kRtl ? o.rtl_model : o.hls_model) = model;
  }
  const fs::path other = fs::path(CARMEN_TEST_MODEL_CACHE).parent_path() / "trained_net_w13";
  testing_net::quantize_with_wider_w1(other);
  for (BackendKind k : kinds) {
    try {
      open_backend(k, other.string(), o);
      ADD_FAILURE() << to_string(k) << ": a model of other formats was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("formats.w1"), std::string::npos) << e.what();
    }
  }
  fs::remove_all(other);
}

}  // namespace
}  // namespace carmen::host
