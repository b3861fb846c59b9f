// carmen_hls ap_compat: ap_fixed<W,I,Q,O,N> / ap_ufixed<W,I,Q,O,N>, a bit-accurate subset of
// the Vitis HLS arbitrary-precision fixed-point types (vendor spelling, global namespace) for
// 1 <= W <= 64. Includes ap_int.h.
//
// Written from the documented semantics (UG1399 "Arbitrary Precision Data Types"); no vendor
// code. Kernel code includes carmen_hls/types.h instead of this file, so that
// -DCARMEN_HLS_VENDOR_HEADERS switches to the vendor's <ap_fixed.h>.
//
// ap_fixed<W, I>: W bits, I integer bits including the sign (I may be negative or exceed W),
// value = raw * 2^(I - W), raw a W-bit two's complement word (ap_ufixed: plain binary).
// Semantics, as the vendor's:
//   * Construction and assignment from any ap_fixed, ap_int, built-in integer (as an
//     ap_[u]int of its width), float or double (exactly: significand and exponent) apply the
//     target's quantisation Q first, then its overflow mode O.
//   * a * b is exact: W1 + W2 bits, I1 + I2 integer bits, signed if either is. a + b:
//     I = max(I1 + (S2 && !S1), I2 + (S1 && !S2)) + 1, F = max(F1, F2), signed if either is.
//     a - b: the same width, and always signed (the vendor's minus_s = true: even
//     ap_ufixed - ap_ufixed is an ap_fixed). a / b: W1 + S2 + max(F2, 0) bits, I1 + S2 + F2
//     integer bits, the quotient truncated towards zero. & | ^: the aligned operands in
//     max(...) integer bits. Every result type is ap_fixed/ap_ufixed with AP_TRN, AP_WRAP.
//   * +=, -=, *=, /= ... compute the full-precision result, then assign with the left
//     operand's Q and O. -x is W + 1 bits, I + 1, signed.
//   * << and >> by an integer keep the type and shift the raw word (bits shifted out are lost,
//     no quantisation or saturation: the vendor's non-SystemC behaviour).
//   * Comparisons between fixed-point and integer types are exact across formats; against a
//     double they compare to_double() (as the vendor). There are no arithmetic operators with
//     float or double (as the vendor: x + 0.5 does not compile; write x + T(0.5)).
//   * to_int(), to_long(), to_int64() ... truncate towards zero; to_double() / to_float()
//     round once to nearest even. Implicit conversions to the built-in types exist, as the
//     vendor's.
//   * range(hi, lo) / range() read the raw bits as an ap_uint and are assignable; x[i] is a bit
//     proxy; setBits(bits) and bitsToFixed(bits) set raw bits. ap_uint<W>(x) converts the value
//     (its integer part), not the raw bits.
// Limits of this compat version: W <= 64 and every full-precision result <= 64 bits (compound
// assignments <= 120 bits internally); N (saturation bits) must be 0; AP_WRAP_SM unsupported;
// no string constructors or to_string().
//
// Compat-only extensions (tests only, never in kernel code): carmen_raw() (raw word sign/
// zero-extended to 64 bits) and T::carmen_from_raw(bits).
#ifndef CARMEN_HLS_AP_COMPAT_AP_FIXED_H_
#define CARMEN_HLS_AP_COMPAT_AP_FIXED_H_

#include <ostream>

#include "carmen_hls/ap_compat/ap_int.h"

namespace carmen_hls {
namespace ap_detail {

template <int W, int I, bool S, ap_q_mode Q = AP_TRN, ap_o_mode O = AP_WRAP, int N = 0>
struct fixed_type {
  typedef ap_fixed<W, I, Q, O, N> type;
};
template <int W, int I, ap_q_mode Q, ap_o_mode O, int N>
struct fixed_type<W, I, false, Q, O, N> {
  typedef ap_ufixed<W, I, Q, O, N> type;
};

/// Full-precision result types of <W1, I1, S1> op <W2, I2, S2> (the vendor's RType).
template <int W1, int I1, bool S1, int W2, int I2, bool S2>
struct fixed_rtype {
  static constexpr int kF1 = W1 - I1;
  static constexpr int kF2 = W2 - I2;
  static constexpr int kF = imax(kF1, kF2);
  static constexpr int kI = imax(I1 + ((S2 && !S1) ? 1 : 0), I2 + ((S1 && !S2) ? 1 : 0));
  static constexpr bool kS = S1 || S2;
  typedef typename fixed_type<W1 + W2, I1 + I2, kS>::type mult;
  typedef typename fixed_type<kI + 1 + kF, kI + 1, kS>::type plus;
  typedef typename fixed_type<kI + 1 + kF, kI + 1, true>::type minus;
  typedef
      typename fixed_type<(S2 ? 1 : 0) + W1 + imax(kF2, 0), (S2 ? 1 : 0) + I1 + kF2, kS>::type div;
  typedef typename fixed_type<kI + kF, kI, kS>::type logic;
};

/// An ap_[u]int as the fixed-point value <W, W> (exact).
template <int W, bool S>
CARMEN_AP_INLINE ap_fixed_base<W, W, S> as_fixed(const ap_int_base<W, S>& x) {
  return ap_fixed_base<W, W, S>(exact_tag(), static_cast<uint64_t>(x.carmen_raw()));
}
/// A built-in integer as the fixed-point value of its width (int: <32, 32>), exact.
template <class T, typename if_integral<T>::type = 0>
CARMEN_AP_INLINE ap_fixed_base<native_int<T>::width, native_int<T>::width, native_int<T>::is_signed>
as_fixed(T x) {
  return ap_fixed_base<native_int<T>::width, native_int<T>::width, native_int<T>::is_signed>(
      exact_tag(), static_cast<uint64_t>(x));
}

/// The raw word of a <W, F> value aligned to F + k fraction bits (exact in the result type).
template <int K, class R>
CARMEN_AP_INLINE uint64_t aligned(R raw) {
  return static_cast<uint64_t>(raw) << imax(0, imin(K, 63));
}

/// (a +- b) exactly, then requantised into <W1, F1, S1, Q, O>: the compound assignment. The
/// sum is formed in the vendor's full-precision format, which may exceed 64 bits here.
template <int W1, int F1, bool S1, ap_q_mode Q, ap_o_mode O, int W2, int F2, bool S2, bool kSub,
          class A, class B>
CARMEN_AP_INLINE uint64_t add_requantize(A a, B b) {
  constexpr int kI1 = W1 - F1;
  constexpr int kI2 = W2 - F2;
  constexpr int kF = imax(F1, F2);
  constexpr int kI = imax(kI1 + ((S2 && !S1) ? 1 : 0), kI2 + ((S1 && !S2) ? 1 : 0)) + 1;
  constexpr int kW = kI + kF;
  constexpr bool kS = kSub || S1 || S2;
  static_assert(kW <= 120, "carmen_hls ap_compat: += / -= intermediate wider than 120 bits");
  typedef typename value_type<kW, kS>::type V;
  constexpr int kMaxShift = sizeof(V) * 8 - 2;
  const V x = shl(static_cast<V>(value_of<W1, S1>(a)), imax(0, imin(kF - F1, kMaxShift)));
  const V y = shl(static_cast<V>(value_of<W2, S2>(b)), imax(0, imin(kF - F2, kMaxShift)));
  return requantize<W1, F1, S1, Q, O, kW, kF, kS>(kSub ? x - y : x + y);
}

/// (a * b) exactly, then requantised into <W1, F1, S1, Q, O>: the compound *=.
template <int W1, int F1, bool S1, ap_q_mode Q, ap_o_mode O, int W2, int F2, bool S2, class A,
          class B>
CARMEN_AP_INLINE uint64_t mul_requantize(A a, B b) {
  constexpr int kW = W1 + W2;
  constexpr bool kS = S1 || S2;
  static_assert(kW <= 120, "carmen_hls ap_compat: *= intermediate wider than 120 bits");
  typedef typename value_type<kW, kS>::type V;
  const V p = static_cast<V>(value_of<W1, S1>(a)) * static_cast<V>(value_of<W2, S2>(b));
  return requantize<W1, F1, S1, Q, O, kW, F1 + F2, kS>(p);
}

}  // namespace ap_detail
}  // namespace carmen_hls

template <int W, int I, bool S, ap_q_mode Q, ap_o_mode O, int N>
using af_bit_ref = carmen_hls::ap_detail::bit_ref<ap_fixed_base<W, I, S, Q, O, N>>;
template <int W, int I, bool S, ap_q_mode Q, ap_o_mode O, int N>
using af_range_ref = carmen_hls::ap_detail::range_ref<ap_fixed_base<W, I, S, Q, O, N>>;

/// Common base of ap_fixed (S = true) and ap_ufixed (S = false).
template <int W, int I, bool S, ap_q_mode Q, ap_o_mode O, int N>
struct ap_fixed_base {
  static_assert(W >= 1 && W <= 64,
                "carmen_hls ap_compat: ap_[u]fixed<W, I> needs 1 <= W <= 64 (a full-precision "
                "result wider than 64 bits also stops here: narrow an operand first)");
  static_assert(N == 0, "carmen_hls ap_compat: saturation bits (N != 0) are not supported");
  static_assert(O != AP_WRAP_SM, "carmen_hls ap_compat: AP_WRAP_SM is not supported");

  static const int width = W;
  static const int iwidth = I;
  static const ap_q_mode qmode = Q;
  static const ap_o_mode omode = O;
  static const bool sign_flag = S;
  /// Compat-only: the type of carmen_raw().
  typedef typename std::conditional<S, int64_t, uint64_t>::type carmen_raw_type;

  ap_fixed_base() : v_(0) {}
  template <int W2, int I2, bool S2, ap_q_mode Q2, ap_o_mode O2, int N2>
  ap_fixed_base(const ap_fixed_base<W2, I2, S2, Q2, O2, N2>& x)
      : v_(convert<W2, W2 - I2, S2>(x.carmen_raw())) {}
  template <int W2, bool S2>
  ap_fixed_base(const ap_int_base<W2, S2>& x) : v_(convert<W2, 0, S2>(x.carmen_raw())) {}
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  ap_fixed_base(T x)
      : v_(convert<carmen_hls::ap_detail::native_int<T>::width, 0,
                   carmen_hls::ap_detail::native_int<T>::is_signed>(
            static_cast<
                typename std::conditional<std::is_signed<T>::value, int64_t, uint64_t>::type>(x))) {
  }
  ap_fixed_base(double x) : v_(store(carmen_hls::ap_detail::from_double<W, W - I, S, Q, O>(x))) {}
  ap_fixed_base(float x) : ap_fixed_base(static_cast<double>(x)) {}
  /// The value of the selected bits as an unsigned integer (as the vendor), not raw bits.
  template <class Owner>
  ap_fixed_base(const carmen_hls::ap_detail::range_ref<Owner>& r)
      : v_(convert<Owner::width, 0, false>(r.carmen_bits())) {}
  template <class Owner>
  ap_fixed_base(const carmen_hls::ap_detail::bit_ref<Owner>& b)
      : v_(convert<1, 0, false>(uint64_t{b.to_bool() ? 1u : 0u})) {}
  ap_fixed_base(carmen_hls::ap_detail::raw_tag, uint64_t raw)
      : v_(store(carmen_hls::ap_detail::wrap_bits<W, S>(raw))) {}
  ap_fixed_base(carmen_hls::ap_detail::exact_tag, uint64_t raw) : v_(store(raw)) {}

  /// Compat-only extension (tests only): the raw word, sign/zero-extended to 64 bits.
  carmen_raw_type carmen_raw() const { return v_; }

  /// The vendor's raw-bit setters: the low W bits of bits become the raw word.
  ap_fixed_base& setBits(unsigned long long bits) {
    v_ = store(carmen_hls::ap_detail::wrap_bits<W, S>(bits));
    return *this;
  }
  static ap_fixed_base bitsToFixed(unsigned long long bits) {
    return ap_fixed_base(carmen_hls::ap_detail::raw_tag(), bits);
  }

  // Conversions to integers truncate towards zero (C semantics), then wrap.
  ap_int_base<carmen_hls::ap_detail::imax(I, 1), S> to_ap_int_base() const {
    return ap_int_base<carmen_hls::ap_detail::imax(I, 1), S>(*this);
  }
  char to_char() const { return static_cast<char>(int_bits()); }
  int to_int() const { return static_cast<int>(int_bits()); }
  unsigned to_uint() const { return static_cast<unsigned>(int_bits()); }
  long to_long() const { return static_cast<long>(int_bits()); }
  unsigned long to_ulong() const { return static_cast<unsigned long>(int_bits()); }
  long long to_int64() const { return static_cast<long long>(int_bits()); }
  unsigned long long to_uint64() const { return static_cast<unsigned long long>(int_bits()); }
  double to_double() const { return carmen_hls::ap_detail::raw_to_double<W - I>(v_); }
  float to_float() const { return carmen_hls::ap_detail::raw_to_float<W - I>(v_); }

  operator long double() const { return static_cast<long double>(to_double()); }
  operator double() const { return to_double(); }
  operator float() const { return to_float(); }
  operator bool() const { return v_ != 0; }
  operator char() const { return static_cast<char>(int_bits()); }
  operator signed char() const { return static_cast<signed char>(int_bits()); }
  operator unsigned char() const { return static_cast<unsigned char>(int_bits()); }
  operator short() const { return static_cast<short>(int_bits()); }
  operator unsigned short() const { return static_cast<unsigned short>(int_bits()); }
  operator int() const { return static_cast<int>(int_bits()); }
  operator unsigned int() const { return static_cast<unsigned int>(int_bits()); }
  operator long() const { return static_cast<long>(int_bits()); }
  operator unsigned long() const { return static_cast<unsigned long>(int_bits()); }
  operator long long() const { return static_cast<long long>(int_bits()); }
  operator unsigned long long() const { return static_cast<unsigned long long>(int_bits()); }

  // Queries.
  int length() const { return W; }
  int wl() const { return W; }
  int iwl() const { return I; }
  ap_q_mode q_mode() const { return Q; }
  ap_o_mode o_mode() const { return O; }
  int n_bits() const { return N; }
  bool is_zero() const { return v_ == 0; }
  bool is_neg() const { return carmen_hls::ap_detail::is_negative(v_); }

  // Raw bits.
  af_range_ref<W, I, S, Q, O, N> range(int hi, int lo) {
    return af_range_ref<W, I, S, Q, O, N>(this, hi, lo);
  }
  af_range_ref<W, I, S, Q, O, N> range(int hi, int lo) const {
    return af_range_ref<W, I, S, Q, O, N>(const_cast<ap_fixed_base*>(this), hi, lo);
  }
  af_range_ref<W, I, S, Q, O, N> range() { return range(W - 1, 0); }
  af_range_ref<W, I, S, Q, O, N> range() const { return range(W - 1, 0); }
  af_range_ref<W, I, S, Q, O, N> operator()(int hi, int lo) { return range(hi, lo); }
  af_range_ref<W, I, S, Q, O, N> operator()(int hi, int lo) const { return range(hi, lo); }
  af_bit_ref<W, I, S, Q, O, N> operator[](int i) { return af_bit_ref<W, I, S, Q, O, N>(this, i); }
  bool operator[](int i) const {
    if (i < 0 || i >= W) carmen_hls::ap_detail::fatal("bit index out of range");
    return ((word() >> i) & 1) != 0;
  }
  af_bit_ref<W, I, S, Q, O, N> bit(int i) { return (*this)[i]; }
  bool bit(int i) const { return (*this)[i]; }

  // Compound assignment: full precision, then this type's Q and O.
  template <int W2, int I2, bool S2, ap_q_mode Q2, ap_o_mode O2, int N2>
  ap_fixed_base& operator+=(const ap_fixed_base<W2, I2, S2, Q2, O2, N2>& y) {
    v_ = store(carmen_hls::ap_detail::add_requantize<W, W - I, S, Q, O, W2, W2 - I2, S2, false>(
        v_, y.carmen_raw()));
    return *this;
  }
  template <int W2, int I2, bool S2, ap_q_mode Q2, ap_o_mode O2, int N2>
  ap_fixed_base& operator-=(const ap_fixed_base<W2, I2, S2, Q2, O2, N2>& y) {
    v_ = store(carmen_hls::ap_detail::add_requantize<W, W - I, S, Q, O, W2, W2 - I2, S2, true>(
        v_, y.carmen_raw()));
    return *this;
  }
  template <int W2, int I2, bool S2, ap_q_mode Q2, ap_o_mode O2, int N2>
  ap_fixed_base& operator*=(const ap_fixed_base<W2, I2, S2, Q2, O2, N2>& y) {
    v_ = store(carmen_hls::ap_detail::mul_requantize<W, W - I, S, Q, O, W2, W2 - I2, S2>(
        v_, y.carmen_raw()));
    return *this;
  }
  template <int W2, int I2, bool S2, ap_q_mode Q2, ap_o_mode O2, int N2>
  ap_fixed_base& operator/=(const ap_fixed_base<W2, I2, S2, Q2, O2, N2>& y) {
    return *this = *this / y;
  }
  template <int W2, int I2, bool S2, ap_q_mode Q2, ap_o_mode O2, int N2>
  ap_fixed_base& operator&=(const ap_fixed_base<W2, I2, S2, Q2, O2, N2>& y) {
    return *this = *this & y;
  }
  template <int W2, int I2, bool S2, ap_q_mode Q2, ap_o_mode O2, int N2>
  ap_fixed_base& operator|=(const ap_fixed_base<W2, I2, S2, Q2, O2, N2>& y) {
    return *this = *this | y;
  }
  template <int W2, int I2, bool S2, ap_q_mode Q2, ap_o_mode O2, int N2>
  ap_fixed_base& operator^=(const ap_fixed_base<W2, I2, S2, Q2, O2, N2>& y) {
    return *this = *this ^ y;
  }
  // ... with an ap_[u]int or a built-in integer as the right operand.
#define CARMEN_AF_COMPOUND_INT(OP)                                             \
  template <int W2, bool S2>                                                   \
  ap_fixed_base& operator OP(const ap_int_base<W2, S2>& y) {                   \
    return *this OP carmen_hls::ap_detail::as_fixed(y);                        \
  }                                                                            \
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0> \
  ap_fixed_base& operator OP(T y) {                                            \
    return *this OP carmen_hls::ap_detail::as_fixed(y);                        \
  }
  CARMEN_AF_COMPOUND_INT(+=)
  CARMEN_AF_COMPOUND_INT(-=)
  CARMEN_AF_COMPOUND_INT(*=)
  CARMEN_AF_COMPOUND_INT(/=)
  CARMEN_AF_COMPOUND_INT(&=)
  CARMEN_AF_COMPOUND_INT(|=)
  CARMEN_AF_COMPOUND_INT(^=)
#undef CARMEN_AF_COMPOUND_INT

  // Shifts of the raw word; the type (and its modes) is kept.
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  typename carmen_hls::ap_detail::fixed_type<W, I, S, Q, O, N>::type operator<<(T sh) const {
    return shifted(sh, true);
  }
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  typename carmen_hls::ap_detail::fixed_type<W, I, S, Q, O, N>::type operator>>(T sh) const {
    return shifted(sh, false);
  }
  template <int W2, bool S2>
  typename carmen_hls::ap_detail::fixed_type<W, I, S, Q, O, N>::type operator<<(
      const ap_int_base<W2, S2>& sh) const {
    return shifted(sh.carmen_raw(), true);
  }
  template <int W2, bool S2>
  typename carmen_hls::ap_detail::fixed_type<W, I, S, Q, O, N>::type operator>>(
      const ap_int_base<W2, S2>& sh) const {
    return shifted(sh.carmen_raw(), false);
  }
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  ap_fixed_base& operator<<=(T sh) {
    v_ = store(carmen_hls::ap_detail::shift_bits<W, S>(word(), sh, true));
    return *this;
  }
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  ap_fixed_base& operator>>=(T sh) {
    v_ = store(carmen_hls::ap_detail::shift_bits<W, S>(word(), sh, false));
    return *this;
  }
  template <int W2, bool S2>
  ap_fixed_base& operator<<=(const ap_int_base<W2, S2>& sh) {
    return *this <<= sh.carmen_raw();
  }
  template <int W2, bool S2>
  ap_fixed_base& operator>>=(const ap_int_base<W2, S2>& sh) {
    return *this >>= sh.carmen_raw();
  }

  // Increment and decrement add or subtract 1 with this type's Q and O.
  ap_fixed_base& operator++() { return *this += true; }
  ap_fixed_base& operator--() { return *this -= true; }
  typename carmen_hls::ap_detail::fixed_type<W, I, S, Q, O, N>::type operator++(int) {
    const typename carmen_hls::ap_detail::fixed_type<W, I, S, Q, O, N>::type old(*this);
    ++*this;
    return old;
  }
  typename carmen_hls::ap_detail::fixed_type<W, I, S, Q, O, N>::type operator--(int) {
    const typename carmen_hls::ap_detail::fixed_type<W, I, S, Q, O, N>::type old(*this);
    --*this;
    return old;
  }

  // Unary operators.
  typename carmen_hls::ap_detail::fixed_type<W, I, S>::type operator+() const {
    return typename carmen_hls::ap_detail::fixed_type<W, I, S>::type(
        carmen_hls::ap_detail::exact_tag(), word());
  }
  typename carmen_hls::ap_detail::fixed_type<W + 1, I + 1, true>::type operator-() const {
    return typename carmen_hls::ap_detail::fixed_type<W + 1, I + 1, true>::type(
        carmen_hls::ap_detail::exact_tag(), 0 - word());
  }
  typename carmen_hls::ap_detail::fixed_type<W, I, S>::type operator~() const {
    return typename carmen_hls::ap_detail::fixed_type<W, I, S>::type(
        carmen_hls::ap_detail::raw_tag(), ~word());
  }
  bool operator!() const { return v_ == 0; }

  // Comparisons with a double compare to_double(), as the vendor.
  bool operator==(double d) const { return to_double() == d; }
  bool operator!=(double d) const { return to_double() != d; }
  bool operator<(double d) const { return to_double() < d; }
  bool operator<=(double d) const { return to_double() <= d; }
  bool operator>(double d) const { return to_double() > d; }
  bool operator>=(double d) const { return to_double() >= d; }

 private:
  static carmen_raw_type store(uint64_t raw) { return static_cast<carmen_raw_type>(raw); }
  /// The raw word of this format holding the exact value raw * 2^-F2 of a <W2, F2, S2> word.
  template <int W2, int F2, bool S2, class R>
  static carmen_raw_type convert(R raw) {
    return store(carmen_hls::ap_detail::requantize<W, W - I, S, Q, O, W2, F2, S2>(
        carmen_hls::ap_detail::value_of<W2, S2>(raw)));
  }
  uint64_t word() const { return static_cast<uint64_t>(v_); }
  /// The integer part truncated towards zero, wrapped to max(I, 1) bits (at most 64).
  uint64_t int_bits() const {
    return carmen_hls::ap_detail::requantize<carmen_hls::ap_detail::imin(
                                                 carmen_hls::ap_detail::imax(I, 1), 64),
                                             0, S, AP_TRN_ZERO, AP_WRAP, W, W - I, S>(
        carmen_hls::ap_detail::value_of<W, S>(v_));
  }
  template <class T>
  typename carmen_hls::ap_detail::fixed_type<W, I, S, Q, O, N>::type shifted(T sh,
                                                                             bool left) const {
    return typename carmen_hls::ap_detail::fixed_type<W, I, S, Q, O, N>::type(
        carmen_hls::ap_detail::exact_tag(),
        carmen_hls::ap_detail::shift_bits<W, S>(word(), sh, left));
  }

  carmen_raw_type v_;
};

template <int W, int I, bool S, ap_q_mode Q, ap_o_mode O, int N>
const int ap_fixed_base<W, I, S, Q, O, N>::width;
template <int W, int I, bool S, ap_q_mode Q, ap_o_mode O, int N>
const int ap_fixed_base<W, I, S, Q, O, N>::iwidth;
template <int W, int I, bool S, ap_q_mode Q, ap_o_mode O, int N>
const ap_q_mode ap_fixed_base<W, I, S, Q, O, N>::qmode;
template <int W, int I, bool S, ap_q_mode Q, ap_o_mode O, int N>
const ap_o_mode ap_fixed_base<W, I, S, Q, O, N>::omode;
template <int W, int I, bool S, ap_q_mode Q, ap_o_mode O, int N>
const bool ap_fixed_base<W, I, S, Q, O, N>::sign_flag;

/// Signed fixed point: W bits, I integer bits (sign included), quantisation Q, overflow O.
template <int W, int I, ap_q_mode Q, ap_o_mode O, int N>
struct ap_fixed : ap_fixed_base<W, I, true, Q, O, N> {
  typedef ap_fixed_base<W, I, true, Q, O, N> Base;
  ap_fixed() = default;
  template <class T,
            typename std::enable_if<std::is_constructible<Base, const T&>::value, int>::type = 0>
  ap_fixed(const T& x) : Base(x) {}
  ap_fixed(carmen_hls::ap_detail::raw_tag tag, uint64_t raw) : Base(tag, raw) {}
  ap_fixed(carmen_hls::ap_detail::exact_tag tag, uint64_t raw) : Base(tag, raw) {}
  /// Compat-only extension (tests only): the value whose raw word is bits (wrapped to W).
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  static ap_fixed carmen_from_raw(T bits) {
    return ap_fixed(carmen_hls::ap_detail::raw_tag(), static_cast<uint64_t>(bits));
  }
};

/// Unsigned fixed point: W bits, I integer bits, quantisation Q, overflow O.
template <int W, int I, ap_q_mode Q, ap_o_mode O, int N>
struct ap_ufixed : ap_fixed_base<W, I, false, Q, O, N> {
  typedef ap_fixed_base<W, I, false, Q, O, N> Base;
  ap_ufixed() = default;
  template <class T,
            typename std::enable_if<std::is_constructible<Base, const T&>::value, int>::type = 0>
  ap_ufixed(const T& x) : Base(x) {}
  ap_ufixed(carmen_hls::ap_detail::raw_tag tag, uint64_t raw) : Base(tag, raw) {}
  ap_ufixed(carmen_hls::ap_detail::exact_tag tag, uint64_t raw) : Base(tag, raw) {}
  /// Compat-only extension (tests only): the value whose raw word is bits (wrapped to W).
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  static ap_ufixed carmen_from_raw(T bits) {
    return ap_ufixed(carmen_hls::ap_detail::raw_tag(), static_cast<uint64_t>(bits));
  }
};

// ------------------------------------------------------------------------------------------
// Binary operators. Every result is exact in its full-precision type, so the 64-bit word
// arithmetic below already is the result's raw word, sign/zero-extended.
// ------------------------------------------------------------------------------------------

#define CARMEN_AF_PARAMS(n) int W##n, int I##n, bool S##n, ap_q_mode Q##n, ap_o_mode O##n, int N##n
#define CARMEN_AF_TYPE(n) ap_fixed_base<W##n, I##n, S##n, Q##n, O##n, N##n>
#define CARMEN_AF_RT(KIND) typename carmen_hls::ap_detail::fixed_rtype<W1, I1, S1, W2, I2, S2>::KIND

template <CARMEN_AF_PARAMS(1), CARMEN_AF_PARAMS(2)>
inline CARMEN_AF_RT(mult) operator*(const CARMEN_AF_TYPE(1) & a, const CARMEN_AF_TYPE(2) & b) {
  return CARMEN_AF_RT(mult)(
      carmen_hls::ap_detail::exact_tag(),
      static_cast<uint64_t>(a.carmen_raw()) * static_cast<uint64_t>(b.carmen_raw()));
}

// +, -, &, |, ^ align both words to the finer fraction first.
#define CARMEN_AF_ALIGNED_BINARY(OP, KIND)                                        \
  template <CARMEN_AF_PARAMS(1), CARMEN_AF_PARAMS(2)>                             \
  inline CARMEN_AF_RT(KIND) operator OP(const CARMEN_AF_TYPE(1) & a,              \
                                        const CARMEN_AF_TYPE(2) & b) {            \
    typedef carmen_hls::ap_detail::fixed_rtype<W1, I1, S1, W2, I2, S2> RT;        \
    return CARMEN_AF_RT(KIND)(                                                    \
        carmen_hls::ap_detail::exact_tag(),                                       \
        carmen_hls::ap_detail::aligned<RT::kF - RT::kF1>(a.carmen_raw())          \
            OP carmen_hls::ap_detail::aligned<RT::kF - RT::kF2>(b.carmen_raw())); \
  }

CARMEN_AF_ALIGNED_BINARY(+, plus)
CARMEN_AF_ALIGNED_BINARY(-, minus)
CARMEN_AF_ALIGNED_BINARY(&, logic)
CARMEN_AF_ALIGNED_BINARY(|, logic)
CARMEN_AF_ALIGNED_BINARY(^, logic)

#undef CARMEN_AF_ALIGNED_BINARY

/// a / b: the quotient of a * 2^max(F2, 0) by b's raw word, truncated towards zero.
template <CARMEN_AF_PARAMS(1), CARMEN_AF_PARAMS(2)>
inline CARMEN_AF_RT(div) operator/(const CARMEN_AF_TYPE(1) & a, const CARMEN_AF_TYPE(2) & b) {
  using carmen_hls::ap_detail::i128;
  const i128 den = static_cast<i128>(carmen_hls::ap_detail::value_of<W2, S2>(b.carmen_raw()));
  if (den == 0) carmen_hls::ap_detail::fatal("division by zero");
  const i128 num = carmen_hls::ap_detail::shl(
      static_cast<i128>(carmen_hls::ap_detail::value_of<W1, S1>(a.carmen_raw())),
      carmen_hls::ap_detail::imax(0, carmen_hls::ap_detail::imin(W2 - I2, 63)));
  return CARMEN_AF_RT(div)(carmen_hls::ap_detail::exact_tag(), static_cast<uint64_t>(num / den));
}

// Mixed operands: an ap_[u]int or a built-in integer is the fixed-point value of its width.
#define CARMEN_AF_MIXED_BINARY(OP)                                                   \
  template <CARMEN_AF_PARAMS(1), int W2, bool S2>                                    \
  inline auto operator OP(const CARMEN_AF_TYPE(1) & a, const ap_int_base<W2, S2>& b) \
      ->decltype(a OP carmen_hls::ap_detail::as_fixed(b)) {                          \
    return a OP carmen_hls::ap_detail::as_fixed(b);                                  \
  }                                                                                  \
  template <int W1, bool S1, CARMEN_AF_PARAMS(2)>                                    \
  inline auto operator OP(const ap_int_base<W1, S1>& a, const CARMEN_AF_TYPE(2) & b) \
      ->decltype(carmen_hls::ap_detail::as_fixed(a) OP b) {                          \
    return carmen_hls::ap_detail::as_fixed(a) OP b;                                  \
  }                                                                                  \
  template <CARMEN_AF_PARAMS(1), class T,                                            \
            typename carmen_hls::ap_detail::if_integral<T>::type = 0>                \
  inline auto operator OP(const CARMEN_AF_TYPE(1) & a, T b)                          \
      ->decltype(a OP carmen_hls::ap_detail::as_fixed(b)) {                          \
    return a OP carmen_hls::ap_detail::as_fixed(b);                                  \
  }                                                                                  \
  template <class T, CARMEN_AF_PARAMS(2),                                            \
            typename carmen_hls::ap_detail::if_integral<T>::type = 0>                \
  inline auto operator OP(T a, const CARMEN_AF_TYPE(2) & b)                          \
      ->decltype(carmen_hls::ap_detail::as_fixed(a) OP b) {                          \
    return carmen_hls::ap_detail::as_fixed(a) OP b;                                  \
  }

CARMEN_AF_MIXED_BINARY(+)
CARMEN_AF_MIXED_BINARY(-)
CARMEN_AF_MIXED_BINARY(*)
CARMEN_AF_MIXED_BINARY(/)
CARMEN_AF_MIXED_BINARY(&)
CARMEN_AF_MIXED_BINARY(|)
CARMEN_AF_MIXED_BINARY(^)

#undef CARMEN_AF_MIXED_BINARY

// Comparisons: exact across formats (and with ap_[u]int and built-in integers); a double on
// the left compares with to_double(), as the vendor.
#define CARMEN_AF_COMPARE(OP)                                                          \
  template <CARMEN_AF_PARAMS(1), CARMEN_AF_PARAMS(2)>                                  \
  inline bool operator OP(const CARMEN_AF_TYPE(1) & a, const CARMEN_AF_TYPE(2) & b) {  \
    return carmen_hls::ap_detail::compare<W1, W1 - I1, S1, W2, W2 - I2, S2>(           \
        carmen_hls::ap_detail::value_of<W1, S1>(a.carmen_raw()),                       \
        carmen_hls::ap_detail::value_of<W2, S2>(b.carmen_raw())) OP 0;                 \
  }                                                                                    \
  template <CARMEN_AF_PARAMS(1), int W2, bool S2>                                      \
  inline bool operator OP(const CARMEN_AF_TYPE(1) & a, const ap_int_base<W2, S2>& b) { \
    return a OP carmen_hls::ap_detail::as_fixed(b);                                    \
  }                                                                                    \
  template <int W1, bool S1, CARMEN_AF_PARAMS(2)>                                      \
  inline bool operator OP(const ap_int_base<W1, S1>& a, const CARMEN_AF_TYPE(2) & b) { \
    return carmen_hls::ap_detail::as_fixed(a) OP b;                                    \
  }                                                                                    \
  template <CARMEN_AF_PARAMS(1), class T,                                              \
            typename carmen_hls::ap_detail::if_integral<T>::type = 0>                  \
  inline bool operator OP(const CARMEN_AF_TYPE(1) & a, T b) {                          \
    return a OP carmen_hls::ap_detail::as_fixed(b);                                    \
  }                                                                                    \
  template <class T, CARMEN_AF_PARAMS(2),                                              \
            typename carmen_hls::ap_detail::if_integral<T>::type = 0>                  \
  inline bool operator OP(T a, const CARMEN_AF_TYPE(2) & b) {                          \
    return carmen_hls::ap_detail::as_fixed(a) OP b;                                    \
  }                                                                                    \
  template <CARMEN_AF_PARAMS(2)>                                                       \
  inline bool operator OP(double a, const CARMEN_AF_TYPE(2) & b) {                     \
    return a OP b.to_double();                                                         \
  }

CARMEN_AF_COMPARE(==)
CARMEN_AF_COMPARE(!=)
CARMEN_AF_COMPARE(<)
CARMEN_AF_COMPARE(<=)
CARMEN_AF_COMPARE(>)
CARMEN_AF_COMPARE(>=)

#undef CARMEN_AF_COMPARE
#undef CARMEN_AF_RT
#undef CARMEN_AF_TYPE
#undef CARMEN_AF_PARAMS

template <int W, int I, bool S, ap_q_mode Q, ap_o_mode O, int N>
inline std::ostream& operator<<(std::ostream& os, const ap_fixed_base<W, I, S, Q, O, N>& x) {
  return os << x.to_double();
}

#endif  // CARMEN_HLS_AP_COMPAT_AP_FIXED_H_
