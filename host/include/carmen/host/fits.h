// FITS images (what AO people open in DS9 and astropy) through cfitsio.
#pragma once

#include <string>
#include <vector>

#include "carmen/sim/types.h"

namespace carmen::host {

struct FitsKey {
  std::string name;  ///< up to 8 characters, upper case
  double value;
  std::string comment;  ///< units go here
};

/// Writes a 2-D double image (BITPIX -64); FITS axis 1 is x (columns), row 0 the lowest y, so
/// DS9 shows the map the right way up. Written to a temporary file and renamed: a failure
/// leaves no partial file. Throws std::runtime_error naming the file.
void write_fits(const std::string& path, const sim::Map2D& image,
                const std::vector<FitsKey>& keys = {});

/// Reads back a 2-D image written by write_fits (for tests and tools).
sim::Map2D read_fits(const std::string& path);

}  // namespace carmen::host
