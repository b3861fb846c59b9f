// Basic array types and unit conversions shared by the whole simulator.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace carmen::sim {

/// A sampled 2-D map (phase, intensity, mask). Row-major, indexed (iy, ix):
/// row 0 is the lowest y, column 0 the lowest x ("lower-left first").
using Map2D = Eigen::Array<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Map2Df = Eigen::Array<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

constexpr double kPi = 3.14159265358979323846;
/// Radians to arcseconds.
constexpr double kRadToArcsec = 180.0 * 3600.0 / kPi;
constexpr double kArcsecToRad = 1.0 / kRadToArcsec;

/// Optical path difference (nm) to phase (rad) at a wavelength (nm), and back.
inline double nm_to_rad(double opd_nm, double wavelength_nm) {
  return 2.0 * kPi * opd_nm / wavelength_nm;
}
inline double rad_to_nm(double phase_rad, double wavelength_nm) {
  return phase_rad * wavelength_nm / (2.0 * kPi);
}

}  // namespace carmen::sim
