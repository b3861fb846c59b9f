#include "carmen/host/quantize.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "atomic_file.h"
#include "carmen/host/config.h"
#include "carmen/host/dataset.h"
#include "carmen/host/simulate.h"
#include "carmen/host/weights.h"
#include "carmen/quant/rom.h"
#include "yaml_section.h"

namespace carmen::host {

namespace fs = std::filesystem;

namespace {

const std::vector<std::pair<quant::RomFormat, const char*>> kRomFormats = {
    {quant::RomFormat::kMem, "mem"},
    {quant::RomFormat::kCoe, "coe"},
    {quant::RomFormat::kMif, "mif"},
    {quant::RomFormat::kBin, "bin"}};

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

}  // namespace

quant::Precision load_precision(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open the precision file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": YAML syntax error: " + e.what());
  }
  detail::Section s(root, path, "", fs::path(path).parent_path().string());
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

nlohmann::json run_quantize(const QuantizeOptions& opt) {
  const quant::Precision p = load_precision(opt.precision);
  const recon::Mlp net = load_mlp(opt.weights);
  if (p.auto_int.needs_calibration() && opt.calibration.empty())
    throw ConfigError(opt.precision +
                      ": 'auto' integer bits of input, act_in or output need --calibration "
                      "DATASET (frames whose ranges set them)");
  Eigen::MatrixXf calibration;
  if (!opt.calibration.empty()) calibration = read_dataset(opt.calibration).slopes.transpose();
  quant::QuantizedNetwork q;
  try {
    q = quant::quantize(net, p, opt.calibration.empty() ? nullptr : &calibration);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(opt.precision + ": " + e.what());
  }
  const int lanes = opt.lanes;
  if (lanes < 1 || lanes > q.n_hidden())
    throw ConfigError("--lanes must be in [1, " + std::to_string(q.n_hidden()) + "]");
  const std::vector<quant::RawVector> banks1 = quant::weight_banks(q.w1, lanes);
  const std::vector<quant::RawVector> banks2 = quant::input_banks(q.w2, lanes);

  // Everything computed: now write (into a fresh directory).
  const fs::path dir(opt.out_dir);
  fs::create_directories(dir);
  nlohmann::json images = nlohmann::json::array();
  const std::string made_by = "made by: " + opt.command;
  auto emit = [&](const std::string& stem, const quant::RawVector& v, const quant::Format& f,
                  const std::string& what) {
    quant::RomImage rom;
    rom.width = f.width;
    rom.words.assign(v.data(), v.data() + v.size());
    nlohmann::json files = nlohmann::json::object();
    for (const auto& [fmt, ext] : kRomFormats) {
      const std::string name = stem + "." + ext;
      quant::write_rom((dir / name).string(), fmt, rom,
                       {made_by, what + ": " + std::to_string(v.size()) + " words of " + f.name(),
                        "carmen " CARMEN_VERSION ", source revision " CARMEN_SOURCE_REVISION});
      files[ext] = {{"file", name}, {"sha256", quant::sha256_file((dir / name).string())}};
    }
    images.push_back({{"name", stem},
                      {"what", what},
                      {"format", f.name()},
                      {"width", f.width},
                      {"signed", f.is_signed},
                      {"depth", v.size()},
                      {"files", files}});
  };
  for (int l = 0; l < lanes; ++l)
    emit("w1_lane" + std::to_string(l), banks1[static_cast<std::size_t>(l)], q.precision.w1,
         "layer-1 weights, lane " + std::to_string(l) + " of " + std::to_string(lanes) +
             ", by output neuron");
  emit("b1", q.b1_raw, q.b1, "layer-1 biases at the accumulator fraction");
  if (q.sigmoid.size() > 0)
    emit("sigmoid", q.sigmoid, q.precision.act_out,
         q.precision.sigmoid.method == quant::SigmoidMethod::kTable
             ? "sigmoid table, bin centres over |u| in [0, 2^range_log2)"
             : "sigmoid table, bin edges over |u| in [0, 2^range_log2]");
  for (int l = 0; l < lanes; ++l)
    emit("w2_lane" + std::to_string(l), banks2[static_cast<std::size_t>(l)], q.precision.w2,
         "layer-2 weights, lane " + std::to_string(l) + " of " + std::to_string(lanes) +
             ", by input");
  emit("b2", q.b2_raw, q.b2, "layer-2 biases at the accumulator fraction");

  const std::string header_name = "carmen_weights.h";
  {
    std::ostringstream h;
    h << "/* Generated by carmen quantize; do not edit.\n   " << opt.command
      << "\n   carmen " CARMEN_VERSION ", source revision " CARMEN_SOURCE_REVISION
      << "\n   Raw integers of the formats named below (value = raw * 2^-(W - I)); weights\n"
      << "   row-major [neuron][input]. Valid C and C++ (C++14 and later). */\n"
      << "#ifndef CARMEN_WEIGHTS_H_\n#define CARMEN_WEIGHTS_H_\n\n#include <stdint.h>\n\n";
    h << "enum {\n  CARMEN_INPUTS = " << q.n_in() << ",\n  CARMEN_HIDDEN = " << q.n_hidden()
      << ",\n  CARMEN_OUTPUTS = " << q.n_out() << ",\n  CARMEN_LANES = " << lanes
      << ",\n  CARMEN_SIGMOID_METHOD = " << static_cast<int>(q.precision.sigmoid.method)
      << ",  /* 0 table, 1 interpolated table, 2 PLAN */"
      << "\n  CARMEN_SIGMOID_SIZE = " << q.precision.sigmoid.size
      << ",\n  CARMEN_SIGMOID_ENTRIES = " << q.sigmoid.size()
      << ",\n  CARMEN_SIGMOID_RANGE_LOG2 = " << q.precision.sigmoid.range_log2
      << ",\n  CARMEN_ACC1_DROP = " << q.acc1_drop << ",  /* product bits truncated */"
      << "\n  CARMEN_ACC2_DROP = " << q.acc2_drop << ",\n";
    const std::vector<std::pair<const char*, quant::Format>> formats = {
        {"INPUT", q.precision.input},
        {"W1", q.precision.w1},
        {"B1", q.b1},
        {"ACC1", q.acc1},
        {"ACT_IN", q.precision.act_in},
        {"ACT_OUT", q.precision.act_out},
        {"W2", q.precision.w2},
        {"B2", q.b2},
        {"ACC2", q.acc2},
        {"OUTPUT", q.precision.output}};
    for (const auto& [n, f] : formats)
      h << "  CARMEN_" << n << "_WIDTH = " << f.width << ",  /* " << f.name() << " */\n  CARMEN_"
        << n << "_INT_BITS = " << f.int_bits << ",\n";
    h << "  CARMEN_FORMATS_END = 0\n};\n\n";
    auto array = [&](const char* name, const quant::RawMatrix& m) {
      h << "static const int64_t " << name << "[" << m.rows() << "][" << m.cols() << "] = {\n";
      for (Eigen::Index j = 0; j < m.rows(); ++j) {
        h << "  {";
        for (Eigen::Index i = 0; i < m.cols(); ++i) h << (i ? ", " : "") << m(j, i);
        h << "}" << (j + 1 < m.rows() ? ",\n" : "\n");
      }
      h << "};\n\n";
    };
    auto vector = [&](const char* name, const quant::RawVector& v) {
      h << "static const int64_t " << name << "[" << v.size() << "] = {";
      for (Eigen::Index i = 0; i < v.size(); ++i) h << (i ? ", " : "") << v(i);
      h << "};\n\n";
    };
    array("carmen_w1", q.w1);
    vector("carmen_b1", q.b1_raw);
    if (q.sigmoid.size() > 0) vector("carmen_sigmoid", q.sigmoid);
    array("carmen_w2", q.w2);
    vector("carmen_b2", q.b2_raw);
    h << "#endif /* CARMEN_WEIGHTS_H_ */\n";
    detail::write_file_atomically(dir / header_name, h.str());
  }

  const auto& pr = q.precision;
  nlohmann::json manifest;
  manifest["format"] = "carmen-quantized";
  manifest["version"] = 1;
  manifest["architecture"] = {{"inputs", q.n_in()},
                              {"hidden", q.n_hidden()},
                              {"outputs", q.n_out()},
                              {"hidden_activation", "sigmoid"}};
  manifest["formats"] = {{"input", pr.input.name()},   {"w1", pr.w1.name()},
                         {"b1", q.b1.name()},          {"acc1", q.acc1.name()},
                         {"act_in", pr.act_in.name()}, {"act_out", pr.act_out.name()},
                         {"w2", pr.w2.name()},         {"b2", q.b2.name()},
                         {"acc2", q.acc2.name()},      {"output", pr.output.name()}};
  manifest["accumulator_bounds_raw"] = {{"layer1", q.acc1_bound}, {"layer2", q.acc2_bound}};
  manifest["accumulator_dropped_bits"] = {{"layer1", q.acc1_drop}, {"layer2", q.acc2_drop}};
  manifest["sigmoid"] = {{"method", quant::to_string(pr.sigmoid.method)},
                         {"size", pr.sigmoid.size},
                         {"entries", q.sigmoid.size()},
                         {"range_log2", pr.sigmoid.range_log2},
                         {"symmetric", true},
                         {"max_error", quant::sigmoid_max_error(q)}};
  manifest["scaling"] = "folded into w1, b1, w2, b2: slopes in arcsec in, Zernikes in nm out";
  manifest["lanes"] = lanes;
  manifest["bank_layout"] = {
      {"w1", "by output: neuron j on lane j mod L; bank_l[k n_in + i] = W1[k L + l][i]"},
      {"w2", "by input: input j on lane j mod L; bank_l[m G + k] = W2[m][k L + l], "
             "G = ceil(n_hidden / L)"}};
  manifest["images"] = images;
  manifest["header"] = {{"file", header_name},
                        {"sha256", quant::sha256_file((dir / header_name).string())}};
  manifest["command"] = opt.command;
  manifest["weights"] = {{"file", opt.weights}, {"sha256", quant::sha256_file(opt.weights)}};
  manifest["precision_file"] = opt.precision;
  if (!opt.calibration.empty())
    manifest["calibration"] = {{"file", opt.calibration},
                               {"frames", calibration.cols()},
                               {"headroom_bits", p.auto_int.headroom_bits}};
  manifest["source_revision"] = CARMEN_SOURCE_REVISION;
  detail::write_file_atomically(dir / "manifest.json", manifest.dump(1) + "\n");
  return manifest;
}

namespace {
void read_images(const nlohmann::json& m, const fs::path& dir, const std::string& mpath,
                 quant::QuantizedNetwork& q);
}  // namespace

quant::QuantizedNetwork load_quantized(const std::string& dir_name) {
  const fs::path dir(dir_name);
  nlohmann::json m;
  {
    std::ifstream in(dir / "manifest.json");
    if (!in) throw ConfigError((dir / "manifest.json").string() + ": cannot open the manifest");
    try {
      in >> m;
    } catch (const nlohmann::json::exception& e) {
      throw ConfigError((dir / "manifest.json").string() + ": not valid JSON: " + e.what());
    }
  }
  const std::string mpath = (dir / "manifest.json").string();
  if (m.value("format", "") != "carmen-quantized" || m.value("version", 0) != 1)
    throw ConfigError(mpath + ": format: not a carmen-quantized manifest of version 1");
  quant::QuantizedNetwork q;
  try {
    const auto& f = m.at("formats");
    auto fmt = [&](const char* k) { return quant::parse_format(f.at(k).get<std::string>()); };
    q.precision.input = fmt("input");
    q.precision.w1 = fmt("w1");
    q.precision.act_in = fmt("act_in");
    q.precision.act_out = fmt("act_out");
    q.precision.w2 = fmt("w2");
    q.precision.output = fmt("output");
    q.precision.auto_int = quant::AutoIntBits{false, false, false, false, false, 0};
    q.b1 = fmt("b1");
    q.b2 = fmt("b2");
    q.acc1 = fmt("acc1");
    q.acc2 = fmt("acc2");
    q.precision.bias_width = q.b1.width;
    q.precision.sigmoid.method =
        quant::parse_sigmoid_method(m.at("sigmoid").at("method").get<std::string>());
    q.precision.sigmoid.size = m.at("sigmoid").at("size").get<int>();
    q.precision.sigmoid.range_log2 = m.at("sigmoid").at("range_log2").get<int>();
    q.acc1_bound = m.at("accumulator_bounds_raw").at("layer1").get<std::int64_t>();
    q.acc2_bound = m.at("accumulator_bounds_raw").at("layer2").get<std::int64_t>();
    q.acc1_drop = m.at("accumulator_dropped_bits").at("layer1").get<int>();
    q.acc2_drop = m.at("accumulator_dropped_bits").at("layer2").get<int>();
  } catch (const std::exception& e) {
    throw ConfigError(mpath + ": " + e.what());
  }
  try {
    read_images(m, dir, mpath, q);
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(mpath + ": " + e.what());
  }
  return q;
}

namespace {

/// The images a manifest lists, each checked (checksum, width, depth, agreement of the four
/// formats), into q's weights, biases and sigmoid table.
void read_images(const nlohmann::json& m, const fs::path& dir, const std::string& mpath,
                 quant::QuantizedNetwork& q) {
  const int n_in = m.at("architecture").at("inputs"), n_hid = m.at("architecture").at("hidden");
  const int n_out = m.at("architecture").at("outputs");
  const int lanes = m.at("lanes");
  if (n_in < 1 || n_hid < 1 || n_out < 1 || lanes < 1 || lanes > n_hid)
    throw ConfigError(mpath + ": architecture or lanes out of range");
  std::map<std::string, quant::RawVector> data;
  for (const auto& img : m.at("images")) {
    const std::string name = img.at("name");
    const int width = img.at("width");
    const std::size_t depth = img.at("depth");
    const bool is_signed = img.at("signed");
    std::vector<std::int64_t> first;
    for (const auto& [fmt, ext] : kRomFormats) {
      const auto& entry = img.at("files").at(ext);
      const std::string path = (dir / entry.at("file").get<std::string>()).string();
      if (quant::sha256_file(path) != entry.at("sha256").get<std::string>())
        throw quant::RomError(path +
                              ": SHA-256 differs from the manifest's: the image was "
                              "changed or damaged");
      const quant::RomImage rom = quant::read_rom(path, fmt, width, depth, is_signed);
      if (first.empty())
        first = rom.words;
      else if (rom.words != first)
        throw quant::RomError(path + ": holds other integers than the ." +
                              std::string(kRomFormats.front().second) + " image");
    }
    data[name] =
        Eigen::Map<const quant::RawVector>(first.data(), static_cast<Eigen::Index>(first.size()));
  }
  auto image = [&](const std::string& name, Eigen::Index depth) -> const quant::RawVector& {
    const auto it = data.find(name);
    if (it == data.end()) throw ConfigError(mpath + ": images: no " + name);
    if (it->second.size() != depth)
      throw ConfigError(mpath + ": images: " + name + " has " + std::to_string(it->second.size()) +
                        " words, the architecture needs " + std::to_string(depth));
    return it->second;
  };
  // The inverses of quant::weight_banks (layer 1: hidden neurons over the lanes) and
  // quant::input_banks (layer 2: hidden inputs over the lanes): G groups either way.
  const Eigen::Index groups = (n_hid + lanes - 1) / lanes;
  q.w1.resize(n_hid, n_in);
  for (int j = 0; j < n_hid; ++j) {
    const quant::RawVector& bank = image("w1_lane" + std::to_string(j % lanes), groups * n_in);
    for (int i = 0; i < n_in; ++i) q.w1(j, i) = bank((j / lanes) * n_in + i);
  }
  q.w2.resize(n_out, n_hid);
  for (int j = 0; j < n_hid; ++j) {
    const quant::RawVector& bank = image("w2_lane" + std::to_string(j % lanes), groups * n_out);
    for (int o = 0; o < n_out; ++o) q.w2(o, j) = bank(o * groups + j / lanes);
  }
  q.b1_raw = image("b1", n_hid);
  q.b2_raw = image("b2", n_out);
  const std::size_t entries = m.at("sigmoid").at("entries");
  if (entries > 0) {
    const auto it = data.find("sigmoid");
    if (it == data.end() || static_cast<std::size_t>(it->second.size()) != entries)
      throw ConfigError(mpath + ": images: the sigmoid table of " + std::to_string(entries) +
                        " entries is missing or of another size");
    q.sigmoid = it->second;
  }
}

}  // namespace

VectorsSummary write_vectors(const std::string& net_dir, const Scenario& sc, long frames,
                             std::uint64_t seed, const std::string& out,
                             const std::string& command) {
  const quant::QuantizedNetwork q = load_quantized(net_dir);
  if (frames < 10) throw ConfigError("--frames must be >= 10");
  if (sc.cases.size() != 1) throw ConfigError(sc.source + ": vectors need a one-case scenario");
  SampleMatrix s = simulate_samples(sc, frames, seed, 0);
  const long strong = frames / 10;
  s.slopes.rightCols(strong) *= 20.0f;  // drive the input and the sigmoid input into saturation
  VectorsSummary sum;
  sum.frames = frames;
  const quant::RawMatrix in = quant::quantize_inputs(q, s.slopes, &sum.saturation);
  const quant::RawMatrix res = quant::reference_batch(q, in, &sum.saturation);
  std::ostringstream os;
  os << "// carmen test vectors: " << command << "\n"
     << "// " << frames << " frames (" << sc.name << ", seed " << seed << "; the last " << strong
     << " x20 to saturate); per line " << q.n_in() << " inputs " << q.precision.input.name()
     << " then " << q.n_out() << " outputs " << q.precision.output.name()
     << ", raw two's complement hex\n"
     << "// saturations: input " << sum.saturation.input << ", act_in " << sum.saturation.act_in
     << ", output " << sum.saturation.output << "\n";
  for (Eigen::Index k = 0; k < in.cols(); ++k) {
    for (int i = 0; i < q.n_in(); ++i)
      os << quant::to_hex(in(i, k), q.precision.input.width) << ' ';
    for (int m = 0; m < q.n_out(); ++m)
      os << quant::to_hex(res(m, k), q.precision.output.width) << (m + 1 < q.n_out() ? ' ' : '\n');
  }
  detail::write_file_atomically(out, os.str());
  return sum;
}

}  // namespace carmen::host
