#include <gtest/gtest.h>

#include <cmath>

#include "carmen/quant/network.h"
#include "carmen/sim/rng.h"

namespace carmen::quant {
namespace {

/// A CARMEN-shaped network with realistic scaling: slopes ~0.2 arcsec rms, outputs ~180 nm.
recon::Mlp test_network(std::uint64_t seed) {
  recon::Mlp net(216, 216, 27, seed);
  sim::Rng rng(seed, 9);
  for (Eigen::Index i = 0; i < net.b1.size(); ++i)
    net.b1(i) = static_cast<float>(0.3 * rng.normal());
  net.scaling.in_scale.setConstant(5.0f);
  net.scaling.out_scale = 1.0f / 180.0f;
  return net;
}

Eigen::MatrixXf slopes(int n, double rms, std::uint64_t seed) {
  sim::Rng rng(seed, 10);
  Eigen::MatrixXf x(216, n);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = static_cast<float>(rms * rng.normal());
  return x;
}

TEST(IntegerReference, BatchedEqualsTheScalarOracleBitForBit) {
  const QuantizedNetwork q = quantize(test_network(1), Precision{});
  // 2000 ordinary frames and 1000 that saturate the input (10 arcsec rms, range +-4) and the
  // sigmoid input.
  Eigen::MatrixXf x(216, 3000);
  x.leftCols(2000) = slopes(2000, 0.2, 2);
  x.rightCols(1000) = slopes(1000, 10.0, 3);
  Counters cin;
  const RawMatrix in = quantize_inputs(q, x, &cin);
  EXPECT_GT(cin.input, 0);
  Counters cb, cs;
  const RawMatrix batch = reference_batch(q, in, &cb);
  for (Eigen::Index k = 0; k < in.cols(); ++k) {
    std::vector<std::int64_t> out(27);
    reference_frame(q, in.col(k).data(), out.data(), &cs);
    for (int m = 0; m < 27; ++m)
      ASSERT_EQ(batch(m, k), out[m])
          << std::hex << "frame " << std::dec << k << " mode " << m << ": batch 0x" << std::hex
          << batch(m, k) << ", oracle 0x" << out[m];
  }
  EXPECT_EQ(cb.act_in, cs.act_in);
  EXPECT_EQ(cb.output, cs.output);
  EXPECT_GT(cb.act_in, 0);  // the saturating frames did saturate the sigmoid input
}

TEST(IntegerReference, AgreesWithTheFloatNetworkWithinTheDerivedBound) {
  // Error propagation for inputs inside the input range, per hidden unit j and output m:
  //   du_j  <= sum_i |W1_ji| e_x + sum_i |dW1_ji| |x_i| + |db1_j| + e_u     (e = half an LSB)
  //   dh_j  <= du_j / 4 + table_j + e_h   (sigmoid' <= 1/4; table: step/8 from the bin centre)
  //   dz_m  <= sum_j |W2_mj| dh_j + sum_j |dW2_mj| + |db2_m| + e_z
  const recon::Mlp net = test_network(4);
  const recon::Mlp f = net.folded();
  const Precision p;
  const QuantizedNetwork q = quantize(net, p);
  const Eigen::MatrixXf x = slopes(2000, 0.2, 5);
  const Eigen::MatrixXd zq = output_nm(q, reference_batch(q, quantize_inputs(q, x)));
  const Eigen::MatrixXd zf = net.predict(x).cast<double>();
  const double e_x = q.precision.input.lsb() / 2, e_u = q.precision.act_in.lsb() / 2;
  const double e_h = q.precision.act_out.lsb() / 2, e_z = q.precision.output.lsb() / 2;
  const double step = std::ldexp(1.0, p.sigmoid.range_log2) / p.sigmoid.size;
  const Eigen::MatrixXd dw1 =
      (q.w1.cast<double>() * q.precision.w1.lsb() - f.w1.cast<double>()).cwiseAbs();
  const Eigen::MatrixXd dw2 =
      (q.w2.cast<double>() * q.precision.w2.lsb() - f.w2.cast<double>()).cwiseAbs();
  const double xmax = x.cwiseAbs().maxCoeff();
  const Eigen::VectorXd du = f.w1.cast<double>().cwiseAbs().rowwise().sum() * e_x +
                             dw1.rowwise().sum() * xmax +
                             Eigen::VectorXd::Constant(216, q.b1.lsb() / 2 + e_u);
  const Eigen::VectorXd dh = du / 4.0 + Eigen::VectorXd::Constant(216, step / 8 + e_h);
  const Eigen::VectorXd bound = f.w2.cast<double>().cwiseAbs() * dh + dw2.rowwise().sum() +
                                Eigen::VectorXd::Constant(27, q.b2.lsb() / 2 + e_z);
  for (int m = 0; m < 27; ++m) {
    const double worst = (zq.row(m) - zf.row(m)).cwiseAbs().maxCoeff();
    EXPECT_LE(worst, bound(m)) << "mode " << m;
  }
  // The bound is not vacuous: well below the outputs' own rms.
  EXPECT_LT(bound.maxCoeff(), 0.2 * std::sqrt(zf.squaredNorm() / static_cast<double>(zf.size())));
}

TEST(IntegerReference, AccumulatorProofRejectsWeightsThatCouldOverflow) {
  Precision p;
  p.input = Format{true, 40, 8, Quant::kRndConv, Overflow::kSat};
  p.w1 = Format{true, 40, 20, Quant::kRndConv, Overflow::kSat};
  p.auto_weight_int_bits = false;
  p.bias_width = 62;  // the biases fit: it is the accumulator that must be refused
  recon::Mlp net = test_network(6);
  net.w1.setConstant(4.0e5f);  // 216 x 2^39 (input) x ~2^38 (weight raws) >> 2^62
  try {
    quantize(net, p);
    FAIL() << "an overflowing accumulator was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("layer-1"), std::string::npos) << e.what();
  }
}

TEST(IntegerReference, WeightBanksFollowTheLaneLayout) {
  RawMatrix w(5, 3);
  for (Eigen::Index j = 0; j < 5; ++j)
    for (Eigen::Index i = 0; i < 3; ++i) w(j, i) = 10 * j + i;
  const std::vector<RawVector> banks = weight_banks(w, 2);  // 5 neurons over 2 lanes: 3 each
  ASSERT_EQ(banks.size(), 2u);
  ASSERT_EQ(banks[0].size(), 9);
  // Lane 0: neurons 0, 2, 4; lane 1: neurons 1, 3 and one padding neuron.
  EXPECT_EQ(banks[0](0), 0);
  EXPECT_EQ(banks[0](3 + 2), 22);
  EXPECT_EQ(banks[0](6 + 1), 41);
  EXPECT_EQ(banks[1](3 + 0), 30);
  EXPECT_EQ(banks[1](6 + 2), 0);
  EXPECT_THROW(weight_banks(w, 6), std::invalid_argument);
}

TEST(IntegerReference, SigmoidTableErrorIsWithinItsBound) {
  const QuantizedNetwork q = quantize(test_network(7), Precision{});
  const Format& a = q.precision.act_in;
  const double step = 8.0 / 1024, e_h = q.precision.act_out.lsb() / 2;
  double worst = 0.0;
  // Every act_in value with |u| < 8 (beyond, the table's last bin saturates by design).
  for (std::int64_t u = -(8LL << a.frac_bits()) + 1; u < (8LL << a.frac_bits()); u += 3) {
    // The contract's lookup, written out again here (independently of the oracle's code):
    // 1024 entries over [0, 8) is 128 per unit, so the index drops frac_bits - 7 bits.
    const std::int64_t mag = u < 0 ? -u : u;
    const std::int64_t idx = std::min<std::int64_t>(mag >> (a.frac_bits() - 7), 1023);
    const std::int64_t h = u < 0 ? (1LL << 16) - q.sigmoid(idx) : q.sigmoid(idx);
    const double x = to_double(u, a);
    worst =
        std::max(worst, std::fabs(to_double(h, q.precision.act_out) - 1.0 / (1.0 + std::exp(-x))));
  }
  EXPECT_LE(worst, step / 8 + e_h);
}

}  // namespace
}  // namespace carmen::quant
