// carmen_core against the golden integer reference and the cycle model, for every configuration
// the build verilated (rtl_configs.h: each a precision file and a lane count, quantised at build
// time by `carmen quantize`). Word for word against quant::reference_batch, cycle for cycle
// against carmen_hls::latency_cycles / interval_cycles. The speed models (SpeedCore) are held to
// the same words and cycles.
#include <gtest/gtest.h>

#include <vector>

#include "carmen/quant/artefacts.h"
#include "carmen/quant/vectors.h"
#include "core_bench.h"
#include "rtl_configs.h"

namespace carmen::testbench {
namespace {

struct ConfigNames {
  template <class T>
  static std::string GetName(int) {
    return T::kName;
  }
};

template <class Config>
class Core : public CoreBench<Config> {
 protected:
  /// Zernike m of frame f, back to back from cycle 0 and never stalled: its last layer-2 step
  /// (m, G - 1) issues at G n_in + B + (m + 1) G, then the MAC, the tree and the output stage.
  long long zernike_cycle(long f, int m) const {
    const auto s = this->shape();
    const auto d = carmen_hls::kRtlDepths;
    return f * this->interval() + carmen_hls::layer1_steps(s) + carmen_hls::bubble_cycles(s, d) +
           (m + 1) * carmen_hls::groups(s) + d.mac + carmen_hls::reduce_depth(s) + d.out;
  }

  // The checks both suites run (bodies of the tests below).
  void bit_exact_on_10000_frames() {
    this->start();
    const long frames = 10000;
    quant::Counters input_sat;
    const quant::RawMatrix in =
        quant::quantize_inputs(this->net_, bench_slopes(this->n_in_, frames, 11), &input_sat);
    const quant::RawMatrix want = quant::reference_batch(this->net_, in);
    // The oracle frame by frame: cumulative saturations, what the sticky flags must show.
    std::vector<char> act_by(frames), out_by(frames);
    quant::Counters cum;
    std::vector<std::int64_t> out(static_cast<std::size_t>(this->n_out_));
    for (long f = 0; f < frames; ++f) {
      quant::reference_frame(this->net_, in.col(f).data(), out.data(), &cum);
      act_by[f] = cum.act_in > 0;
      out_by[f] = cum.output > 0;
    }
    ASSERT_GT(input_sat.input, 0) << "no frame saturates the input: the bench tests too little";
    ASSERT_GT(cum.act_in, 0) << "no frame saturates act_in";
    ASSERT_GT(cum.output, 0) << "no frame saturates the output";

    const StreamResult r = this->stream(in, StreamOptions{}, frames * this->interval() + 10000);
    EXPECT_TRUE(this->matches(r, want));
    EXPECT_FALSE(r.frame_err);
    long flag_errors = 0;
    for (long f = 0; f < frames && this->last_of(f) < static_cast<long>(r.zernikes.size()); ++f) {
      const Zernike& z = r.zernikes[this->last_of(f)];
      if (z.act_sat != (act_by[f] != 0) || z.out_sat != (out_by[f] != 0)) {
        if (flag_errors == 0)
          ADD_FAILURE() << "frame " << f << " (cycle " << z.cycle << "): act_sat_o " << z.act_sat
                        << " out_sat_o " << z.out_sat << ", reference saturations so far: act_in "
                        << (act_by[f] != 0) << " output " << (out_by[f] != 0);
        ++flag_errors;
      }
    }
    EXPECT_EQ(flag_errors, 0);
  }

  void cycle_model_exact() {
    this->start();
    const long frames = 6;
    const quant::RawMatrix in = this->bench_inputs(frames, 5);
    StreamOptions opt;
    opt.record_slope_cycles = true;
    const StreamResult r = this->stream(in, opt, frames * this->interval() + 1000);
    ASSERT_EQ(static_cast<long>(r.zernikes.size()), frames * this->n_out_);
    EXPECT_TRUE(this->matches(r, quant::reference_batch(this->net_, in)));
    // Double buffering: the first two frames go in without a stall.
    for (long long k = 0; k < 2 * this->n_in_; ++k)
      ASSERT_EQ(r.slope_cycles[k], k) << "slope " << k;
    EXPECT_EQ(r.zernikes[this->last_of(0)].cycle, this->latency())
        << "first slope accepted at cycle 0, last Zernike valid at cycle "
        << r.zernikes[this->last_of(0)].cycle;
    for (long f = 1; f < frames; ++f)
      EXPECT_EQ(r.zernikes[this->last_of(f)].cycle - r.zernikes[this->last_of(f - 1)].cycle,
                this->interval())
          << "frames " << f - 1 << " -> " << f;
    long wrong = 0;
    for (long f = 0; f < frames; ++f)
      for (int m = 0; m < this->n_out_; ++m)
        if (r.zernikes[f * this->n_out_ + m].cycle != this->zernike_cycle(f, m)) {
          if (wrong++ == 0)
            ADD_FAILURE() << "frame " << f << " mode " << m << " valid at cycle "
                          << r.zernikes[f * this->n_out_ + m].cycle << ", the model says "
                          << this->zernike_cycle(f, m);
        }
    EXPECT_EQ(wrong, 0);
    ::testing::Test::RecordProperty("latency_cycles",
                                    static_cast<int>(r.zernikes[this->last_of(0)].cycle));
    ::testing::Test::RecordProperty(
        "interval_cycles",
        static_cast<int>(r.zernikes[this->last_of(1)].cycle - r.zernikes[this->last_of(0)].cycle));
  }

  void replays_carmen_vectors() {
    this->start();
    const quant::TestVectors v = quant::read_vectors(Config::kVectors, this->net_);
    ASSERT_EQ(v.inputs.cols(), 300);
    const StreamResult r = this->stream(v.inputs, StreamOptions{}, 310 * this->interval());
    EXPECT_TRUE(this->matches(r, v.outputs));
  }
};

TYPED_TEST_SUITE(Core, Configs, ConfigNames);

// (a) 10,000 frames, a tenth of them x20 (saturating), compared word for word; the sticky flags
// agree with the reference's saturation counts frame by frame.
TYPED_TEST(Core, BitExactOn10000FramesWithSaturation) { this->bit_exact_on_10000_frames(); }

// (b) The cycle model, exactly: slopes every cycle from cycle 0, the output never stalled.
TYPED_TEST(Core, LatencyAndIntervalEqualTheCycleModel) { this->cycle_model_exact(); }

// (c) Random valid/ready on both sides, with long output stalls that back-pressure the input.
TYPED_TEST(Core, RandomStallsLoseDuplicateOrReorderNothing) {
  this->start();
  const long frames = TypeParam::kStallFrames;
  const quant::RawMatrix in = this->bench_inputs(frames, 23);
  StreamOptions opt;
  opt.valid_percent = 60;
  opt.ready_percent = 40;
  opt.long_stall_every = this->n_out_ * 250 + 5;  // mid-frame, every 250 frames
  opt.long_stall_cycles = 3 * this->interval();
  opt.seed = 99;
  const StreamResult r = this->stream(in, opt, 2 * frames * this->interval() + 100000);
  EXPECT_TRUE(this->matches(r, quant::reference_batch(this->net_, in)));
  EXPECT_GT(r.input_stalls, 0) << "the input was never back-pressured";
  EXPECT_GT(r.output_stalls, 0);
  EXPECT_FALSE(r.frame_err);
}

// (d) Reset in the middle of a frame (in layer 1, in layer 2, with Zernikes waiting in the
// FIFO), then a clean restart: nothing of the old frames comes out, flags are clear, the next
// frames are exact and on time.
TYPED_TEST(Core, ResetMidFrameThenCleanRestart) {
  const quant::RawMatrix fresh = this->bench_inputs(110, 3).rightCols(3);
  const quant::RawMatrix want = quant::reference_batch(this->net_, fresh);
  const quant::RawMatrix strong = this->bench_inputs(110, 4).middleCols(100, 2);  // extreme
  const long long points[] = {
      5,                                            // group 0, slopes still arriving
      300,                                          // layer 1, group 1 (or 0 of frame 1)
      carmen_hls::layer1_steps(this->shape()) + 2,  // bubble / first layer-2 steps
      this->interval() + 40,                        // Zernikes waiting, frame 1 in layer 1
  };
  for (long long at : points) {
    SCOPED_TRACE("reset " + std::to_string(at) + " cycles after the first slope");
    this->start();
    // Saturating frames, output stalled: the FIFO fills and the flags rise.
    long next = 0;
    for (long long c = 0; c < at; ++c) {
      this->model_->s_valid_i = next < strong.size();
      if (next < strong.size()) {
        this->model_->s_data_i =
            static_cast<std::remove_reference_t<decltype(this->model_->s_data_i)>>(
                static_cast<std::uint64_t>(strong.data()[next]) &
                ((std::uint64_t{1} << this->net_.precision.input.width) - 1));
        this->model_->s_last_i = next % this->n_in_ == this->n_in_ - 1;
      }
      this->model_->m_ready_i = 0;
      this->model_->clk_i = 0;
      this->model_->eval();
      const bool accepted = this->model_->s_valid_i && this->model_->s_ready_o;
      this->tick();
      next += accepted ? 1 : 0;
      ASSERT_FALSE(this->error());
    }
    // What the reset must clear is there: saturation seen, Zernikes waiting in the FIFO.
    this->model_->clk_i = 0;
    this->model_->eval();
    if (at > this->n_in_ + 10) {
      EXPECT_TRUE(this->model_->act_sat_o) << "the strong frame saturated nothing";
    }
    if (at > this->latency()) {
      EXPECT_TRUE(this->model_->m_valid_o) << "no Zernike waiting";
    }
    this->model_->rst_ni = 0;     // asynchronous: mid-cycle, clock low
    this->model_->s_valid_i = 0;  // a sender's valid is low in reset (AXI4-Stream)
    this->model_->clk_i = 0;
    this->model_->eval();
    EXPECT_FALSE(this->model_->m_valid_o);
    EXPECT_FALSE(this->model_->s_ready_o);
    EXPECT_FALSE(this->model_->act_sat_o);
    EXPECT_FALSE(this->model_->out_sat_o);
    this->tick();
    this->tick();
    this->model_->rst_ni = 1;
    ASSERT_LE(this->wait_ready(), this->lanes_ + 4);
    EXPECT_FALSE(this->model_->m_valid_o) << "a Zernike survived the reset";
    const StreamResult r = this->stream(fresh, StreamOptions{}, 3 * this->interval() + 1000);
    EXPECT_TRUE(this->matches(r, want));
    ASSERT_EQ(static_cast<long>(r.zernikes.size()), 3 * this->n_out_);
    EXPECT_EQ(r.zernikes[this->last_of(0)].cycle, this->latency());
    EXPECT_EQ(r.zernikes[this->last_of(1)].cycle - r.zernikes[this->last_of(0)].cycle,
              this->interval());
    EXPECT_FALSE(r.frame_err);
  }
}

// The weight-load port: the same images streamed in after reset change nothing; a load offered
// while frames are in flight waits for them (they finish with the old weights), then the next
// frames are exactly the new network's; loading the first network back restores it.
TYPED_TEST(Core, WeightLoadPortReloadsTheNetworkBetweenFrames) {
  this->start();
  const quant::LaidOutNetwork alt_dir = quant::read_network(TypeParam::kAltDir);
  const quant::QuantizedNetwork& alt = alt_dir.q;
  // The core's parameters are the first directory's: the variant must have the same ones.
  ASSERT_EQ(quant::verilator_parameter_file(quant::rtl_parameters(alt, alt_dir.lanes, ""), {}),
            quant::verilator_parameter_file(
                quant::rtl_parameters(this->net_, this->lanes_, ""), {}))
      << "the variant network needs other parameters";
  const std::vector<std::uint64_t> base_words = quant::load_words(this->net_, this->lanes_);
  const std::vector<std::uint64_t> alt_words = quant::load_words(alt, alt_dir.lanes);
  ASSERT_EQ(base_words.size(), alt_words.size());
  const quant::RawMatrix in = this->bench_inputs(130, 31).rightCols(30);
  const quant::RawMatrix want_base = quant::reference_batch(this->net_, in);
  const quant::RawMatrix want_alt = quant::reference_batch(alt, in);
  ASSERT_GT((want_base.array() != want_alt.array()).count(), want_base.size() * 9 / 10);
  const long long limit = 10 * static_cast<long long>(base_words.size()) + 10 * this->interval();

  // 1. After reset, the images the core was built with.
  LoadResult l = this->load(base_words, limit);
  EXPECT_EQ(l.waited, 0);
  EXPECT_EQ(l.cycles, static_cast<long long>(base_words.size())) << "one word a cycle";
  EXPECT_FALSE(l.load_err);
  EXPECT_TRUE(this->matches(this->stream(in, StreamOptions{}, 40 * this->interval()), want_base));

  // 2. Two frames in, then the variant offered at once: it waits for them.
  const quant::RawMatrix two = in.leftCols(2);
  for (long k = 0; k < two.size(); ++k) {
    this->model_->s_valid_i = 1;
    this->model_->s_data_i = static_cast<std::remove_reference_t<decltype(this->model_->s_data_i)>>(
        static_cast<std::uint64_t>(two.data()[k]) & ((std::uint64_t{1} << this->net_.precision.input.width) - 1));
    this->model_->s_last_i = k % this->n_in_ == this->n_in_ - 1;
    this->model_->clk_i = 0;
    this->model_->eval();
    ASSERT_TRUE(this->model_->s_ready_o);
    this->tick();
  }
  this->model_->s_valid_i = 0;
  l = this->load(alt_words, limit);
  EXPECT_GT(l.waited, this->interval()) << "the load went in while frames were in flight";
  EXPECT_FALSE(l.load_err);
  StreamResult during;
  during.zernikes = l.zernikes;
  ASSERT_EQ(static_cast<long>(during.zernikes.size()), 2 * this->n_out_);
  EXPECT_TRUE(this->matches(during, want_base.leftCols(2))) << "frames in flight saw new weights";
  StreamResult r = this->stream(in, StreamOptions{}, 40 * this->interval());
  EXPECT_TRUE(this->matches(r, want_alt));
  EXPECT_EQ(r.zernikes[this->last_of(0)].cycle, this->latency());

  // 3. Back to the first network, with a w_last_i one word early (flagged, loaded by count).
  l = this->load(base_words, limit, static_cast<long>(base_words.size()) - 2);
  EXPECT_TRUE(l.load_err);
  EXPECT_TRUE(this->matches(this->stream(in, StreamOptions{}, 40 * this->interval()), want_base));
}

// Vectors as `carmen vectors` writes them for any flow (carmen/quant/vectors.h), read back
// through the same reader `carmen cosim --vectors` uses: the core gives their outputs.
TYPED_TEST(Core, ReplaysCarmenVectors) { this->replays_carmen_vectors(); }

// A last flag off the slope count: the core frames by count and says so (frame_err_o).
TYPED_TEST(Core, LastFlagOffTheCountIsFlagged) {
  this->start();
  quant::RawMatrix in = this->bench_inputs(2, 8);
  // Drive by hand: frame 0 with s_last_i on slope 100 instead of its last.
  for (long k = 0; k < in.size(); ++k) {
    this->model_->s_valid_i = 1;
    this->model_->s_data_i = static_cast<std::remove_reference_t<decltype(this->model_->s_data_i)>>(
        static_cast<std::uint64_t>(in.data()[k]) &
        ((std::uint64_t{1} << this->net_.precision.input.width) - 1));
    this->model_->s_last_i = k == 100 || k == 2 * this->n_in_ - 1;
    this->model_->m_ready_i = 1;
    this->model_->clk_i = 0;
    this->model_->eval();
    ASSERT_TRUE(this->model_->s_ready_o);
    EXPECT_EQ(static_cast<bool>(this->model_->frame_err_o), k > 100) << "slope " << k;
    this->tick();
  }
  EXPECT_TRUE(this->model_->frame_err_o);
}

// (e) The RTL's assertions fail the test: a sender that withdraws s_valid_i before s_ready_o
// breaks AXI4-Stream, and SlopeHeldUntilAccepted must say so.
TYPED_TEST(Core, SenderDroppingValidFailsAnAssertion) {
  this->reset();
  // Right after reset s_ready_o is low (the biases load): offer a slope, then take it back.
  this->model_->clk_i = 0;
  this->model_->eval();
  ASSERT_FALSE(this->model_->s_ready_o);
  this->model_->s_valid_i = 1;
  this->tick();
  ASSERT_FALSE(this->error());
  this->model_->s_valid_i = 0;
  this->tick();
  this->tick();
  EXPECT_TRUE(this->error()) << "a withdrawn s_valid_i went unnoticed";
}

// The speed models (the same RTL verilated without assertions or tracing, which bench_rtl_speed
// times): the same words and the same cycles as the checked models give.
template <class Config>
class SpeedCore : public Core<Config> {};

TYPED_TEST_SUITE(SpeedCore, SpeedConfigs, ConfigNames);

TYPED_TEST(SpeedCore, BitExactOn10000FramesWithSaturation) { this->bit_exact_on_10000_frames(); }
TYPED_TEST(SpeedCore, LatencyAndIntervalEqualTheCycleModel) { this->cycle_model_exact(); }
TYPED_TEST(SpeedCore, ReplaysCarmenVectors) { this->replays_carmen_vectors(); }

}  // namespace
}  // namespace carmen::testbench
