// The HLS kernel (hls/include/carmen_hls/mlp.h) in C simulation against the golden integer
// reference, bit for bit. Built once per configuration: CARMEN_NET_DIR names a directory that
// `carmen quantize` wrote at build time, whose carmen_net.h this file includes and whose images
// the reference reads back (quant::read_network), so both sides see the same network.
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "carmen/quant/contract.h"
#include "carmen/quant/manifest.h"
#include "carmen/quant/vectors.h"
#include "carmen/sim/rng.h"
#include "carmen_hls/latency.h"
#include "carmen_hls/mlp.h"
#include "carmen_net.h"

namespace {

using namespace carmen;
typedef carmen_net Cfg;
typedef Cfg::input_t input_t;

/// 9,000 ordinary frames (0.2 arcsec rms) and 1,000 at 20 times that, which saturate the input
/// and the sigmoid input.
quant::RawMatrix test_frames(const quant::QuantizedNetwork& q, quant::Counters* c) {
  const int n = 10000, strong = 1000;
  sim::Rng rng(2026, 12);
  Eigen::MatrixXf x(q.n_in(), n);
  for (Eigen::Index k = 0; k < n; ++k)
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      x(i, k) = static_cast<float>((k >= n - strong ? 4.0 : 0.2) * rng.normal());
  return quant::quantize_inputs(q, x, c);
}

class HlsCsim : public ::testing::Test {
 protected:
  void SetUp() override { q_ = quant::read_network(CARMEN_NET_DIR).q; }
  quant::QuantizedNetwork q_;
};

TEST_F(HlsCsim, TheGeneratedConfigurationIsTheManifestsNetwork) {
  EXPECT_EQ(Cfg::n_in, q_.n_in());
  EXPECT_EQ(Cfg::n_hidden, q_.n_hidden());
  EXPECT_EQ(Cfg::n_out, q_.n_out());
  EXPECT_EQ(Cfg::acc1_drop, q_.acc1_drop);
  EXPECT_EQ(Cfg::sigmoid_method, quant::code(q_.precision.sigmoid.method));
  EXPECT_EQ(Cfg::acc2_drop, q_.acc2_drop);
  EXPECT_EQ(int(Cfg::acc1_t::width), q_.acc1.width);
  EXPECT_EQ(int(Cfg::acc2_t::width), q_.acc2.width);
  EXPECT_EQ(int(Cfg::output_t::width), q_.precision.output.width);
  EXPECT_EQ(int(Cfg::output_t::iwidth), q_.precision.output.int_bits);
}

TEST_F(HlsCsim, LayersAreBitExactWithTheIntegerReference) {
  quant::Counters c;
  const quant::RawMatrix in = test_frames(q_, &c);
  long act_saturations = 0;
  std::vector<std::int64_t> want_h(q_.n_hidden()), want_z(q_.n_out());
  for (Eigen::Index k = 0; k < in.cols(); ++k) {
    input_t x[Cfg::n_in];
    for (int i = 0; i < Cfg::n_in; ++i) x[i] = carmen_hls::from_raw<input_t>(in(i, k));
    Cfg::act_out_t h[Cfg::n_hidden];
    Cfg::output_t z[Cfg::n_out];
    carmen_hls::dense_sigmoid<Cfg::input_t, Cfg::act_out_t, Cfg>(x, carmen_net_w1, carmen_net_b1,
                                                                 carmen_net_sigmoid, h);
    carmen_hls::dense_output<Cfg::act_out_t, Cfg::output_t, Cfg>(h, carmen_net_w2, carmen_net_b2,
                                                                 z);
    quant::Counters fc;
    quant::reference_frame(q_, in.col(k).data(), want_z.data(), &fc, want_h.data());
    act_saturations += fc.act_in;
    for (int j = 0; j < Cfg::n_hidden; ++j)
      ASSERT_EQ(carmen_hls::to_raw(h[j]), want_h[j])
          << std::hex << "frame " << std::dec << k << ", layer 1, neuron " << j << ": C-sim 0x"
          << std::hex << carmen_hls::to_raw(h[j]) << ", reference 0x" << want_h[j];
    for (int m = 0; m < Cfg::n_out; ++m)
      ASSERT_EQ(carmen_hls::to_raw(z[m]), want_z[m])
          << std::hex << "frame " << std::dec << k << ", layer 2, mode " << m << ": C-sim 0x"
          << std::hex << carmen_hls::to_raw(z[m]) << ", reference 0x" << want_z[m];
  }
  EXPECT_GT(c.input, 0) << "no frame saturated the input";
  EXPECT_GT(act_saturations, 0) << "no frame saturated the sigmoid input";
}

TEST_F(HlsCsim, TheStreamingTopGivesTheReferenceOutputsFrameAfterFrame) {
  const quant::RawMatrix in = test_frames(q_, nullptr).leftCols(2000);
  const quant::RawMatrix want = quant::reference_batch(q_, in);
  hls::stream<carmen_hls::axis_beat<input_t> > s_in;
  hls::stream<carmen_hls::axis_beat<Cfg::output_t> > s_out;
  for (Eigen::Index k = 0; k < in.cols(); ++k) {
    for (int i = 0; i < Cfg::n_in; ++i) {
      carmen_hls::axis_beat<input_t> beat;
      beat.data = carmen_hls::from_raw<input_t>(in(i, k));
      beat.last = i == Cfg::n_in - 1;
      s_in.write(beat);
    }
    carmen_hls::carmen_mlp<Cfg>(s_in, s_out, carmen_net_w1, carmen_net_b1, carmen_net_sigmoid,
                                carmen_net_w2, carmen_net_b2);
    ASSERT_TRUE(s_in.empty()) << "frame " << k << ": the top left slopes unread";
    for (int m = 0; m < Cfg::n_out; ++m) {
      ASSERT_FALSE(s_out.empty()) << "frame " << k << ": only " << m << " Zernikes";
      const carmen_hls::axis_beat<Cfg::output_t> beat = s_out.read();
      ASSERT_EQ(carmen_hls::to_raw(beat.data), want(m, k))
          << std::hex << "frame " << std::dec << k << ", mode " << m << ": top 0x" << std::hex
          << carmen_hls::to_raw(beat.data) << ", reference 0x" << want(m, k);
      EXPECT_EQ(beat.last, m == Cfg::n_out - 1) << "frame " << k << ", mode " << m;
    }
    ASSERT_TRUE(s_out.empty()) << "frame " << k << ": more than " << Cfg::n_out << " Zernikes";
  }
}

// Vectors as `carmen vectors` writes them, read through quant::read_vectors (the reader of
// `carmen cosim --vectors`): the streaming top gives their outputs.
TEST_F(HlsCsim, TheTopReplaysCarmenVectors) {
  const quant::TestVectors v = quant::read_vectors(CARMEN_NET_VECTORS, q_);
  ASSERT_EQ(v.inputs.cols(), 300);
  hls::stream<carmen_hls::axis_beat<input_t> > s_in;
  hls::stream<carmen_hls::axis_beat<Cfg::output_t> > s_out;
  for (Eigen::Index k = 0; k < v.inputs.cols(); ++k) {
    for (int i = 0; i < Cfg::n_in; ++i) {
      carmen_hls::axis_beat<input_t> beat;
      beat.data = carmen_hls::from_raw<input_t>(v.inputs(i, k));
      beat.last = i == Cfg::n_in - 1;
      s_in.write(beat);
    }
    carmen_hls::carmen_mlp<Cfg>(s_in, s_out, carmen_net_w1, carmen_net_b1, carmen_net_sigmoid,
                                carmen_net_w2, carmen_net_b2);
    for (int m = 0; m < Cfg::n_out; ++m)
      ASSERT_EQ(carmen_hls::to_raw(s_out.read().data), v.outputs(m, k))
          << "frame " << k << ", mode " << m;
  }
}

}  // namespace
