// detail::Narrowing: convert() (carmen/quant/fixed.h) with its shift and target format fixed,
// inline, in 64-bit arithmetic: each rounding mode is a bias added before an arithmetic shift.
// A second formulation of the same steps, checked against convert() on every mode
// (test_fixed: Fixed.InlineNarrowingGivesConvertsIntegers); reference_batch narrows a whole
// layer's sums with it. Private to carmen::quant.
#pragma once

#include <cstdint>

#include "carmen/quant/fixed.h"

namespace carmen::quant::detail {

class Narrowing {
 public:
  /// From raws at `from_frac` fraction bits to `to`.
  Narrowing(int from_frac, const Format& to)
      : to_(to), from_frac_(from_frac), shift_(to.frac_bits() - from_frac) {
    to.check();
    lo_ = to.raw_min();
    hi_ = to.raw_max();
    // 64 bits are exact for right shifts of up to 62 bits of raws below 2^62 (raw + bias stays
    // below 2^63), and for left shifts that leave the result below 2^62; convert() does the rest.
    if (shift_ < -62 || shift_ > 61)
      limit_ = 0;
    else if (shift_ > 0)
      limit_ = std::int64_t{1} << (62 - shift_);
    else
      limit_ = std::int64_t{1} << 62;
    if (shift_ < 0 && limit_ > 0) {  // a right shift it does itself (at most 62 bits)
      k_ = -shift_;
      half_ = std::int64_t{1} << (k_ - 1);
    }
  }

  /// *overflowed (not null): whether the quantised value fell outside the target range.
  std::int64_t operator()(std::int64_t raw, bool* overflowed) const {
    if (raw >= limit_ || raw <= -limit_) return convert(raw, from_frac_, to_, overflowed);
    const std::int64_t v = shift_ >= 0 ? raw * (std::int64_t{1} << shift_) : rounded(raw);
    const bool ovf = v < lo_ || v > hi_;
    *overflowed = ovf;
    if (!ovf) return v;
    switch (to_.overflow) {
      case Overflow::kSat:
        return v < lo_ ? lo_ : hi_;
      case Overflow::kSatZero:
        return 0;
      case Overflow::kSatSym:
        return v < lo_ ? (to_.is_signed ? -hi_ : lo_) : hi_;
      case Overflow::kWrap:
      default: {
        // The low W bits (W <= 62), read as two's complement (signed) or binary.
        const std::int64_t mod = std::int64_t{1} << to_.width;
        std::int64_t w = v & (mod - 1);
        if (to_.is_signed && w > hi_) w -= mod;
        return w;
      }
    }
  }

 private:
  /// raw / 2^k_ in the target's quantisation mode: floor((raw + bias) / 2^k_).
  std::int64_t rounded(std::int64_t raw) const {
    const bool neg = raw < 0;
    std::int64_t bias = 0;
    switch (to_.quant) {
      case Quant::kTrn:
        break;
      case Quant::kTrnZero:
        bias = neg ? 2 * half_ - 1 : 0;
        break;
      case Quant::kRnd:  // ties towards +inf
        bias = half_;
        break;
      case Quant::kRndZero:
        bias = neg ? half_ : half_ - 1;
        break;
      case Quant::kRndInf:  // ties away from zero
        bias = neg ? half_ - 1 : half_;
        break;
      case Quant::kRndMinInf:
        bias = half_ - 1;
        break;
      case Quant::kRndConv:  // ties to even: up at a tie only when floor(raw / 2^k) is odd
        bias = half_ - 1 + ((raw >> k_) & 1);
        break;
    }
    return (raw + bias) >> k_;
  }

  Format to_;
  int from_frac_, shift_;
  int k_ = 0;
  std::int64_t half_ = 0, lo_ = 0, hi_ = 0, limit_ = 0;
};

}  // namespace carmen::quant::detail
