// `carmen cosim`: a quantised network through the bit-exact backends (fixed, hls, rtl) on the
// same frames, every Zernike word compared with the reference, and the RTL's cycles with the
// cycle model (carmen_hls/latency.h).
//
// The reference is the integer reference (the fixed backend), or, with --vectors, the outputs
// the vectors file holds (and then fixed is compared with them too). The report:
//   {"frames": N, "source": ..., "reference": "fixed" | "vectors",
//    "mismatches": {"hls": 0, "rtl": 0}, "first_mismatch": null | {"backend", "frame", "mode",
//    "got", "want"} (hex words), "max_abs_lsb": {"hls": 0, "rtl": 0},
//    "rtl_cycles_per_frame": latency of a frame (first slope accepted to its last Zernike valid),
//    "model_cycles_per_frame": latency_cycles, "rtl_ii_cycles": the interval between frames
//    streamed back to back (null with fewer than two frames per RTL instance),
//    "model_ii_cycles": interval_cycles, "cycles_match_model": bool, "seconds" and
//    "frames_per_second" of each backend compared, "passed": bool}
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "carmen/host/backend.h"

namespace carmen::host {

struct CosimOptions {
  std::string net;          ///< the `carmen quantize` directory
  std::string backends = "fixed,hls,rtl";
  long frames = 2000;       ///< saturating frames of `config` (the last tenth x20)
  std::string config;       ///< scenario of those frames (empty: the embedded default)
  std::uint64_t seed = 1;
  std::string vectors;      ///< replay this vectors file instead
  std::string slopes;       ///< run this dataset's slopes instead
  std::string out;          ///< report.json
  BackendOptions backend;   ///< model cache, prebuilt models, threads, --fst
  std::string command;
};

/// Runs the co-simulation and writes the report; returns it. The caller exits 1 when
/// report["passed"] is false (a mismatch, or cycles off the model).
nlohmann::json run_cosim(const CosimOptions& opt);

}  // namespace carmen::host
