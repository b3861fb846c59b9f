// `carmen quantize`: float weights + precision -> the quantised network's ROM images, a C++
// header for hls/, and a manifest (formats, lanes, bank sizes, checksums, provenance).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "carmen/quant/network.h"

namespace carmen::host {

/// Reads a precision YAML (configs/precision/); throws ConfigError naming the file and key.
quant::Precision load_precision(const std::string& path);

struct QuantizeOptions {
  std::string weights;    ///< float weights (carmen train)
  std::string precision;  ///< precision YAML
  std::string out_dir;
  int lanes = 1;          ///< MAC lanes of layer 1; layer 2 uses min(lanes, outputs)
  std::string command;    ///< for provenance
};

/// Writes DIR/manifest.json and the images; returns the manifest.
nlohmann::json run_quantize(const QuantizeOptions& opt);

}  // namespace carmen::host
