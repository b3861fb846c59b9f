// `carmen quantize`: float weights + precision -> a quantised-network directory
// (carmen/quant/manifest.h: ROM images, hls/'s carmen_net.h, the RTL's carmen_core.vc, the
// manifest with the cycle model's schedule and provenance); `carmen vectors`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "carmen/host/config.h"
#include "carmen/quant/manifest.h"

namespace carmen::host {

/// Reads a precision YAML (configs/precision/); throws ConfigError naming the file and key.
quant::Precision load_precision(const std::string& path);
/// The same from a precision file's text, `name` standing for the file in messages.
quant::Precision parse_precision(const std::string& yaml_text, const std::string& name);

struct QuantizeOptions {
  std::string weights;    ///< float weights (carmen train)
  std::string precision;  ///< precision YAML
  std::string calibration;  ///< dataset whose slopes set 'auto' data-tensor ranges (optional)
  std::string out_dir;
  int lanes = 1;        ///< MAC lanes, shared by both layers (docs/datapath.md)
  std::string command;  ///< for provenance
};

/// Writes the directory (quant::write_network); returns the manifest.
nlohmann::json run_quantize(const QuantizeOptions& opt);

/// Slopes (arcsec, frames as columns) that exercise the whole data path: `frames` frames of a
/// one-case scenario, the last tenth scaled by 20 so that they saturate the input and the
/// sigmoid input. What `carmen vectors` and `carmen cosim --frames` run.
Eigen::MatrixXf saturating_slopes(const Scenario& scenario, long frames, std::uint64_t seed);

/// `carmen vectors`: test vectors (carmen/quant/vectors.h) of saturating_slopes and the integer
/// reference's outputs for them.
struct VectorsSummary {
  long frames = 0;
  quant::Counters saturation;
};
VectorsSummary write_vectors(const std::string& net_dir, const Scenario& scenario, long frames,
                             std::uint64_t seed, const std::string& out,
                             const std::string& command);

}  // namespace carmen::host
