// A quantised network as a directory: the ROM images (each in the four formats of
// carmen/quant/rom.h), hls/'s configuration header, the RTL parameter file and the manifest
// that lists them with their checksums. Written and read by this module only.
//
//   DIR/manifest.json     format "carmen-quantized", version 1: architecture, formats,
//                         accumulator bounds and dropped bits, sigmoid, lanes, bank layout,
//                         images (name, tensor, format, width, signedness, depth, files with
//                         SHA-256), the generated files, and what the writer adds (schedule,
//                         provenance)
//   DIR/<image>.mem/.coe/.mif/.bin   one per image of contract.h's images(), in load order
//   DIR/carmen_net.h      hls/'s configuration (artefacts.h)
//   DIR/carmen_core.vc    carmen_core's parameters, a Verilator command file (artefacts.h)
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "carmen/quant/contract.h"

namespace carmen::quant {

/// A user error in a quantised-network directory: names the file and the field.
class ManifestError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A quantised network laid out on its MAC lanes: what a directory holds.
struct LaidOutNetwork {
  QuantizedNetwork q;
  int lanes = 1;
};

/// The generated files beside the images.
inline constexpr char kManifestFile[] = "manifest.json";
inline constexpr char kHlsConfigFile[] = "carmen_net.h";
inline constexpr char kRtlParameterFile[] = "carmen_core.vc";

/// Writes the directory: every image in every format, carmen_net.h, carmen_core.vc, then
/// manifest.json, into a temporary directory beside `dir` that replaces `dir` whole when
/// complete (recon::StagedDirectory; an existing `dir` is replaced, whatever it holds: the
/// caller checks that it is an earlier network).
/// `comments` (what made it) head every generated text file; `extra` is merged into the
/// manifest (the schedule, the command, the inputs' checksums). Returns the manifest.
nlohmann::json write_network(const std::string& dir, const LaidOutNetwork& net,
                             const std::vector<std::string>& comments,
                             const nlohmann::json& extra);

/// The key of the manifest's own checksum, so that an edited format, shape or image entry is
/// caught like an edited image; its value is manifest_checksum(manifest).
inline constexpr char kManifestChecksumKey[] = "manifest_sha256";
/// The SHA-256 of the manifest `m` (a JSON object) but its own checksum (compact JSON, keys
/// sorted).
std::string manifest_checksum(nlohmann::json m);

/// Reads a directory back: the manifest, then every image in every format, each checked
/// against its SHA-256, its width and its depth (RomError naming the file otherwise); all four
/// formats must hold the same integers. A malformed manifest is a ManifestError naming it and
/// the field. `manifest`, if given, receives the manifest.
LaidOutNetwork read_network(const std::string& dir, nlohmann::json* manifest = nullptr);

}  // namespace carmen::quant
