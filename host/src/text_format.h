// Internal to carmen::host: numbers as text in the reports (results.md, quantisation.md,
// report.md).
#pragma once

#include <cstdio>
#include <string>

namespace carmen::host::detail {

/// `v` with `prec` digits after the point ("%.*f").
inline std::string fmt(double v, int prec) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

/// `v` in the shortest of %g's forms ("1e-03" as "0.001", "1e+05").
inline std::string fmt_g(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

}  // namespace carmen::host::detail
