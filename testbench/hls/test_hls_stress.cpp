// The long stress bench of the HLS data path (ctest label long): the synthesis top carmen_top
// (hls/src/carmen_top.cpp) and layer 1 (dense_sigmoid) in C simulation on kFrames stress frames
// of testbench/stress (extreme, saturating and boundary-exact frames, deterministic from kSeed),
// every Zernike, its last flag and every hidden activation against the golden integer
// reference, bit for bit; the reference is itself checked against its batched form. Built once
// per configuration, against the carmen_net.h of CARMEN_NET_DIR (as test_hls_csim.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <string>

#include "carmen/quant/manifest.h"
#include "carmen/quant/rom.h"
#include "carmen_hls/carmen_top.h"
#include "stress_frames.h"

namespace {

using namespace carmen;
typedef carmen_net Cfg;
using testbench::stress::Block;
using testbench::stress::Expected;

constexpr long kFrames = 100000;     ///< frames per configuration
constexpr long kBlockFrames = 1000;  ///< frames generated and checked at a time
constexpr std::uint64_t kSeed = 20260513;

/// Frame f of the block through the top and through layer 1; the first difference from the
/// reference in hex (layer, neuron or mode), or "".
std::string run_frame(const quant::QuantizedNetwork& q, const Block& b, const Expected& e, long f) {
  hls::stream<carmen_hls::axis_beat<Cfg::input_t> > s_in;
  hls::stream<carmen_hls::axis_beat<Cfg::output_t> > s_out;
  Cfg::input_t x[Cfg::n_in];
  for (int i = 0; i < Cfg::n_in; ++i) {
    carmen_hls::axis_beat<Cfg::input_t> beat;
    beat.data = x[i] = carmen_hls::from_raw<Cfg::input_t>(b.in(i, f));
    beat.last = i == Cfg::n_in - 1;
    s_in.write(beat);
  }
  carmen_top(s_in, s_out);
  if (!s_in.empty()) return "the top left slopes unread";
  const int out_w = q.precision.output.width, h_w = q.precision.act_out.width;
  for (int m = 0; m < Cfg::n_out; ++m) {
    if (s_out.empty()) return "only " + std::to_string(m) + " Zernikes";
    const carmen_hls::axis_beat<Cfg::output_t> beat = s_out.read();
    const std::int64_t got = carmen_hls::to_raw(beat.data);
    if (got != e.out(m, f) || beat.last != (m == Cfg::n_out - 1))
      return "mode " + std::to_string(m) + ": top 0x" + quant::to_hex(got, out_w) +
             (beat.last ? " (last)" : "") + ", reference 0x" + quant::to_hex(e.out(m, f), out_w);
  }
  if (!s_out.empty()) return "more than " + std::to_string(Cfg::n_out) + " Zernikes";
  Cfg::act_out_t h[Cfg::n_hidden];
  carmen_hls::dense_sigmoid<Cfg::input_t, Cfg::act_out_t, Cfg>(x, carmen_net_w1, carmen_net_b1,
                                                               carmen_net_sigmoid, h);
  for (int j = 0; j < Cfg::n_hidden; ++j)
    if (carmen_hls::to_raw(h[j]) != e.hidden(j, f))
      return "layer 1, neuron " + std::to_string(j) + ": C-sim 0x" +
             quant::to_hex(carmen_hls::to_raw(h[j]), h_w) + ", reference 0x" +
             quant::to_hex(e.hidden(j, f), h_w);
  return "";
}

TEST(HlsStress, TopAndLayer1BitExactOnStressFrames) {
  const quant::QuantizedNetwork q = quant::read_network(CARMEN_NET_DIR).q;
  const testbench::stress::FrameSource source(q, kSeed);
  testbench::stress::Tally tally;
  long bad = 0;
  for (long blk = 0; blk * kBlockFrames < kFrames; ++blk) {
    const Block b = source.block(blk, std::min(kBlockFrames, kFrames - blk * kBlockFrames));
    std::string fixed;
    const Expected e = testbench::stress::expect(q, b, &fixed);
    EXPECT_TRUE(fixed.empty()) << "fixed (seed " << kSeed << ", block " << blk << "): " << fixed;
    tally.add(b, e);
    for (long f = 0; f < b.in.cols(); ++f) {
      const std::string diff = run_frame(q, b, e, f);
      if (diff.empty()) continue;
      if (bad++ == 0)
        ADD_FAILURE() << "seed " << kSeed << " block " << blk << " frame " << f << " ("
                      << testbench::stress::name(b.kind[static_cast<std::size_t>(f)])
                      << "): " << diff;
    }
  }
  EXPECT_EQ(bad, 0) << "frames that differ";
  std::cout << CARMEN_NET_DIR << ": " << tally.summary() << "\n";
  EXPECT_EQ(tally.frames, kFrames);
  EXPECT_GT(tally.input_saturations, 0);
  EXPECT_GT(tally.act_in_saturations, 0);
  EXPECT_GT(tally.output_saturations, 0);
  EXPECT_GT(tally.act_flag_edges, 0) << "no act_in pair at the threshold";
  EXPECT_GT(tally.out_flag_edges, 0) << "no output pair at the threshold";
  EXPECT_LE(tally.misses, kFrames / 1000) << "the steered frames missed their targets";
}

}  // namespace
