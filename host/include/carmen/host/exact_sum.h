// Exact sums of doubles. A Monte-Carlo total must not depend on how its frames were split
// (threads, blocks, shards on several machines): floating-point addition is not associative,
// so the engine adds into a fixed-point accumulator wide enough that every addition is exact.
// The total is then the exact sum of the terms whatever their order, and value() rounds it to
// a double once, deterministically.
//
// Representation: a 384-bit two's-complement integer in units of 2^-200 (six 64-bit limbs,
// least significant first). A term keeps every bit at or above 2^-200 (smaller bits are
// dropped, the same for every order: a term's contribution depends on the term alone);
// |term| < 2^150, so that 2^32 terms cannot overflow.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace carmen::host {

class ExactSum {
 public:
  static constexpr int kLimbs = 6;
  static constexpr int kFracBits = 200;  ///< the unit is 2^-kFracBits
  static constexpr int kMaxExponent = 150;
  using Limbs = std::array<std::uint64_t, kLimbs>;

  /// Adds x exactly (to 2^-200). Throws std::domain_error for a non-finite x and
  /// std::overflow_error for |x| >= 2^150.
  void add(double x);
  /// Adds another sum exactly.
  void add(const ExactSum& o);
  /// The sum rounded to a double (within one unit in the last place of the exact sum).
  double value() const;

  const Limbs& limbs() const { return w_; }
  static ExactSum from_limbs(const Limbs& w);
  bool operator==(const ExactSum& o) const { return w_ == o.w_; }

 private:
  Limbs w_{};
};

/// An exact sum per element (a PSF's pixels, the residual per mode).
using ExactSums = std::vector<ExactSum>;

/// The limbs of every sum in order (kLimbs each), and back (what shards store).
std::vector<std::uint64_t> to_limbs(const ExactSums& v);
ExactSums from_limbs(const std::vector<std::uint64_t>& limbs);

}  // namespace carmen::host
