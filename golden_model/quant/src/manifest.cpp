#include "carmen/quant/manifest.h"

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "carmen/quant/artefacts.h"
#include "carmen/quant/rom.h"
#include "carmen/recon/atomic_file.h"
#include "carmen/recon/input_file.h"

namespace carmen::quant {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr char kManifestFormat[] = "carmen-quantized";
constexpr int kManifestVersion = 2;  // 2: the manifest's own checksum

/// Writes one image in every format; returns its manifest entry.
json write_image(const fs::path& dir, const Image& img, const Format& f,
                 const std::vector<std::string>& comments) {
  RomImage rom;
  rom.width = f.width;
  rom.words.assign(img.words.data(), img.words.data() + img.words.size());
  std::vector<std::string> header = comments;
  header.push_back(img.what + ": " + std::to_string(img.words.size()) + " words of " + f.name());
  json files = json::object();
  for (const RomFormatSpelling& r : kRomFormats) {
    const std::string name = img.name + "." + r.extension;
    write_rom((dir / name).string(), r.format, rom, header);
    files[r.extension] = {{"file", name}, {"sha256", sha256_file((dir / name).string())}};
  }
  return {{"name", img.name},       {"tensor", spec(img.tensor).name},
          {"what", img.what},       {"format", f.name()},
          {"width", f.width},       {"signed", f.is_signed},
          {"depth", img.words.size()}, {"files", files}};
}

json generated_file(const fs::path& dir, const char* name, const std::string& text) {
  recon::write_file_atomically(dir / name, text);
  return {{"file", name}, {"sha256", sha256_file((dir / name).string())}};
}

}  // namespace

json write_network(const std::string& dir_name, const LaidOutNetwork& net,
                   const std::vector<std::string>& comments, const json& extra) {
  const QuantizedNetwork& q = net.q;
  // Everything that can be refused is computed before the first file is written.
  const std::vector<Image> imgs = images(q, net.lanes);
  const fs::path dir = fs::absolute(dir_name);
  const std::string vc = verilator_parameter_file(rtl_parameters(q, net.lanes, dir.string()),
                                                  comments);
  const std::string hls = hls_config_header(q, net.lanes, comments);
  // Built beside `dir` and swapped in whole: an old network there stays intact until then.
  recon::StagedDirectory staged(dir);
  const fs::path& tmp = staged.path();
  json m;
  m["format"] = kManifestFormat;
  m["version"] = kManifestVersion;
  m["architecture"] = {{"inputs", q.n_in()},
                       {"hidden", q.n_hidden()},
                       {"outputs", q.n_out()},
                       {"hidden_activation", "sigmoid"}};
  m["formats"] = json::object();
  for (const TensorSpec& s : kTensors) m["formats"][s.name] = format(q, s.id).name();
  m["accumulator_bounds_raw"] = {{"layer1", q.acc1_bound}, {"layer2", q.acc2_bound}};
  m["accumulator_dropped_bits"] = {{"layer1", q.acc1_drop}, {"layer2", q.acc2_drop}};
  const Sigmoid& sg = q.precision.sigmoid;
  m["sigmoid"] = {{"method", to_string(sg.method)},    {"size", sg.size},
                  {"entries", q.sigmoid.size()},       {"range_log2", sg.range_log2},
                  {"symmetric", true},                 {"max_error", sigmoid_max_error(q)}};
  m["scaling"] = "folded into w1, b1, w2, b2: slopes in arcsec in, Zernikes in nm out";
  m["lanes"] = net.lanes;
  m["bank_layout"] = {
      {"w1", "by output: neuron j on lane j mod L; bank_l[k n_in + i] = W1[k L + l][i]"},
      {"w2",
       "by input: input j on lane j mod L; bank_l[m G + k] = W2[m][k L + l], "
       "G = ceil(n_hidden / L)"}};
  m["images"] = json::array();
  for (const Image& img : imgs)
    m["images"].push_back(write_image(tmp, img, format(q, img.tensor), comments));
  m["hls_header"] = generated_file(tmp, kHlsConfigFile, hls);
  m["rtl_parameters"] = generated_file(tmp, kRtlParameterFile, vc);
  for (const auto& [k, v] : extra.items()) m[k] = v;
  m[kManifestChecksumKey] = manifest_checksum(m);
  recon::write_file_atomically(tmp / kManifestFile, m.dump(1) + "\n");
  staged.commit();
  return m;
}

namespace {

/// The manifest's images, which must be the contract's in its load order (what the RTL's port
/// takes), each checked against its checksums, width and depth, and its formats against each
/// other.
std::vector<Image> read_images(const json& m, const fs::path& dir, const QuantizedNetwork& q,
                               int lanes) {
  const std::vector<ImageSlot> slots = image_slots(q, lanes);
  const json& list = m.at("images");
  if (!list.is_array()) throw ManifestError("images: expected a list");
  std::vector<Image> out;
  for (std::size_t k = 0; k < std::max(slots.size(), list.size()); ++k) {
    if (k >= list.size() || k >= slots.size() || list[k].at("name") != slots[k].name)
      throw ManifestError(
          "images: entry " + std::to_string(k) + " is " +
          (k < list.size() ? list[k].at("name").dump() : std::string("missing")) +
          ", the load order has " + (k < slots.size() ? "\"" + slots[k].name + "\"" : "no more"));
    const json& img = list[k];
    const Format& f = format(q, slots[k].tensor);
    if (img.at("format").get<std::string>() != f.name() || img.at("width") != f.width ||
        img.at("signed") != f.is_signed)
      throw ManifestError("images: " + slots[k].name + " holds " +
                          img.at("format").get<std::string>() + " words, formats." +
                          spec(slots[k].tensor).name + " is " + f.name());
    const std::size_t depth = img.at("depth");
    std::vector<std::int64_t> first;
    for (const RomFormatSpelling& r : kRomFormats) {
      const auto& entry = img.at("files").at(r.extension);
      const std::string name = entry.at("file").get<std::string>();
      if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos)
        throw ManifestError("images: " + slots[k].name + ": file '" + name +
                            "' is not a file name in the network's directory");
      const std::string path = (dir / name).string();
      if (sha256_file(path) != entry.at("sha256").get<std::string>())
        throw RomError(path + ": SHA-256 differs from the manifest's: the image was changed or "
                              "damaged");
      const RomImage rom = read_rom(path, r.format, f.width, depth, f.is_signed);
      if (first.empty())
        first = rom.words;
      else if (rom.words != first)
        throw RomError(path + ": holds other integers than the ." + kRomFormats[0].extension +
                       " image");
    }
    out.push_back({slots[k].name, slots[k].tensor,
                   Eigen::Map<const RawVector>(first.data(),
                                               static_cast<Eigen::Index>(first.size())),
                   img.value("what", "")});
  }
  return out;
}

/// Everything but the images: formats, sigmoid, bounds and dropped bits.
void read_header(const json& m, QuantizedNetwork& q) {
  const json& f = m.at("formats");
  for (const TensorSpec& s : kTensors) {
    try {
      format(q, s.id) = parse_format(f.at(s.name).get<std::string>());
    } catch (const std::invalid_argument& e) {
      throw ManifestError(std::string("formats.") + s.name + ": " + e.what());
    }
  }
  q.precision.auto_int = AutoIntBits{false, false, false, false, false, 0};
  q.precision.bias_width = q.b1.width;
  const json& sg = m.at("sigmoid");
  q.precision.sigmoid.method = parse_sigmoid_method(sg.at("method").get<std::string>());
  q.precision.sigmoid.size = sg.at("size").get<int>();
  q.precision.sigmoid.range_log2 = sg.at("range_log2").get<int>();
  q.acc1_bound = m.at("accumulator_bounds_raw").at("layer1").get<std::int64_t>();
  q.acc2_bound = m.at("accumulator_bounds_raw").at("layer2").get<std::int64_t>();
  q.acc1_drop = m.at("accumulator_dropped_bits").at("layer1").get<int>();
  q.acc2_drop = m.at("accumulator_dropped_bits").at("layer2").get<int>();
  try {
    q.precision.sigmoid.check();
    q.precision.sigmoid.check_act_in(q.precision.act_in);
  } catch (const std::invalid_argument& e) {
    throw ManifestError(std::string("sigmoid: ") + e.what());
  }
  // A product is an int64 shifted right by these.
  for (const int drop : {q.acc1_drop, q.acc2_drop})
    if (drop < 0 || drop > 63)
      throw ManifestError("accumulator_dropped_bits: " + std::to_string(drop) +
                          " is not in [0, 63]");
}

}  // namespace

std::string manifest_checksum(json m) {
  m.erase(kManifestChecksumKey);
  return sha256(m.dump());
}

LaidOutNetwork read_network(const std::string& dir_name, json* manifest) {
  const fs::path dir(dir_name);
  const std::string mpath = (dir / kManifestFile).string();
  json m;
  try {
    m = json::parse(recon::read_input_file(mpath));
  } catch (const recon::InputFileError& e) {
    throw ManifestError(std::string(e.what()) + " (not a carmen quantize directory?)");
  } catch (const json::exception& e) {
    throw ManifestError(mpath + ": not valid JSON: " + e.what());
  }
  const auto format = m.find("format"), version = m.find("version");
  if (format == m.end() || !format->is_string() || *format != kManifestFormat ||
      version == m.end() || !version->is_number_integer() || *version != kManifestVersion)
    throw ManifestError(mpath + ": format: not a " + kManifestFormat + " manifest of version " +
                        std::to_string(kManifestVersion));
  const auto sum = m.find(kManifestChecksumKey);
  if (sum == m.end() || !sum->is_string() || *sum != manifest_checksum(m))
    throw ManifestError(mpath + ": " + kManifestChecksumKey +
                        ": the manifest is not as carmen quantize wrote it (a format, the shape "
                        "or an image entry was edited): quantize the network again");
  LaidOutNetwork net;
  try {
    read_header(m, net.q);
    const FrameShape shape{m.at("architecture").at("inputs").get<int>(),
                           m.at("architecture").at("hidden").get<int>(),
                           m.at("architecture").at("outputs").get<int>()};
    net.lanes = m.at("lanes").get<int>();
    if (shape.n_in < 1 || shape.n_hidden < 1 || shape.n_out < 1 || net.lanes < 1 ||
        net.lanes > shape.n_hidden)
      throw ManifestError("architecture or lanes out of range");
    from_images(read_images(m, dir, net.q, net.lanes), shape, net.lanes, net.q);
  } catch (const RomError&) {
    throw;
  } catch (const ManifestError& e) {
    throw ManifestError(mpath + ": " + e.what());
  } catch (const std::exception& e) {  // a missing key, a wrong type, a wrong depth
    throw ManifestError(mpath + ": " + e.what());
  }
  if (manifest != nullptr) *manifest = std::move(m);
  return net;
}

}  // namespace carmen::quant
