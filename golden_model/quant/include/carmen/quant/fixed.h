// Fixed-point formats and the narrowing arithmetic of the hardware data path, written with
// plain integers (no fixed-point class is shared with hls/, so that their agreement means
// something). The semantics are those of Xilinx's ap_fixed<W, I, Q, O>: W total bits, I
// integer bits including the sign bit; a value is raw * 2^-(W - I) with raw a W-bit two's
// complement (signed) or plain binary (unsigned) integer. Narrowing quantises first (Q), then
// handles overflow (O).
#pragma once

#include <cstdint>
#include <string>

namespace carmen::quant {

/// Quantisation modes, ap_fixed's exact meanings (v = the exact value in target LSBs). The
/// values are the data path's mode codes (carmen/quant/contract.h spells them).
enum class Quant {
  kTrn = 0,        ///< AP_TRN: floor(v), towards minus infinity (the default)
  kTrnZero = 1,    ///< AP_TRN_ZERO: towards zero
  kRnd = 2,        ///< AP_RND: nearest, ties towards plus infinity
  kRndZero = 3,    ///< AP_RND_ZERO: nearest, ties towards zero
  kRndInf = 4,     ///< AP_RND_INF: nearest, ties away from zero
  kRndMinInf = 5,  ///< AP_RND_MIN_INF: nearest, ties towards minus infinity
  kRndConv = 6,    ///< AP_RND_CONV: nearest, ties to even (convergent)
};

/// Overflow modes (values: the mode codes, as for Quant):
enum class Overflow {
  kWrap = 0,     ///< AP_WRAP: keep the low W bits (the default)
  kSat = 1,      ///< AP_SAT: clamp to [min, max]
  kSatZero = 2,  ///< AP_SAT_ZERO: 0 on overflow
  kSatSym = 3,   ///< AP_SAT_SYM: clamp to [-max, max] (signed); as AP_SAT for unsigned
};

/// ap_fixed<W, I, Q, O> (is_signed) or ap_ufixed<W, I, Q, O>. 1 <= W <= 62.
struct Format {
  bool is_signed = true;
  int width = 16;
  int int_bits = 1;
  Quant quant = Quant::kTrn;
  Overflow overflow = Overflow::kWrap;

  int frac_bits() const { return width - int_bits; }
  std::int64_t raw_min() const;  ///< smallest raw integer
  std::int64_t raw_max() const;  ///< largest raw integer
  double lsb() const;            ///< 2^-frac_bits
  /// "ap_fixed<16,4,AP_RND_CONV,AP_SAT>" - the spelling of the vendor type.
  std::string name() const;
  /// Throws std::invalid_argument for an unsupported width.
  void check() const;
};

/// The raw value `raw` * 2^-from_frac narrowed (or widened) to `to`: quantisation, then
/// overflow. `raw` may be any 64-bit integer (a wide accumulator). Sets *overflowed when the
/// quantised value did not fit (whatever the overflow mode did about it).
std::int64_t convert(std::int64_t raw, int from_frac, const Format& to, bool* overflowed = nullptr);

/// A double to the format, as ap_fixed's constructor from double does (exact: the double is
/// decomposed into its integer mantissa and exponent, then converted). NaN is an error.
std::int64_t from_double(double x, const Format& to, bool* overflowed = nullptr);

/// The exact value of a raw integer.
double to_double(std::int64_t raw, const Format& f);

std::string to_string(Quant q);
std::string to_string(Overflow o);

/// Parses the vendor spelling: "ap_fixed<16,3>", "ap_ufixed<16,0,AP_RND_CONV,AP_SAT>" (Q and O
/// default to AP_TRN and AP_WRAP as in ap_fixed). If `allow_auto`, the integer bits may be
/// "auto" (returned as *is_auto = true, int_bits 0). Throws std::invalid_argument.
Format parse_format(const std::string& text, bool allow_auto = false, bool* is_auto = nullptr);

}  // namespace carmen::quant
