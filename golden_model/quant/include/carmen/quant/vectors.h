// Test vectors: frames of input raws and the outputs expected for them, the interchange between
// `carmen vectors` (which writes them from the integer reference), `carmen cosim --vectors` and
// the benches (which replay them), and any outside flow. Written and read by this module only.
//
// Text, one frame a line after a header:
//   // carmen-vectors 1
//   // inputs <n_in> <input format> outputs <n_out> <output format>
//   // (any further // comment lines: what made them)
//   <n_in input words> <n_out output words>        raw two's complement, hex (rom.h's to_hex)
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "carmen/quant/network.h"

namespace carmen::quant {

/// A user error in a vectors file: names the file, the line and what is wrong.
class VectorsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TestVectors {
  RawMatrix inputs;   ///< n_in x frames, raws of the network's input format
  RawMatrix outputs;  ///< n_out x frames, raws of its output format
  std::vector<std::string> comments;  ///< what made them (without the // and the format lines)
};

/// Writes the vectors for the network `q` (its input and output formats, its shape) atomically.
void write_vectors(const std::string& path, const QuantizedNetwork& q, const TestVectors& v);

/// Reads vectors for `q`: the header's shape and formats must be q's (a VectorsError naming the
/// field otherwise), every line whole, every word of its format's width.
TestVectors read_vectors(const std::string& path, const QuantizedNetwork& q);

}  // namespace carmen::quant
