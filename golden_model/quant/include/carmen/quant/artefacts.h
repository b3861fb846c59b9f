// What the other implementations read, generated from the contract (carmen/quant/contract.h):
// the configuration header of hls/ (carmen_net.h) and the parameters of rtl/'s carmen_core
// (a Verilator command file that the benches, the backends' model builder and the synthesis
// script read). Nothing here is typed in twice: every name comes from the contract's tables.
#pragma once

#include <string>
#include <vector>

#include "carmen/quant/contract.h"

namespace carmen::quant {

/// carmen_net.h: the network as the HLS kernel's configuration (hls/include/carmen_hls/mlp.h):
/// sizes, lanes, the mode codes, the formats as ap types, the ROMs as arrays of raw words.
/// `comments` become the header's first comment lines (what made it); the rest depends on the
/// network alone.
std::string hls_config_header(const QuantizedNetwork& q, int lanes,
                              const std::vector<std::string>& comments);

/// One parameter of carmen_core: a number, a bit, or a file name (a string).
struct RtlParameter {
  enum class Kind { kInteger, kBit, kString };
  std::string name;
  std::string value;  ///< decimal (0 or 1 for a bit), or the file name itself (unquoted)
  Kind kind = Kind::kInteger;
  /// The contract field it comes from, for messages ("formats.w1", "lanes", "sigmoid.size").
  std::string field;
};

/// The parameters of carmen_core for the network on `lanes` lanes, its images in `image_dir`
/// (lane banks as <image_dir>/w1_lane<l>.mem...; an empty image_dir leaves the bare file
/// names). Throws std::invalid_argument naming the field when a format's signedness is one the
/// data path cannot take, or when a file name holds a quote or a backslash.
std::vector<RtlParameter> rtl_parameters(const QuantizedNetwork& q, int lanes,
                                         const std::string& image_dir);

/// The parameters as a Verilator command file (`verilator -f FILE`): `comments` as // lines,
/// then one -G<Name>=<value> a line: a decimal, a bit as 1'b0 or 1'b1, a string quoted for
/// Verilator's -f reader.
std::string verilator_parameter_file(const std::vector<RtlParameter>& params,
                                     const std::vector<std::string>& comments);

}  // namespace carmen::quant
