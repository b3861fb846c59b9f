// The carmen_core bench: a GoogleTest fixture that owns the VerilatedContext and one
// configuration's Verilated model, clocks it through carmen_tb::CoreDriver (inputs settle before
// each rising edge; the driver the rtl backend uses too), drives the slope stream and takes the
// Zernike stream with optional random stalls, and writes an FST named after the test when
// CARMEN_FST=1. Failed assertions and $fatal in the RTL end the run and fail the test (the
// context does not abort: fatalOnError(false), gotError() checked every cycle), as does any
// breach of the stream protocol the driver sees.
#pragma once

#include <gtest/gtest.h>
#include <verilated.h>
#include <verilated_fst_c.h>

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "carmen/quant/contract.h"
#include "carmen/quant/manifest.h"
#include "carmen/quant/rom.h"
#include "carmen_hls/latency.h"
#include "carmen_tb/core_driver.h"

namespace carmen::testbench {

using carmen_tb::LoadResult;
using carmen_tb::Rng;
using carmen_tb::StreamOptions;
using carmen_tb::StreamResult;
using carmen_tb::Zernike;

/// Standard normal (Box-Muller; one of the pair).
double normal(Rng& rng);

/// Slopes (arcsec, n_in x frames) for the benches: frames 0-99 mild (sigma 0.02: nothing
/// saturates), four extreme frames (all at the input's maximum, minimum, zero, alternating),
/// then sigma 0.3 frames with every tenth scaled by 20 (saturating the input and act_in, and
/// the strong output rows).
Eigen::MatrixXf bench_slopes(int n_in, long frames, std::uint64_t seed);

/// The cycle model's shape of a network on its lanes (latency.h), read from the network.
carmen_hls::Shape model_shape(const quant::LaidOutNetwork& net);

/// The ports' view of a network's frame.
carmen_tb::PortShape port_shape(const quant::QuantizedNetwork& q);

template <class Config>
class CoreBench : public ::testing::Test {
 protected:
  using Model = typename Config::Model;

  void SetUp() override {
    const quant::LaidOutNetwork dir = quant::read_network(Config::kDir);
    net_ = dir.q;
    lanes_ = dir.lanes;
    shape_ = model_shape(dir);
    n_in_ = shape_.n_in;
    n_out_ = shape_.n_out;
    ctx_ = std::make_unique<VerilatedContext>();
    ctx_->fatalOnError(false);  // RTL errors end the run here, failing the test, not abort()
    ctx_->randReset(0);
    const char* fst = std::getenv("CARMEN_FST");
    // (a speed model has no tracing compiled in: it writes no FST)
    const bool trace = Config::kTraces && fst != nullptr && std::string(fst) == "1";
    if (trace) ctx_->traceEverOn(true);
    model_ = std::make_unique<Model>(ctx_.get(), "core");
    if constexpr (Config::kTraces) {
      if (trace) {
        const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name = std::string(info->test_suite_name()) + "." + info->name() + ".fst";
        for (char& c : name)
          if (c == '/') c = '_';
        trace_ = std::make_unique<VerilatedFstC>();
        model_->trace(trace_.get(), 99);
        trace_->open(name.c_str());
      }
    }
    driver_ = std::make_unique<carmen_tb::CoreDriver<Model>>(*model_, *ctx_, port_shape(net_),
                                                             trace_.get());
  }

  void TearDown() override {
    if (model_) model_->final();
    if (trace_) trace_->close();
    driver_.reset();
    trace_.reset();
    model_.reset();
    ctx_.reset();
  }

  /// Settle the inputs, then one rising edge.
  void tick() { driver_->tick(); }
  /// Asserts rst_ni for `cycles` cycles (asynchronously, mid-cycle), then releases it.
  void reset(int cycles = 3) { driver_->reset(cycles); }
  /// Cycles until s_ready_o rises after reset, at most `limit`.
  int wait_ready(int limit = 1000) { return driver_->wait_ready(limit); }
  bool error() const { return ctx_->gotError(); }

  /// Streams the frames (input raws, frames as columns) through the core and takes every
  /// Zernike (CoreDriver::stream); a protocol breach, an RTL error or a missing Zernike (a slope
  /// not taken, without opt.drain) fails the test.
  StreamResult stream(const quant::RawMatrix& in, const StreamOptions& opt, long long max_cycles) {
    StreamResult r = driver_->stream(in.data(), in.cols(), opt, max_cycles);
    for (const std::string& v : r.violations) ADD_FAILURE() << v;
    EXPECT_FALSE(r.rtl_error) << "the RTL reported an error (above) at cycle " << driver_->cycle();
    if (opt.drain) {
      EXPECT_EQ(static_cast<long>(r.zernikes.size()), in.cols() * n_out_)
          << "only " << r.zernikes.size() << " of " << in.cols() * n_out_ << " Zernikes in "
          << r.cycles << " cycles";
    } else {
      EXPECT_LT(r.cycles, max_cycles)
          << "the slopes were not all taken in " << r.cycles << " cycles";
    }
    return r;
  }

  /// Streams the words into the weight-load port (CoreDriver::load); a breach, an RTL error or
  /// an unfinished load fails the test.
  LoadResult load(const std::vector<std::uint64_t>& words, long long max_cycles,
                  long last_at = -1) {
    LoadResult r = driver_->load(words, max_cycles, last_at);
    for (const std::string& v : r.violations) ADD_FAILURE() << v;
    EXPECT_EQ(r.words, words.size()) << "the load did not finish in " << max_cycles << " cycles";
    EXPECT_FALSE(r.rtl_error) << "the RTL reported an error (above) at cycle " << driver_->cycle();
    return r;
  }

  /// Where the Zernikes differ from the reference (outputs x frames): how many words (or
  /// m_last_o flags) and the index of the first (-1: none).
  struct Mismatches {
    long count = 0;
    long first = -1;
  };
  Mismatches mismatches(const StreamResult& r, const quant::RawMatrix& want) const {
    Mismatches m;
    for (std::size_t k = 0; k < r.zernikes.size(); ++k) {
      const long frame = static_cast<long>(k) / n_out_;
      const int mode = static_cast<int>(static_cast<long>(k) % n_out_);
      if (frame >= want.cols()) break;
      const Zernike& z = r.zernikes[k];
      if (z.raw != want(mode, frame) || z.last != (mode == n_out_ - 1)) {
        if (m.count++ == 0) m.first = static_cast<long>(k);
      }
    }
    return m;
  }

  /// Zernike k against the reference in hex, with its frame (numbered from `first_frame`), mode
  /// and cycle.
  std::string describe(const StreamResult& r, const quant::RawMatrix& want, long k,
                       long first_frame = 0) const {
    const int width = net_.precision.output.width;
    const long frame = k / n_out_;
    const int mode = static_cast<int>(k % n_out_);
    const Zernike& z = r.zernikes[static_cast<std::size_t>(k)];
    return "frame " + std::to_string(first_frame + frame) + " mode " + std::to_string(mode) +
           " cycle " + std::to_string(z.cycle) + ": rtl 0x" + quant::to_hex(z.raw, width) +
           (z.last ? " (last)" : "") + ", reference 0x" + quant::to_hex(want(mode, frame), width) +
           (mode == n_out_ - 1 ? " (last)" : "");
  }

  /// Compares the Zernikes word for word with the reference (outputs x frames); reports the
  /// first mismatch in hex with its frame, mode and cycle, and the number of mismatches.
  ::testing::AssertionResult matches(const StreamResult& r, const quant::RawMatrix& want,
                                     long first_frame = 0) const {
    const Mismatches m = mismatches(r, want);
    if (m.count == 0) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << m.count << " of " << r.zernikes.size()
           << " Zernikes differ; first: " << describe(r, want, m.first, first_frame);
  }

  /// Input raws of the bench frames.
  quant::RawMatrix bench_inputs(long frames, std::uint64_t seed) const {
    return quant::quantize_inputs(net_, bench_slopes(n_in_, frames, seed));
  }

  /// Index of frame f's last Zernike in a StreamResult.
  long last_of(long f) const { return f * n_out_ + n_out_ - 1; }
  carmen_hls::Shape shape() const { return shape_; }
  long long interval() const { return carmen_hls::interval_cycles(shape_, carmen_hls::kRtlDepths); }
  long long latency() const { return carmen_hls::latency_cycles(shape_, carmen_hls::kRtlDepths); }

  /// Reset, and ready for slopes: on a configuration whose weights only the load port writes
  /// (SPRAM), the network's images are loaded first, once per model (a reset keeps RAM).
  void start() {
    reset();
    ASSERT_LE(wait_ready(), lanes_ + 4) << "s_ready_o did not rise after reset";
    if (Config::kWeightsByPort && !loaded_) {
      const std::vector<std::uint64_t> words = quant::load_words(net_, lanes_);
      const LoadResult l = load(words, 2 * static_cast<long long>(words.size()) + 100);
      ASSERT_FALSE(l.load_err);
      loaded_ = true;
      ASSERT_LE(wait_ready(), lanes_ + 4) << "s_ready_o did not rise after the load";
    }
  }

  quant::QuantizedNetwork net_;
  int lanes_ = 0;
  carmen_hls::Shape shape_{};
  int n_in_ = 0, n_out_ = 0;  ///< the frame: slopes in, Zernikes out
  std::unique_ptr<VerilatedContext> ctx_;
  std::unique_ptr<Model> model_;
  std::unique_ptr<VerilatedFstC> trace_;
  std::unique_ptr<carmen_tb::CoreDriver<Model>> driver_;
  bool loaded_ = false;  ///< the SPRAM holds the network (start())
};

}  // namespace carmen::testbench
