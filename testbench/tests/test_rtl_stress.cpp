// The long stress benches of carmen_core (ctest label long), for every configuration the build
// verilated (rtl_configs.h): the stress frames of testbench/stress (extreme, saturating and
// boundary-exact frames, deterministic from kSeed) against the golden integer reference, which
// is itself checked against its batched form on the same frames.
//
// 1. kBitExactFrames frames, a reset before each segment, the output never stalled: every
//    Zernike word and the sticky flags after every frame exactly as the reference says.
// 2. kStallFrames frames with random stalls on both sides (valid and ready at random rates per
//    segment, long back-pressure bursts), random weight reloads between frames (the other
//    network of the same formats, or the same one again, offered with frames still in flight or
//    with the core idle) and random resets: every frame's Zernikes in order against the
//    reference of the network loaded when it went in, nothing lost, duplicated or reordered, the
//    flags within what the frames in flight allow, the protocol monitors clean.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <vector>

#include "carmen/quant/artefacts.h"
#include "carmen/sim/rng.h"
#include "core_bench.h"
#include "rtl_configs.h"
#include "stress_frames.h"

namespace carmen::testbench {
namespace {

constexpr long kBitExactFrames = 100000;  ///< frames of the bit-exact bench, per configuration
constexpr long kStallFrames = 100000;     ///< frames of the stall-and-reload bench
constexpr long kBlockFrames = 1000;       ///< frames generated and checked at a time
constexpr std::uint64_t kSeed = 20260513;

using stress::Block;
using stress::Expected;

struct ConfigNames {
  template <class T>
  static std::string GetName(int) {
    return T::kName;
  }
};

/// What the stall bench does after a segment.
enum class Then { kNothing, kReset, kReloadIdle, kReloadInFlight };

/// The stall bench's state and counts.
struct StallRun {
  int net = 0;                    ///< the network loaded (0: the build's, 1: the variant)
  bool act = false, out = false;  ///< saturated since reset, in the frames taken
  long reloads_idle = 0, reloads_in_flight = 0, switches = 0, resets = 0, flag_errors = 0;
  long long input_stalls = 0, output_stalls = 0, cycles = 0, zernikes = 0, longest_wait = 0;
  std::string summary() const {
    return std::to_string(zernikes) + " Zernikes in " + std::to_string(cycles) +
           " streaming cycles, " + std::to_string(input_stalls) + " input and " +
           std::to_string(output_stalls) + " output stall cycles, " + std::to_string(reloads_idle) +
           " reloads idle and " + std::to_string(reloads_in_flight) + " with frames in flight (" +
           std::to_string(switches) + " to the other network; longest wait " +
           std::to_string(longest_wait) + " cycles), " + std::to_string(resets) + " resets";
  }
};

template <class Config>
class Stress : public CoreBench<Config> {
 protected:
  /// The frames of block `index` from `source` and the reference's answer for each network in
  /// `nets`; the batched reference must agree with the oracle (the fixed implementation).
  Block block(const stress::FrameSource& source, long index, long frames,
              const std::vector<const quant::QuantizedNetwork*>& nets,
              std::vector<Expected>* expected) {
    Block b = source.block(index, frames);
    expected->clear();
    for (const quant::QuantizedNetwork* q : nets) {
      std::string fixed;
      expected->push_back(stress::expect(*q, b, &fixed));
      EXPECT_TRUE(fixed.empty()) << "fixed (seed " << kSeed << ", block " << index
                                 << "): " << fixed;
    }
    return b;
  }

  /// The Zernikes of frames [first, first + r's frames) against the reference: the first
  /// mismatch in hex with its frame, kind and mode. Returns whether all matched.
  bool check_words(const StreamResult& r, const Block& b, const Expected& e, long first,
                   long frames, long block_index) {
    const quant::RawMatrix want = e.out.middleCols(first, frames);
    EXPECT_EQ(static_cast<long>(r.zernikes.size()), frames * this->n_out_)
        << "seed " << kSeed << " block " << block_index << " frames " << first << "-"
        << first + frames - 1 << ": Zernikes lost or duplicated";
    const auto m = this->mismatches(r, want);
    if (m.count == 0) return static_cast<long>(r.zernikes.size()) == frames * this->n_out_;
    const long f = first + m.first / this->n_out_;
    ADD_FAILURE() << "seed " << kSeed << " block " << block_index << ": " << m.count
                  << " Zernikes differ; first: " << this->describe(r, want, m.first, first)
                  << " (a " << stress::name(b.kind[static_cast<std::size_t>(f)]) << " frame)";
    return false;
  }

  /// Per segment of the stall bench: valid and ready each high 5-100% of the cycles, and half
  /// the time a long output stall (up to three intervals, which back-pressures the input)
  /// every 5-104 frames, mid-frame.
  StreamOptions random_stalls(sim::Rng& rng) const {
    const auto n_out = static_cast<std::uint64_t>(this->n_out_);
    StreamOptions opt;
    opt.valid_percent = 5 + static_cast<int>(rng() % 96);
    opt.ready_percent = 5 + static_cast<int>(rng() % 96);
    if (rng.uniform() < 0.5) {
      opt.long_stall_every = static_cast<long long>(n_out * (5 + rng() % 100) + rng() % n_out);
      opt.long_stall_cycles =
          1 + static_cast<long long>(rng() % static_cast<std::uint64_t>(3 * this->interval()));
    }
    opt.seed = rng();
    return opt;
  }

  /// The sticky flags at each frame's last Zernike, a run of frames [first, first + n) taken
  /// since reset with `act`/`out` seen before: at least what the reference says up to that
  /// frame, at most that and the next frame of the run (it may be in layer 1 or have Zernikes
  /// in the FIFO by then). Updates act and out.
  void check_flags_in_flight(const StreamResult& r, const Block& b, const Expected& e, long first,
                             long n, bool* act, bool* out, long* errors) {
    for (long f = 0; f < n; ++f) {
      const auto g = static_cast<std::size_t>(first + f);
      const bool next = f + 1 < n;
      const bool act_lo = *act || e.act_in_saturations[g] > 0;
      const bool out_lo = *out || e.output_saturations[g] > 0;
      const bool act_hi = act_lo || (next && e.act_in_saturations[g + 1] > 0);
      const bool out_hi = out_lo || (next && e.output_saturations[g + 1] > 0);
      const Zernike& z = r.zernikes[static_cast<std::size_t>(this->last_of(f))];
      if ((z.act_sat == act_lo || z.act_sat == act_hi) &&
          (z.out_sat == out_lo || z.out_sat == out_hi)) {
        *act = act_lo, *out = out_lo;
        continue;
      }
      if ((*errors)++ == 0)
        ADD_FAILURE() << "seed " << kSeed << " frame " << first + f << " ("
                      << stress::name(b.kind[g]) << "): act_sat_o " << z.act_sat << " out_sat_o "
                      << z.out_sat << ", the reference since reset through this frame: act_in "
                      << act_lo << " output " << out_lo << ", through the next: " << act_hi << " "
                      << out_hi;
      *act = act_lo, *out = out_lo;
    }
  }

  /// Segment s of block b with random stalls, then `then` (a reload of network `next`, offered
  /// once the last slope is in or once the core is idle; or a reset); its Zernikes, those taken
  /// during the reload included, against `want` (the network loaded when it went in).
  void stall_segment(const Block& b, std::size_t s, long blk, const Expected& want, Then then,
                     int next, sim::Rng& rng, StallRun* run) {
    const long first = b.segments[s], len = b.segment_end(s) - first;
    StreamOptions opt = random_stalls(rng);
    opt.drain = then != Then::kReloadInFlight;
    StreamResult r =
        this->stream(b.in.middleCols(first, len), opt, 20 * len * this->interval() + 100000);
    run->input_stalls += r.input_stalls;
    run->output_stalls += r.output_stalls;
    run->cycles += r.cycles;
    if (then == Then::kReloadIdle || then == Then::kReloadInFlight) {
      const std::vector<std::uint64_t>& w = words_[static_cast<std::size_t>(next)];
      const LoadResult l =
          this->load(w, 10 * static_cast<long long>(w.size()) + 10 * this->interval());
      EXPECT_FALSE(l.load_err);
      EXPECT_TRUE(then != Then::kReloadIdle || l.zernikes.empty())
          << "a Zernike from an idle core, during a reload";
      r.zernikes.insert(r.zernikes.end(), l.zernikes.begin(), l.zernikes.end());
      run->longest_wait = std::max(run->longest_wait, l.waited);
      ++(then == Then::kReloadIdle ? run->reloads_idle : run->reloads_in_flight);
      run->switches += next != run->net;
    }
    run->zernikes += static_cast<long long>(r.zernikes.size());
    if (!check_words(r, b, want, first, len, blk)) return;
    check_flags_in_flight(r, b, want, first, len, &run->act, &run->out, &run->flag_errors);
    run->net = next;
    if (then == Then::kReset) {
      this->start();
      run->act = run->out = false;
      ++run->resets;
    }
  }

  std::vector<std::vector<std::uint64_t>> words_;  ///< load words of the two networks

  /// No Zernike appears once every frame is out (none duplicated at the end).
  void expect_idle(long long cycles) {
    this->model_->s_valid_i = 0;
    this->model_->m_ready_i = 1;
    for (long long c = 0; c < cycles; ++c) {
      this->model_->clk_i = 0;
      this->model_->eval();
      ASSERT_FALSE(this->model_->m_valid_o)
          << "a Zernike after the last frame, " << c << " cycles after it";
      this->tick();
    }
    this->model_->m_ready_i = 0;
  }
};

TYPED_TEST_SUITE(Stress, Configs, ConfigNames);

// 1. Bit-exact on the stress frames, flags exact after every frame.
TYPED_TEST(Stress, BitExactOnStressFrames) {
  this->start();
  const stress::FrameSource source(this->net_, kSeed);
  stress::Tally tally;
  long flag_errors = 0, segments = 0;
  std::vector<Expected> e;
  for (long blk = 0; blk * kBlockFrames < kBitExactFrames && !this->HasFailure(); ++blk) {
    const Block b =
        this->block(source, blk, std::min(kBlockFrames, kBitExactFrames - blk * kBlockFrames),
                    {&this->net_}, &e);
    tally.add(b, e[0]);
    for (std::size_t s = 0; s < b.segments.size() && !this->HasFailure(); ++s, ++segments) {
      const long first = b.segments[s], n = b.segment_end(s) - first;
      this->start();  // the flags clear
      const StreamResult r =
          this->stream(b.in.middleCols(first, n), StreamOptions{}, n * this->interval() + 10000);
      if (!this->check_words(r, b, e[0], first, n, blk)) break;
      bool act = false, out = false;
      for (long f = 0; f < n; ++f) {
        const auto g = static_cast<std::size_t>(first + f);
        act = act || e[0].act_in_saturations[g] > 0;
        out = out || e[0].output_saturations[g] > 0;
        const Zernike& z = r.zernikes[static_cast<std::size_t>(this->last_of(f))];
        if (z.act_sat == act && z.out_sat == out) continue;
        if (flag_errors++ == 0)
          ADD_FAILURE() << "seed " << kSeed << " block " << blk << " frame " << first + f << " ("
                        << stress::name(b.kind[g]) << "): act_sat_o " << z.act_sat << " out_sat_o "
                        << z.out_sat << ", the reference since reset: act_in " << act << " output "
                        << out;
      }
    }
  }
  EXPECT_EQ(flag_errors, 0);
  std::cout << TypeParam::kName << ": " << tally.summary() << "\n";
  EXPECT_EQ(tally.frames, kBitExactFrames);
  EXPECT_GT(tally.act_flag_edges, 0) << "no act_in pair raised act_sat_o at the threshold";
  EXPECT_GT(tally.out_flag_edges, 0) << "no output pair raised out_sat_o at the threshold";
  EXPECT_LE(tally.misses, kBitExactFrames / 1000) << "the frames missed their targets";
}

// 2. Random stalls on both sides, random reloads and resets between frames.
TYPED_TEST(Stress, RandomStallsAndReloadsLoseDuplicateOrReorderNothing) {
  this->start();
  const quant::LaidOutNetwork alt = quant::read_network(TypeParam::kAltDir);
  ASSERT_EQ(
      quant::verilator_parameter_file(quant::rtl_parameters(alt.q, alt.lanes, ""), {}),
      quant::verilator_parameter_file(quant::rtl_parameters(this->net_, this->lanes_, ""), {}))
      << "the variant network needs other parameters";
  const std::vector<const quant::QuantizedNetwork*> nets = {&this->net_, &alt.q};
  const stress::FrameSource sources[] = {{this->net_, kSeed + 1}, {alt.q, kSeed + 2}};
  this->words_ = {quant::load_words(this->net_, this->lanes_), quant::load_words(alt.q, alt.lanes)};
  sim::Rng rng(kSeed, 0x5354414c4cULL);  // "STALL"
  stress::Tally tally;
  StallRun run;
  std::vector<Expected> e;
  for (long blk = 0; blk * kBlockFrames < kStallFrames && !this->HasFailure(); ++blk) {
    const long frames = std::min(kBlockFrames, kStallFrames - blk * kBlockFrames);
    const Block b = this->block(sources[run.net], blk, frames, nets, &e);
    tally.add(b, e[static_cast<std::size_t>(run.net)]);
    for (std::size_t s = 0; s < b.segments.size() && !this->HasFailure(); ++s) {
      const double u = rng.uniform();  // then: 5% reset, 10% reload idle, 10% in flight
      const Then then = u < 0.05   ? Then::kReset
                        : u < 0.15 ? Then::kReloadIdle
                        : u < 0.25 ? Then::kReloadInFlight
                                   : Then::kNothing;
      const int next = then == Then::kReloadIdle || then == Then::kReloadInFlight
                           ? (rng() % 3 != 0 ? 1 - run.net : run.net)  // 2/3 to the other
                           : run.net;
      this->stall_segment(b, s, blk, e[static_cast<std::size_t>(run.net)], then, next, rng, &run);
    }
  }
  this->expect_idle(2 * this->latency());
  EXPECT_EQ(run.flag_errors, 0);
  std::cout << TypeParam::kName << ": " << tally.summary() << "; " << run.summary() << "\n";
  EXPECT_EQ(tally.frames, kStallFrames);
  EXPECT_EQ(run.zernikes, kStallFrames * this->n_out_);
  EXPECT_GT(run.reloads_in_flight, 0);
  EXPECT_GT(run.reloads_idle, 0);
  EXPECT_GT(run.switches, 0);
  EXPECT_GT(run.resets, 0);
  EXPECT_GT(run.input_stalls, 0) << "the input was never back-pressured";
  EXPECT_GT(run.output_stalls, 0);
}

}  // namespace
}  // namespace carmen::testbench
