#include "carmen/quant/fixed.h"

#include "carmen/quant/contract.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace carmen::quant {

namespace {

__extension__ typedef __int128 i128;  // GCC/Clang: exact products and shifts of 64-bit raws

/// floor(a / 2^k) for k >= 0, exact.
i128 floor_shift(i128 a, int k) { return a >> k; }  // arithmetic shift floors for negatives

/// The quantised value (in target LSBs) of a / 2^k, k > 0 bits dropped.
i128 quantise(i128 a, int k, Quant q) {
  const i128 one = 1;
  const i128 floor_v = floor_shift(a, k);
  const i128 rem = a - floor_v * (one << k);  // in [0, 2^k); << of a negative value is UB
  const i128 half = one << (k - 1);
  const bool exact = rem == 0;
  const bool negative = a < 0;
  switch (q) {
    case Quant::kTrn:
      return floor_v;
    case Quant::kTrnZero:
      return (negative && !exact) ? floor_v + 1 : floor_v;
    default:
      break;
  }
  if (rem > half) return floor_v + 1;
  if (rem < half) return floor_v;
  // A tie: exactly halfway between floor_v and floor_v + 1.
  switch (q) {
    case Quant::kRnd:
      return floor_v + 1;  // towards +inf
    case Quant::kRndZero:
      return negative ? floor_v + 1 : floor_v;  // towards zero
    case Quant::kRndInf:
      return negative ? floor_v : floor_v + 1;  // away from zero
    case Quant::kRndMinInf:
      return floor_v;  // towards -inf
    case Quant::kRndConv:
      return (floor_v & 1) == 0 ? floor_v : floor_v + 1;  // to even
    default:
      return floor_v;  // unreachable: truncation modes returned above
  }
}

}  // namespace

void Format::check() const {
  if (width < 1 || width > 62)
    throw std::invalid_argument("fixed-point width must be in [1, 62], got " +
                                std::to_string(width));
}

std::int64_t Format::raw_min() const { return is_signed ? -(std::int64_t{1} << (width - 1)) : 0; }

std::int64_t Format::raw_max() const {
  return is_signed ? (std::int64_t{1} << (width - 1)) - 1 : (std::int64_t{1} << width) - 1;
}

double Format::lsb() const { return std::ldexp(1.0, -frac_bits()); }

namespace {

template <class Mode, std::size_t N>
const char* spelling(const std::array<ModeSpelling<Mode>, N>& table, Mode m) {
  for (const auto& e : table)
    if (e.mode == m) return e.name;
  return "?";
}

}  // namespace

std::string to_string(Quant q) { return spelling(kQuantModes, q); }
std::string to_string(Overflow o) { return spelling(kOverflowModes, o); }

std::string Format::name() const {
  return std::string(is_signed ? "ap_fixed<" : "ap_ufixed<") + std::to_string(width) + "," +
         std::to_string(int_bits) + "," + to_string(quant) + "," + to_string(overflow) + ">";
}

namespace {

/// Overflow handling of a value already quantised to the target's LSB.
std::int64_t narrow(i128 v, const Format& to, bool* overflowed) {
  const i128 lo = to.raw_min(), hi = to.raw_max();
  const bool ovf = v < lo || v > hi;
  if (overflowed != nullptr) *overflowed = ovf;
  if (!ovf) return static_cast<std::int64_t>(v);
  switch (to.overflow) {
    case Overflow::kSat:
      return static_cast<std::int64_t>(v < lo ? lo : hi);
    case Overflow::kSatZero:
      return 0;
    case Overflow::kSatSym:
      if (to.is_signed) return static_cast<std::int64_t>(v < lo ? -hi : hi);
      return static_cast<std::int64_t>(v < lo ? lo : hi);
    case Overflow::kWrap:
    default: {
      // Keep the low W bits, then read them as two's complement (signed) or binary.
      const i128 mod = i128{1} << to.width;
      i128 w = v % mod;
      if (w < 0) w += mod;
      if (to.is_signed && w > hi) w -= mod;
      return static_cast<std::int64_t>(w);
    }
  }
}

/// v * 2^s in target LSBs, quantised (s < 0) or widened (s >= 0), then narrowed.
/// |v| < 2^63. Shifts beyond the 128-bit range are clamped where the result cannot change:
/// left by more than 64 leaves the low 62 bits 0 and overflows every format either way;
/// right by more than 100 leaves |v| < 2^-37 LSB, which every mode maps as it maps 2^-100.
std::int64_t scale_and_narrow(i128 v, int s, const Format& to, bool* overflowed) {
  to.check();
  if (s > 0) {
    v = v * (i128{1} << std::min(s, 64));
  } else if (s < 0) {
    v = quantise(v, std::min(-s, 100), to.quant);
  }
  return narrow(v, to, overflowed);
}

}  // namespace

std::int64_t convert(std::int64_t raw, int from_frac, const Format& to, bool* overflowed) {
  return scale_and_narrow(raw, to.frac_bits() - from_frac, to, overflowed);
}

std::int64_t from_double(double x, const Format& to, bool* overflowed) {
  if (std::isnan(x)) throw std::invalid_argument("fixed-point conversion of NaN");
  if (std::isinf(x)) return scale_and_narrow(x > 0 ? 1 : -1, 64, to, overflowed);
  if (x == 0.0) return scale_and_narrow(0, 0, to, overflowed);
  // x = mant * 2^exp exactly, with |mant| < 2^53.
  int exp = 0;
  const double m = std::frexp(x, &exp);  // x = m 2^exp, 0.5 <= |m| < 1
  const auto mant = static_cast<std::int64_t>(std::ldexp(m, 53));
  exp -= 53;
  return scale_and_narrow(mant, exp + to.frac_bits(), to, overflowed);
}

Format parse_format(const std::string& text, bool allow_auto, bool* is_auto) {
  auto fail = [&](const std::string& why) -> Format {
    throw std::invalid_argument("'" + text + "' is not a fixed-point format: " + why +
                                " (expected e.g. ap_fixed<16,3,AP_RND_CONV,AP_SAT>)");
  };
  std::string t;
  for (char c : text)
    if (c != ' ') t += c;
  Format f;
  std::string rest;
  if (t.rfind("ap_fixed<", 0) == 0) {
    f.is_signed = true;
    rest = t.substr(9);
  } else if (t.rfind("ap_ufixed<", 0) == 0) {
    f.is_signed = false;
    rest = t.substr(10);
  } else {
    return fail("it must start with ap_fixed< or ap_ufixed<");
  }
  if (rest.empty() || rest.back() != '>') return fail("missing '>'");
  rest.pop_back();
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= rest.size(); ++i)
    if (i == rest.size() || rest[i] == ',') {
      parts.push_back(rest.substr(start, i - start));
      start = i + 1;
    }
  if (parts.size() < 2 || parts.size() > 4) return fail("2 to 4 parameters");
  auto integer = [&](const std::string& s) {
    std::size_t used = 0;
    int v = 0;
    try {
      v = std::stoi(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != s.size() || s.empty()) fail("'" + s + "' is not an integer");
    return v;
  };
  f.width = integer(parts[0]);
  if (is_auto != nullptr) *is_auto = false;
  if (parts[1] == "auto") {
    if (!allow_auto) return fail("'auto' integer bits are not allowed here");
    if (is_auto != nullptr) *is_auto = true;
    f.int_bits = 0;
  } else {
    f.int_bits = integer(parts[1]);
  }
  f.quant = Quant::kTrn;
  f.overflow = Overflow::kWrap;
  if (parts.size() > 2) {
    bool found = false;
    for (const auto& e : kQuantModes)
      if (e.name == parts[2]) {
        f.quant = e.mode;
        found = true;
      }
    if (!found) return fail("unknown quantisation mode '" + parts[2] + "'");
  }
  if (parts.size() > 3) {
    bool found = false;
    for (const auto& e : kOverflowModes)
      if (e.name == parts[3]) {
        f.overflow = e.mode;
        found = true;
      }
    if (!found) return fail("unknown overflow mode '" + parts[3] + "'");
  }
  if (f.width < 1 || f.width > 62) return fail("width must be in [1, 62]");
  return f;
}

double to_double(std::int64_t raw, const Format& f) {
  return std::ldexp(static_cast<double>(raw), -f.frac_bits());
}

}  // namespace carmen::quant
