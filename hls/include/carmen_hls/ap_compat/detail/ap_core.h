// carmen_hls ap_compat: the shared core of the compatible ap_int / ap_fixed implementation.
//
// Not a vendor header and not meant to be included directly: kernel code includes
// carmen_hls/types.h, which picks these compat headers or the vendor's. This file holds the
// mode enums and forward declarations in the vendor spelling (global namespace) and, in
// carmen_hls::ap_detail, the 128-bit helpers and the one requantisation routine every
// fixed-point conversion goes through.
//
// Representation (all types): the raw word is kept in one int64_t (signed types) or uint64_t
// (unsigned types), always sign- or zero-extended from bit W-1. Every arithmetic result is exact
// in its full-precision type, so ring operations work on the 64-bit words directly; only a
// narrowing conversion (requantize) looks at quantisation and overflow, and its shift amounts are
// template constants.
#ifndef CARMEN_HLS_AP_COMPAT_DETAIL_AP_CORE_H_
#define CARMEN_HLS_AP_COMPAT_DETAIL_AP_CORE_H_

#if defined(__AP_INT_H__) || defined(__AP_FIXED_H__) || defined(__AP_COMMON_H__)
#error \
    "carmen_hls ap_compat: the vendor ap_int.h / ap_fixed.h is already included; use one set (carmen_hls/types.h chooses)"
#endif

#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <type_traits>

/// Quantisation modes (vendor spelling and order).
enum ap_q_mode {
  AP_RND,          ///< nearest, ties towards +inf
  AP_RND_ZERO,     ///< nearest, ties towards zero
  AP_RND_MIN_INF,  ///< nearest, ties towards -inf
  AP_RND_INF,      ///< nearest, ties away from zero
  AP_RND_CONV,     ///< nearest, ties to even
  AP_TRN,          ///< floor (the default)
  AP_TRN_ZERO      ///< towards zero
};

/// Overflow modes (vendor spelling and order). AP_WRAP_SM is not supported (static_assert).
enum ap_o_mode {
  AP_SAT,       ///< clamp to [min, max]
  AP_SAT_ZERO,  ///< 0 on overflow
  AP_SAT_SYM,   ///< clamp to [-max, max] (signed; as AP_SAT for unsigned)
  AP_WRAP,      ///< keep the low W bits (the default)
  AP_WRAP_SM    ///< sign-magnitude wrap: unsupported
};

typedef long long ap_slong;
typedef unsigned long long ap_ulong;

template <int W, bool S>
struct ap_int_base;
template <int W>
struct ap_int;
template <int W>
struct ap_uint;
template <int W, int I, bool S, ap_q_mode Q = AP_TRN, ap_o_mode O = AP_WRAP, int N = 0>
struct ap_fixed_base;
template <int W, int I, ap_q_mode Q = AP_TRN, ap_o_mode O = AP_WRAP, int N = 0>
struct ap_fixed;
template <int W, int I, ap_q_mode Q = AP_TRN, ap_o_mode O = AP_WRAP, int N = 0>
struct ap_ufixed;

namespace carmen_hls {
namespace ap_detail {

__extension__ typedef __int128 i128;
__extension__ typedef unsigned __int128 u128;

#define CARMEN_AP_INLINE inline __attribute__((always_inline))

/// Constructor tag: the argument is a raw word; it is wrapped to the width.
struct raw_tag {};
/// Constructor tag: the argument is a raw word already sign/zero-extended from bit W-1.
struct exact_tag {};

/// Host-side precondition failure (the C simulation aborts, as the vendor's does).
[[noreturn]] inline void fatal(const char* what) {
  std::fprintf(stderr, "ERROR [carmen_hls ap_compat]: %s\n", what);
  std::fflush(stderr);
  std::abort();
}

constexpr int imin(int a, int b) { return a < b ? a : b; }
constexpr int imax(int a, int b) { return a > b ? a : b; }
/// Keeps shift amounts of never-taken branches legal (every W is also static_asserted).
constexpr int clamp_width(int w) { return imax(1, imin(w, 64)); }

template <class T>
struct if_integral : std::enable_if<std::is_integral<T>::value, int> {};

/// A built-in integer type seen as an ap_[u]int: its width and signedness.
template <class T>
struct native_int {
  static const int width = std::is_same<T, bool>::value ? 1 : static_cast<int>(sizeof(T) * 8);
  static const bool is_signed = std::is_signed<T>::value;
};

inline bool is_negative(int64_t x) { return x < 0; }
inline bool is_negative(uint64_t) { return false; }

/// bits wrapped to W bits and sign- (S) or zero-extended to 64.
template <int W, bool S>
CARMEN_AP_INLINE uint64_t wrap_bits(uint64_t bits) {
  constexpr int kPad = 64 - clamp_width(W);
  return S ? static_cast<uint64_t>(static_cast<int64_t>(bits << kPad) >> kPad)
           : (bits << kPad) >> kPad;
}

/// The exact value of a W-bit word as a signed integer: int64_t when it fits, i128 otherwise
/// (only a 64-bit unsigned word, or a full-precision intermediate wider than 64 bits).
template <int W, bool S>
struct value_type {
  typedef typename std::conditional<(W + (S ? 0 : 1) <= 64), int64_t, i128>::type type;
};

template <int W, bool S, class R>
CARMEN_AP_INLINE typename value_type<W, S>::type value_of(R raw) {
  return static_cast<typename value_type<W, S>::type>(raw);
}

/// Left shifts of signed values without the pre-C++20 undefined behaviour.
CARMEN_AP_INLINE int64_t shl(int64_t x, int k) {
  return static_cast<int64_t>(static_cast<uint64_t>(x) << k);
}
CARMEN_AP_INLINE i128 shl(i128 x, int k) { return static_cast<i128>(static_cast<u128>(x) << k); }

template <class T>
CARMEN_AP_INLINE int sign3(T a, T b) {
  return a < b ? -1 : (b < a ? 1 : 0);
}

/// Three-way comparison of a * 2^-Fa with b * 2^-Fb where Fa >= Fb (a is on the finer grid):
/// exact for any formats. a fits Wa bits (signed Sa), b fits Wb bits.
template <int Wa, int Fa, bool Sa, int Wb, int Fb, bool Sb, class A, class B>
CARMEN_AP_INLINE int compare_finer(A a, B b) {
  constexpr int kS = imax(0, Fa - Fb);
  constexpr int kAlignedBits = Wb + kS + (Sb ? 0 : 1);  // b * 2^kS as a signed integer
  constexpr bool kFits64 = kAlignedBits <= 64 && Wa + (Sa ? 0 : 1) <= 64;
  if (kFits64) {
    return sign3<int64_t>(static_cast<int64_t>(a), shl(static_cast<int64_t>(b), imin(kS, 63)));
  }
  if (kAlignedBits <= 127) {
    return sign3<i128>(static_cast<i128>(a), shl(static_cast<i128>(b), imin(kS, 126)));
  }
  // b * 2^kS needs more than 127 bits: compare floor(a / 2^kS) with b, then the remainder.
  // |a| < 2^64, so any kS >= 65 gives the same answer as kS = 126.
  constexpr int kSc = imin(kS, 126);
  const i128 wa = static_cast<i128>(a);
  const i128 wb = static_cast<i128>(b);
  const i128 q = wa >> kSc;
  if (q != wb) return q < wb ? -1 : 1;
  return (static_cast<u128>(wa) & ((static_cast<u128>(1) << kSc) - 1)) != 0 ? 1 : 0;
}

/// Three-way comparison of a * 2^-F1 with b * 2^-F2, exact.
template <int W1, int F1, bool S1, int W2, int F2, bool S2, class A, class B>
CARMEN_AP_INLINE int compare(A a, B b) {
  return F1 >= F2 ? compare_finer<W1, F1, S1, W2, F2, S2>(a, b)
                  : -compare_finer<W2, F2, S2, W1, F1, S1>(b, a);
}

/// 2^e as a double (exact for |e| <= 1022), usable in constant expressions.
constexpr double pow2(int e) {
  double r = 1.0;
  while (e > 0) {
    r *= 2.0;
    --e;
  }
  while (e < 0) {
    r *= 0.5;
    ++e;
  }
  return r;
}

/// raw * 2^-F rounded once to double (to nearest even), as the vendor's to_double.
template <int F, class R>
inline double raw_to_double(R raw) {
  constexpr bool kScaleIsExact = F > -900 && F < 1000;  // no overflow or subnormal on the way
  return kScaleIsExact ? static_cast<double>(raw) * pow2(-F)
                       : std::ldexp(static_cast<double>(raw), -F);
}

/// raw * 2^-F rounded once to float.
template <int F, class R>
inline float raw_to_float(R raw) {
  constexpr bool kScaleIsExact = F > -60 && F < 100;
  return kScaleIsExact ? static_cast<float>(raw) * static_cast<float>(pow2(-F))
                       : std::ldexp(static_cast<float>(raw), -F);
}

// ------------------------------------------------------------------------------------------
// Requantisation: the exact value x * 2^-F1 to a <W2, F2, S2> word under Q then O.
// ------------------------------------------------------------------------------------------

/// The bias b such that floor((x + b) / 2^d) is x / 2^d rounded by mode Q (d >= 1). The caller
/// guarantees |x| + 2^d fits T.
template <ap_q_mode Q, class T>
CARMEN_AP_INLINE T round_bias(T x, int d) {
  const T one = 1;
  const T half = one << (d - 1);
  const T neg = x < 0 ? one : 0;
  switch (Q) {
    case AP_TRN:
      return 0;
    case AP_TRN_ZERO:
      return neg != 0 ? (half << 1) - one : 0;  // ceil for negative x
    case AP_RND:
      return half;
    case AP_RND_MIN_INF:
      return half - one;
    case AP_RND_INF:
      return half - neg;  // ties up if x >= 0, down if x < 0
    case AP_RND_ZERO:
      return half - (one - neg);  // ties down if x >= 0, up if x < 0
    case AP_RND_CONV:
      return half - one + ((x >> d) & one);  // ties up only from an odd floor
  }
  return 0;
}

/// Largest raw value of a <W, S> word.
template <int W, bool S>
constexpr i128 max_raw() {
  return S ? (static_cast<i128>(1) << (clamp_width(W) - 1)) - 1
           : (static_cast<i128>(1) << clamp_width(W)) - 1;
}

/// Smallest raw value an overflow mode lets through: -max for AP_SAT_SYM on a signed word.
/// A 1-bit signed word has max 0; the vendor saturates it to its minimum (-1) even under
/// AP_SAT_SYM (overflow_adjust sets the sign bit, then ORs in bit 0), and so does this.
template <int W, bool S, ap_o_mode O>
constexpr i128 low_raw() {
  return !S                           ? 0
         : (O == AP_SAT_SYM && W > 1) ? -max_raw<W, S>()
                                      : -(static_cast<i128>(1) << (clamp_width(W) - 1));
}

/// q is the quantised value in target LSBs. Saturates it (kCheck) or wraps it to W2 bits.
template <int W2, bool S2, ap_o_mode O, bool kCheck, class T>
CARMEN_AP_INLINE uint64_t finish(T q) {
  if (kCheck) {
    constexpr i128 kMax = max_raw<W2, S2>();
    constexpr i128 kLow = low_raw<W2, S2, O>();
    const i128 wide = static_cast<i128>(q);
    if (wide > kMax) return O == AP_SAT_ZERO ? 0 : static_cast<uint64_t>(kMax);
    if (wide < kLow) return O == AP_SAT_ZERO ? 0 : static_cast<uint64_t>(kLow);
  }
  return wrap_bits<W2, S2>(static_cast<uint64_t>(q));
}

/// The value is x * 2^s in target LSBs (s >= 0, exact: no quantisation). Saturates (kCheck,
/// by comparing x with the target limits shifted right) or wraps.
template <int W2, bool S2, ap_o_mode O, bool kCheck, class T>
CARMEN_AP_INLINE uint64_t finish_shl(T x, int s) {
  if (kCheck) {
    const int sc = s < 126 ? s : 126;  // any s >= 65 overflows every non-zero x alike
    const i128 hi = max_raw<W2, S2>() >> sc;
    const i128 lo = -((-low_raw<W2, S2, O>()) >> sc);  // ceil(low / 2^s)
    const i128 wide = static_cast<i128>(x);
    if (wide > hi) return O == AP_SAT_ZERO ? 0 : static_cast<uint64_t>(max_raw<W2, S2>());
    if (wide < lo) return O == AP_SAT_ZERO ? 0 : static_cast<uint64_t>(low_raw<W2, S2, O>());
  }
  return wrap_bits<W2, S2>(s >= 64 ? 0 : static_cast<uint64_t>(x) << s);
}

/// Converts the exact value v * 2^-F1 (v fits W1 bits, signed S1) to the raw word of a
/// <W2, F2, S2> format: quantise with Q first, then overflow with O. Returns the word
/// sign/zero-extended to 64 bits. All shift amounts are template constants; a same-or-finer
/// fraction with AP_WRAP (or a target that cannot overflow) compiles to a shift and a sign
/// extension.
template <int W2, int F2, bool S2, ap_q_mode Q, ap_o_mode O, int W1, int F1, bool S1, class V>
CARMEN_AP_INLINE uint64_t requantize(V v) {
  static_assert(W1 >= 1 && W1 <= 120,
                "carmen_hls ap_compat: a full-precision intermediate wider than 120 bits");
  constexpr int kDrop = F1 - F2;  // > 0: fraction bits dropped (quantisation); < 0: shift left
  constexpr int kI1 = W1 - F1;
  constexpr int kI2 = W2 - F2;
  constexpr bool kRounds = kDrop > 0 && Q != AP_TRN && !(Q == AP_TRN_ZERO && !S1);
  // The vendor's test for "the target may overflow": no overflow mode work is done otherwise.
  constexpr bool kCheck =
      O != AP_WRAP &&
      ((S1 && !S2) ||
       kI2 - (S2 ? 1 : 0) < kI1 - (S1 ? 1 : 0) + ((kRounds || (S1 && O == AP_SAT_SYM)) ? 1 : 0));
  // |v| < 2^60 leaves room for the rounding bias (<= 2^61) in 64 bits.
  typedef typename std::conditional<(W1 <= 60), int64_t, i128>::type T;
  const T x = static_cast<T>(v);
  if (kDrop > 0) {
    // Dropping more than W1 + 1 bits gives the same result as W1 + 1: |v| < 2^W1 <= half an LSB.
    constexpr int kD = imax(1, imin(kDrop, W1 + 1));
    const T q = kRounds ? (x + round_bias<Q>(x, kD)) >> kD : x >> kD;
    return finish<W2, S2, O, kCheck>(q);
  }
  return finish_shl<W2, S2, O, kCheck>(x, imax(0, -kDrop));
}

/// requantize for a run-time scale: the value v * 2^-drop in target LSBs, |v| < 2^53.
template <int W2, bool S2, ap_q_mode Q, ap_o_mode O>
inline uint64_t requantize_runtime(int64_t v, int drop) {
  if (drop > 0) {
    const int d = drop < 55 ? drop : 55;  // |v| < 2^54 = half an LSB beyond this
    return finish<W2, S2, O, O != AP_WRAP>((v + round_bias<Q>(v, d)) >> d);
  }
  return finish_shl<W2, S2, O, O != AP_WRAP>(v, -drop);
}

/// A double to the raw word of a <W2, F2, S2> format, exactly (the double is decomposed into
/// its integer significand and exponent), under Q then O. NaN is undefined: it asserts in debug
/// builds and gives 0 otherwise. +-inf overflow (saturate; 0 under AP_WRAP and AP_SAT_ZERO).
template <int W2, int F2, bool S2, ap_q_mode Q, ap_o_mode O>
inline uint64_t from_double(double x) {
  assert(!std::isnan(x) && "carmen_hls ap_compat: NaN converted to a fixed-point type");
  if (std::isnan(x) || x == 0.0) return 0;
  if (std::isinf(x)) return requantize_runtime<W2, S2, Q, O>(x > 0 ? 1 : -1, -1000);
  int e = 0;
  const double m = std::frexp(x, &e);                            // x = m 2^e, |m| in [0.5, 1)
  const int64_t mant = static_cast<int64_t>(std::ldexp(m, 53));  // exact, |mant| < 2^53
  // x = mant 2^(e - 53) = mant 2^-(53 - e - F2) target LSBs.
  return requantize_runtime<W2, S2, Q, O>(mant, 53 - e - F2);
}

// ------------------------------------------------------------------------------------------
// Integer helpers shared by ap_int and ap_fixed.
// ------------------------------------------------------------------------------------------

/// Magnitude of a shift count, and whether it is negative (reverses the shift, as the vendor).
template <class T>
CARMEN_AP_INLINE uint64_t shift_magnitude(T sh, bool* reverse, std::true_type /*signed*/) {
  *reverse = sh < 0;
  return *reverse ? 0 - static_cast<uint64_t>(sh) : static_cast<uint64_t>(sh);
}
template <class T>
CARMEN_AP_INLINE uint64_t shift_magnitude(T sh, bool* reverse, std::false_type /*unsigned*/) {
  *reverse = false;
  return static_cast<uint64_t>(sh);
}

/// A <W, S> word shifted left by n (low W bits kept) or right by n (arithmetic if signed).
template <int W, bool S>
CARMEN_AP_INLINE uint64_t shift_left_bits(uint64_t bits, uint64_t n) {
  return n >= 64 ? 0 : wrap_bits<W, S>(bits << n);
}
template <int W, bool S>
CARMEN_AP_INLINE uint64_t shift_right_bits(uint64_t bits, uint64_t n) {
  if (S) {
    return static_cast<uint64_t>(static_cast<int64_t>(bits) >> (n >= 63 ? 63 : n));
  }
  return n >= 64 ? 0 : bits >> n;
}
template <int W, bool S, class T>
CARMEN_AP_INLINE uint64_t shift_bits(uint64_t bits, T sh, bool left) {
  bool reverse = false;
  const uint64_t n =
      shift_magnitude(sh, &reverse, std::integral_constant<bool, std::is_signed<T>::value>());
  return (left != reverse) ? shift_left_bits<W, S>(bits, n) : shift_right_bits<W, S>(bits, n);
}

/// Truncating (C) division and remainder of exact values; division by zero aborts.
template <int W1, bool S1, int W2, bool S2, class A, class B>
inline uint64_t div_bits(A a, B b) {
  if (b == 0) fatal("division by zero");
  // int64 suffices unless an operand is 64-bit unsigned or INT64_MIN / -1 can occur.
  constexpr bool kNarrow =
      W1 + (S1 ? 0 : 1) <= 64 && W2 + (S2 ? 0 : 1) <= 64 && !(S1 && S2 && W1 == 64);
  if (kNarrow) return static_cast<uint64_t>(static_cast<int64_t>(a) / static_cast<int64_t>(b));
  return static_cast<uint64_t>(value_of<W1, S1>(a) / static_cast<i128>(value_of<W2, S2>(b)));
}
template <int W1, bool S1, int W2, bool S2, class A, class B>
inline uint64_t mod_bits(A a, B b) {
  if (b == 0) fatal("modulo by zero");
  constexpr bool kNarrow =
      W1 + (S1 ? 0 : 1) <= 64 && W2 + (S2 ? 0 : 1) <= 64 && !(S1 && S2 && W1 == 64);
  if (kNarrow) return static_cast<uint64_t>(static_cast<int64_t>(a) % static_cast<int64_t>(b));
  return static_cast<uint64_t>(value_of<W1, S1>(a) % static_cast<i128>(value_of<W2, S2>(b)));
}

CARMEN_AP_INLINE uint64_t low_mask(int n) {
  return n >= 64 ? ~uint64_t{0} : (uint64_t{1} << n) - 1;
}

}  // namespace ap_detail
}  // namespace carmen_hls

#endif  // CARMEN_HLS_AP_COMPAT_DETAIL_AP_CORE_H_
