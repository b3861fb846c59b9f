#include "carmen/host/quantize.h"

#include <filesystem>

#include "carmen/host/config.h"
#include "carmen/host/dataset.h"
#include "carmen/host/outputs.h"
#include "carmen/host/simulate.h"
#include "carmen/quant/artefacts.h"
#include "carmen/quant/contract.h"
#include "carmen/quant/manifest.h"
#include "carmen/quant/rom.h"
#include "carmen/quant/vectors.h"
#include "carmen/recon/weights_file.h"
#include "carmen_hls/latency.h"
#include "yaml_section.h"

namespace carmen::host {

namespace fs = std::filesystem;

namespace {

/// A tensor's format; an absent key keeps the default, whose integer bits are auto when
/// `auto_by_default`.
quant::Format format_key(detail::Section& s, const char* key, const quant::Format& def,
                         bool allow_auto, bool* is_auto, bool auto_by_default) {
  if (!s.has(key)) {
    if (is_auto != nullptr) *is_auto = auto_by_default;
    return def;
  }
  try {
    return quant::parse_format(s.string(key, ""), allow_auto, is_auto);
  } catch (const std::invalid_argument& e) {
    s.fail(key, e.what());
  }
}

quant::Precision precision_from_yaml(const YAML::Node& root, const std::string& path) {
  detail::Section s(root, path, "", fs::path(path).parent_path().string());
  std::vector<std::string> known = {"headroom_bits", "bias_width", "acc1", "acc2", "sigmoid"};
  for (const quant::TensorSpec& t : quant::kTensors)
    if (t.in_precision) known.emplace_back(t.name);
  s.keys(known);
  quant::Precision p;
  auto& a = p.auto_int;
  p.input = format_key(s, "input", p.input, true, &a.input, false);
  p.w1 = format_key(s, "w1", p.w1, true, &a.w1, true);
  p.act_in = format_key(s, "act_in", p.act_in, true, &a.act_in, false);
  p.act_out = format_key(s, "act_out", p.act_out, false, nullptr, false);
  p.w2 = format_key(s, "w2", p.w2, true, &a.w2, true);
  p.output = format_key(s, "output", p.output, true, &a.output, false);
  a.headroom_bits = static_cast<int>(s.integer("headroom_bits", a.headroom_bits));
  if (a.headroom_bits < 0 || a.headroom_bits > 8) s.fail("headroom_bits", "must be in [0, 8]");
  if (s.has("bias_width") && s.string("bias_width", "") == "acc") {
    p.bias_width = 0;
  } else if (s.has("bias_width")) {
    p.bias_width = static_cast<int>(s.integer_at_least("bias_width", p.bias_width, 2));
    if (p.bias_width > 62) s.fail("bias_width", "expected 'acc' or a width in [2, 62] bits");
  }
  auto accumulator = [&](const char* key) {
    if (!s.has(key) || s.string(key, "") == "exact") return 0;
    const long w = s.integer(key, 0);
    if (w < 2 || w > 62) s.fail(key, "expected 'exact' or a width in [2, 62] bits");
    return static_cast<int>(w);
  };
  p.acc1_width = accumulator("acc1");
  p.acc2_width = accumulator("acc2");
  detail::Section sg = s.child("sigmoid");
  sg.keys({"method", "size", "range_log2"});
  try {
    p.sigmoid.method = quant::parse_sigmoid_method(sg.string("method", "table"));
  } catch (const std::invalid_argument& e) {
    sg.fail("method", e.what());
  }
  p.sigmoid.size = static_cast<int>(sg.integer_at_least("size", p.sigmoid.size, 2));
  p.sigmoid.range_log2 = static_cast<int>(sg.integer("range_log2", p.sigmoid.range_log2));
  sg.finish();
  s.finish();
  return p;
}

}  // namespace

quant::Precision load_precision(const std::string& path) {
  return precision_from_yaml(detail::load_yaml_file(path), path);
}

quant::Precision parse_precision(const std::string& yaml_text, const std::string& name) {
  return precision_from_yaml(detail::parse_yaml(yaml_text, name), name);
}

namespace {

/// What the manifest records beside the network: the cycle model's schedule for this shape and
/// lane count (carmen_hls/latency.h, the RTL's depths: what a synthesis report turns into frames
/// per second) and where the network came from.
nlohmann::json manifest_extra(const QuantizeOptions& opt, const quant::LaidOutNetwork& net,
                              long calibration_frames, int headroom_bits) {
  const quant::FrameShape f = quant::frame_shape(net.q);
  const carmen_hls::Shape shape{f.n_in, f.n_hidden, f.n_out, net.lanes};
  const carmen_hls::PipelineDepths d = carmen_hls::kRtlDepths;
  nlohmann::json x;
  x["schedule"] = {{"model", "carmen_hls/latency.h, rtl/ pipeline depths"},
                   {"groups", carmen_hls::groups(shape)},
                   {"bubble_cycles", carmen_hls::bubble_cycles(shape, d)},
                   {"interval_cycles", carmen_hls::interval_cycles(shape, d)},
                   {"latency_cycles", carmen_hls::latency_cycles(shape, d)},
                   {"mac_bound_cycles", carmen_hls::mac_bound_cycles(shape)},
                   {"depths", {{"mac", d.mac}, {"act", d.act}, {"out", d.out}}}};
  x["command"] = opt.command;
  x["weights"] = {{"file", opt.weights}, {"sha256", quant::sha256_file(opt.weights)}};
  x["precision_file"] = opt.precision;
  if (!opt.calibration.empty())
    x["calibration"] = {{"file", opt.calibration},
                        {"frames", calibration_frames},
                        {"headroom_bits", headroom_bits}};
  x["source_revision"] = CARMEN_SOURCE_REVISION;
  return x;
}

}  // namespace

nlohmann::json run_quantize(const QuantizeOptions& opt) {
  check_paths({{"--weights", opt.weights},
               {"--precision", opt.precision},
               {"--calibration", opt.calibration}},
              {{"--out", opt.out_dir, OutputPath::Kind::kDirectory, quant::kManifestFile}});
  const quant::Precision p = load_precision(opt.precision);
  const recon::Mlp net = recon::load_mlp(opt.weights);
  if (p.auto_int.needs_calibration() && opt.calibration.empty())
    throw ConfigError(opt.precision +
                      ": 'auto' integer bits of input, act_in or output need --calibration "
                      "DATASET (frames whose ranges set them)");
  Eigen::MatrixXf calibration;
  if (!opt.calibration.empty()) calibration = read_dataset(opt.calibration).slopes.transpose();
  quant::LaidOutNetwork laid;
  laid.lanes = opt.lanes;
  try {
    laid.q = quant::quantize(net, p, opt.calibration.empty() ? nullptr : &calibration);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(opt.precision + ": " + e.what());
  }
  if (opt.lanes < 1 || opt.lanes > laid.q.n_hidden())
    throw ConfigError("--lanes must be in [1, " + std::to_string(laid.q.n_hidden()) + "]");
  const std::vector<std::string> comments = {
      "made by: " + opt.command,
      "carmen " CARMEN_VERSION ", source revision " CARMEN_SOURCE_REVISION};
  try {  // what the RTL cannot take: a format (the precision's), then the images' path (--out's)
    quant::rtl_parameters(laid.q, laid.lanes, "");
  } catch (const std::invalid_argument& e) {
    throw ConfigError(opt.precision + ": " + e.what());
  }
  try {
    quant::rtl_parameters(laid.q, laid.lanes, fs::absolute(opt.out_dir).string());
  } catch (const std::invalid_argument& e) {
    throw ConfigError("--out " + opt.out_dir + ": " + e.what());
  }
  try {
    return quant::write_network(
        opt.out_dir, laid, comments,
        manifest_extra(opt, laid, calibration.cols(), p.auto_int.headroom_bits));
  } catch (const std::invalid_argument& e) {  // a format the data path cannot take
    throw ConfigError(opt.precision + ": " + e.what());
  }
}

Eigen::MatrixXf saturating_slopes(const Scenario& sc, long frames, std::uint64_t seed) {
  if (frames < 10 || frames > kMaxCalibrationFrames)
    throw ConfigError("--frames must be in [10, " + std::to_string(kMaxCalibrationFrames) + "]");
  if (sc.cases.size() != 1) throw ConfigError(sc.source + ": needs a one-case scenario");
  Eigen::MatrixXf slopes = simulate_samples(sc, frames, seed, 0).slopes;
  slopes.rightCols(frames / 10) *= 20.0f;  // drive the input and the sigmoid input into saturation
  return slopes;
}

VectorsSummary write_vectors(const std::string& net_dir, const Scenario& sc, long frames,
                             std::uint64_t seed, const std::string& out,
                             const std::string& command) {
  check_paths({{"--net", net_dir}, {"--config", sc.source}}, {{"--out", out}});
  const quant::QuantizedNetwork q = quant::read_network(net_dir).q;
  const Eigen::MatrixXf slopes = saturating_slopes(sc, frames, seed);
  VectorsSummary sum;
  sum.frames = frames;
  quant::TestVectors v;
  v.inputs = quant::quantize_inputs(q, slopes, &sum.saturation);
  v.outputs = quant::reference_batch(q, v.inputs, &sum.saturation);
  v.comments = {"made by: " + command,
                "network: " + net_dir,
                std::to_string(frames) + " frames of " + sc.name + ", seed " +
                    std::to_string(seed) + "; the last " + std::to_string(frames / 10) +
                    " x20 to saturate",
                "saturations: input " + std::to_string(sum.saturation.input) + ", act_in " +
                    std::to_string(sum.saturation.act_in) + ", output " +
                    std::to_string(sum.saturation.output),
                "outputs: the integer reference (carmen " CARMEN_VERSION ", source revision " CARMEN_SOURCE_REVISION ")"};
  quant::write_vectors(out, q, v);
  return sum;
}

}  // namespace carmen::host
