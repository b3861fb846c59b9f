// Internal to carmen::sim: branch-free elementary functions over arrays, written so that the
// compiler vectorises them (libm's scalar sin/cos are ~10x slower on the hot paths).
#pragma once

namespace carmen::sim::detail {

/// sin and cos of n phases (rad), |phase| <= kMaxFastPhase, to ~1 ulp: Cody-Waite reduction by
/// pi/2 (three-part constant, q * part exact for |q| < 2^20) and Taylor series on |r| <= pi/4
/// (truncation below 5e-17). Branch-free so the compiler vectorises it; ~10x faster than libm.
constexpr double kMaxFastPhase = 1e5;
inline void sincos_array(const double* phase, double* sn, double* cs, int n) {
  constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
  constexpr double kPio2a = 0x1.921fb544p+0;        // pi/2 to 33 bits
  constexpr double kPio2b = 0x1.0b4611a6p-34;       // next 33 bits
  constexpr double kPio2c = 0x1.3198a2e037073p-69;  // remainder
  constexpr double kRound = 0x1.8p52;               // adding it rounds to an integer
  for (int i = 0; i < n; ++i) {
    const double x = phase[i];
    const double q = (x * kTwoOverPi + kRound) - kRound;
    const double r = ((x - q * kPio2a) - q * kPio2b) - q * kPio2c;
    const double r2 = r * r;
    const double s =
        r + r * r2 *
                (-1.0 / 6 +
                 r2 * (1.0 / 120 +
                       r2 * (-1.0 / 5040 +
                             r2 * (1.0 / 362880 +
                                   r2 * (-1.0 / 39916800 +
                                         r2 * (1.0 / 6227020800 + r2 * (-1.0 / 1307674368000)))))));
    const double c =
        1.0 +
        r2 * (-0.5 +
              r2 * (1.0 / 24 +
                    r2 * (-1.0 / 720 +
                          r2 * (1.0 / 40320 + r2 * (-1.0 / 3628800 +
                                                    r2 * (1.0 / 479001600 +
                                                          r2 * (-1.0 / 87178291200 +
                                                                r2 * (1.0 / 20922789888000))))))));
    // d = q - 4 round(q / 4) is in {-2, -1, 0, 1, 2}: quadrant 0, 1, 2, 3 <-> d = 0, 1, +-2, -1
    // (magic-number rounding instead of std::floor, which blocks vectorisation).
    const double d = q - 4.0 * ((0.25 * q + kRound) - kRound);
    const bool odd = d == 1.0 || d == -1.0;
    const double a = odd ? c : s;
    const double b = odd ? s : c;
    sn[i] = (d > 1.5 || d < -0.5) ? -a : a;  // quadrants 2, 3
    cs[i] = (d > 0.5 || d < -1.5) ? -b : b;  // quadrants 1, 2
  }
}

}  // namespace carmen::sim::detail
