#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "carmen/quant/network.h"
#include "test_nets.h"

namespace carmen::quant {
namespace {

/// Precisions the bit-exactness test runs through: the default, every sigmoid method, narrow
/// formats and accumulators that drop product bits.
struct PrecisionCase {
  const char* name;
  Precision p;
  SumArithmetic layer1, layer2;  ///< what reference_batch's sums must run in
};

Precision with(std::function<void(Precision&)> edit) {
  Precision p;
  edit(p);
  return p;
}

const PrecisionCase kPrecisions[] = {
    {"default", Precision{}, SumArithmetic::kDouble, SumArithmetic::kDouble},
    {"interp", with([](Precision& p) {
       p.sigmoid = {SigmoidMethod::kInterp, 256, 3};
     }),
     SumArithmetic::kDouble, SumArithmetic::kDouble},
    {"plan", with([](Precision& p) {
       p.sigmoid = {SigmoidMethod::kPlan, 2, 3};
     }),
     SumArithmetic::kDouble, SumArithmetic::kDouble},
    {"narrow", with([](Precision& p) {
       p.input = Format{true, 10, 3, Quant::kRnd, Overflow::kSat};
       p.w1.width = p.w2.width = 9;
       p.act_in = Format{true, 11, 5, Quant::kTrn, Overflow::kSatSym};
       p.act_out = Format{false, 8, 0, Quant::kRndInf, Overflow::kSat};
       p.output = Format{true, 12, 12, Quant::kRndZero, Overflow::kSat};
       p.sigmoid = {SigmoidMethod::kTable, 64, 3};
     }),
     SumArithmetic::kInt16, SumArithmetic::kInt16},
    {"dropped_products", with([](Precision& p) {
       p.acc1_width = 24;
       p.acc2_width = 20;
       p.sigmoid = {SigmoidMethod::kInterp, 128, 3};
     }),
     SumArithmetic::kInt32, SumArithmetic::kInt32},
    // configs/precision/default.yaml's shape: the shipped formats' arithmetic.
    {"shipped", with([](Precision& p) {
       p.input = Format{true, 10, 3, Quant::kRndConv, Overflow::kSat};
       p.w1.width = p.w2.width = 12;
       p.act_in = Format{true, 11, 4, Quant::kRndConv, Overflow::kSat};
       p.act_out = Format{false, 7, 0, Quant::kRndConv, Overflow::kSat};
       p.output = Format{true, 12, 14, Quant::kRndConv, Overflow::kSat};
       p.acc2_width = 22;
       p.sigmoid = {SigmoidMethod::kTable, 256, 3};
     }),
     SumArithmetic::kInt16, SumArithmetic::kInt32},
    // Products wider than 32 bits, truncated: 64-bit loops; a wrapping output.
    {"wide_dropped", with([](Precision& p) {
       p.input = Format{true, 24, 3, Quant::kRndConv, Overflow::kSat};
       p.w1.width = 24;
       p.act_in = Format{true, 20, 5, Quant::kRndMinInf, Overflow::kSatZero};
       p.output = Format{true, 10, 10, Quant::kTrnZero, Overflow::kWrap};
       p.acc1_width = 40;
     }),
     SumArithmetic::kInt64, SumArithmetic::kDouble},
};

class BitExact : public ::testing::TestWithParam<PrecisionCase> {};

TEST_P(BitExact, BatchedEqualsTheScalarOracle) {
  const QuantizedNetwork q = quantize(test_network(1), GetParam().p);
  EXPECT_EQ(sum_arithmetic(q, 1), GetParam().layer1);
  EXPECT_EQ(sum_arithmetic(q, 2), GetParam().layer2);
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
  // A batch too small for the activation table (single saturating frames) takes the other path.
  for (Eigen::Index k = 2000; k < 2004; ++k) {
    const RawMatrix one = reference_batch(q, in.middleCols(k, 1));
    for (int m = 0; m < 27; ++m)
      ASSERT_EQ(one(m, 0), batch(m, k)) << "frame " << k << " mode " << m;
  }
}

INSTANTIATE_TEST_SUITE_P(Precisions, BitExact, ::testing::ValuesIn(kPrecisions),
                         [](const auto& c) { return std::string(c.param.name); });

TEST(IntegerReference, BatchRefusesInputsOutsideTheInputFormat) {
  const QuantizedNetwork q = quantize(test_network(1), kPrecisions[5].p);
  RawMatrix in = RawMatrix::Zero(216, 3);
  EXPECT_NO_THROW(reference_batch(q, in));
  in(7, 2) = q.precision.input.raw_max() + 1;
  EXPECT_THROW(reference_batch(q, in), std::invalid_argument);
  in(7, 2) = q.precision.input.raw_min() - 1;
  EXPECT_THROW(reference_batch(q, in), std::invalid_argument);
  EXPECT_THROW(reference_batch(q, RawMatrix::Zero(215, 3)), std::invalid_argument);
  EXPECT_THROW(sum_arithmetic(q, 3), std::invalid_argument);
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
  p.auto_int.w1 = false;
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
  // Split by input: 3 inputs over 2 lanes, G = 2 groups; lane 0 holds inputs 0, 2, lane 1
  // input 1 and one padding input, output after output.
  const std::vector<RawVector> in = input_banks(w, 2);
  ASSERT_EQ(in.size(), 2u);
  ASSERT_EQ(in[0].size(), 10);
  EXPECT_EQ(in[0](0), 0);           // W[0][0]
  EXPECT_EQ(in[0](1), 2);           // W[0][2]
  EXPECT_EQ(in[1](0), 1);           // W[0][1]
  EXPECT_EQ(in[1](1), 0);           // padding
  EXPECT_EQ(in[0](2 * 4 + 1), 42);  // W[4][2]
  EXPECT_EQ(in[1](2 * 3), 31);      // W[3][1]
  EXPECT_THROW(input_banks(w, 4), std::invalid_argument);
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

double logistic(double x) { return 1.0 / (1.0 + std::exp(-x)); }

/// Largest |h(u) - sigmoid(u)| over every act_in value, and that every u < 0 obeys the symmetry.
double method_error(const QuantizedNetwork& q) {
  const Format& a = q.precision.act_in;
  const std::int64_t one = std::int64_t{1} << q.precision.act_out.frac_bits();
  double worst = 0.0;
  for (std::int64_t u = a.raw_min(); u <= a.raw_max(); ++u) {
    const std::int64_t h = sigmoid_raw(q, u);
    if (u < 0) {
      EXPECT_EQ(h, one - sigmoid_raw(q, -u)) << "u raw " << u;
    }
    worst =
        std::max(worst, std::fabs(to_double(h, q.precision.act_out) - logistic(to_double(u, a))));
  }
  EXPECT_DOUBLE_EQ(worst, sigmoid_max_error(q));
  return worst;
}

TEST(Sigmoid, InterpolatedTableErrorIsWithinItsBound) {
  // Linear interpolation between exact samples errs by at most step^2 max|sigmoid''| / 8
  // (max |sigmoid''| = 1 / (6 sqrt 3)); rounded entries and the rounded product add at most
  // one act_out LSB; beyond the range the last entry misses by sigmoid(-range).
  for (int size : {64, 256, 1024}) {
    Precision p;
    p.sigmoid = {SigmoidMethod::kInterp, size, 3};
    const QuantizedNetwork q = quantize(test_network(7), p);
    ASSERT_EQ(q.sigmoid.size(), size + 1);
    const double step = 8.0 / size, lsb = q.precision.act_out.lsb();
    const double bound = std::max(step * step / (6.0 * std::sqrt(3.0)) / 8.0, logistic(-8.0)) + lsb;
    const double e = method_error(q);
    EXPECT_LE(e, bound) << size << " entries";
    EXPECT_GT(e, 0.25 * bound) << size << " entries: the bound should be nearly tight";
  }
}

TEST(Sigmoid, PlanMatchesHandWorkedValuesAndItsPublishedError) {
  Precision p;
  p.sigmoid.method = SigmoidMethod::kPlan;
  const QuantizedNetwork q = quantize(test_network(7), p);
  EXPECT_EQ(q.sigmoid.size(), 0);  // no table
  const int fi = q.precision.act_in.frac_bits();
  auto at = [&](double u) {
    return to_double(sigmoid_raw(q, from_double(u, q.precision.act_in)), q.precision.act_out);
  };
  // Segments: 0.25|u| + 0.5 below 1, 0.125|u| + 0.625 below 2.375, |u|/32 + 0.84375 below 5.
  EXPECT_DOUBLE_EQ(at(0.0), 0.5);
  EXPECT_DOUBLE_EQ(at(0.5), 0.625);
  EXPECT_DOUBLE_EQ(at(1.0), 0.75);
  EXPECT_DOUBLE_EQ(at(2.0), 0.875);
  EXPECT_DOUBLE_EQ(at(2.375), 0.91796875);
  EXPECT_DOUBLE_EQ(at(-1.0), 0.25);
  EXPECT_DOUBLE_EQ(at(4.0), 0.96875);
  // |u| >= 5 is 1, saturated to act_out's largest value 1 - 2^-16.
  EXPECT_DOUBLE_EQ(at(6.0), 1.0 - std::ldexp(1.0, -16));
  EXPECT_GE(fi, 3);
  // Amin et al. (1997) give a maximum error of 0.0189 (at |u| = 1); act_out rounding adds half
  // an LSB.
  const double e = method_error(q);
  EXPECT_LE(e, 0.01895 + q.precision.act_out.lsb() / 2);
  EXPECT_GT(e, 0.0189);
}

TEST(Quantize, AutoIntegerBitsOfDataTensorsComeFromCalibrationWithHeadroom) {
  const recon::Mlp net = test_network(8);
  Precision p;
  p.auto_int.input = p.auto_int.act_in = p.auto_int.output = true;
  EXPECT_THROW(quantize(net, p), std::invalid_argument);  // no calibration frames
  const Eigen::MatrixXf cal = slopes(500, 0.2, 9);
  for (int headroom : {0, 1, 2}) {
    p.auto_int.headroom_bits = headroom;
    const QuantizedNetwork q = quantize(net, p, &cal);
    // The input: the fewest integer bits holding 2^headroom max|slope| (0.2 rms: max ~0.8).
    const double xmax = std::ldexp(cal.cwiseAbs().maxCoeff(), headroom);
    const Format& in = q.precision.input;
    EXPECT_LE(xmax, to_double(in.raw_max(), in));
    Format one_less = in;
    --one_less.int_bits;
    EXPECT_GT(xmax, to_double(one_less.raw_max(), one_less)) << "headroom " << headroom;
    // More headroom, more integer bits (one each: the max is not near a power of two here).
    if (headroom > 0) {
      p.auto_int.headroom_bits = headroom - 1;
      EXPECT_EQ(quantize(net, p, &cal).precision.input.int_bits + 1, in.int_bits);
    }
  }
  Eigen::MatrixXf bad = cal;
  bad(3, 7) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(quantize(net, p, &bad), std::invalid_argument);
}

TEST(Quantize, NarrowAccumulatorDropsProductBitsAndStaysProvenFree) {
  const recon::Mlp net = test_network(10);
  Precision p;
  const QuantizedNetwork exact = quantize(net, p);
  EXPECT_EQ(exact.acc1_drop, 0);
  p.acc1_width = exact.acc1.width - 6;
  const QuantizedNetwork q = quantize(net, p);
  EXPECT_EQ(q.acc1.width, p.acc1_width);
  EXPECT_GE(q.acc1_drop, 6);
  EXPECT_EQ(q.acc1.frac_bits(), exact.acc1.frac_bits() - q.acc1_drop);
  EXPECT_LT(q.acc1_bound, std::int64_t{1} << (q.acc1.width - 1));
  // Worst-case inputs (each at the input's extreme with the sign of its weight) reach close to
  // the bound but never past it.
  for (int j = 0; j < 216; j += 43) {
    std::int64_t acc = q.b1_raw(j);
    for (int i = 0; i < 216; ++i) {
      const std::int64_t x =
          q.w1(j, i) < 0 ? q.precision.input.raw_min() : q.precision.input.raw_max();
      acc += (q.w1(j, i) * x) >> q.acc1_drop;
    }
    EXPECT_LE(std::abs(acc), q.acc1_bound) << "neuron " << j;
  }
  EXPECT_THROW(
      [&] {
        Precision tiny;
        tiny.acc2_width = 3;
        quantize(net, tiny);
      }(),
      std::invalid_argument);
}

}  // namespace
}  // namespace carmen::quant
