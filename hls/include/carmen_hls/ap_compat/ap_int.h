// carmen_hls ap_compat: ap_int<W> / ap_uint<W>, a bit-accurate subset of the Vitis HLS
// arbitrary-precision integer types (vendor spelling, global namespace) for 1 <= W <= 64.
//
// Written from the documented semantics (UG1399 "Arbitrary Precision Data Types"); no vendor
// code. Kernel code includes carmen_hls/types.h instead of this file, so that
// -DCARMEN_HLS_VENDOR_HEADERS switches to the vendor's <ap_int.h>.
//
// Semantics, as the vendor's:
//   * a + b, a - b, a * b, a / b, a % b, a & b, a | b, a ^ b return the full-precision result:
//     +: max(W1 + (S2 && !S1), W2 + (S1 && !S2)) + 1 bits, signed if either is; -: the same
//     width, always signed; *: W1 + W2; /: W1 + S2 (truncates towards zero); %: min(W1, W2 +
//     (S1 && !S2)) bits with the dividend's sign; & | ^: max(...) bits. A built-in integer
//     operand counts as an ap_[u]int of its own width (int: ap_int<32>).
//   * Assignment, construction and compound assignment (+= ...) wrap to W bits; from a double,
//     truncation towards zero then wrap; from an ap_fixed, its integer part truncated towards
//     zero, then wrap.
//   * << and >> keep the left operand's type (bits shifted out are lost; >> is arithmetic for
//     signed types; a negative count shifts the other way). Comparisons are exact across
//     widths and signedness.
//   * Implicit conversion to long long / unsigned long long (the vendor's RetType).
// Limits of this compat version: W <= 64, and so is every full-precision result (a wider
// result is a compile-time error: narrow an operand); no concatenation operator, no string
// constructors, range(hi, lo) needs hi >= lo.
//
// Compat-only extensions (not in the vendor headers; tests only, never in kernel code):
// carmen_raw() returns the raw word sign/zero-extended to 64 bits, T::carmen_from_raw(bits)
// builds a value from raw bits. Kernel code gets and sets raw bits the vendor way:
// x.range() / x.range(hi, lo) (read as ap_uint, assignable) and ap_[u]int casts.
#ifndef CARMEN_HLS_AP_COMPAT_AP_INT_H_
#define CARMEN_HLS_AP_COMPAT_AP_INT_H_

#include <ostream>

#include "carmen_hls/ap_compat/detail/ap_core.h"

namespace carmen_hls {
namespace ap_detail {

template <int W, bool S>
struct int_type {
  typedef ap_int<W> type;
};
template <int W>
struct int_type<W, false> {
  typedef ap_uint<W> type;
};

/// Full-precision result types of ap_[u]int<W1> op ap_[u]int<W2> (the vendor's RType).
template <int W1, bool S1, int W2, bool S2>
struct int_rtype {
  static constexpr int kA = W1 + ((S2 && !S1) ? 1 : 0);
  static constexpr int kB = W2 + ((S1 && !S2) ? 1 : 0);
  static constexpr int kMax = kA > kB ? kA : kB;
  typedef typename int_type<W1 + W2, S1 || S2>::type mult;
  typedef typename int_type<kMax + 1, S1 || S2>::type plus;
  typedef typename int_type<kMax + 1, true>::type minus;
  typedef typename int_type<W1 + (S2 ? 1 : 0), S1 || S2>::type div;
  typedef typename int_type<imin(W1, W2 + ((S1 && !S2) ? 1 : 0)), S1>::type mod;
  typedef typename int_type<kMax, S1 || S2>::type logic;
};

/// A built-in integer as the ap_int_base of its width (exact).
template <class T>
CARMEN_AP_INLINE ap_int_base<native_int<T>::width, native_int<T>::is_signed> as_ap_int(T x) {
  return ap_int_base<native_int<T>::width, native_int<T>::is_signed>(exact_tag(),
                                                                     static_cast<uint64_t>(x));
}

/// Proxy for x[i]: reads as bool, assignable. Owner is an ap_int_base or ap_fixed_base.
template <class Owner>
class bit_ref {
 public:
  bit_ref(Owner* owner, int index) : owner_(owner), index_(index) {
    if (index < 0 || index >= Owner::width) fatal("bit index out of range");
  }
  bit_ref(const bit_ref&) = default;

  operator bool() const { return to_bool(); }
  bool to_bool() const {
    return ((static_cast<uint64_t>(owner_->carmen_raw()) >> index_) & 1) != 0;
  }
  bool operator~() const { return !to_bool(); }
  int length() const { return 1; }

  bit_ref& operator=(bool value) {
    const uint64_t bit = uint64_t{1} << index_;
    const uint64_t old = static_cast<uint64_t>(owner_->carmen_raw());
    *owner_ = Owner(raw_tag(), value ? (old | bit) : (old & ~bit));
    return *this;
  }
  bit_ref& operator=(const bit_ref& other) { return *this = other.to_bool(); }
  template <class Other>
  bit_ref& operator=(const bit_ref<Other>& other) {
    return *this = other.to_bool();
  }

 private:
  Owner* owner_;
  int index_;
};

/// Proxy for x.range(hi, lo): reads as the unsigned bits hi..lo, assignable (the low
/// hi - lo + 1 bits of the assigned value replace them).
template <class Owner>
class range_ref {
 public:
  range_ref(Owner* owner, int hi, int lo) : owner_(owner), hi_(hi), lo_(lo) {
    if (lo < 0 || hi < lo || hi >= Owner::width) {
      fatal("range(hi, lo) needs 0 <= lo <= hi < W (hi < lo bit reversal is not supported)");
    }
  }
  range_ref(const range_ref&) = default;

  /// Compat-only: the selected bits, shifted down.
  uint64_t carmen_bits() const {
    return (static_cast<uint64_t>(owner_->carmen_raw()) >> lo_) & low_mask(length());
  }
  int length() const { return hi_ - lo_ + 1; }
  ap_uint<Owner::width> get() const { return ap_uint<Owner::width>(exact_tag(), carmen_bits()); }
  operator unsigned long long() const { return carmen_bits(); }
  unsigned long long to_uint64() const { return carmen_bits(); }
  long long to_int64() const { return static_cast<long long>(carmen_bits()); }
  unsigned to_uint() const { return static_cast<unsigned>(carmen_bits()); }
  int to_int() const { return static_cast<int>(carmen_bits()); }
  unsigned long to_ulong() const { return static_cast<unsigned long>(carmen_bits()); }
  long to_long() const { return static_cast<long>(carmen_bits()); }
  bool and_reduce() const { return carmen_bits() == low_mask(length()); }
  bool or_reduce() const { return carmen_bits() != 0; }
  bool xor_reduce() const { return (__builtin_popcountll(carmen_bits()) & 1) != 0; }

  range_ref& operator=(const range_ref& other) { return assign(other.carmen_bits()); }
  template <class Other>
  range_ref& operator=(const range_ref<Other>& other) {
    return assign(other.carmen_bits());
  }
  template <int W2, bool S2>
  range_ref& operator=(const ap_int_base<W2, S2>& value) {
    return assign(static_cast<uint64_t>(value.carmen_raw()));
  }
  template <class T, typename if_integral<T>::type = 0>
  range_ref& operator=(T value) {
    return assign(static_cast<uint64_t>(value));
  }

 private:
  range_ref& assign(uint64_t value) {
    const uint64_t field = low_mask(length()) << lo_;
    const uint64_t old = static_cast<uint64_t>(owner_->carmen_raw());
    *owner_ = Owner(raw_tag(), (old & ~field) | ((value << lo_) & field));
    return *this;
  }

  Owner* owner_;
  int hi_;
  int lo_;
};

}  // namespace ap_detail
}  // namespace carmen_hls

template <int W, bool S>
using ap_bit_ref = carmen_hls::ap_detail::bit_ref<ap_int_base<W, S>>;
template <int W, bool S>
using ap_range_ref = carmen_hls::ap_detail::range_ref<ap_int_base<W, S>>;

/// Common base of ap_int<W> (S = true) and ap_uint<W> (S = false).
template <int W, bool S>
struct ap_int_base {
  static_assert(W >= 1 && W <= 64,
                "carmen_hls ap_compat: ap_[u]int<W> needs 1 <= W <= 64 (a full-precision result "
                "wider than 64 bits also stops here: narrow an operand first)");

  static const int width = W;
  static const bool sign_flag = S;
  typedef typename std::conditional<S, long long, unsigned long long>::type RetType;
  /// Compat-only: the type of carmen_raw().
  typedef typename std::conditional<S, int64_t, uint64_t>::type carmen_raw_type;

  ap_int_base() : v_(0) {}
  template <int W2, bool S2>
  ap_int_base(const ap_int_base<W2, S2>& x) : v_(store(wrap(x.carmen_raw()))) {}
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  ap_int_base(T x) : v_(store(wrap(x))) {}
  ap_int_base(double x)
      : v_(store(carmen_hls::ap_detail::from_double<W, 0, S, AP_TRN_ZERO, AP_WRAP>(x))) {}
  ap_int_base(float x) : ap_int_base(static_cast<double>(x)) {}
  /// The integer part of x, truncated towards zero, wrapped to W bits.
  template <int W2, int I2, bool S2, ap_q_mode Q2, ap_o_mode O2, int N2>
  ap_int_base(const ap_fixed_base<W2, I2, S2, Q2, O2, N2>& x)
      : v_(store(carmen_hls::ap_detail::requantize<W, 0, S, AP_TRN_ZERO, AP_WRAP, W2, W2 - I2, S2>(
            carmen_hls::ap_detail::value_of<W2, S2>(x.carmen_raw())))) {}
  template <class Owner>
  ap_int_base(const carmen_hls::ap_detail::range_ref<Owner>& r)
      : v_(store(wrap(r.carmen_bits()))) {}
  template <class Owner>
  ap_int_base(const carmen_hls::ap_detail::bit_ref<Owner>& b)
      : v_(store(wrap(b.to_bool() ? 1u : 0u))) {}
  ap_int_base(carmen_hls::ap_detail::raw_tag, uint64_t bits) : v_(store(wrap(bits))) {}
  ap_int_base(carmen_hls::ap_detail::exact_tag, uint64_t bits) : v_(store(bits)) {}

  /// Compat-only extension (tests only): the raw word, sign/zero-extended to 64 bits.
  carmen_raw_type carmen_raw() const { return v_; }

  // Conversions.
  operator RetType() const { return static_cast<RetType>(v_); }
  bool to_bool() const { return v_ != 0; }
  char to_char() const { return static_cast<char>(v_); }
  signed char to_schar() const { return static_cast<signed char>(v_); }
  unsigned char to_uchar() const { return static_cast<unsigned char>(v_); }
  short to_short() const { return static_cast<short>(v_); }
  unsigned short to_ushort() const { return static_cast<unsigned short>(v_); }
  int to_int() const { return static_cast<int>(v_); }
  unsigned to_uint() const { return static_cast<unsigned>(v_); }
  long to_long() const { return static_cast<long>(v_); }
  unsigned long to_ulong() const { return static_cast<unsigned long>(v_); }
  long long to_int64() const { return static_cast<long long>(v_); }
  unsigned long long to_uint64() const { return static_cast<unsigned long long>(v_); }
  float to_float() const { return static_cast<float>(v_); }
  double to_double() const { return static_cast<double>(v_); }

  // Queries and bit manipulation.
  int length() const { return W; }
  bool iszero() const { return v_ == 0; }
  bool is_zero() const { return v_ == 0; }
  bool sign() const { return carmen_hls::ap_detail::is_negative(v_); }
  bool test(int i) const { return bit_at(i); }
  bool get_bit(int i) const { return bit_at(i); }
  void set(int i) { set_bit(i, true); }
  void clear(int i) { set_bit(i, false); }
  void set(int i, bool value) { set_bit(i, value); }
  void set_bit(int i, bool value) { (*this)[i] = value; }
  void invert(int i) { set_bit(i, !bit_at(i)); }
  void b_not() { v_ = store(wrap(~word())); }
  ap_int_base& lrotate(int n) {
    check_rotate(n);
    v_ = store(wrap(n == 0 ? word() : (word() << n) | (field() >> (W - n))));
    return *this;
  }
  ap_int_base& rrotate(int n) {
    check_rotate(n);
    v_ = store(wrap(n == 0 ? word() : (field() >> n) | (word() << (W - n))));
    return *this;
  }
  ap_int_base& reverse() {
    uint64_t r = 0;
    for (int i = 0; i < W; ++i) r |= ((word() >> i) & 1) << (W - 1 - i);
    v_ = store(wrap(r));
    return *this;
  }
  bool and_reduce() const { return field() == carmen_hls::ap_detail::low_mask(W); }
  bool or_reduce() const { return v_ != 0; }
  bool xor_reduce() const { return (__builtin_popcountll(field()) & 1) != 0; }
  bool nand_reduce() const { return !and_reduce(); }
  bool nor_reduce() const { return !or_reduce(); }
  bool xnor_reduce() const { return !xor_reduce(); }

  ap_range_ref<W, S> range(int hi, int lo) { return ap_range_ref<W, S>(this, hi, lo); }
  ap_range_ref<W, S> range(int hi, int lo) const {
    return ap_range_ref<W, S>(const_cast<ap_int_base*>(this), hi, lo);
  }
  ap_range_ref<W, S> range() { return range(W - 1, 0); }
  ap_range_ref<W, S> range() const { return range(W - 1, 0); }
  ap_range_ref<W, S> operator()(int hi, int lo) { return range(hi, lo); }
  ap_range_ref<W, S> operator()(int hi, int lo) const { return range(hi, lo); }
  ap_bit_ref<W, S> operator[](int i) { return ap_bit_ref<W, S>(this, i); }
  bool operator[](int i) const { return bit_at(i); }
  ap_bit_ref<W, S> bit(int i) { return ap_bit_ref<W, S>(this, i); }
  bool bit(int i) const { return bit_at(i); }

  // Compound assignment: the result wraps to W bits (as the vendor's, which operates on the
  // W-bit word). Division and remainder are exact before the wrap.
  template <int W2, bool S2>
  ap_int_base& operator+=(const ap_int_base<W2, S2>& y) {
    v_ = store(wrap(word() + static_cast<uint64_t>(y.carmen_raw())));
    return *this;
  }
  template <int W2, bool S2>
  ap_int_base& operator-=(const ap_int_base<W2, S2>& y) {
    v_ = store(wrap(word() - static_cast<uint64_t>(y.carmen_raw())));
    return *this;
  }
  template <int W2, bool S2>
  ap_int_base& operator*=(const ap_int_base<W2, S2>& y) {
    v_ = store(wrap(word() * static_cast<uint64_t>(y.carmen_raw())));
    return *this;
  }
  template <int W2, bool S2>
  ap_int_base& operator/=(const ap_int_base<W2, S2>& y) {
    v_ = store(wrap(carmen_hls::ap_detail::div_bits<W, S, W2, S2>(v_, y.carmen_raw())));
    return *this;
  }
  template <int W2, bool S2>
  ap_int_base& operator%=(const ap_int_base<W2, S2>& y) {
    v_ = store(wrap(carmen_hls::ap_detail::mod_bits<W, S, W2, S2>(v_, y.carmen_raw())));
    return *this;
  }
  template <int W2, bool S2>
  ap_int_base& operator&=(const ap_int_base<W2, S2>& y) {
    v_ = store(wrap(word() & static_cast<uint64_t>(y.carmen_raw())));
    return *this;
  }
  template <int W2, bool S2>
  ap_int_base& operator|=(const ap_int_base<W2, S2>& y) {
    v_ = store(wrap(word() | static_cast<uint64_t>(y.carmen_raw())));
    return *this;
  }
  template <int W2, bool S2>
  ap_int_base& operator^=(const ap_int_base<W2, S2>& y) {
    v_ = store(wrap(word() ^ static_cast<uint64_t>(y.carmen_raw())));
    return *this;
  }
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  ap_int_base& operator+=(T y) {
    return *this += carmen_hls::ap_detail::as_ap_int(y);
  }
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  ap_int_base& operator-=(T y) {
    return *this -= carmen_hls::ap_detail::as_ap_int(y);
  }
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  ap_int_base& operator*=(T y) {
    return *this *= carmen_hls::ap_detail::as_ap_int(y);
  }
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  ap_int_base& operator/=(T y) {
    return *this /= carmen_hls::ap_detail::as_ap_int(y);
  }
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  ap_int_base& operator%=(T y) {
    return *this %= carmen_hls::ap_detail::as_ap_int(y);
  }
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  ap_int_base& operator&=(T y) {
    return *this &= carmen_hls::ap_detail::as_ap_int(y);
  }
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  ap_int_base& operator|=(T y) {
    return *this |= carmen_hls::ap_detail::as_ap_int(y);
  }
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  ap_int_base& operator^=(T y) {
    return *this ^= carmen_hls::ap_detail::as_ap_int(y);
  }

  // Shifts keep this type.
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  typename carmen_hls::ap_detail::int_type<W, S>::type operator<<(T sh) const {
    return shifted(sh, true);
  }
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  typename carmen_hls::ap_detail::int_type<W, S>::type operator>>(T sh) const {
    return shifted(sh, false);
  }
  template <int W2, bool S2>
  typename carmen_hls::ap_detail::int_type<W, S>::type operator<<(
      const ap_int_base<W2, S2>& sh) const {
    return shifted(sh.carmen_raw(), true);
  }
  template <int W2, bool S2>
  typename carmen_hls::ap_detail::int_type<W, S>::type operator>>(
      const ap_int_base<W2, S2>& sh) const {
    return shifted(sh.carmen_raw(), false);
  }
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  ap_int_base& operator<<=(T sh) {
    v_ = store(carmen_hls::ap_detail::shift_bits<W, S>(word(), sh, true));
    return *this;
  }
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  ap_int_base& operator>>=(T sh) {
    v_ = store(carmen_hls::ap_detail::shift_bits<W, S>(word(), sh, false));
    return *this;
  }
  template <int W2, bool S2>
  ap_int_base& operator<<=(const ap_int_base<W2, S2>& sh) {
    return *this <<= sh.carmen_raw();
  }
  template <int W2, bool S2>
  ap_int_base& operator>>=(const ap_int_base<W2, S2>& sh) {
    return *this >>= sh.carmen_raw();
  }

  ap_int_base& operator++() {
    v_ = store(wrap(word() + 1));
    return *this;
  }
  ap_int_base& operator--() {
    v_ = store(wrap(word() - 1));
    return *this;
  }
  typename carmen_hls::ap_detail::int_type<W, S>::type operator++(int) {
    const typename carmen_hls::ap_detail::int_type<W, S>::type old(*this);
    ++*this;
    return old;
  }
  typename carmen_hls::ap_detail::int_type<W, S>::type operator--(int) {
    const typename carmen_hls::ap_detail::int_type<W, S>::type old(*this);
    --*this;
    return old;
  }

  // Unary operators: -x is one bit wider and signed, as the vendor's.
  typename carmen_hls::ap_detail::int_type<W, S>::type operator+() const {
    return typename carmen_hls::ap_detail::int_type<W, S>::type(*this);
  }
  typename carmen_hls::ap_detail::int_type<W + 1, true>::type operator-() const {
    return typename carmen_hls::ap_detail::int_type<W + 1, true>::type(
        carmen_hls::ap_detail::exact_tag(), 0 - word());
  }
  typename carmen_hls::ap_detail::int_type<W, S>::type operator~() const {
    return typename carmen_hls::ap_detail::int_type<W, S>::type(carmen_hls::ap_detail::raw_tag(),
                                                                ~word());
  }
  bool operator!() const { return v_ == 0; }

 private:
  static carmen_raw_type store(uint64_t raw) { return static_cast<carmen_raw_type>(raw); }
  template <class T>
  static uint64_t wrap(T x) {
    return carmen_hls::ap_detail::wrap_bits<W, S>(static_cast<uint64_t>(x));
  }
  uint64_t word() const { return static_cast<uint64_t>(v_); }
  uint64_t field() const { return word() & carmen_hls::ap_detail::low_mask(W); }
  bool bit_at(int i) const {
    if (i < 0 || i >= W) carmen_hls::ap_detail::fatal("bit index out of range");
    return ((word() >> i) & 1) != 0;
  }
  static void check_rotate(int n) {
    if (n < 0 || n >= W) carmen_hls::ap_detail::fatal("rotate count out of range");
  }
  template <class T>
  typename carmen_hls::ap_detail::int_type<W, S>::type shifted(T sh, bool left) const {
    return typename carmen_hls::ap_detail::int_type<W, S>::type(
        carmen_hls::ap_detail::exact_tag(),
        carmen_hls::ap_detail::shift_bits<W, S>(word(), sh, left));
  }

  carmen_raw_type v_;
};

template <int W, bool S>
const int ap_int_base<W, S>::width;
template <int W, bool S>
const bool ap_int_base<W, S>::sign_flag;

/// Signed W-bit integer.
template <int W>
struct ap_int : ap_int_base<W, true> {
  typedef ap_int_base<W, true> Base;
  ap_int() = default;
  template <class T,
            typename std::enable_if<std::is_constructible<Base, const T&>::value, int>::type = 0>
  ap_int(const T& x) : Base(x) {}
  ap_int(carmen_hls::ap_detail::raw_tag tag, uint64_t bits) : Base(tag, bits) {}
  ap_int(carmen_hls::ap_detail::exact_tag tag, uint64_t bits) : Base(tag, bits) {}
  /// Compat-only extension (tests only): the value whose raw word is bits (wrapped to W).
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  static ap_int carmen_from_raw(T bits) {
    return ap_int(carmen_hls::ap_detail::raw_tag(), static_cast<uint64_t>(bits));
  }
};

/// Unsigned W-bit integer.
template <int W>
struct ap_uint : ap_int_base<W, false> {
  typedef ap_int_base<W, false> Base;
  ap_uint() = default;
  template <class T,
            typename std::enable_if<std::is_constructible<Base, const T&>::value, int>::type = 0>
  ap_uint(const T& x) : Base(x) {}
  ap_uint(carmen_hls::ap_detail::raw_tag tag, uint64_t bits) : Base(tag, bits) {}
  ap_uint(carmen_hls::ap_detail::exact_tag tag, uint64_t bits) : Base(tag, bits) {}
  /// Compat-only extension (tests only): the value whose raw word is bits (wrapped to W).
  template <class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0>
  static ap_uint carmen_from_raw(T bits) {
    return ap_uint(carmen_hls::ap_detail::raw_tag(), static_cast<uint64_t>(bits));
  }
};

// ------------------------------------------------------------------------------------------
// Binary operators: ap_int op ap_int, ap_int op built-in integer, built-in integer op ap_int.
// ------------------------------------------------------------------------------------------

#define CARMEN_AP_INT_RT(KIND, W1, S1, W2, S2) \
  typename carmen_hls::ap_detail::int_rtype<W1, S1, W2, S2>::KIND
#define CARMEN_AP_INT_RT_NATIVE_R(KIND, W1, S1, T)                                               \
  typename carmen_hls::ap_detail::int_rtype<W1, S1, carmen_hls::ap_detail::native_int<T>::width, \
                                            carmen_hls::ap_detail::native_int<T>::is_signed>::KIND
#define CARMEN_AP_INT_RT_NATIVE_L(KIND, T, W2, S2)                                               \
  typename carmen_hls::ap_detail::int_rtype<carmen_hls::ap_detail::native_int<T>::width,         \
                                            carmen_hls::ap_detail::native_int<T>::is_signed, W2, \
                                            S2>::KIND

// The result of +, -, *, &, |, ^ is exact in its full-precision type, so the 64-bit word
// arithmetic below already is that result, sign/zero-extended.
#define CARMEN_AP_INT_BINARY(OP, KIND, EXPR)                                                    \
  template <int W1, bool S1, int W2, bool S2>                                                   \
  inline CARMEN_AP_INT_RT(KIND, W1, S1, W2, S2) operator OP(const ap_int_base<W1, S1>& a,       \
                                                            const ap_int_base<W2, S2>& b) {     \
    typedef CARMEN_AP_INT_RT(KIND, W1, S1, W2, S2) R;                                           \
    const uint64_t x = static_cast<uint64_t>(a.carmen_raw());                                   \
    const uint64_t y = static_cast<uint64_t>(b.carmen_raw());                                   \
    (void)x;                                                                                    \
    (void)y;                                                                                    \
    return R(carmen_hls::ap_detail::exact_tag(), EXPR);                                         \
  }                                                                                             \
  template <int W1, bool S1, class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0> \
  inline CARMEN_AP_INT_RT_NATIVE_R(KIND, W1, S1, T) operator OP(const ap_int_base<W1, S1>& a,   \
                                                                T b) {                          \
    return a OP carmen_hls::ap_detail::as_ap_int(b);                                            \
  }                                                                                             \
  template <class T, int W2, bool S2, typename carmen_hls::ap_detail::if_integral<T>::type = 0> \
  inline CARMEN_AP_INT_RT_NATIVE_L(KIND, T, W2, S2) operator OP(T a,                            \
                                                                const ap_int_base<W2, S2>& b) { \
    return carmen_hls::ap_detail::as_ap_int(a) OP b;                                            \
  }

CARMEN_AP_INT_BINARY(+, plus, x + y)
CARMEN_AP_INT_BINARY(-, minus, x - y)
CARMEN_AP_INT_BINARY(*, mult, x* y)
CARMEN_AP_INT_BINARY(&, logic, x& y)
CARMEN_AP_INT_BINARY(|, logic, x | y)
CARMEN_AP_INT_BINARY(^, logic, x ^ y)
CARMEN_AP_INT_BINARY(/, div,
                     (carmen_hls::ap_detail::div_bits<W1, S1, W2, S2>(a.carmen_raw(),
                                                                      b.carmen_raw())))
CARMEN_AP_INT_BINARY(%, mod,
                     (carmen_hls::ap_detail::mod_bits<W1, S1, W2, S2>(a.carmen_raw(),
                                                                      b.carmen_raw())))

#undef CARMEN_AP_INT_BINARY
#undef CARMEN_AP_INT_RT_NATIVE_L
#undef CARMEN_AP_INT_RT_NATIVE_R
#undef CARMEN_AP_INT_RT

// Comparisons are exact across widths and signedness.
#define CARMEN_AP_INT_COMPARE(OP)                                                               \
  template <int W1, bool S1, int W2, bool S2>                                                   \
  inline bool operator OP(const ap_int_base<W1, S1>& a, const ap_int_base<W2, S2>& b) {         \
    return carmen_hls::ap_detail::compare<W1, 0, S1, W2, 0, S2>(                                \
        carmen_hls::ap_detail::value_of<W1, S1>(a.carmen_raw()),                                \
        carmen_hls::ap_detail::value_of<W2, S2>(b.carmen_raw())) OP 0;                          \
  }                                                                                             \
  template <int W1, bool S1, class T, typename carmen_hls::ap_detail::if_integral<T>::type = 0> \
  inline bool operator OP(const ap_int_base<W1, S1>& a, T b) {                                  \
    return a OP carmen_hls::ap_detail::as_ap_int(b);                                            \
  }                                                                                             \
  template <class T, int W2, bool S2, typename carmen_hls::ap_detail::if_integral<T>::type = 0> \
  inline bool operator OP(T a, const ap_int_base<W2, S2>& b) {                                  \
    return carmen_hls::ap_detail::as_ap_int(a) OP b;                                            \
  }

CARMEN_AP_INT_COMPARE(==)
CARMEN_AP_INT_COMPARE(!=)
CARMEN_AP_INT_COMPARE(<)
CARMEN_AP_INT_COMPARE(<=)
CARMEN_AP_INT_COMPARE(>)
CARMEN_AP_INT_COMPARE(>=)

#undef CARMEN_AP_INT_COMPARE

template <int W, bool S>
inline std::ostream& operator<<(std::ostream& os, const ap_int_base<W, S>& x) {
  return S ? (os << x.to_int64()) : (os << x.to_uint64());
}

#endif  // CARMEN_HLS_AP_COMPAT_AP_INT_H_
