// The kernel as an HLS flow compiles it: C++14, -Wall -Wextra -Werror, only hls/'s own headers
// and the generated configuration. One frame through the synthesis top (hls/src/carmen_top.cpp):
// 27 Zernikes, the last flagged, and the same as the layer functions give.
#include <gtest/gtest.h>

#include "carmen_hls/carmen_top.h"

namespace {

typedef carmen_net Cfg;

TEST(HlsKernelCxx14, TheSynthesisTopStreamsOneFrameAsTheLayersComputeIt) {
  static_assert(__cplusplus == 201402L, "this bench must be compiled as C++14");
  hls::stream<carmen_hls::axis_beat<Cfg::input_t> > in;
  hls::stream<carmen_hls::axis_beat<Cfg::output_t> > out;
  Cfg::input_t x[Cfg::n_in];
  for (int i = 0; i < Cfg::n_in; ++i) {
    x[i] = 0.01 * (i % 41 - 20);
    carmen_hls::axis_beat<Cfg::input_t> beat;
    beat.data = x[i];
    beat.last = i == Cfg::n_in - 1;
    in.write(beat);
  }
  carmen_top(in, out);
  Cfg::act_out_t h[Cfg::n_hidden];
  Cfg::output_t z[Cfg::n_out];
  carmen_hls::dense_sigmoid<Cfg::input_t, Cfg::act_out_t, Cfg>(x, carmen_net_w1, carmen_net_b1,
                                                               carmen_net_sigmoid, h);
  carmen_hls::dense_output<Cfg::act_out_t, Cfg::output_t, Cfg>(h, carmen_net_w2, carmen_net_b2, z);
  for (int m = 0; m < Cfg::n_out; ++m) {
    ASSERT_FALSE(out.empty());
    const carmen_hls::axis_beat<Cfg::output_t> beat = out.read();
    EXPECT_EQ(beat.data, z[m]) << "mode " << m;
    EXPECT_EQ(beat.last, m == Cfg::n_out - 1) << "mode " << m;
  }
  EXPECT_TRUE(out.empty());
}

}  // namespace
