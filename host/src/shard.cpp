#include "carmen/host/shard.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>

#include "carmen/host/config.h"
#include "carmen/recon/atomic_file.h"

namespace carmen::host {

namespace fs = std::filesystem;

ShardSpec parse_shard(const std::string& text, const std::string& option) {
  const auto bad = [&](const std::string& why) {
    return ConfigError(option + " " + text + ": " + why + " (give I/N, 1 <= I <= N)");
  };
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) throw bad("no '/'");
  ShardSpec s;
  try {
    std::size_t used_i = 0, used_n = 0;
    const std::string i = text.substr(0, slash), n = text.substr(slash + 1);
    s.index = std::stol(i, &used_i);
    s.count = std::stol(n, &used_n);
    if (used_i != i.size() || used_n != n.size()) throw bad("not two integers");
  } catch (const std::logic_error&) {  // stol: invalid_argument, out_of_range
    throw bad("not two integers");
  }
  if (s.count < 1) throw bad("N must be at least 1");
  if (s.index < 1 || s.index > s.count) throw bad("I must be between 1 and N");
  return s;
}

FrameRange shard_range(const ShardSpec& spec, long total, const std::string& what) {
  if (spec.count > total)
    throw ConfigError("--shard " + std::to_string(spec.index) + "/" + std::to_string(spec.count) +
                      ": more shards than the " + std::to_string(total) + " " + what);
  FrameRange r;
  r.first = total * (spec.index - 1) / spec.count;
  r.count = total * spec.index / spec.count - r.first;
  return r;
}

std::string source_revision() { return CARMEN_SOURCE_REVISION; }

std::string file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot be read");
  return fnv1a_hex(std::string(std::istreambuf_iterator<char>(in), {}));
}

nlohmann::json to_json(const ShardInfo& s) {
  return {
      {"kind", s.kind},
      {"index", s.spec.index},
      {"count", s.spec.count},
      {"config_hash", s.config_hash},
      {"seed", s.seed},
      {"source_revision", s.source_revision},
      {"frames", {{"first", s.frames.first}, {"count", s.frames.count}, {"total", s.total_frames}}},
      {"command", s.command}};
}

ShardInfo shard_info_from_json(const nlohmann::json& j, const std::string& file) {
  ShardInfo s;
  std::string field = "shard";
  try {
    const auto get = [&](const char* key) -> const nlohmann::json& {
      field = std::string("shard.") + key;
      return j.at(key);
    };
    s.kind = get("kind").get<std::string>();
    s.spec.index = get("index").get<long>();
    s.spec.count = get("count").get<long>();
    s.config_hash = get("config_hash").get<std::string>();
    s.seed = get("seed").get<std::uint64_t>();
    s.source_revision = get("source_revision").get<std::string>();
    const nlohmann::json& f = get("frames");
    field = "shard.frames";
    s.frames.first = f.at("first").get<long>();
    s.frames.count = f.at("count").get<long>();
    s.total_frames = f.at("total").get<long>();
    s.command = get("command").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(file + ": " + field + ": missing or of the wrong type (" + e.what() + ")");
  }
  return s;
}

namespace {

/// The first field in which b differs from a, or "".
std::string differing_field(const ShardInfo& a, const ShardInfo& b, std::string& va,
                            std::string& vb) {
  const std::pair<const char*, std::pair<std::string, std::string>> fields[] = {
      {"kind", {a.kind, b.kind}},
      {"count", {std::to_string(a.spec.count), std::to_string(b.spec.count)}},
      {"seed", {std::to_string(a.seed), std::to_string(b.seed)}},
      {"source_revision", {a.source_revision, b.source_revision}},
      {"frames.total", {std::to_string(a.total_frames), std::to_string(b.total_frames)}},
      {"config_hash", {a.config_hash, b.config_hash}}};
  for (const auto& [name, v] : fields)
    if (v.first != v.second) {
      va = v.first;
      vb = v.second;
      return name;
    }
  return "";
}

}  // namespace

std::vector<std::size_t> check_shard_set(
    const std::vector<std::pair<std::string, ShardInfo>>& shards) {
  if (shards.empty()) throw ConfigError("merge: no shards given");
  const auto& [file0, s0] = shards.front();
  if (s0.source_revision != source_revision())
    throw ConfigError(file0 + ": shard.source_revision is " + s0.source_revision +
                      ", this carmen is " + source_revision() +
                      ": merge with the carmen that made the shards");
  std::map<long, std::size_t> by_index;
  for (std::size_t k = 0; k < shards.size(); ++k) {
    const auto& [file, s] = shards[k];
    std::string va, vb;
    const std::string field = differing_field(s0, s, va, vb);
    if (!field.empty())
      throw ConfigError(file + ": shard." + field + " is " + vb + ", " + file0 + "'s is " + va +
                        ": not shards of one run");
    if (const auto it = by_index.find(s.spec.index); it != by_index.end())
      throw ConfigError(file + ": shard " + std::to_string(s.spec.index) + "/" +
                        std::to_string(s.spec.count) + " is given twice (also " +
                        shards[it->second].first + ")");
    ShardSpec spec = s.spec;
    if (spec.index < 1 || spec.index > spec.count)
      throw ConfigError(file + ": shard.index " + std::to_string(spec.index) + " is not in 1.." +
                        std::to_string(spec.count));
    const FrameRange want = shard_range(spec, s.total_frames, "frames");
    if (s.frames.first != want.first || s.frames.count != want.count)
      throw ConfigError(file + ": shard.frames [" + std::to_string(s.frames.first) + ", +" +
                        std::to_string(s.frames.count) + ") is not shard " +
                        std::to_string(spec.index) + "/" + std::to_string(spec.count) +
                        "'s partition of " + std::to_string(s.total_frames) + " frames");
    by_index[s.spec.index] = k;
  }
  std::vector<std::size_t> order;
  std::string missing;
  for (long i = 1; i <= s0.spec.count; ++i) {
    const auto it = by_index.find(i);
    if (it == by_index.end())
      missing += (missing.empty() ? "" : ", ") + std::to_string(i);
    else
      order.push_back(it->second);
  }
  if (!missing.empty())
    throw ConfigError("merge: shard(s) " + missing + " of " + std::to_string(s0.spec.count) +
                      " missing (the run of " + file0 + ")");
  return order;
}

void ShardArrays::add_raw(const std::string& name, const char* type, const void* data,
                          std::size_t n, std::size_t size) {
  if (index_.contains(name)) throw std::logic_error("ShardArrays: " + name + " added twice");
  index_[name] = {{"type", type}, {"offset", bytes_.size()}, {"count", n}};
  bytes_.append(static_cast<const char*>(data), n * size);
}

void ShardArrays::add(const std::string& name, const std::vector<double>& v) {
  add_raw(name, "f64", v.data(), v.size(), sizeof(double));
}
void ShardArrays::add(const std::string& name, const std::vector<float>& v) {
  add_raw(name, "f32", v.data(), v.size(), sizeof(float));
}
void ShardArrays::add(const std::string& name, const std::vector<std::uint64_t>& v) {
  add_raw(name, "u64", v.data(), v.size(), sizeof(std::uint64_t));
}

namespace {

/// j's member `key`, or null when j is not an object or has none (nlohmann's value() throws
/// type_error when j or the member is of another type).
nlohmann::json member(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) ? j.at(key) : nlohmann::json();
}

template <class T>
std::vector<T> array_of(const ShardDir& d, const std::string& name, const char* type,
                        std::size_t n) {
  const std::string file = d.dir + "/" + kShardMarker;
  const nlohmann::json& index = d.record.at("arrays");
  if (!index.contains(name)) throw ConfigError(file + ": arrays." + name + ": missing");
  const nlohmann::json& a = index.at(name);
  const nlohmann::json t = member(a, "type"), o = member(a, "offset"), c = member(a, "count");
  if (!t.is_string() || !o.is_number_unsigned() || !c.is_number_unsigned())
    throw ConfigError(file + ": arrays." + name +
                      ": expected a type name and a non-negative integer offset and count");
  const std::size_t offset = o.get<std::size_t>(), count = c.get<std::size_t>();
  // Without offset + count * size, which a record can make wrap.
  if (t != type || count != n || offset > d.bytes.size() ||
      count > (d.bytes.size() - offset) / sizeof(T))
    throw ConfigError(file + ": arrays." + name + ": " + std::to_string(count) + " " +
                      t.get<std::string>() + " values at byte " + std::to_string(offset) + " of " +
                      std::to_string(d.bytes.size()) + ", expected " + std::to_string(n) + " " +
                      type);
  std::vector<T> v(n);
  if (n > 0) std::memcpy(v.data(), d.bytes.data() + offset, n * sizeof(T));  // data() may be null
  return v;
}

}  // namespace

std::vector<double> ShardDir::f64(const std::string& name, std::size_t n) const {
  return array_of<double>(*this, name, "f64", n);
}
std::vector<float> ShardDir::f32(const std::string& name, std::size_t n) const {
  return array_of<float>(*this, name, "f32", n);
}
std::vector<std::uint64_t> ShardDir::u64(const std::string& name, std::size_t n) const {
  return array_of<std::uint64_t>(*this, name, "u64", n);
}

nlohmann::json write_shard_dir(const fs::path& dir, nlohmann::json record, const ShardInfo& info,
                               const ShardArrays& arrays) {
  recon::StagedDirectory staged(dir);
  record["format"] = "carmen shard";
  record["version"] = 1;
  record["shard"] = to_json(info);
  record["arrays"] = arrays.index();
  record["bin"] = {{"bytes", arrays.bytes().size()}, {"fnv1a", fnv1a_hex(arrays.bytes())}};
  recon::write_file_atomically(staged.path() / "shard.bin", arrays.bytes());
  recon::write_file_atomically(staged.path() / kShardMarker, record.dump(1) + "\n");
  staged.commit();
  return record;
}

ShardDir read_shard_dir(const std::string& dir) {
  ShardDir d;
  d.dir = dir;
  const std::string file = dir + "/" + kShardMarker;
  std::ifstream in(file);
  if (!in)
    throw ConfigError(dir +
                      ": not a shard (no shard.json: a `--shard I/N` output directory, "
                      "complete)");
  try {
    d.record = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(file + ": not JSON: " + e.what());
  }
  if (member(d.record, "format") != "carmen shard" || !d.record.contains("shard") ||
      !d.record.contains("arrays") || !d.record.contains("bin"))
    throw ConfigError(file + ": format: not a carmen shard record");
  d.info = shard_info_from_json(d.record["shard"], file);
  std::ifstream bin(dir + "/shard.bin", std::ios::binary);
  d.bytes.assign(std::istreambuf_iterator<char>(bin), std::istreambuf_iterator<char>());
  const nlohmann::json sums = member(d.record, "bin");
  if (!bin.is_open() || member(sums, "bytes") != d.bytes.size() ||
      member(sums, "fnv1a") != fnv1a_hex(d.bytes))
    throw ConfigError(dir + "/shard.bin: missing, truncated or not the one shard.json describes");
  return d;
}

}  // namespace carmen::host
