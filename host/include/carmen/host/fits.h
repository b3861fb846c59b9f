// FITS images (what AO people open in DS9 and astropy) through cfitsio.
#pragma once

#include <string>
#include <vector>

#include "carmen/sim/types.h"

namespace carmen::host {

/// A header keyword: a real number, an integer or a string.
struct FitsKey {
  enum class Kind { kReal, kInteger, kString };
  FitsKey(std::string n, double v, std::string c)
      : name(std::move(n)), value(v), comment(std::move(c)) {}
  FitsKey(std::string n, long long i, std::string c)
      : name(std::move(n)), integer(i), comment(std::move(c)), kind(Kind::kInteger) {}
  FitsKey(std::string n, std::string t, std::string c)
      : name(std::move(n)), comment(std::move(c)), text(std::move(t)), kind(Kind::kString) {}
  std::string name;  ///< up to 8 characters, upper case
  double value = 0.0;
  long long integer = 0;  ///< FITS integers are signed 64-bit
  std::string comment;  ///< units go here
  std::string text;
  Kind kind = Kind::kReal;
};

/// Writes a 2-D double image (BITPIX -64); FITS axis 1 is x (columns), row 0 the lowest y, so
/// DS9 shows the map the right way up. Written to a temporary file and renamed: a failure
/// leaves no partial file. Throws std::runtime_error naming the file.
void write_fits(const std::string& path, const sim::Map2D& image,
                const std::vector<FitsKey>& keys = {});

/// Reads back a 2-D image written by write_fits (for tests and tools).
sim::Map2D read_fits(const std::string& path);

}  // namespace carmen::host
