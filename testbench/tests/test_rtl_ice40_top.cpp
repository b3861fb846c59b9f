// carmen_ice40_top, a UP5K build that scripts/hardware_report.py places and routes (one
// executable a configuration: CARMEN_ICE40_MODEL is its Verilated class, CARMEN_ICE40_DIR its
// network; up5k_l4: default precision, 4 lanes, an SPRAM each; up5k_l8: the UP5K precision, 8
// lanes, an SPRAM a pair): its shared input bus carries the weights as bytes (least significant
// first) and then the slopes, and the Zernikes must be the integer reference's word for word,
// with random stalls on both sides.
#include <gtest/gtest.h>
#include <verilated.h>
#include <verilated_fst_c.h>

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include CARMEN_ICE40_HEADER
#include "carmen/quant/manifest.h"
#include "core_bench.h"

namespace carmen::testbench {
namespace {

/// One transfer on the shared input bus.
struct Beat {
  bool sel;        ///< 1: a weight byte, 0: a slope
  std::uint32_t data;
  bool last;
};

class Ice40Top : public ::testing::Test {
 protected:
  void SetUp() override {
    const quant::LaidOutNetwork dir = quant::read_network(CARMEN_ICE40_DIR);
    net_ = dir.q;
    lanes_ = dir.lanes;
    load_bytes_ = (quant::load_width(net_) + 7) / 8;
    ctx_ = std::make_unique<VerilatedContext>();
    ctx_->fatalOnError(false);
    ctx_->randReset(0);
    // CARMEN_FST=1: a waveform named after the test, as CoreBench writes one.
    const char* fst = std::getenv("CARMEN_FST");
    const bool trace = fst != nullptr && std::string(fst) == "1";
    if (trace) ctx_->traceEverOn(true);
    top_ = std::make_unique<CARMEN_ICE40_MODEL>(ctx_.get(), "top");
    if (trace) {
      const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
      trace_ = std::make_unique<VerilatedFstC>();
      top_->trace(trace_.get(), 99);
      trace_->open((std::string(info->test_suite_name()) + "." + info->name() + ".fst").c_str());
    }
    top_->clk_i = 0;
    top_->rst_ni = 0;
    top_->in_valid_i = 0;
    top_->out_ready_i = 0;
    eval();
    for (int c = 0; c < 3; ++c) tick();
    top_->rst_ni = 1;
    eval();
  }
  void TearDown() override {
    top_->final();
    if (trace_) trace_->close();
    trace_.reset();
    top_.reset();
    ctx_.reset();
  }
  /// The model evaluated, the waveform (if any) dumped, time advanced by half a cycle.
  void eval() {
    top_->eval();
    if (trace_) trace_->dump(ctx_->time());
    ctx_->timeInc(1);
  }
  void tick() {
    top_->clk_i = 0;
    eval();
    top_->clk_i = 1;
    eval();
  }

  /// The load words as bytes, least significant first, in_last on the last word's last byte.
  std::vector<Beat> weight_beats() const {
    const std::vector<std::uint64_t> words = quant::load_words(net_, lanes_);
    std::vector<Beat> beats;
    for (std::size_t k = 0; k < words.size(); ++k)
      for (int b = 0; b < load_bytes_; ++b)
        beats.push_back({true, static_cast<std::uint32_t>((words[k] >> (8 * b)) & 0xFF),
                         k + 1 == words.size() && b + 1 == load_bytes_});
    return beats;
  }

  std::vector<Beat> slope_beats(const quant::RawMatrix& in) const {
    std::vector<Beat> beats;
    const std::uint32_t mask = (1u << net_.precision.input.width) - 1;
    for (long k = 0; k < in.size(); ++k)
      beats.push_back({false, static_cast<std::uint32_t>(in.data()[k]) & mask,
                       k % net_.n_in() == net_.n_in() - 1});
    return beats;
  }

  /// Offers the beats in order (each with probability valid_percent per cycle, held until
  /// taken, as AXI4-Stream wants), takes Zernikes with probability ready_percent; returns the
  /// Zernikes (sign-extended raws) once `want` arrived or max_cycles passed.
  std::vector<std::int64_t> run(const std::vector<Beat>& beats, std::size_t want,
                                int valid_percent, int ready_percent, long long max_cycles) {
    Rng rng(7);
    std::vector<std::int64_t> z;
    std::size_t next = 0;
    bool offered = false;
    const int w = net_.precision.output.width;
    for (long long c = 0; c < max_cycles && (z.size() < want || next < beats.size()); ++c) {
      if (!offered && next < beats.size() && rng.percent(valid_percent)) offered = true;
      top_->in_valid_i = offered;
      if (offered) {
        top_->in_sel_i = beats[next].sel;
        top_->in_data_i =
            static_cast<std::remove_reference_t<decltype(top_->in_data_i)>>(beats[next].data);
        top_->in_last_i = beats[next].last;
      }
      top_->out_ready_i = rng.percent(ready_percent);
      top_->clk_i = 0;
      eval();
      if (offered && top_->in_ready_o) {
        offered = false;
        ++next;
      }
      if (top_->out_valid_o && top_->out_ready_i) {
        std::int64_t raw = top_->out_data_o & ((1 << w) - 1);
        if (raw >> (w - 1)) raw -= std::int64_t{1} << w;
        z.push_back(raw);
        EXPECT_EQ(static_cast<bool>(top_->out_last_o), z.size() % net_.n_out() == 0);
      }
      top_->clk_i = 1;
      eval();
      if (ctx_->gotError()) {
        ADD_FAILURE() << "the RTL reported an error (above) at cycle " << c;
        break;
      }
    }
    top_->in_valid_i = 0;
    return z;
  }

  int lanes_ = 0;
  /// bytes per load word: ceil(the core's LoadWidth, the widest image word, / 8)
  int load_bytes_ = 0;
  quant::QuantizedNetwork net_;
  std::unique_ptr<VerilatedContext> ctx_;
  std::unique_ptr<CARMEN_ICE40_MODEL> top_;
  std::unique_ptr<VerilatedFstC> trace_;
};

// Weights in through the byte bus after power-up (SPRAM starts empty), then 200 frames, a tenth
// of them saturating, with both sides stalling at random: word for word the reference's, and
// the status pins as the reference's saturation says.
TEST_F(Ice40Top, WeightBytesThenFramesMatchTheReference) {
  const quant::RawMatrix in = quant::quantize_inputs(net_, bench_slopes(net_.n_in(), 200, 5));
  const quant::RawMatrix want = quant::reference_batch(net_, in);
  std::vector<Beat> beats = weight_beats();
  const std::size_t n_weight_beats = beats.size();
  const std::vector<Beat> slopes = slope_beats(in);
  beats.insert(beats.end(), slopes.begin(), slopes.end());
  const long long interval =
      carmen_hls::interval_cycles(model_shape({net_, lanes_}), carmen_hls::kRtlDepths);
  const std::vector<std::int64_t> z = run(beats, static_cast<std::size_t>(want.size()), 70, 70,
                                          40 * (static_cast<long long>(n_weight_beats) +
                                                200 * interval));
  ASSERT_EQ(z.size(), static_cast<std::size_t>(want.size()));
  long bad = 0;
  for (long k = 0; k < want.size(); ++k) bad += z[k] != want.data()[k];
  EXPECT_EQ(bad, 0) << "Zernikes differing from the reference, of " << want.size();
  EXPECT_FALSE(top_->err_o);
  EXPECT_TRUE(top_->sat_o) << "saturating frames left sat_o low";
}

// A last flag on a byte that does not end a word raises err_o.
TEST_F(Ice40Top, LastFlagInsideAWordIsAnError) {
  std::vector<Beat> beats = {{true, 0x12, false}, {true, 0x34, true}};
  run(beats, 0, 100, 100, 20);
  top_->clk_i = 0;
  eval();
  EXPECT_TRUE(top_->err_o);
}

}  // namespace
}  // namespace carmen::testbench
