// Internal to carmen::host: strict reading of one YAML mapping of a configuration file.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "carmen/host/config.h"

namespace carmen::host::detail {

/// A YAML mapping being read: remembers its file and key path for messages, and which keys
/// were consumed so that unknown (misspelt) keys are reported instead of silently ignored.
class Section {
 public:
  Section(YAML::Node node, std::string file, std::string path, std::string base_dir)
      : node_(std::move(node)),
        file_(std::move(file)),
        path_(std::move(path)),
        base_dir_(std::move(base_dir)) {
    if (!node_.IsMap()) fail("", "expected a mapping of keys");
  }

  [[noreturn]] void fail(const std::string& key, const std::string& msg) const {
    throw ConfigError(file_ + ": " +
                      (key.empty() ? (path_.empty() ? "(top level)" : path_) : qualified(key)) +
                      ": " + msg);
  }

  std::string qualified(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }

  bool has(const std::string& key) const {
    const YAML::Node& cn = node_;  // const access never inserts the key
    return static_cast<bool>(cn[key]);
  }

  double number(const std::string& key, double def) {
    return has(key) ? number(key) : touch(key, def);
  }
  double number(const std::string& key) {
    const YAML::Node n = get(key);
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v))
      fail(key, "expected a finite number, got '" + text(n) + "'");
    return v;
  }
  double positive(const std::string& key, double def) {
    const double v = number(key, def);
    if (!(v > 0.0)) fail(key, "must be > 0, got " + fmt(v));
    return v;
  }
  long integer(const std::string& key, long def) {
    if (!has(key)) return touch(key, def);
    const YAML::Node n = get(key);
    long v = 0;
    if (!n.IsScalar() || !YAML::convert<long>::decode(n, v))
      fail(key, "expected an integer, got '" + text(n) + "'");
    return v;
  }
  long integer_at_least(const std::string& key, long def, long lo) {
    const long v = integer(key, def);
    if (v < lo) fail(key, "must be >= " + std::to_string(lo) + ", got " + std::to_string(v));
    return v;
  }
  bool boolean(const std::string& key, bool def) {
    if (!has(key)) return touch(key, def);
    const YAML::Node n = get(key);
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v))
      fail(key, "expected true or false, got '" + text(n) + "'");
    return v;
  }
  std::string string(const std::string& key, const std::string& def) {
    if (!has(key)) return touch(key, def);
    const YAML::Node n = get(key);
    if (!n.IsScalar()) fail(key, "expected a string");
    return n.Scalar();
  }

  /// A sub-mapping, inline or a path to a YAML file holding it. Absent -> empty mapping.
  Section child(const std::string& key) {
    if (!has(key))
      return Section(YAML::Node(YAML::NodeType::Map), file_, qualified(key), base_dir_);
    const YAML::Node n = get(key);
    if (n.IsScalar()) {
      const std::filesystem::path p = std::filesystem::path(base_dir_) / n.Scalar();
      YAML::Node loaded;
      try {
        loaded = YAML::LoadFile(p.string());
      } catch (const YAML::BadFile&) {
        fail(key, "cannot read the file '" + p.string() + "'");
      } catch (const YAML::Exception& e) {
        throw ConfigError(p.string() + ": YAML syntax error: " + e.what());
      }
      return Section(loaded, p.string(), "", p.parent_path().string());
    }
    return Section(n, file_, qualified(key), base_dir_);
  }

  /// The elements of a sequence of mappings.
  std::vector<Section> list(const std::string& key) {
    const YAML::Node n = get(key);
    if (!n.IsSequence()) fail(key, "expected a list");
    std::vector<Section> out;
    for (std::size_t i = 0; i < n.size(); ++i)
      out.emplace_back(n[i], file_, qualified(key) + "[" + std::to_string(i) + "]", base_dir_);
    return out;
  }

  /// The raw node of a required key (marked as read), for shapes the helpers do not cover.
  YAML::Node raw(const std::string& key) { return get(key); }

  /// Every key must have been read: anything left is unknown.
  void finish() const {
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (!used_.count(k)) fail(k, "unknown key");
    }
  }

  const std::string& file() const { return file_; }

 private:
  template <class T>
  T touch(const std::string& key, T def) {
    used_.insert(key);
    return def;
  }
  YAML::Node get(const std::string& key) {
    used_.insert(key);
    const YAML::Node& cn = node_;
    const YAML::Node n = cn[key];
    if (!n) fail(key, "missing required key");
    return n;
  }
  static std::string text(const YAML::Node& n) {
    if (n.IsScalar()) return n.Scalar();
    if (n.IsSequence()) return "<list>";
    if (n.IsMap()) return "<mapping>";
    return "<null>";
  }
  static std::string fmt(double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  }

  YAML::Node node_;
  std::string file_, path_, base_dir_;
  std::set<std::string> used_;
};

}  // namespace carmen::host::detail
