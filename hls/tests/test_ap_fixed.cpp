// Tests of carmen_hls's compat ap_int / ap_fixed / hls::stream (carmen_hls/types.h without
// CARMEN_HLS_VENDOR_HEADERS) against definitions written here independently of the header:
// exact rational values, floor division, explicit tie rules and explicit clamps, in 128-bit
// integer arithmetic, plus hand-worked tables.
//
// Compat-only members (carmen_raw, carmen_from_raw, carmen_name) are used here and only here.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>

#include "carmen_hls/types.h"

// The file is built twice (hls/CMakeLists.txt): as C++17 and as C++14, the standard Vitis HLS
// compiles kernels in. The C++14 suites carry a suffix so that ctest lists both builds.
#if __cplusplus >= 201703L
#define HLS_STD(name) name
#else
#define HLS_STD(name) name##Cxx14
#endif
#define SUITE_CONVERT HLS_STD(ApFixedConvertExhaustive)
#define SUITE_INT_CONVERT HLS_STD(ApIntConvertExhaustive)
#define SUITE_ARITH HLS_STD(ApFixedArithmeticExhaustive)
#define SUITE_MODES HLS_STD(ApFixedModes)
#define SUITE_FIXED_API HLS_STD(ApFixedApi)
#define SUITE_WIDE HLS_STD(ApFixed64Bit)
#define SUITE_INT HLS_STD(ApInt)
#define SUITE_STREAM HLS_STD(HlsStream)
#define SUITE_DEATH HLS_STD(ApCompatDeathTest)

namespace {

__extension__ typedef __int128 i128;
__extension__ typedef unsigned __int128 u128;

// ------------------------------------------------------------------------------------------
// The reference: what a conversion means, written from the mode definitions.
// ------------------------------------------------------------------------------------------

struct Format {
  int w;  // total bits
  int i;  // integer bits, sign included
  bool s;
};

i128 pow2(int n) { return static_cast<i128>(1) << n; }

i128 floor_div(i128 a, i128 b) {  // b > 0
  i128 q = a / b;
  if (a % b != 0 && a < 0) --q;
  return q;
}

i128 min_raw(Format f) { return f.s ? -pow2(f.w - 1) : 0; }
i128 max_raw(Format f) { return f.s ? pow2(f.w - 1) - 1 : pow2(f.w) - 1; }

i128 clamp(i128 v, i128 lo, i128 hi) { return v < lo ? lo : (v > hi ? hi : v); }

std::string to_string(i128 v) {
  if (v == 0) return "0";
  const bool neg = v < 0;
  u128 m = neg ? static_cast<u128>(0) - static_cast<u128>(v) : static_cast<u128>(v);
  std::string digits;
  while (m != 0) {
    digits.insert(digits.begin(), static_cast<char>('0' + static_cast<int>(m % 10)));
    m /= 10;
  }
  return (neg ? "-" : "") + digits;
}

const char* q_name(ap_q_mode q) {
  switch (q) {
    case AP_RND:
      return "AP_RND";
    case AP_RND_ZERO:
      return "AP_RND_ZERO";
    case AP_RND_MIN_INF:
      return "AP_RND_MIN_INF";
    case AP_RND_INF:
      return "AP_RND_INF";
    case AP_RND_CONV:
      return "AP_RND_CONV";
    case AP_TRN:
      return "AP_TRN";
    case AP_TRN_ZERO:
      return "AP_TRN_ZERO";
  }
  return "?";
}

const char* o_name(ap_o_mode o) {
  switch (o) {
    case AP_SAT:
      return "AP_SAT";
    case AP_SAT_ZERO:
      return "AP_SAT_ZERO";
    case AP_SAT_SYM:
      return "AP_SAT_SYM";
    case AP_WRAP:
      return "AP_WRAP";
    case AP_WRAP_SM:
      return "AP_WRAP_SM";
  }
  return "?";
}

std::string describe(Format f) {
  return std::string(f.s ? "ap_fixed<" : "ap_ufixed<") + std::to_string(f.w) + "," +
         std::to_string(f.i) + ">";
}

std::string hex(i128 raw, int w) {
  std::ostringstream os;
  os << "0x" << std::hex
     << static_cast<unsigned long long>(static_cast<u128>(raw) & ((static_cast<u128>(1) << w) - 1));
  return os.str();
}

/// The raw word of dst that holds the value raw * 2^-(src.w - src.i), quantised with q, then
/// overflowed with o.
i128 reference_convert(i128 raw, Format src, Format dst, ap_q_mode q, ap_o_mode o) {
  const int f1 = src.w - src.i;
  const int f2 = dst.w - dst.i;
  // The exact value in target LSBs is num / den.
  const i128 num = f2 >= f1 ? raw * pow2(f2 - f1) : raw;
  const i128 den = f2 >= f1 ? 1 : pow2(f1 - f2);
  const i128 fl = floor_div(num, den);
  const i128 rem = num - fl * den;                                    // 0 <= rem < den
  const int vs_half = 2 * rem < den ? -1 : (2 * rem == den ? 0 : 1);  // rem vs half an LSB
  const bool tie = vs_half == 0;
  bool up = false;  // round fl up by one LSB
  switch (q) {
    case AP_TRN:
      up = false;
      break;
    case AP_TRN_ZERO:
      up = num < 0 && rem != 0;
      break;
    case AP_RND:
      up = vs_half >= 0;
      break;
    case AP_RND_ZERO:
      up = vs_half > 0 || (tie && num < 0);
      break;
    case AP_RND_MIN_INF:
      up = vs_half > 0;
      break;
    case AP_RND_INF:
      up = vs_half > 0 || (tie && num > 0);
      break;
    case AP_RND_CONV:
      up = vs_half > 0 || (tie && fl % 2 != 0);
      break;
  }
  const i128 v = fl + (up ? 1 : 0);
  const i128 lo = min_raw(dst);
  const i128 hi = max_raw(dst);
  switch (o) {
    case AP_WRAP: {
      i128 m = v - floor_div(v, pow2(dst.w)) * pow2(dst.w);  // v mod 2^w in [0, 2^w)
      if (dst.s && m > hi) m -= pow2(dst.w);
      return m;
    }
    case AP_SAT:
      return clamp(v, lo, hi);
    case AP_SAT_ZERO:
      return (v < lo || v > hi) ? 0 : v;
    case AP_SAT_SYM:
      // [-max, max] when signed. A 1-bit signed word has max 0: the vendor saturates it to -1.
      return clamp(v, dst.s && dst.w > 1 ? -hi : lo, hi);
    case AP_WRAP_SM:
      break;
  }
  ADD_FAILURE() << "unexpected overflow mode";
  return 0;
}

template <int W, int I, bool S, ap_q_mode Q, ap_o_mode O, int N>
Format format_of(const ap_fixed_base<W, I, S, Q, O, N>*) {
  return Format{W, I, S};
}
template <int W, bool S>
Format format_of(const ap_int_base<W, S>*) {
  return Format{W, W, S};
}
template <class T>
Format format_of() {
  return format_of(static_cast<const T*>(nullptr));
}

template <class T>
i128 raw_of(const T& x) {
  return static_cast<i128>(x.carmen_raw());
}

/// Asserts that T is the format (w, i, s): the vendor's width / iwidth / sign_flag constants.
template <class T>
void expect_fixed_format(int w, int i, bool s) {
  EXPECT_EQ(T::width, w);
  EXPECT_EQ(T::iwidth, i);
  EXPECT_EQ(T::sign_flag, s);
  EXPECT_EQ(T::qmode, AP_TRN);
  EXPECT_EQ(T::omode, AP_WRAP);
}

// ------------------------------------------------------------------------------------------
// Exhaustive conversions between small formats.
// ------------------------------------------------------------------------------------------

template <int W, int I, bool S>
struct Fmt {
  static constexpr int w = W;
  static constexpr int i = I;
  static constexpr bool s = S;
};

template <class F, ap_q_mode Q = AP_TRN, ap_o_mode O = AP_WRAP>
using FixedOf =
    typename std::conditional<F::s, ap_fixed<F::w, F::i, Q, O>, ap_ufixed<F::w, F::i, Q, O>>::type;

/// Compares the conversions of every raw value of src (got[k]: from the fixed-point value,
/// got_double[k]: from its double; k = raw - min) with the reference; reports the count and the
/// first mismatch. Not a template, so that the thousands of instantiations below stay small.
void expect_matches_reference(Format src, Format dst, ap_q_mode q, ap_o_mode o,
                              const long long* got, const long long* got_double) {
  int mismatches = 0;
  std::string first;
  for (i128 raw = min_raw(src); raw <= max_raw(src); ++raw) {
    const std::size_t k = static_cast<std::size_t>(raw - min_raw(src));
    const i128 want = reference_convert(raw, src, dst, q, o);
    if (got[k] != want || got_double[k] != want) {
      if (mismatches == 0) {
        first = describe(src) + " raw " + hex(raw, src.w) + " -> " + describe(dst) + " " +
                q_name(q) + " " + o_name(o) + ": got " + hex(got[k], dst.w) + " (from double " +
                hex(got_double[k], dst.w) + "), expected " + hex(want, dst.w) + " (" +
                to_string(want) + ")";
      }
      ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0) << "first mismatch: " << first;
}

/// Dst from a double, out of line: one copy per target rather than one per (source, target).
template <class Dst>
__attribute__((noinline)) Dst from_double(double x) {
  return Dst(x);
}

/// Converts every raw value of Src (at most 8 bits) to Dst, from the fixed-point value and from
/// its double.
template <class Src, class Dst>
void expect_every_value_converts_as_defined() {
  const Format src = format_of<Src>();
  const long long lo = static_cast<long long>(min_raw(src));
  const int count = static_cast<int>(max_raw(src) - min_raw(src)) + 1;
  long long got[256];
  long long got_double[256];
  for (int k = 0; k < count; ++k) {
    const Src x = Src::carmen_from_raw(lo + k);
    got[k] = static_cast<long long>(Dst(x).carmen_raw());
    got_double[k] = static_cast<long long>(from_double<Dst>(x.to_double()).carmen_raw());
  }
  expect_matches_reference(src, format_of<Dst>(), Dst::qmode, Dst::omode, got, got_double);
}

template <class Src, class F, ap_q_mode Q>
void for_each_overflow_mode() {
  expect_every_value_converts_as_defined<Src, FixedOf<F, Q, AP_WRAP>>();
  expect_every_value_converts_as_defined<Src, FixedOf<F, Q, AP_SAT>>();
  expect_every_value_converts_as_defined<Src, FixedOf<F, Q, AP_SAT_ZERO>>();
  expect_every_value_converts_as_defined<Src, FixedOf<F, Q, AP_SAT_SYM>>();
}

template <class Src, class F>
void for_each_mode() {
  for_each_overflow_mode<Src, F, AP_TRN>();
  for_each_overflow_mode<Src, F, AP_TRN_ZERO>();
  for_each_overflow_mode<Src, F, AP_RND>();
  for_each_overflow_mode<Src, F, AP_RND_ZERO>();
  for_each_overflow_mode<Src, F, AP_RND_MIN_INF>();
  for_each_overflow_mode<Src, F, AP_RND_INF>();
  for_each_overflow_mode<Src, F, AP_RND_CONV>();
}

/// Targets: I > 0, I < 0, I > W, a 1-bit format; signed and unsigned.
template <class Src>
void for_each_target() {
  for_each_mode<Src, Fmt<4, 2, true>>();
  for_each_mode<Src, Fmt<6, 1, true>>();
  for_each_mode<Src, Fmt<4, -1, true>>();
  for_each_mode<Src, Fmt<5, 7, true>>();
  for_each_mode<Src, Fmt<1, 1, true>>();
  for_each_mode<Src, Fmt<4, 2, false>>();
  for_each_mode<Src, Fmt<6, 1, false>>();
  for_each_mode<Src, Fmt<4, -1, false>>();
  for_each_mode<Src, Fmt<5, 7, false>>();
  for_each_mode<Src, Fmt<1, 1, false>>();
}

/// Sources: I inside (0, W), I = 0, I < 0, I > W, I = W, a 3-bit format; signed and unsigned.
typedef ::testing::Types<
    FixedOf<Fmt<8, 3, true>>, FixedOf<Fmt<8, 0, true>>, FixedOf<Fmt<8, -2, true>>,
    FixedOf<Fmt<8, 10, true>>, FixedOf<Fmt<5, 5, true>>, FixedOf<Fmt<3, 1, true>>,
    FixedOf<Fmt<8, 3, false>>, FixedOf<Fmt<8, 0, false>>, FixedOf<Fmt<8, -2, false>>,
    FixedOf<Fmt<8, 10, false>>, FixedOf<Fmt<5, 5, false>>, FixedOf<Fmt<3, 1, false>>, ap_int<6>,
    ap_uint<6>>
    SourceFormats;

class FormatNames {
 public:
  template <class T>
  static std::string GetName(int) {
    const Format f = format_of<T>();
    return std::string(f.s ? "s" : "u") + std::to_string(f.w) + "_" +
           (f.i < 0 ? "m" + std::to_string(-f.i) : std::to_string(f.i));
  }
};

template <class Src>
class SUITE_CONVERT : public ::testing::Test {};
TYPED_TEST_SUITE(SUITE_CONVERT, SourceFormats, FormatNames);

TYPED_TEST(SUITE_CONVERT, EveryValueToEveryTargetInEveryModeMatchesTheDefinition) {
  for_each_target<TypeParam>();
}

TYPED_TEST(SUITE_CONVERT, ToDoubleIsTheExactValue) {
  const Format f = format_of<TypeParam>();
  for (i128 raw = min_raw(f); raw <= max_raw(f); ++raw) {
    const TypeParam x = TypeParam::carmen_from_raw(static_cast<long long>(raw));
    ASSERT_EQ(x.to_double(), std::ldexp(static_cast<double>(raw), f.i - f.w)) << to_string(raw);
    ASSERT_EQ(x.to_float(), std::ldexp(static_cast<float>(raw), f.i - f.w)) << to_string(raw);
    ASSERT_EQ(raw_of(x), raw);
  }
}

/// Every value of Src to an ap_[u]int: the integer part truncated towards zero, then wrapped;
/// to_int() and to_long() give the unwrapped integer part.
template <class Src, class Dst>
void expect_integer_conversion_as_defined() {
  const Format src = format_of<Src>();
  const Format dst = format_of<Dst>();
  for (i128 raw = min_raw(src); raw <= max_raw(src); ++raw) {
    const Src x = Src::carmen_from_raw(static_cast<long long>(raw));
    const Dst d = x;
    ASSERT_EQ(raw_of(d), reference_convert(raw, src, dst, AP_TRN_ZERO, AP_WRAP))
        << describe(src) << " raw " << hex(raw, src.w);
    const i128 int_part = reference_convert(raw, src, Format{64, 64, true}, AP_TRN_ZERO, AP_WRAP);
    ASSERT_EQ(x.to_int(), static_cast<int>(int_part))
        << describe(src) << " raw " << hex(raw, src.w);
    ASSERT_EQ(x.to_long(), static_cast<long>(int_part));
    ASSERT_EQ(x.to_int64(), static_cast<long long>(int_part));
  }
}

TYPED_TEST(SUITE_CONVERT, EveryValueToApIntTruncatesTowardsZeroThenWraps) {
  expect_integer_conversion_as_defined<TypeParam, ap_int<4>>();
  expect_integer_conversion_as_defined<TypeParam, ap_uint<4>>();
  expect_integer_conversion_as_defined<TypeParam, ap_int<1>>();
  expect_integer_conversion_as_defined<TypeParam, ap_int<12>>();
}

TEST(SUITE_INT_CONVERT, EveryIntegerToApIntWrapsAndToFixedMatchesTheDefinition) {
  // Built-in integers count as ap_[u]int of their width; ap_int to ap_int wraps.
  for (int v = -300; v <= 300; ++v) {
    ASSERT_EQ(raw_of(ap_int<5>(v)),
              reference_convert(v, {32, 32, true}, {5, 5, true}, AP_TRN, AP_WRAP));
    ASSERT_EQ(raw_of(ap_uint<5>(v)),
              reference_convert(v, {32, 32, true}, {5, 5, false}, AP_TRN, AP_WRAP));
    ASSERT_EQ(
        raw_of(ap_int<5>(ap_int<10>(v))),
        reference_convert(reference_convert(v, {32, 32, true}, {10, 10, true}, AP_TRN, AP_WRAP),
                          {10, 10, true}, {5, 5, true}, AP_TRN, AP_WRAP));
    const ap_fixed<6, 3, AP_RND_CONV, AP_SAT> f = v;
    ASSERT_EQ(raw_of(f), reference_convert(v, {32, 32, true}, {6, 3, true}, AP_RND_CONV, AP_SAT));
    const ap_ufixed<6, 8, AP_TRN, AP_WRAP> u = static_cast<short>(v);
    ASSERT_EQ(raw_of(u), reference_convert(v, {16, 16, true}, {6, 8, false}, AP_TRN, AP_WRAP));
  }
}

TEST(SUITE_INT_CONVERT, DoublesToApIntTruncateTowardsZeroThenWrap) {
  const double values[] = {0.0, 0.5, -0.5, 2.99, -2.99, 127.0, 128.5, -128.9, 300.5, -1e30, 1e30};
  const long long wrapped[] = {0, 0, 0, 2, -2, 127, -128, -128, 44, 0, 0};
  for (int k = 0; k < 11; ++k) {
    EXPECT_EQ(ap_int<8>(values[k]).to_int64(), wrapped[k]) << values[k];
  }
  EXPECT_EQ(ap_uint<8>(-1.5).to_uint(), 255u);
  EXPECT_EQ(ap_int<64>(-9007199254740993.0).to_int64(), -9007199254740992LL);  // nearest double
  EXPECT_EQ(ap_uint<64>(18446744073709549568.0).to_uint64(), 18446744073709549568ULL);
}

// ------------------------------------------------------------------------------------------
// Exhaustive arithmetic on pairs of small formats, against double arithmetic (exact here).
// ------------------------------------------------------------------------------------------

template <class A, class B>
struct Pair {
  typedef A first;
  typedef B second;
};

typedef ::testing::Types<
    Pair<ap_fixed<5, 2>, ap_ufixed<4, 1>>, Pair<ap_ufixed<4, 1>, ap_ufixed<3, 3>>,
    Pair<ap_fixed<4, -1>, ap_fixed<3, 5>>, Pair<ap_ufixed<5, 0>, ap_fixed<6, 6>>>
    FormatPairs;

class PairNames {
 public:
  template <class P>
  static std::string GetName(int) {
    return FormatNames::GetName<typename P::first>(0) + "_and_" +
           FormatNames::GetName<typename P::second>(0);
  }
};

template <class P>
class SUITE_ARITH : public ::testing::Test {};
TYPED_TEST_SUITE(SUITE_ARITH, FormatPairs, PairNames);

int imax(int a, int b) { return a > b ? a : b; }

TYPED_TEST(SUITE_ARITH, ResultFormatsAreTheVendorsFullPrecisionTypes) {
  typedef typename TypeParam::first A;
  typedef typename TypeParam::second B;
  const Format a = format_of<A>();
  const Format b = format_of<B>();
  const int fa = a.w - a.i;
  const int fb = b.w - b.i;
  const int f = imax(fa, fb);
  const int sum_i = imax(a.i + (b.s && !a.s ? 1 : 0), b.i + (a.s && !b.s ? 1 : 0)) + 1;
  const bool s = a.s || b.s;
  expect_fixed_format<decltype(A() * B())>(a.w + b.w, a.i + b.i, s);
  expect_fixed_format<decltype(A() + B())>(sum_i + f, sum_i, s);
  expect_fixed_format<decltype(A() - B())>(sum_i + f, sum_i, true);
  expect_fixed_format<decltype(B() - A())>(sum_i + f, sum_i, true);
  expect_fixed_format<decltype(A() & B())>(sum_i - 1 + f, sum_i - 1, s);
  expect_fixed_format<decltype(A() / B())>((b.s ? 1 : 0) + a.w + imax(fb, 0),
                                           (b.s ? 1 : 0) + a.i + fb, s);
  expect_fixed_format<decltype(-A())>(a.w + 1, a.i + 1, true);
  // The factories return ap_fixed / ap_ufixed themselves (with AP_TRN, AP_WRAP).
  EXPECT_TRUE(
      (std::is_same<decltype(A() - B()),
                    ap_fixed<decltype(A() - B())::width, decltype(A() - B())::iwidth>>::value));
}

TYPED_TEST(SUITE_ARITH, EveryPairMultipliesAddsSubtractsAndComparesExactly) {
  typedef typename TypeParam::first A;
  typedef typename TypeParam::second B;
  const Format fa = format_of<A>();
  const Format fb = format_of<B>();
  int failures = 0;
  for (i128 ra = min_raw(fa); ra <= max_raw(fa); ++ra) {
    for (i128 rb = min_raw(fb); rb <= max_raw(fb); ++rb) {
      const A a = A::carmen_from_raw(static_cast<long long>(ra));
      const B b = B::carmen_from_raw(static_cast<long long>(rb));
      const double x = a.to_double();
      const double y = b.to_double();
      const bool ok = (a * b).to_double() == x * y && (a + b).to_double() == x + y &&
                      (a - b).to_double() == x - y && (b - a).to_double() == y - x &&
                      (-a).to_double() == -x && (a < b) == (x < y) && (a <= b) == (x <= y) &&
                      (a > b) == (x > y) && (a >= b) == (x >= y) && (a == b) == (x == y) &&
                      (a != b) == (x != y) && (b < a) == (y < x);
      if (!ok && failures++ == 0) {
        ADD_FAILURE() << "first failure: a = " << x << " (raw " << hex(ra, fa.w) << "), b = " << y
                      << " (raw " << hex(rb, fb.w) << "): a*b " << (a * b) << ", a+b " << (a + b)
                      << ", a-b " << (a - b);
      }
    }
  }
  EXPECT_EQ(failures, 0);
}

TYPED_TEST(SUITE_ARITH, EveryPairDividesTruncatingAtTheResultLsb) {
  typedef typename TypeParam::first A;
  typedef typename TypeParam::second B;
  typedef decltype(A() / B()) Q;
  const Format fa = format_of<A>();
  const Format fb = format_of<B>();
  const int fq = Q::width - Q::iwidth;
  int failures = 0;
  for (i128 ra = min_raw(fa); ra <= max_raw(fa); ++ra) {
    for (i128 rb = min_raw(fb); rb <= max_raw(fb); ++rb) {
      if (rb == 0) continue;
      const A a = A::carmen_from_raw(static_cast<long long>(ra));
      const B b = B::carmen_from_raw(static_cast<long long>(rb));
      // The double quotient is correctly rounded and cannot cross an integer at these sizes.
      const double want =
          std::ldexp(std::trunc(std::ldexp(a.to_double() / b.to_double(), fq)), -fq);
      if ((a / b).to_double() != want && failures++ == 0) {
        ADD_FAILURE() << a << " / " << b << " = " << (a / b) << ", expected " << want;
      }
    }
  }
  EXPECT_EQ(failures, 0);
}

TYPED_TEST(SUITE_ARITH, CompoundAssignmentIsFullPrecisionThenTheLeftOperandsModes) {
  typedef typename TypeParam::first A;
  typedef typename TypeParam::second B;
  typedef ap_fixed<5, 2, AP_RND_CONV, AP_SAT> Acc;  // narrower than the results: Q and O matter
  const Format fa = format_of<A>();
  const Format fb = format_of<B>();
  int failures = 0;
  for (i128 ra = min_raw(fa); ra <= max_raw(fa); ++ra) {
    for (i128 rb = min_raw(fb); rb <= max_raw(fb); ++rb) {
      const A a = A::carmen_from_raw(static_cast<long long>(ra));
      const B b = B::carmen_from_raw(static_cast<long long>(rb));
      const Acc a0 = a;
      Acc sum = a0;
      sum += b;
      Acc difference = a0;
      difference -= b;
      Acc product = a0;
      product *= b;
      const bool ok = raw_of(sum) == raw_of(Acc(a0 + b)) &&
                      raw_of(difference) == raw_of(Acc(a0 - b)) &&
                      raw_of(product) == raw_of(Acc(a0 * b)) &&
                      raw_of(Acc(a + b)) == raw_of(Acc((a + b).to_double()));
      if (!ok && failures++ == 0) ADD_FAILURE() << "a = " << a << ", b = " << b;
    }
  }
  EXPECT_EQ(failures, 0);
}

// ------------------------------------------------------------------------------------------
// Hand-worked cases.
// ------------------------------------------------------------------------------------------

template <ap_q_mode Q>
void expect_ties(const int (&want)[10]) {
  // ap_fixed<8,6> has 2 fraction bits; ap_fixed<8,8> none: these are ties and near-ties.
  const double values[10] = {-2.5, -1.5, -0.5, 0.5, 1.5, 2.5, -0.25, 0.25, -0.75, 0.75};
  for (int k = 0; k < 10; ++k) {
    const ap_fixed<8, 6> x = values[k];
    const ap_fixed<8, 8, Q> y = x;
    EXPECT_EQ(y.to_int(), want[k]) << q_name(Q) << " of " << values[k];
  }
}

TEST(SUITE_MODES, TiesAndNearTiesRoundAsEachModeDefines) {
  // clang-format off
  //                                   -2.5 -1.5 -0.5 0.5 1.5 2.5 -.25 .25 -.75 .75
  expect_ties<AP_TRN>({                 -3,  -2,  -1,  0,  1,  2,  -1,  0,  -1,  0});
  expect_ties<AP_TRN_ZERO>({            -2,  -1,   0,  0,  1,  2,   0,  0,   0,  0});
  expect_ties<AP_RND>({                 -2,  -1,   0,  1,  2,  3,   0,  0,  -1,  1});
  expect_ties<AP_RND_ZERO>({            -2,  -1,   0,  0,  1,  2,   0,  0,  -1,  1});
  expect_ties<AP_RND_MIN_INF>({         -3,  -2,  -1,  0,  1,  2,   0,  0,  -1,  1});
  expect_ties<AP_RND_INF>({             -3,  -2,  -1,  1,  2,  3,   0,  0,  -1,  1});
  expect_ties<AP_RND_CONV>({            -2,  -2,   0,  0,  2,  2,   0,  0,  -1,  1});
  // clang-format on
}

template <ap_o_mode O>
void expect_overflow(const int (&want_signed)[5], const int (&want_unsigned)[4]) {
  const int signed_in[5] = {7, 8, -8, -9, 100};
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ((ap_fixed<4, 4, AP_TRN, O>(signed_in[k]).to_int()), want_signed[k])
        << o_name(O) << " of " << signed_in[k];
  }
  const int unsigned_in[4] = {-1, 16, 15, 20};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ((ap_ufixed<4, 4, AP_TRN, O>(unsigned_in[k]).to_int()), want_unsigned[k])
        << o_name(O) << " of " << unsigned_in[k];
  }
}

TEST(SUITE_MODES, MinMaxAndOverflowInEveryOverflowMode) {
  // clang-format off
  //                             7   8  -8  -9  100     -1  16  15  20
  expect_overflow<AP_WRAP>(    {7, -8, -8,  7,   4},  {15,  0, 15,  4});
  expect_overflow<AP_SAT>(     {7,  7, -8, -8,   7},  { 0, 15, 15, 15});
  expect_overflow<AP_SAT_ZERO>({7,  0, -8,  0,   0},  { 0,  0, 15,  0});
  expect_overflow<AP_SAT_SYM>( {7,  7, -7, -7,   7},  { 0, 15, 15, 15});
  // clang-format on

  EXPECT_EQ((ap_fixed<8, 3, AP_TRN, AP_SAT>(1000.0).to_double()), 4.0 - 1.0 / 32);
  EXPECT_EQ((ap_fixed<8, 3, AP_TRN, AP_SAT>(-1000.0).to_double()), -4.0);
  EXPECT_EQ((ap_fixed<8, 3, AP_TRN, AP_SAT_SYM>(-1000.0).to_double()), -4.0 + 1.0 / 32);
  EXPECT_EQ((ap_fixed<8, 3, AP_TRN, AP_SAT_SYM>(-4.0).to_double()), -4.0 + 1.0 / 32);
  EXPECT_EQ((ap_fixed<8, 3, AP_TRN, AP_SAT>(-4.0).to_double()), -4.0);
  EXPECT_EQ((ap_ufixed<8, 3, AP_TRN, AP_SAT>(-0.1).to_double()), 0.0);
  EXPECT_EQ((ap_ufixed<8, 3, AP_TRN, AP_SAT_ZERO>(8.0).to_double()), 0.0);
}

TEST(SUITE_MODES, QuantisationComesBeforeOverflow) {
  // 1.9 rounds to 2.0, which overflows ap_fixed<4,2> (max 1.75).
  EXPECT_EQ((ap_fixed<4, 2, AP_RND, AP_SAT>(1.9).to_double()), 1.75);
  EXPECT_EQ((ap_fixed<4, 2, AP_RND, AP_WRAP>(1.9).to_double()), -2.0);
  EXPECT_EQ((ap_fixed<4, 2, AP_TRN, AP_SAT>(1.9).to_double()), 1.75);
  EXPECT_EQ((ap_fixed<4, 2, AP_RND, AP_SAT_ZERO>(1.9).to_double()), 0.0);
  EXPECT_EQ((ap_fixed<4, 2, AP_TRN, AP_SAT_ZERO>(1.9).to_double()), 1.75);
  // -2.1 truncates (floor) to -2.25, below the minimum -2.0; towards zero it is -2.0.
  EXPECT_EQ((ap_fixed<4, 2, AP_TRN, AP_SAT_ZERO>(-2.1).to_double()), 0.0);
  EXPECT_EQ((ap_fixed<4, 2, AP_TRN_ZERO, AP_SAT_ZERO>(-2.1).to_double()), -2.0);
}

TEST(SUITE_MODES, InfinitiesSaturateAndDoublesConvertExactly) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ((ap_fixed<8, 3, AP_TRN, AP_SAT>(inf).to_double()), 4.0 - 1.0 / 32);
  EXPECT_EQ((ap_fixed<8, 3, AP_TRN, AP_SAT>(-inf).to_double()), -4.0);
  EXPECT_EQ((ap_fixed<8, 3>(inf).to_double()), 0.0);
  // 2^-40 + 2^-41 rounds (AP_RND) up to 2^-39 in ap_fixed<64,-20> ... and is exact in <64,-30>.
  const double tiny = std::ldexp(3.0, -41);
  EXPECT_EQ((ap_fixed<20, -20, AP_RND>(tiny).to_double()), std::ldexp(1.0, -39));
  EXPECT_EQ((ap_fixed<20, -20, AP_TRN>(tiny).to_double()), std::ldexp(1.0, -40));
  EXPECT_EQ((ap_fixed<64, -30>(tiny).to_double()), tiny);
  EXPECT_EQ((ap_fixed<16, 40>(std::ldexp(3.0, 30)).to_double()), std::ldexp(3.0, 30));
  EXPECT_EQ((ap_ufixed<64, 64>(std::ldexp(1.0, 63)).to_uint64()), 1ULL << 63);
}

TEST(SUITE_FIXED_API, ToIntTruncatesNegativeValuesTowardsZero) {
  EXPECT_EQ((ap_fixed<8, 4>(-7.5).to_int()), -7);
  EXPECT_EQ((ap_fixed<8, 4>(-0.25).to_int()), 0);
  EXPECT_EQ((ap_fixed<8, 4>(-8.0).to_int()), -8);
  EXPECT_EQ((ap_fixed<8, 4>(7.75).to_int()), 7);
  EXPECT_EQ((ap_fixed<8, 0>(-0.25).to_int()), 0);
  EXPECT_EQ((ap_fixed<8, -2>(-0.125).to_long()), 0L);
  EXPECT_EQ((ap_fixed<4, 6>(-12.0).to_int64()), -12LL);
  EXPECT_EQ((ap_ufixed<8, 8>(200).to_int()), 200);
  EXPECT_EQ((ap_fixed<40, 38>(-100000000000.75).to_int64()), -100000000000LL);
  const int implicit = ap_fixed<8, 4>(-7.5);
  EXPECT_EQ(implicit, -7);
  EXPECT_EQ((ap_int<8>(ap_fixed<8, 4>(-7.5)).to_int()), -7);
  EXPECT_EQ((ap_fixed<8, 4>(-7.5).to_ap_int_base().to_int()), -7);
}

TEST(SUITE_FIXED_API, RangeAndBitsReadAndWriteTheRawWord) {
  ap_fixed<8, 3> x = -1.0;  // raw -32 = 0xe0
  EXPECT_EQ(x.range(7, 0).to_uint64(), 0xe0u);
  EXPECT_EQ(x.range().to_uint64(), 0xe0u);
  EXPECT_EQ(x.range(7, 5).to_uint(), 7u);
  const ap_uint<8> bits = x.range(7, 0);
  EXPECT_EQ(bits.to_uint(), 0xe0u);
  EXPECT_EQ((ap_uint<8>(x.range()).to_uint()), 0xe0u);
  EXPECT_TRUE(x[5]);
  EXPECT_FALSE(x[4]);
  x[0] = 1;
  EXPECT_EQ(x.to_double(), -1.0 + 1.0 / 32);
  x[7] = false;
  EXPECT_EQ(x.to_double(), 3.0 + 1.0 / 32);
  x.range(7, 0) = 0x10;
  EXPECT_EQ(x.to_double(), 0.5);
  x.range(7, 4) = ap_uint<4>(0xf);  // the high nibble: raw 0xf0 = -16 -> -0.5
  EXPECT_EQ(x.to_double(), -0.5);
  ap_fixed<8, 3> y;
  y.range() = x.range();  // raw copy between words
  EXPECT_EQ(y.to_double(), -0.5);
  y[1] = x[4];
  EXPECT_EQ(raw_of(y), -14);
  // ap_uint<W>(x) converts the value (its integer part), not the raw bits.
  EXPECT_EQ((ap_uint<8>(ap_fixed<8, 4>(5.75)).to_uint()), 5u);
  EXPECT_EQ((ap_fixed<8, 4>(5.75).range(7, 0).to_uint()), 0x5cu);
  // Raw bits into a fixed-point word the vendor ways.
  ap_fixed<16, 6> z;
  z.range(15, 0) = ap_uint<16>(0x8000);
  EXPECT_EQ(z.to_double(), -32.0);
  z.setBits(0x10400);  // only the low 16 bits count
  EXPECT_EQ(z.to_double(), 1.0);
  EXPECT_EQ((ap_fixed<8, 3>::bitsToFixed(0xe0).to_double()), -1.0);
}

TEST(SUITE_FIXED_API, ShiftsMoveTheRawWordAndKeepTheType) {
  const ap_fixed<8, 4> x = 1.5;
  EXPECT_TRUE((std::is_same<decltype(x << 1), ap_fixed<8, 4>>::value));
  EXPECT_EQ((x << 1).to_double(), 3.0);
  EXPECT_EQ((x >> 2).to_double(), 0.375);
  EXPECT_EQ((x >> -1).to_double(), 3.0);
  EXPECT_EQ((ap_fixed<8, 4>(-1.5) >> 3).to_double(), -0.1875);  // arithmetic: floor
  // Bits shifted out are lost, with no saturation even under AP_SAT (the vendor's behaviour).
  EXPECT_EQ((ap_fixed<8, 4>(5.0) << 1).to_double(), -6.0);
  EXPECT_EQ((ap_fixed<8, 4, AP_TRN, AP_SAT>(5.0) << 1).to_double(), -6.0);
  ap_ufixed<8, 4> u = 9.5;
  u >>= 1;
  EXPECT_EQ(u.to_double(), 4.75);
  u <<= ap_uint<2>(2);
  EXPECT_EQ(u.to_double(), 3.0);  // 19.0 wraps modulo 16
}

TEST(SUITE_FIXED_API, ComparisonsWithIntegersAndDoubles) {
  const ap_fixed<8, 4> x = -2.5;
  EXPECT_TRUE(x < 0);
  EXPECT_TRUE(x > -3);
  EXPECT_TRUE(-3 < x);
  EXPECT_TRUE(x == -2.5);
  EXPECT_TRUE(-2.5 == x);
  EXPECT_TRUE(x < -2.25);  // (with a float this is ambiguous, as with the vendor's header)
  EXPECT_TRUE(x != ap_int<3>(-2));
  EXPECT_TRUE(ap_int<3>(-3) < x);
  EXPECT_TRUE((ap_ufixed<8, 8>(255) > ap_fixed<8, 8>(-1)));
  EXPECT_TRUE((ap_ufixed<64, 64>(~0ULL) > ap_fixed<64, 64>(-1)));
  EXPECT_TRUE((ap_ufixed<64, 64>(~0ULL) > ap_fixed<64, 0>(0.5)));
  EXPECT_TRUE((ap_ufixed<64, 1>::carmen_from_raw(1) > ap_fixed<64, 100>(0)));  // 2^-63 > 0
  EXPECT_TRUE((ap_ufixed<64, 1>::carmen_from_raw(1) < ap_fixed<64, 100>::carmen_from_raw(1)));
  EXPECT_FALSE((ap_fixed<64, 1>::carmen_from_raw(-1) == ap_fixed<64, 100>(0)));
}

TEST(SUITE_FIXED_API, MixedIntegerOperandsAreFixedPointValuesOfTheirWidth) {
  const ap_fixed<8, 4> x = 1.5;
  expect_fixed_format<decltype(x + 1)>(33 + 4, 33, true);  // int is ap_fixed<32, 32>
  expect_fixed_format<decltype(x * ap_uint<3>(5))>(11, 7, true);
  expect_fixed_format<decltype(true + x)>(9, 5, true);
  EXPECT_EQ((x + 1).to_double(), 2.5);
  EXPECT_EQ((2 * x).to_double(), 3.0);
  EXPECT_EQ((x * ap_uint<3>(5)).to_double(), 7.5);
  EXPECT_EQ((x - ap_int<4>(-3)).to_double(), 4.5);
  EXPECT_EQ((ap_int<4>(-3) - x).to_double(), -4.5);
  ap_fixed<8, 4, AP_TRN, AP_SAT> acc = 6.0;
  acc += 3;  // 9 saturates to 7.9375
  EXPECT_EQ(acc.to_double(), 8.0 - 1.0 / 16);
  acc -= ap_int<8>(20);  // -12.0625 saturates to -8
  EXPECT_EQ(acc.to_double(), -8.0);
  acc = 1.25;
  acc *= 2;
  EXPECT_EQ(acc.to_double(), 2.5);
  ++acc;
  EXPECT_EQ(acc.to_double(), 3.5);
  acc--;
  EXPECT_EQ(acc.to_double(), 2.5);
}

TEST(SUITE_FIXED_API, WrapAndSaturationOfAnAccumulator) {
  ap_fixed<8, 8> wrap = 127;
  wrap += 1;
  EXPECT_EQ(wrap.to_int(), -128);
  ap_fixed<8, 8, AP_TRN, AP_SAT> sat = 127;
  sat += 1;
  EXPECT_EQ(sat.to_int(), 127);
  ap_ufixed<4, 2> u = 3.75;
  u += ap_ufixed<4, 2>(0.25);
  EXPECT_EQ(u.to_double(), 0.0);
}

TEST(SUITE_FIXED_API, PrintsItsValue) {
  std::ostringstream os;
  os << ap_fixed<8, 4>(-1.25) << " " << ap_ufixed<8, 0>(0.5) << " " << ap_int<8>(-5) << " "
     << ap_uint<64>(~0ULL);
  EXPECT_EQ(os.str(), "-1.25 0.5 -5 18446744073709551615");
}

// ------------------------------------------------------------------------------------------
// 64-bit results against 128-bit integer arithmetic (fixed seed).
// ------------------------------------------------------------------------------------------

template <class T>
T random_value(std::mt19937_64& rng) {
  return T::carmen_from_raw(rng());  // carmen_from_raw wraps the 64 random bits to W
}

TEST(SUITE_WIDE, ProductsOfTwo32BitOperandsAreExact64BitWords) {
  std::mt19937_64 rng(20240611);
  for (int k = 0; k < 20000; ++k) {
    const ap_fixed<32, 7> a = random_value<ap_fixed<32, 7>>(rng);
    const ap_fixed<32, -3> b = random_value<ap_fixed<32, -3>>(rng);
    const ap_ufixed<32, 16> c = random_value<ap_ufixed<32, 16>>(rng);
    const ap_ufixed<32, 40> d = random_value<ap_ufixed<32, 40>>(rng);
    static_assert(std::is_same<decltype(a * b), ap_fixed<64, 4>>::value, "signed x signed");
    static_assert(std::is_same<decltype(c * d), ap_ufixed<64, 56>>::value, "unsigned x unsigned");
    static_assert(std::is_same<decltype(a * c), ap_fixed<64, 23>>::value, "signed x unsigned");
    ASSERT_EQ(raw_of(a * b), raw_of(a) * raw_of(b));
    ASSERT_EQ(static_cast<u128>(raw_of(c * d)),
              static_cast<u128>(raw_of(c)) * static_cast<u128>(raw_of(d)));
    ASSERT_EQ(raw_of(a * c), raw_of(a) * raw_of(c));
    ASSERT_EQ(raw_of(c * a), raw_of(a) * raw_of(c));
  }
}

TEST(SUITE_WIDE, SumsAndDifferencesOf63BitOperandsAreExact) {
  std::mt19937_64 rng(7);
  for (int k = 0; k < 20000; ++k) {
    const ap_fixed<63, 10> a = random_value<ap_fixed<63, 10>>(rng);
    const ap_fixed<63, 10> b = random_value<ap_fixed<63, 10>>(rng);
    const ap_ufixed<63, 10> c = random_value<ap_ufixed<63, 10>>(rng);
    const ap_ufixed<63, 10> d = random_value<ap_ufixed<63, 10>>(rng);
    static_assert(std::is_same<decltype(a + b), ap_fixed<64, 11>>::value, "sum");
    static_assert(std::is_same<decltype(c + d), ap_ufixed<64, 11>>::value, "unsigned sum");
    static_assert(std::is_same<decltype(c - d), ap_fixed<64, 11>>::value, "unsigned difference");
    ASSERT_EQ(raw_of(a + b), raw_of(a) + raw_of(b));
    ASSERT_EQ(raw_of(a - b), raw_of(a) - raw_of(b));
    ASSERT_EQ(raw_of(c + d), raw_of(c) + raw_of(d));
    ASSERT_EQ(raw_of(c - d), raw_of(c) - raw_of(d));
    ASSERT_EQ(a < b, raw_of(a) < raw_of(b));
  }
}

TEST(SUITE_WIDE, NarrowingA64BitProductMatchesTheDefinition) {
  std::mt19937_64 rng(99);
  for (int k = 0; k < 20000; ++k) {
    const ap_fixed<32, 7> a = random_value<ap_fixed<32, 7>>(rng);
    const ap_fixed<32, -3> b = random_value<ap_fixed<32, -3>>(rng);
    const ap_fixed<64, 4> p = a * b;
    const i128 raw = raw_of(p);
    const ap_fixed<16, 2, AP_RND_CONV, AP_SAT> n1 = p;
    const ap_ufixed<12, -4, AP_RND_ZERO, AP_SAT_SYM> n2 = p;
    const ap_fixed<20, 1, AP_TRN_ZERO, AP_SAT_ZERO> n3 = p;
    const ap_fixed<64, 3, AP_RND_INF, AP_SAT> n4 = p;
    ASSERT_EQ(raw_of(n1),
              reference_convert(raw, {64, 4, true}, {16, 2, true}, AP_RND_CONV, AP_SAT));
    ASSERT_EQ(raw_of(n2),
              reference_convert(raw, {64, 4, true}, {12, -4, false}, AP_RND_ZERO, AP_SAT_SYM));
    ASSERT_EQ(raw_of(n3),
              reference_convert(raw, {64, 4, true}, {20, 1, true}, AP_TRN_ZERO, AP_SAT_ZERO));
    ASSERT_EQ(raw_of(n4), reference_convert(raw, {64, 4, true}, {64, 3, true}, AP_RND_INF, AP_SAT));
  }
}

TEST(SUITE_WIDE, CompoundAssignmentBeyond64BitsIsExactThenNarrowed) {
  std::mt19937_64 rng(3);
  for (int k = 0; k < 20000; ++k) {
    // The full-precision sum is ap_fixed<97, 33>, the product ap_fixed<80, 30>.
    ap_fixed<64, 32, AP_RND, AP_SAT> acc = random_value<ap_fixed<64, 32>>(rng);
    const ap_fixed<64, 0> y = random_value<ap_fixed<64, 0>>(rng);
    const i128 sum = raw_of(acc) * pow2(32) + raw_of(y);
    const i128 want_sum = reference_convert(sum, {97, 33, true}, {64, 32, true}, AP_RND, AP_SAT);
    acc += y;
    ASSERT_EQ(raw_of(acc), want_sum);
    ap_fixed<40, 20, AP_RND_CONV, AP_SAT> m = random_value<ap_fixed<40, 20>>(rng);
    const ap_fixed<40, 10> z = random_value<ap_fixed<40, 10>>(rng);
    const i128 want_product = reference_convert(raw_of(m) * raw_of(z), {80, 30, true},
                                                {40, 20, true}, AP_RND_CONV, AP_SAT);
    m *= z;
    ASSERT_EQ(raw_of(m), want_product);
  }
}

TEST(SUITE_WIDE, MultiplyAccumulateEqualsTheExactSum) {
  // The data path's MAC: 16-bit weights and inputs into an accumulator at their fraction
  // (27 bits) wide enough for any 216 products (|w x| < 8).
  std::mt19937_64 rng(11);
  ap_fixed<40, 13> acc = 0;
  i128 exact = 0;
  for (int k = 0; k < 216; ++k) {
    const ap_fixed<16, 2, AP_RND_CONV, AP_SAT> w = random_value<ap_fixed<16, 2>>(rng);
    const ap_fixed<16, 3, AP_RND_CONV, AP_SAT> x = random_value<ap_fixed<16, 3>>(rng);
    acc += w * x;
    exact += raw_of(w) * raw_of(x);
  }
  EXPECT_EQ(raw_of(acc), exact);
  const ap_fixed<16, 5, AP_RND_CONV, AP_SAT> u = acc;
  EXPECT_EQ(raw_of(u),
            reference_convert(exact, {40, 13, true}, {16, 5, true}, AP_RND_CONV, AP_SAT));
}

// ------------------------------------------------------------------------------------------
// ap_int / ap_uint.
// ------------------------------------------------------------------------------------------

TEST(SUITE_INT, ResultTypesAreTheVendorsFullPrecisionTypes) {
  EXPECT_TRUE((std::is_same<decltype(ap_int<8>() + ap_int<8>()), ap_int<9>>::value));
  EXPECT_TRUE((std::is_same<decltype(ap_uint<8>() + ap_int<8>()), ap_int<10>>::value));
  EXPECT_TRUE((std::is_same<decltype(ap_uint<8>() + ap_uint<8>()), ap_uint<9>>::value));
  EXPECT_TRUE((std::is_same<decltype(ap_uint<8>() - ap_uint<8>()), ap_int<9>>::value));
  EXPECT_TRUE((std::is_same<decltype(ap_uint<8>() * ap_int<4>()), ap_int<12>>::value));
  EXPECT_TRUE((std::is_same<decltype(ap_int<8>() / ap_int<4>()), ap_int<9>>::value));
  EXPECT_TRUE((std::is_same<decltype(ap_uint<8>() / ap_uint<4>()), ap_uint<8>>::value));
  EXPECT_TRUE((std::is_same<decltype(ap_int<8>() % ap_uint<4>()), ap_int<5>>::value));
  EXPECT_TRUE((std::is_same<decltype(ap_uint<8>() & ap_int<4>()), ap_int<9>>::value));
  EXPECT_TRUE((std::is_same<decltype(ap_int<8>() + 1), ap_int<33>>::value));
  EXPECT_TRUE((std::is_same<decltype(-ap_uint<8>()), ap_int<9>>::value));
  EXPECT_TRUE((std::is_same<decltype(ap_uint<8>() << 3), ap_uint<8>>::value));
  EXPECT_TRUE((std::is_same<decltype(~ap_int<5>()), ap_int<5>>::value));
}

TEST(SUITE_INT, ArithmeticIsExactAndAssignmentWraps) {
  const ap_int<8> a = 127;
  EXPECT_EQ((a + ap_int<8>(1)).to_int(), 128);
  const ap_int<8> wrapped = a + ap_int<8>(1);
  EXPECT_EQ(wrapped.to_int(), -128);
  ap_int<8> b = 127;
  b += 1;
  EXPECT_EQ(b.to_int(), -128);
  EXPECT_EQ(ap_int<8>(200).to_int(), -56);
  EXPECT_EQ(ap_uint<4>(-1).to_uint(), 15u);
  ap_uint<4> c = 15;
  ++c;
  EXPECT_EQ(c.to_uint(), 0u);
  c--;
  EXPECT_EQ(c.to_uint(), 15u);
  c *= 3;
  EXPECT_EQ(c.to_uint(), 13u);  // 45 mod 16
  EXPECT_EQ((ap_uint<8>(3) - ap_uint<8>(5)).to_int(), -2);
  EXPECT_EQ((ap_int<8>(-128) * ap_int<8>(-128)).to_int(), 16384);
  EXPECT_EQ((-ap_uint<8>(255)).to_int(), -255);
  EXPECT_EQ((~ap_uint<4>(5)).to_uint(), 10u);
  EXPECT_EQ((~ap_int<4>(5)).to_int(), -6);
  EXPECT_EQ((ap_uint<8>(0xf0) ^ ap_int<4>(-1)).to_int(), 0xf0 ^ -1);
  EXPECT_EQ((ap_uint<8>(0xf0) | 0x0f).to_int(), 0xff);
  const long long implicit = ap_int<8>(-3);
  EXPECT_EQ(implicit, -3);
  const int table[8] = {0, 10, 20, 30, 40, 50, 60, 70};
  EXPECT_EQ(table[ap_uint<3>(5)], 50);
}

TEST(SUITE_INT, DivisionAndRemainderTruncateTowardsZero) {
  EXPECT_EQ((ap_int<8>(-7) / ap_int<8>(2)).to_int(), -3);
  EXPECT_EQ((ap_int<8>(-7) % ap_int<8>(2)).to_int(), -1);
  EXPECT_EQ((ap_int<8>(7) % ap_int<8>(-2)).to_int(), 1);
  EXPECT_EQ((ap_uint<8>(200) / ap_int<8>(-3)).to_int(), -66);
  EXPECT_EQ((ap_int<8>(-128) / ap_int<8>(-1)).to_int(), 128);
  EXPECT_EQ((ap_uint<64>(~0ULL) / ap_uint<64>(3)).to_uint64(), 6148914691236517205ULL);
  EXPECT_EQ((ap_int<64>(-9) / ap_uint<64>(2)).to_int64(), -4);
  ap_int<8> d = -100;
  d /= 3;
  EXPECT_EQ(d.to_int(), -33);
  d %= 5;
  EXPECT_EQ(d.to_int(), -3);
}

TEST(SUITE_INT, ShiftsKeepTheTypeAndNegativeCountsReverse) {
  EXPECT_EQ((ap_int<8>(-16) >> 2).to_int(), -4);
  EXPECT_EQ((ap_uint<8>(0x81) << 1).to_uint(), 0x02u);
  EXPECT_EQ((ap_int<8>(1) << -1).to_int(), 0);
  EXPECT_EQ((ap_int<8>(64) << 1).to_int(), -128);
  EXPECT_EQ((ap_uint<8>(0xf0) >> 100).to_uint(), 0u);
  EXPECT_EQ((ap_int<8>(-1) >> 100).to_int(), -1);
  EXPECT_EQ((ap_uint<8>(1) << ap_uint<4>(7)).to_uint(), 0x80u);
  ap_uint<16> x = 0x1234;
  x <<= 4;
  EXPECT_EQ(x.to_uint(), 0x2340u);
  x >>= ap_int<3>(-1);
  EXPECT_EQ(x.to_uint(), 0x4680u);
}

TEST(SUITE_INT, ComparisonsAreExactAcrossSignedness) {
  EXPECT_TRUE(ap_int<8>(-1) < ap_uint<8>(255));
  EXPECT_TRUE(ap_int<8>(-1) != ap_uint<8>(255));
  EXPECT_TRUE(ap_uint<64>(~0ULL) > ap_int<64>(-1));
  EXPECT_TRUE(ap_uint<64>(1ULL << 63) > ap_int<64>(0x7fffffffffffffffLL));
  EXPECT_TRUE(ap_int<5>(-3) == -3);
  EXPECT_TRUE(-3 == ap_int<5>(-3));
  EXPECT_TRUE(ap_uint<5>(31) > -1);  // exact, not the C conversion of -1 to unsigned
  EXPECT_TRUE(ap_uint<5>(31) <= 31u);
}

TEST(SUITE_INT, BitsAndRangesReadAndWrite) {
  ap_uint<16> x = 0;
  x.range(11, 4) = 0xab;
  EXPECT_EQ(x.to_uint(), 0x0ab0u);
  x[0] = 1;
  EXPECT_EQ(x.to_uint(), 0x0ab1u);
  x.range(15, 12) = x.range(7, 4);
  EXPECT_EQ(x.to_uint(), 0xbab1u);
  EXPECT_EQ(x(15, 8).to_uint(), 0xbau);
  EXPECT_TRUE(x[15]);
  EXPECT_FALSE(x[14]);
  EXPECT_EQ((ap_uint<4>(x.range(3, 0))).to_uint(), 1u);
  ap_int<8> s = 0;
  s[7] = true;
  EXPECT_EQ(s.to_int(), -128);
  s.set(0);
  s.clear(7);
  EXPECT_EQ(s.to_int(), 1);
  s.range() = 0xff;
  EXPECT_EQ(s.to_int(), -1);
  EXPECT_TRUE(s.and_reduce());
  EXPECT_FALSE(ap_uint<4>(0).or_reduce());
  EXPECT_TRUE(ap_uint<4>(7).xor_reduce());
  ap_uint<8> r = 0x81;
  r.lrotate(1);
  EXPECT_EQ(r.to_uint(), 0x03u);
  r.reverse();
  EXPECT_EQ(r.to_uint(), 0xc0u);
  EXPECT_EQ(ap_uint<64>(~0ULL).range(63, 60).to_uint(), 0xfu);
}

// ------------------------------------------------------------------------------------------
// hls::stream.
// ------------------------------------------------------------------------------------------

TEST(SUITE_STREAM, IsAFifoWithSizeAndNeverFull) {
  hls::stream<ap_fixed<16, 4>> s("slopes");
  EXPECT_EQ(s.carmen_name(), "slopes");
  EXPECT_TRUE(s.empty());
  EXPECT_FALSE(s.full());
  s.write(1.5);
  s << ap_fixed<16, 4>(-2.25);
  s.write(ap_fixed<16, 4>(3));
  EXPECT_EQ(s.size(), 3u);
  EXPECT_FALSE(s.empty());
  EXPECT_EQ(s.read().to_double(), 1.5);
  ap_fixed<16, 4> v;
  s >> v;
  EXPECT_EQ(v.to_double(), -2.25);
  s.read(v);
  EXPECT_EQ(v.to_double(), 3.0);
  EXPECT_TRUE(s.empty());
  EXPECT_FALSE(s.read_nb(v));
  EXPECT_TRUE(s.write_nb(v));
  EXPECT_TRUE(s.read_nb(v));
  EXPECT_EQ(s.size(), 0u);
}

TEST(SUITE_DEATH, ReadingAnEmptyStreamAborts) {
  hls::stream<int> s("empty_fifo");
  EXPECT_DEATH(s.read(), "hls::stream 'empty_fifo' is read while empty");
}

TEST(SUITE_DEATH, DivisionByZeroAborts) {
  const ap_int<8> one = 1;
  const ap_int<8> zero = 0;
  EXPECT_DEATH(one / zero, "division by zero");
  const ap_fixed<8, 4> half = 0.5;
  const ap_fixed<8, 4> none = 0;
  EXPECT_DEATH(half / none, "division by zero");
}

}  // namespace
