#include "carmen/host/exact_sum.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace carmen::host {

namespace {

/// w += t where t is zero except t[i] = lo, t[i + 1] = hi; carries run to the top limb.
void add_at(ExactSum::Limbs& w, int i, std::uint64_t lo, std::uint64_t hi) {
  std::uint64_t carry = 0;
  for (int j = i; j < ExactSum::kLimbs; ++j) {
    const std::uint64_t t = j == i ? lo : j == i + 1 ? hi : 0;
    if (j > i + 1 && carry == 0) break;
    const std::uint64_t s = w[j] + t;
    const std::uint64_t c1 = s < t;
    w[j] = s + carry;
    carry = c1 | (w[j] < s);
  }
}

/// w -= t, t as in add_at; borrows run to the top limb.
void sub_at(ExactSum::Limbs& w, int i, std::uint64_t lo, std::uint64_t hi) {
  std::uint64_t borrow = 0;
  for (int j = i; j < ExactSum::kLimbs; ++j) {
    const std::uint64_t t = j == i ? lo : j == i + 1 ? hi : 0;
    if (j > i + 1 && borrow == 0) break;
    const std::uint64_t d = w[j] - t;
    const std::uint64_t b1 = w[j] < t;
    w[j] = d - borrow;
    borrow = b1 | (d < borrow);
  }
}

}  // namespace

void ExactSum::add(double x) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  std::uint64_t mant = bits & ((std::uint64_t{1} << 52) - 1);
  if (biased == 0x7ff) throw std::domain_error("ExactSum: a non-finite term");
  if (biased == 0 && mant == 0) return;             // +-0
  if (biased != 0) mant |= std::uint64_t{1} << 52;  // normal: the implicit bit
  // |x| = mant 2^(e - 1075) with e = max(biased, 1); p: mant's lowest bit above 2^-200.
  int p = std::max(biased, 1) - 1075 + kFracBits;
  if (p + 53 > kMaxExponent + kFracBits)
    throw std::overflow_error("ExactSum: a term of 2^150 or more");
  if (p < 0) {
    if (p <= -64) return;
    mant >>= -p;  // the bits below 2^-200 are dropped
    p = 0;
  }
  const int i = p / 64, s = p % 64;
  const std::uint64_t lo = mant << s, hi = s == 0 ? 0 : mant >> (64 - s);
  if ((bits >> 63) == 0)
    add_at(w_, i, lo, hi);
  else
    sub_at(w_, i, lo, hi);
}

void ExactSum::add(const ExactSum& o) {
  std::uint64_t carry = 0;
  for (int j = 0; j < kLimbs; ++j) {
    const std::uint64_t s = w_[j] + o.w_[j];
    const std::uint64_t c1 = s < o.w_[j];
    w_[j] = s + carry;
    carry = c1 | (w_[j] < s);
  }
}

double ExactSum::value() const {
  Limbs a = w_;
  const bool negative = (a[kLimbs - 1] >> 63) != 0;
  if (negative) {  // two's complement: invert and add one
    for (auto& l : a) l = ~l;
    add_at(a, 0, 1, 0);
  }
  // Most significant limb first in 64-bit-mantissa arithmetic, then one rounding to double.
  long double r = 0.0L;
  for (int j = kLimbs - 1; j >= 0; --j) r = std::ldexp(r, 64) + static_cast<long double>(a[j]);
  const double v = static_cast<double>(std::ldexp(r, -kFracBits));
  return negative ? -v : v;
}

ExactSum ExactSum::from_limbs(const Limbs& w) {
  ExactSum s;
  s.w_ = w;
  return s;
}

std::vector<std::uint64_t> to_limbs(const ExactSums& v) {
  std::vector<std::uint64_t> out;
  out.reserve(v.size() * ExactSum::kLimbs);
  for (const ExactSum& s : v) out.insert(out.end(), s.limbs().begin(), s.limbs().end());
  return out;
}

ExactSums from_limbs(const std::vector<std::uint64_t>& limbs) {
  if (limbs.size() % ExactSum::kLimbs != 0)
    throw std::invalid_argument("from_limbs: not a whole number of sums");
  ExactSums v(limbs.size() / ExactSum::kLimbs);
  for (std::size_t i = 0; i < v.size(); ++i) {
    ExactSum::Limbs w;
    std::copy_n(limbs.begin() + static_cast<std::ptrdiff_t>(i * ExactSum::kLimbs), ExactSum::kLimbs,
                w.begin());
    v[i] = ExactSum::from_limbs(w);
  }
  return v;
}

}  // namespace carmen::host
