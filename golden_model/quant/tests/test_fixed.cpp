#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <tuple>
#include <vector>

#include "../src/narrowing.h"
#include "carmen/quant/fixed.h"

namespace carmen::quant {
namespace {

Format fmt(bool s, int w, int i, Quant q, Overflow o = Overflow::kWrap) {
  return Format{s, w, i, q, o};
}

/// Converts a double that is exactly representable with 8 fractional bits.
double q8(double x, const Format& f) {
  return to_double(convert(static_cast<std::int64_t>(std::ldexp(x, 8)), 8, f), f);
}

TEST(Fixed, RoundingModesOnHandWorkedTies) {
  // To integers (ap_fixed<8,8>): +-2.5, +-3.5 are ties, +-2.25 and +-2.75 are not.
  struct Case {
    Quant q;
    double in, out;
  };
  const std::vector<Case> cases = {
      {Quant::kTrn, 2.75, 2},      {Quant::kTrn, -2.25, -3},      {Quant::kTrn, -2.0, -2},
      {Quant::kTrnZero, 2.75, 2},  {Quant::kTrnZero, -2.75, -2},  {Quant::kTrnZero, -3.0, -3},
      {Quant::kRnd, 2.5, 3},       {Quant::kRnd, -2.5, -2},       {Quant::kRnd, -2.75, -3},
      {Quant::kRndZero, 2.5, 2},   {Quant::kRndZero, -2.5, -2},   {Quant::kRndZero, 2.75, 3},
      {Quant::kRndInf, 2.5, 3},    {Quant::kRndInf, -2.5, -3},    {Quant::kRndInf, -2.25, -2},
      {Quant::kRndMinInf, 2.5, 2}, {Quant::kRndMinInf, -2.5, -3}, {Quant::kRndMinInf, 2.75, 3},
      {Quant::kRndConv, 2.5, 2},   {Quant::kRndConv, 3.5, 4},     {Quant::kRndConv, -2.5, -2},
      {Quant::kRndConv, -3.5, -4}, {Quant::kRndConv, 2.25, 2},    {Quant::kRndConv, -2.75, -3},
  };
  for (const auto& c : cases)
    EXPECT_EQ(q8(c.in, fmt(true, 8, 8, c.q)), c.out) << to_string(c.q) << " of " << c.in;
}

TEST(Fixed, OverflowModesAtTheLimits) {
  // ap_fixed<4,4>: raw range [-8, 7].
  EXPECT_EQ(q8(9.0, fmt(true, 4, 4, Quant::kTrn, Overflow::kWrap)), -7);  // 9 - 16
  EXPECT_EQ(q8(-9.0, fmt(true, 4, 4, Quant::kTrn, Overflow::kWrap)), 7);  // -9 + 16
  EXPECT_EQ(q8(9.0, fmt(true, 4, 4, Quant::kTrn, Overflow::kSat)), 7);
  EXPECT_EQ(q8(-9.0, fmt(true, 4, 4, Quant::kTrn, Overflow::kSat)), -8);
  EXPECT_EQ(q8(-9.0, fmt(true, 4, 4, Quant::kTrn, Overflow::kSatSym)), -7);
  EXPECT_EQ(q8(-8.0, fmt(true, 4, 4, Quant::kTrn, Overflow::kSatSym)), -8);  // in range: kept
  EXPECT_EQ(q8(9.0, fmt(true, 4, 4, Quant::kTrn, Overflow::kSatZero)), 0);
  EXPECT_EQ(q8(7.0, fmt(true, 4, 4, Quant::kTrn, Overflow::kSatZero)), 7);
  // Rounding can be what overflows: 7.5 rounds to 8, beyond ap_fixed<4,4>'s 7.
  bool ovf = false;
  const Format f = fmt(true, 4, 4, Quant::kRnd, Overflow::kSat);
  EXPECT_EQ(to_double(convert(static_cast<std::int64_t>(7.5 * 256), 8, f, &ovf), f), 7);
  EXPECT_TRUE(ovf);
  // Unsigned: ap_ufixed<4,4> holds [0, 15]; negative values overflow.
  EXPECT_EQ(q8(-1.0, fmt(false, 4, 4, Quant::kTrn, Overflow::kWrap)), 15);
  EXPECT_EQ(q8(-1.0, fmt(false, 4, 4, Quant::kTrn, Overflow::kSat)), 0);
  EXPECT_EQ(q8(17.0, fmt(false, 4, 4, Quant::kTrn, Overflow::kSatSym)), 15);
}

TEST(Fixed, FormatsWithFractionalAndNegativeIntegerBits) {
  // ap_fixed<8,2>: LSB 1/64, range [-2, 2 - 1/64].
  const Format a = fmt(true, 8, 2, Quant::kRndConv, Overflow::kSat);
  EXPECT_EQ(a.lsb(), 1.0 / 64);
  EXPECT_EQ(to_double(a.raw_max(), a), 2.0 - 1.0 / 64);
  EXPECT_EQ(to_double(from_double(3.0, a), a), 2.0 - 1.0 / 64);
  EXPECT_EQ(to_double(from_double(0.1, a), a), 6.0 / 64);  // 6.4 LSB -> 6
  // ap_ufixed<4,-2>: LSB 2^-6, range [0, 15/64].
  const Format b = fmt(false, 4, -2, Quant::kRnd, Overflow::kSat);
  EXPECT_EQ(to_double(from_double(0.1, b), b), 6.0 / 64);
  EXPECT_EQ(to_double(from_double(1.0, b), b), 15.0 / 64);
  EXPECT_EQ(a.name(), "ap_fixed<8,2,AP_RND_CONV,AP_SAT>");
}

TEST(Fixed, FromDoubleIsExactAndRejectsNan) {
  const Format f = fmt(true, 40, 10, Quant::kTrn, Overflow::kSat);
  const double x = 123.456789;
  EXPECT_EQ(from_double(x, f), static_cast<std::int64_t>(std::floor(std::ldexp(x, 30))));
  EXPECT_EQ(from_double(-x, f), static_cast<std::int64_t>(std::floor(std::ldexp(-x, 30))));
  EXPECT_EQ(from_double(1e300, f), f.raw_max());
  EXPECT_EQ(from_double(-1e300, f), f.raw_min());
  EXPECT_EQ(from_double(1e-300, f), 0);
  EXPECT_EQ(from_double(-1e-300, f), -1);  // floor of a tiny negative value
  EXPECT_THROW(from_double(std::nan(""), f), std::invalid_argument);
}

TEST(Fixed, ParsesTheVendorSpelling) {
  const Format a = parse_format("ap_fixed<16,3,AP_RND_CONV,AP_SAT>");
  EXPECT_TRUE(a.is_signed);
  EXPECT_EQ(a.width, 16);
  EXPECT_EQ(a.int_bits, 3);
  EXPECT_EQ(a.quant, Quant::kRndConv);
  EXPECT_EQ(a.overflow, Overflow::kSat);
  EXPECT_EQ(parse_format(a.name()).name(), a.name());
  const Format b = parse_format("ap_ufixed<8, -2>");
  EXPECT_FALSE(b.is_signed);
  EXPECT_EQ(b.int_bits, -2);
  EXPECT_EQ(b.quant, Quant::kTrn);  // ap_fixed's defaults
  EXPECT_EQ(b.overflow, Overflow::kWrap);
  bool is_auto = false;
  EXPECT_EQ(parse_format("ap_fixed<16,auto,AP_RND>", true, &is_auto).width, 16);
  EXPECT_TRUE(is_auto);
  EXPECT_THROW(parse_format("ap_fixed<16,auto>"), std::invalid_argument);
  EXPECT_THROW(parse_format("ap_int<16>"), std::invalid_argument);
  EXPECT_THROW(parse_format("ap_fixed<16,3,AP_ROUND>"), std::invalid_argument);
  EXPECT_THROW(parse_format("ap_fixed<99,3>"), std::invalid_argument);
}

/// An independent definition with doubles (exact for these small widths): the quantised value
/// by floor/ceil and the tie rules, then the overflow rules.
double reference(double v_lsb, const Format& f) {
  const double fl = std::floor(v_lsb), frac = v_lsb - fl;
  double q = fl;
  const bool tie = frac == 0.5, neg = v_lsb < 0;
  switch (f.quant) {
    case Quant::kTrn:
      q = fl;
      break;
    case Quant::kTrnZero:
      q = std::trunc(v_lsb);
      break;
    case Quant::kRnd:
      q = frac > 0.5 || tie ? fl + 1 : fl;
      break;
    case Quant::kRndZero:
      q = frac > 0.5 || (tie && neg) ? fl + 1 : fl;
      break;
    case Quant::kRndInf:
      q = frac > 0.5 || (tie && !neg) ? fl + 1 : fl;
      break;
    case Quant::kRndMinInf:
      q = frac > 0.5 ? fl + 1 : fl;
      break;
    case Quant::kRndConv:
      q = frac > 0.5 || (tie && std::fmod(std::fabs(fl), 2.0) == 1.0) ? fl + 1 : fl;
      break;
  }
  const double lo = static_cast<double>(f.raw_min()), hi = static_cast<double>(f.raw_max());
  if (q >= lo && q <= hi) return q;
  switch (f.overflow) {
    case Overflow::kSat:
      return q < lo ? lo : hi;
    case Overflow::kSatZero:
      return 0;
    case Overflow::kSatSym:
      return f.is_signed ? (q < lo ? -hi : hi) : (q < lo ? lo : hi);
    case Overflow::kWrap: {
      const double mod = std::ldexp(1.0, f.width);
      double w = std::fmod(q, mod);
      if (w < 0) w += mod;
      if (f.is_signed && w > hi) w -= mod;
      return w;
    }
  }
  return q;
}

TEST(Fixed, ExhaustiveSmallWidthsAgainstTheDoubleDefinition) {
  // Every raw value of a 12-bit source with 6 fractional bits, into every target of width
  // 1..8, integer bits -2..W+2, signed and unsigned, every Q and every O.
  const std::vector<Quant> qs = {Quant::kTrn,    Quant::kTrnZero,   Quant::kRnd,    Quant::kRndZero,
                                 Quant::kRndInf, Quant::kRndMinInf, Quant::kRndConv};
  const std::vector<Overflow> os = {Overflow::kWrap, Overflow::kSat, Overflow::kSatZero,
                                    Overflow::kSatSym};
  long checked = 0;
  for (int w = 1; w <= 8; ++w)
    for (int i = -2; i <= w + 2; ++i)
      for (bool s : {true, false})
        for (Quant q : qs)
          for (Overflow o : os) {
            const Format f{s, w, i, q, o};
            for (std::int64_t raw = -2048; raw < 2048; ++raw) {
              const double v_lsb = std::ldexp(static_cast<double>(raw), f.frac_bits() - 6);
              const double want = reference(v_lsb, f);
              const auto got = convert(raw, 6, f);
              if (static_cast<double>(got) != want) {
                FAIL() << f.name() << " of raw " << raw << " (frac 6): got " << got
                       << ", the definition gives " << want;
              }
              ++checked;
            }
          }
  EXPECT_GT(checked, 1000000);
}

TEST(Fixed, InlineNarrowingGivesConvertsIntegers) {
  // detail::Narrowing (reference_batch's inline narrowing) against convert() on every mode pair,
  // signedness, widths from 1 to 62, shifts from -70 to 70 (its 64-bit steps and its fallbacks)
  // and raws of every size, ties and the 64-bit extremes included.
  std::mt19937_64 rng(7);
  const std::vector<Quant> quants = {Quant::kTrn,     Quant::kTrnZero, Quant::kRnd,
                                     Quant::kRndZero, Quant::kRndInf,  Quant::kRndMinInf,
                                     Quant::kRndConv};
  const std::vector<Overflow> overflows = {Overflow::kWrap, Overflow::kSat, Overflow::kSatZero,
                                           Overflow::kSatSym};
  long checked = 0;
  for (int round = 0; round < 400; ++round) {
    const int width = 1 + static_cast<int>(rng() % 62);
    const int shift = static_cast<int>(rng() % 141) - 70;
    for (const Quant q : quants)
      for (const Overflow o : overflows)
        for (const bool is_signed : {true, false}) {
          const Format to{is_signed, width, width - 8, q, o};
          const int from_frac = to.frac_bits() - shift;
          const detail::Narrowing narrowing(from_frac, to);
          for (int k = 0; k < 40; ++k) {
            const int bits = 1 + static_cast<int>(rng() % 63);  // |raw| below 2^bits
            std::int64_t raw = static_cast<std::int64_t>(rng() >> (64 - bits));
            if (k % 2) raw = -raw;
            if (k == 0) raw = INT64_MIN;
            if (k == 1) raw = INT64_MAX;
            if (k == 2 && shift < 0 && -shift < 62) raw = std::int64_t{3} << (-shift - 1);  // a tie
            if (k == 3 && shift < 0 && -shift < 62) raw = -(std::int64_t{5} << (-shift - 1));
            bool o1 = false, o2 = false;
            const std::int64_t want = convert(raw, from_frac, to, &o1);
            ASSERT_EQ(narrowing(raw, &o2), want)
                << "raw " << raw << " from fraction " << from_frac << " to " << to.name();
            ASSERT_EQ(o2, o1) << "overflow flag, raw " << raw << " to " << to.name();
            ++checked;
          }
        }
  }
  EXPECT_EQ(checked, 400L * 7 * 4 * 2 * 40);
}

}  // namespace
}  // namespace carmen::quant
