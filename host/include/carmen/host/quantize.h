// `carmen quantize`: float weights + precision -> the quantised network's ROM images, a C++
// header for hls/, and a manifest (formats, lanes, bank sizes, checksums, provenance).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "carmen/host/config.h"
#include "carmen/quant/network.h"

namespace carmen::host {

/// Reads a precision YAML (configs/precision/); throws ConfigError naming the file and key.
quant::Precision load_precision(const std::string& path);

struct QuantizeOptions {
  std::string weights;    ///< float weights (carmen train)
  std::string precision;  ///< precision YAML
  std::string calibration;  ///< dataset whose slopes set 'auto' data-tensor ranges (optional)
  std::string out_dir;
  int lanes = 1;        ///< MAC lanes, shared by both layers (docs/datapath.md)
  std::string command;  ///< for provenance
};

/// Writes DIR/manifest.json and the images; returns the manifest.
nlohmann::json run_quantize(const QuantizeOptions& opt);

/// Reads a quantised network back from DIR: the manifest, then every image in every format,
/// each checked against its SHA-256, its width and its depth (quant::RomError naming the file
/// otherwise); all four formats must hold the same integers.
quant::QuantizedNetwork load_quantized(const std::string& dir);

/// `carmen vectors`: test vectors for the testbenches. `frames` frames of the scenario, the last
/// tenth with their slopes scaled by 20 so that they saturate the input and the sigmoid input;
/// each line: the input raws then the integer reference's output raws, in hex.
struct VectorsSummary {
  long frames = 0;
  quant::Counters saturation;
};
VectorsSummary write_vectors(const std::string& net_dir, const Scenario& scenario, long frames,
                             std::uint64_t seed, const std::string& out,
                             const std::string& command);

}  // namespace carmen::host
