#include "carmen/host/cosim.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "carmen/host/config.h"
#include "carmen/host/dataset.h"
#include "carmen/host/outputs.h"
#include "carmen/host/quantize.h"
#include "carmen/quant/rom.h"
#include "carmen/quant/vectors.h"
#include "carmen/recon/atomic_file.h"
#include "carmen_hls/latency.h"

namespace carmen::host {

namespace fs = std::filesystem;

namespace {

/// The frames to run (input raws) and, with vectors, the outputs expected for them.
struct Frames {
  quant::RawMatrix in;
  std::optional<quant::RawMatrix> expected;
  std::string source;
};

Frames load_frames(const CosimOptions& opt, const quant::QuantizedNetwork& q) {
  const int sources = !opt.vectors.empty() + !opt.slopes.empty();
  if (sources > 1) throw ConfigError("give at most one of --vectors and --slopes");
  Frames f;
  if (!opt.vectors.empty()) {
    quant::TestVectors v = quant::read_vectors(opt.vectors, q);
    f.in = std::move(v.inputs);
    f.expected = std::move(v.outputs);
    f.source = "vectors " + opt.vectors;
  } else if (!opt.slopes.empty()) {
    const Dataset d = read_dataset(opt.slopes);
    if (d.header.nslopes != q.n_in())
      throw DatasetError(opt.slopes + ": nslopes: " + std::to_string(d.header.nslopes) +
                         " slopes per frame, the network takes " + std::to_string(q.n_in()));
    f.in = quant::quantize_inputs(q, Eigen::MatrixXf(d.slopes.transpose()));
    f.source = "dataset " + opt.slopes;
  } else {
    const Scenario sc = opt.config.empty() ? default_scenario() : load_scenario(opt.config);
    f.in = quant::quantize_inputs(q, saturating_slopes(sc, opt.frames, opt.seed));
    f.source = std::to_string(opt.frames) + " frames of " + sc.name + ", seed " +
               std::to_string(opt.seed) + ", the last tenth x20";
  }
  return f;
}

/// Word-for-word comparison of one backend's outputs with the reference.
struct Comparison {
  long mismatches = 0;
  long long max_abs_lsb = 0;
  nlohmann::json first = nullptr;
};

Comparison compare(const std::string& backend, const quant::RawMatrix& got,
                   const quant::RawMatrix& want, int width) {
  Comparison c;
  for (Eigen::Index k = 0; k < want.cols(); ++k)
    for (Eigen::Index m = 0; m < want.rows(); ++m) {
      const std::int64_t d = got(m, k) - want(m, k);
      if (d == 0) continue;
      c.max_abs_lsb = std::max<long long>(c.max_abs_lsb, d < 0 ? -d : d);
      if (c.mismatches++ == 0)
        c.first = {{"backend", backend},
                   {"frame", k},
                   {"mode", m},
                   {"got", "0x" + quant::to_hex(got(m, k), width)},
                   {"want", "0x" + quant::to_hex(want(m, k), width)}};
    }
  return c;
}

/// The outputs (the report, the waveform) must not be inputs, nor each other, nor land in the
/// network's directory, and their directories must exist: refused before any work.
void check_outputs(const CosimOptions& opt) {
  if (opt.out.empty()) throw ConfigError("--out: give the report's path");
  check_paths({{"--net", opt.net},
               {"--vectors", opt.vectors},
               {"--slopes", opt.slopes},
               {"--config", opt.config}},
              {{"--out", opt.out}, {"--fst", opt.backend.fst}});
}

void add_cycles(nlohmann::json& r, const FixedPointBackend& rtl) {
  const carmen_hls::Shape s = cycle_shape(rtl.network());
  const RtlCycles c = rtl_cycles(rtl);
  r["rtl_cycles_per_frame"] = c.first_latency;
  r["model_cycles_per_frame"] = carmen_hls::latency_cycles(s, carmen_hls::kRtlDepths);
  r["rtl_ii_cycles"] = c.interval_measured ? nlohmann::json(c.interval) : nlohmann::json(nullptr);
  r["model_ii_cycles"] = carmen_hls::interval_cycles(s, carmen_hls::kRtlDepths);
  r["cycles_match_model"] = r["rtl_cycles_per_frame"] == r["model_cycles_per_frame"] &&
                            (!c.interval_measured || r["rtl_ii_cycles"] == r["model_ii_cycles"]);
  r["rtl_cycles_clocked"] = c.cycles;
}

}  // namespace

/// The backends to compare, checked against what is asked of them.
std::vector<BackendKind> backends(const CosimOptions& opt) {
  const std::vector<BackendKind> kinds = parse_backends(opt.backends, "--backends");
  bool rtl = false, other = false;
  for (BackendKind k : kinds) {
    if (k == BackendKind::kFloat)
      throw ConfigError("--backends: float is not bit-exact; cosim compares fixed, hls and rtl");
    rtl = rtl || k == BackendKind::kRtl;
    other = other || k != BackendKind::kFixed;
  }
  if (!opt.backend.fst.empty() && !rtl)
    throw ConfigError("--fst: the waveform is the rtl backend's");
  if (!other && opt.vectors.empty())
    throw ConfigError(
        "--backends fixed: the integer reference is what the others are compared "
        "with; add hls or rtl, or give --vectors to compare it with");
  return kinds;
}

nlohmann::json run_cosim(const CosimOptions& opt) {
  check_outputs(opt);
  const std::vector<BackendKind> kinds = backends(opt);
  const quant::LaidOutNetwork net = quant::read_network(opt.net);
  const Frames frames = load_frames(opt, net.q);
  const int width = net.q.precision.output.width;

  nlohmann::json r;
  r["network"] = opt.net;
  r["command"] = opt.command;
  r["frames"] = frames.in.cols();
  r["source"] = frames.source;
  r["reference"] = frames.expected ? "vectors" : "fixed";
  r["mismatches"] = nlohmann::json::object();
  r["max_abs_lsb"] = nlohmann::json::object();
  r["first_mismatch"] = nullptr;
  const quant::RawMatrix want =
      frames.expected ? *frames.expected : fixed_backend(net)->run(frames.in);
  for (BackendKind k : kinds) {
    if (k == BackendKind::kFixed && !frames.expected) continue;  // it is the reference
    const std::unique_ptr<FixedPointBackend> b = open_backend(k, net, opt.net, opt.backend);
    const auto t0 = std::chrono::steady_clock::now();
    const quant::RawMatrix got = b->run(frames.in);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Comparison c = compare(to_string(k), got, want, width);
    r["mismatches"][to_string(k)] = c.mismatches;
    r["max_abs_lsb"][to_string(k)] = c.max_abs_lsb;
    if (r["first_mismatch"].is_null()) r["first_mismatch"] = c.first;
    r["seconds"][to_string(k)] = s;
    r["frames_per_second"][to_string(k)] = static_cast<double>(frames.in.cols()) / s;
    if (k == BackendKind::kRtl) add_cycles(r, *b);
  }
  bool passed = r["first_mismatch"].is_null();
  if (r.contains("cycles_match_model")) passed = passed && r["cycles_match_model"].get<bool>();
  r["passed"] = passed;
  r["source_revision"] = CARMEN_SOURCE_REVISION;
  recon::write_file_atomically(opt.out, r.dump(1) + "\n");
  return r;
}

}  // namespace carmen::host
