// The RTL's ap_fixed narrowing (narrow() of rtl/carmen_narrow.svh, at 64 bits) against the
// golden model's quant::convert: every quantisation and overflow mode, signed and unsigned
// targets, narrowing and widening shifts (within its stated range at 64 bits: at most 62 bits
// dropped, |v| < 2^62), on random values of every magnitude and on every tie and range edge near
// them.
#include <gtest/gtest.h>
#include <verilated.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "Vcarmen_narrow_tb.h"
#include "carmen/quant/fixed.h"

namespace carmen::quant {
namespace {

__extension__ typedef __int128 i128;  // GCC/Clang: exact edges of 62-bit values

struct Case {
  int from_frac, width, to_frac;
  bool is_signed;
};

class Narrow : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    ctx_ = std::make_unique<VerilatedContext>();
    ctx_->fatalOnError(false);
    model_ = std::make_unique<Vcarmen_narrow_tb>(ctx_.get(), "narrow");
  }
  void TearDown() override {
    model_->final();
    model_.reset();
    ctx_.reset();
  }
  /// The package's result for raw v; *ovf its overflow flag.
  std::int64_t rtl(std::int64_t v, const Case& c, Quant q, Overflow o, bool* ovf) {
    model_->v_i = static_cast<std::uint64_t>(v);
    model_->from_frac_i = static_cast<std::uint8_t>(static_cast<std::int8_t>(c.from_frac));
    model_->width_i = static_cast<std::uint8_t>(c.width);
    model_->to_frac_i = static_cast<std::uint8_t>(static_cast<std::int8_t>(c.to_frac));
    model_->is_signed_i = c.is_signed;
    model_->quant_i = static_cast<std::uint8_t>(q);
    model_->overflow_i = static_cast<std::uint8_t>(o);
    model_->eval();
    *ovf = model_->overflow_o != 0;
    return static_cast<std::int64_t>(model_->raw_o);
  }
  std::unique_ptr<VerilatedContext> ctx_;
  std::unique_ptr<Vcarmen_narrow_tb> model_;
};

/// Values to try for a case: ties and their neighbours at the dropped bits, the range edges of
/// the target, and random values of random bit length (the generator is fixed: xorshift64).
std::vector<std::int64_t> values(const Case& c) {
  std::vector<std::int64_t> v = {0, 1, -1, 2, -2, 3, -3};
  const int k = c.from_frac - c.to_frac;  // bits dropped (> 0) or added (< 0)
  const std::int64_t limit = std::int64_t{1} << 61;
  auto add = [&](i128 x) {
    if (x > -static_cast<i128>(limit) && x < limit) v.push_back(static_cast<std::int64_t>(x));
  };
  for (std::int64_t n : {0LL, 1LL, 2LL, 3LL, -1LL, -2LL, -3LL, 5LL, -6LL}) {
    if (k > 0) {
      // n 2^k by multiplication: a negative n shifted left is undefined before C++20.
      const i128 base = static_cast<i128>(n) * (static_cast<i128>(1) << k),
                 half = static_cast<i128>(1) << (k - 1);
      for (int d = -1; d <= 1; ++d) add(base + half + d), add(base - half + d), add(base + d);
    }
  }
  // Target range edges, in source LSBs.
  const i128 lo = c.is_signed ? -(static_cast<i128>(1) << (c.width - 1)) : 0;
  const i128 hi = c.is_signed ? (static_cast<i128>(1) << (c.width - 1)) - 1
                              : (static_cast<i128>(1) << c.width) - 1;
  for (i128 edge : {lo, hi, lo - 1, hi + 1, -hi, -hi - 1}) {
    const i128 s = k >= 0 ? edge * (static_cast<i128>(1) << (k < 100 ? k : 100)) : edge;
    for (int d = -2; d <= 2; ++d) add(k >= 0 ? s + d : edge / (static_cast<i128>(1) << -k) + d);
  }
  std::uint64_t x = 0x9e3779b97f4a7c15ULL ^ static_cast<std::uint64_t>(c.width * 131 + c.to_frac);
  for (int i = 0; i < 1500; ++i) {
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    const std::uint64_t r = x * 0x2545f4914f6cdd1dULL;
    const int bits = 1 + static_cast<int>(r % 61);
    std::int64_t m = static_cast<std::int64_t>((r >> 8) & ((std::uint64_t{1} << bits) - 1));
    if (r & 0x80) m = -m;
    v.push_back(m);
  }
  return v;
}

TEST_P(Narrow, EveryModeAgreesWithQuantConvert) {
  const Case c = GetParam();
  const std::vector<std::int64_t> vs = values(c);
  long checked = 0, bad = 0;
  std::string first;
  for (Quant q : {Quant::kTrn, Quant::kTrnZero, Quant::kRnd, Quant::kRndZero, Quant::kRndInf,
                  Quant::kRndMinInf, Quant::kRndConv}) {
    for (Overflow o : {Overflow::kWrap, Overflow::kSat, Overflow::kSatZero, Overflow::kSatSym}) {
      const Format f{c.is_signed, c.width, c.width - c.to_frac, q, o};
      for (std::int64_t v : vs) {
        bool want_ovf = false, got_ovf = false;
        const std::int64_t want = convert(v, c.from_frac, f, &want_ovf);
        const std::int64_t got = rtl(v, c, q, o, &got_ovf);
        ++checked;
        if (got != want || got_ovf != want_ovf) {
          if (bad++ == 0)
            first = f.name() + " from fraction " + std::to_string(c.from_frac) +
                    ", v = " + std::to_string(v) + ": rtl " + std::to_string(got) +
                    (got_ovf ? " (overflow)" : "") + ", quant::convert " + std::to_string(want) +
                    (want_ovf ? " (overflow)" : "");
        }
      }
    }
  }
  EXPECT_EQ(bad, 0) << bad << " of " << checked << " differ; first: " << first;
  EXPECT_GT(checked, 28 * 1500);
}

INSTANTIATE_TEST_SUITE_P(
    Formats, Narrow,
    ::testing::Values(Case{15, 11, 7, true},    // acc1 -> act_in (default precision)
                      Case{7, 12, -2, true},    // acc2 -> output (default precision)
                      Case{27, 16, 11, true},   // 16-bit acc1 -> act_in
                      Case{10, 4, 0, false},    // unsigned target
                      Case{3, 1, 0, true},      // one-bit signed target
                      Case{-3, 8, -5, true},    // negative fractions
                      Case{62, 10, 0, true},    // the most bits the package drops
                      Case{0, 8, 3, true},      // widening: the value shifts left
                      Case{5, 6, 10, false},    // widening into an unsigned target
                      Case{0, 20, 70, true},    // a left shift past 64 bits
                      Case{40, 62, 20, true}),  // the widest target
    [](const ::testing::TestParamInfo<Case>& param_info) {
      const Case& c = param_info.param;
      auto num = [](int n) { return n < 0 ? "m" + std::to_string(-n) : std::to_string(n); };
      return std::string(c.is_signed ? "s" : "u") + std::to_string(c.width) + "_frac" +
             num(c.to_frac) + "_from" + num(c.from_frac);
    });

}  // namespace
}  // namespace carmen::quant
