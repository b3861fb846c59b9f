// The carmen_core bench: a GoogleTest fixture that owns the VerilatedContext and one
// configuration's Verilated model, clocks it (inputs settle before each rising edge), drives the
// slope stream and takes the Zernike stream with optional random stalls, and writes an FST named
// after the test when CARMEN_FST=1. Failed assertions and $fatal in the RTL end the run and fail
// the test (the context does not abort: fatalOnError(false), gotError() checked every cycle).
#pragma once

#include <gtest/gtest.h>
#include <verilated.h>
#include <verilated_fst_c.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "carmen/quant/manifest.h"
#include "carmen/quant/rom.h"
#include "carmen_hls/latency.h"

namespace carmen::testbench {

/// xorshift64*: stall patterns and test slopes (fast, seeded, no std distributions).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed * 0x9e3779b97f4a7c15ULL + 1) {}
  std::uint64_t next() {
    s_ ^= s_ >> 12;
    s_ ^= s_ << 25;
    s_ ^= s_ >> 27;
    return s_ * 0x2545f4914f6cdd1dULL;
  }
  /// true with probability percent / 100
  bool percent(int percent) { return static_cast<int>(next() % 100) < percent; }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Standard normal (Box-Muller; one of the pair).
  double normal();

 private:
  std::uint64_t s_;
};

/// One Zernike taken from the core.
struct Zernike {
  long long cycle;   ///< cycle it was valid and taken (0 = first slope accepted)
  std::int64_t raw;  ///< sign-extended word
  bool last;         ///< m_last_o
  bool act_sat;      ///< sticky act_in saturation flag at that cycle
  bool out_sat;      ///< sticky output saturation flag at that cycle
};

/// How the bench drives the two streams.
struct StreamOptions {
  int valid_percent = 100;  ///< chance per cycle that the next slope is offered
  int ready_percent = 100;  ///< chance per cycle that m_ready_i is high
  /// Every this many Zernikes taken, hold m_ready_i low for long_stall_cycles (0: never): long
  /// enough to fill the output FIFO and back-pressure the input.
  long long long_stall_every = 0;
  long long long_stall_cycles = 0;
  std::uint64_t seed = 1;
};

/// What a weight load took.
struct LoadResult {
  long long waited = 0;           ///< cycles w_valid_i was high before the first word went in
  long long cycles = 0;           ///< cycles from the first word accepted to the last
  std::vector<Zernike> zernikes;  ///< Zernikes taken meanwhile (frames still in flight)
  bool load_err = false;          ///< load_err_o afterwards
};

struct StreamResult {
  std::vector<Zernike> zernikes;
  std::vector<long long> slope_cycles;  ///< cycle each slope was accepted
  long long input_stalls = 0;           ///< cycles with s_valid_i && !s_ready_o
  long long output_stalls = 0;          ///< cycles with m_valid_o && !m_ready_i
  bool frame_err = false;               ///< frame_err_o at the end
};

/// Slopes (arcsec, n_in x frames) for the benches: frames 0-99 mild (sigma 0.02: nothing
/// saturates), four extreme frames (all at the input's maximum, minimum, zero, alternating),
/// then sigma 0.3 frames with every tenth scaled by 20 (saturating the input and act_in, and
/// the strong output rows).
Eigen::MatrixXf bench_slopes(int n_in, long frames, std::uint64_t seed);

/// The cycle model's shape of a network on its lanes (latency.h), read from the network.
carmen_hls::Shape model_shape(const quant::LaidOutNetwork& net);

template <class Config>
class CoreBench : public ::testing::Test {
 protected:
  using Model = typename Config::Model;

  void SetUp() override {
    const quant::LaidOutNetwork dir = quant::read_network(Config::kDir);
    net_ = dir.q;
    lanes_ = dir.lanes;
    ASSERT_EQ(lanes_, Config::kLanes) << Config::kDir << ": not the configuration's lane count";
    shape_ = model_shape(dir);
    n_in_ = shape_.n_in;
    n_out_ = shape_.n_out;
    ctx_ = std::make_unique<VerilatedContext>();
    ctx_->fatalOnError(false);  // RTL errors end the run here, failing the test, not abort()
    ctx_->randReset(0);
    const char* fst = std::getenv("CARMEN_FST");
    if (fst != nullptr && std::string(fst) == "1") ctx_->traceEverOn(true);
    model_ = std::make_unique<Model>(ctx_.get(), "core");
    if (fst != nullptr && std::string(fst) == "1") {
      const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
      std::string name = std::string(info->test_suite_name()) + "." + info->name() + ".fst";
      for (char& c : name)
        if (c == '/') c = '_';
      trace_ = std::make_unique<VerilatedFstC>();
      model_->trace(trace_.get(), 99);
      trace_->open(name.c_str());
    }
    model_->clk_i = 0;
    model_->rst_ni = 1;
    model_->s_valid_i = 0;
    model_->s_data_i = 0;
    model_->s_last_i = 0;
    model_->m_ready_i = 0;
    model_->w_valid_i = 0;
    model_->w_data_i = 0;
    model_->w_last_i = 0;
    eval();
  }

  void TearDown() override {
    if (model_) model_->final();
    if (trace_) trace_->close();
    trace_.reset();
    model_.reset();
    ctx_.reset();
  }

  /// Settle the inputs, then one rising edge. Fails the test on an RTL error.
  void tick() {
    model_->clk_i = 0;
    eval();
    model_->clk_i = 1;
    eval();
    ++cycle_;
  }

  /// Asserts rst_ni for `cycles` cycles (asynchronously, mid-cycle), then releases it and
  /// waits for s_ready_o (the biases of group 0 load first).
  void reset(int cycles = 3) {
    model_->s_valid_i = 0;
    model_->m_ready_i = 0;
    model_->rst_ni = 0;
    eval();
    for (int c = 0; c < cycles; ++c) tick();
    model_->rst_ni = 1;
    eval();
  }

  /// Cycles until s_ready_o rises after reset, at most `limit`.
  int wait_ready(int limit = 1000) {
    int n = 0;
    model_->clk_i = 0;
    eval();
    while (!model_->s_ready_o && n < limit) {
      tick();
      model_->clk_i = 0;
      eval();
      ++n;
    }
    return n;
  }

  bool error() const { return ctx_->gotError(); }

  /// Streams the frames (input raws, frames as columns) through the core and takes every
  /// Zernike; cycles count from the first slope accepted. Stops on an RTL error or when
  /// max_cycles pass.
  StreamResult stream(const quant::RawMatrix& in, const StreamOptions& opt, long long max_cycles) {
    StreamResult r;
    Rng rng(opt.seed);
    const long total = static_cast<long>(in.size());
    const long want = in.cols() * n_out_;
    const std::uint64_t in_mask = mask(net_.precision.input.width);
    long next = 0;
    bool offered = false;
    long long t0 = -1, stall_left = 0;
    bool prev_stalled = false;
    std::uint64_t prev_data = 0;
    bool prev_last = false;
    long long n_cycles = 0;
    while (static_cast<long>(r.zernikes.size()) < want && n_cycles < max_cycles && !error()) {
      if (!offered && next < total && rng.percent(opt.valid_percent)) {
        offered = true;
        model_->s_data_i = static_cast<std::remove_reference_t<decltype(model_->s_data_i)>>(
            static_cast<std::uint64_t>(in.data()[next]) & in_mask);
        model_->s_last_i = (next % n_in_) == n_in_ - 1;
      }
      model_->s_valid_i = offered;
      bool ready = rng.percent(opt.ready_percent);
      if (stall_left > 0) {
        ready = false;
        --stall_left;
      }
      model_->m_ready_i = ready;
      model_->clk_i = 0;
      eval();
      // What this cycle transfers (the edge below takes it).
      const bool accepted = offered && model_->s_ready_o;
      const bool taken = model_->m_valid_o && ready;
      if (offered && !model_->s_ready_o && t0 >= 0) ++r.input_stalls;
      if (model_->m_valid_o && !ready) ++r.output_stalls;
      // AXI4-Stream, checked from outside as well: a stalled Zernike stays, unchanged.
      if (prev_stalled) {
        EXPECT_TRUE(model_->m_valid_o) << "m_valid_o dropped while stalled, cycle " << cycle_;
        EXPECT_EQ(static_cast<std::uint64_t>(model_->m_data_o), prev_data)
            << "m_data_o changed while stalled, cycle " << cycle_;
        EXPECT_EQ(static_cast<bool>(model_->m_last_o), prev_last)
            << "m_last_o changed while stalled, cycle " << cycle_;
      }
      prev_stalled = model_->m_valid_o && !ready;
      prev_data = static_cast<std::uint64_t>(model_->m_data_o);
      prev_last = model_->m_last_o;
      if (accepted && t0 < 0) t0 = cycle_;
      if (accepted) r.slope_cycles.push_back(cycle_ - t0);
      if (taken) {
        r.zernikes.push_back({cycle_ - t0, output_raw(model_->m_data_o), model_->m_last_o != 0,
                              model_->act_sat_o != 0, model_->out_sat_o != 0});
        if (opt.long_stall_every > 0 &&
            static_cast<long long>(r.zernikes.size()) % opt.long_stall_every == 0)
          stall_left = opt.long_stall_cycles;
      }
      model_->clk_i = 1;
      eval();
      ++cycle_;
      ++n_cycles;
      if (accepted) {
        ++next;
        offered = false;
      }
    }
    model_->s_valid_i = 0;
    model_->m_ready_i = 0;
    r.frame_err = model_->frame_err_o != 0;
    EXPECT_FALSE(error()) << "the RTL reported an error (above) at cycle " << cycle_;
    EXPECT_EQ(static_cast<long>(r.zernikes.size()), want)
        << "only " << r.zernikes.size() << " of " << want << " Zernikes in " << n_cycles
        << " cycles";
    return r;
  }

  /// Streams the words into the weight-load port (offered from the first cycle, one a cycle),
  /// taking Zernikes meanwhile; w_last_i on word last_at (-1: the last word). Call it between
  /// frames: with no frame partly sent, a pending load must hold every slope off.
  LoadResult load(const std::vector<std::uint64_t>& words, long long max_cycles,
                  long last_at = -1) {
    const std::size_t last = last_at < 0 ? words.size() - 1 : static_cast<std::size_t>(last_at);
    LoadResult r;
    std::size_t k = 0;
    long long n = 0, first = -1;
    model_->s_valid_i = 0;
    while (k < words.size() && n < max_cycles && !error()) {
      model_->w_valid_i = 1;
      model_->w_data_i = static_cast<std::remove_reference_t<decltype(model_->w_data_i)>>(words[k]);
      model_->w_last_i = k == last;
      model_->m_ready_i = 1;
      model_->clk_i = 0;
      eval();
      // The core registers the request: from the cycle after w_valid_i rises, no new frame.
      if (n > 0) {
        EXPECT_FALSE(model_->s_ready_o) << "slopes open while a load is pending, cycle " << cycle_;
      }
      if (model_->m_valid_o)
        r.zernikes.push_back({cycle_, output_raw(model_->m_data_o), model_->m_last_o != 0,
                              model_->act_sat_o != 0, model_->out_sat_o != 0});
      if (model_->w_ready_o) {
        if (first < 0) first = cycle_;
        ++k;
      }
      if (first < 0) ++r.waited;
      model_->clk_i = 1;
      eval();
      ++cycle_;
      ++n;
    }
    r.cycles = cycle_ - first;
    model_->w_valid_i = 0;
    model_->w_last_i = 0;
    model_->m_ready_i = 0;
    r.load_err = model_->load_err_o != 0;
    EXPECT_EQ(k, words.size()) << "the load did not finish in " << max_cycles << " cycles";
    EXPECT_FALSE(error()) << "the RTL reported an error (above) at cycle " << cycle_;
    return r;
  }

  /// Compares the Zernikes word for word with the reference (outputs x frames); reports the
  /// first mismatch in hex with its frame, mode and cycle, and the number of mismatches.
  ::testing::AssertionResult matches(const StreamResult& r, const quant::RawMatrix& want) {
    const int width = net_.precision.output.width;
    long bad = 0;
    std::string first;
    for (std::size_t k = 0; k < r.zernikes.size(); ++k) {
      const long frame = static_cast<long>(k) / n_out_;
      const int mode = static_cast<int>(static_cast<long>(k) % n_out_);
      if (frame >= want.cols()) break;
      const Zernike& z = r.zernikes[k];
      const std::int64_t ref = want(mode, frame);
      const bool last_ok = z.last == (mode == n_out_ - 1);
      if (z.raw != ref || !last_ok) {
        if (bad == 0) {
          first = "frame " + std::to_string(frame) + " mode " + std::to_string(mode) + " cycle " +
                  std::to_string(z.cycle) + ": rtl 0x" + quant::to_hex(z.raw, width) +
                  (z.last ? " (last)" : "") + ", reference 0x" + quant::to_hex(ref, width) +
                  (mode == n_out_ - 1 ? " (last)" : "");
        }
        ++bad;
      }
    }
    if (bad == 0) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << bad << " of " << r.zernikes.size() << " Zernikes differ; first: " << first;
  }

  /// Input raws of the bench frames.
  quant::RawMatrix bench_inputs(long frames, std::uint64_t seed) const {
    return quant::quantize_inputs(net_, bench_slopes(n_in_, frames, seed));
  }

  /// Index of frame f's last Zernike in a StreamResult.
  long last_of(long f) const { return f * n_out_ + n_out_ - 1; }
  carmen_hls::Shape shape() const { return shape_; }

  quant::QuantizedNetwork net_;
  int lanes_ = 0;
  carmen_hls::Shape shape_{};
  int n_in_ = 0, n_out_ = 0;  ///< the frame: slopes in, Zernikes out
  std::unique_ptr<VerilatedContext> ctx_;
  std::unique_ptr<Model> model_;
  std::unique_ptr<VerilatedFstC> trace_;
  long long cycle_ = 0;  ///< rising edges since construction

 private:
  static std::uint64_t mask(int width) {
    return width >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << width) - 1;
  }
  std::int64_t output_raw(std::uint64_t word) const {
    const quant::Format& f = net_.precision.output;
    word &= mask(f.width);
    if (f.is_signed && ((word >> (f.width - 1)) & 1)) word |= ~mask(f.width);
    return static_cast<std::int64_t>(word);
  }
  void eval() {
    model_->eval();
    if (trace_) trace_->dump(static_cast<std::uint64_t>(2 * cycle_ + model_->clk_i));
    ctx_->timeInc(1);
  }
};

}  // namespace carmen::testbench
