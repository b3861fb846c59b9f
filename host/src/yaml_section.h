// Internal to carmen::host: strict reading of one YAML mapping of a configuration file.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "carmen/host/config.h"
#include "text_format.h"

namespace carmen::host::detail {

/// One YAML document, read strictly: a syntax error, a second document, a duplicate key in
/// any mapping or a key that is not a plain string is a ConfigError naming `origin` and line.
YAML::Node parse_yaml(const std::string& text, const std::string& origin);
/// parse_yaml of a file's text; a missing file, a directory or an unreadable file is a
/// ConfigError naming it.
YAML::Node load_yaml_file(const std::string& path);

/// Scalars in YAML 1.2's core schema, unquoted (a quoted "3" is a string): an integer is
/// [-+]?[0-9]+ (decimal, so 010 is ten), 0o[0-7]+ or 0x[0-9a-fA-F]+, in the range of long; a
/// number is an integer or a finite float ([-+]?(.[0-9]+|[0-9]+(.[0-9]*)?)([eE][-+]?[0-9]+)?);
/// a boolean is true/True/TRUE or false/False/FALSE. False (and `out` untouched) otherwise.
bool yaml_integer(const YAML::Node& n, long& out);
bool yaml_number(const YAML::Node& n, double& out);
bool yaml_bool(const YAML::Node& n, bool& out);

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

  /// Declares every key this mapping may hold and reports the first other one at once, before
  /// any value is checked: a misspelt key is named as unknown, not by the error its absence
  /// causes. Reading an undeclared key afterwards is a bug of the reader (std::logic_error).
  Section& keys(std::initializer_list<const char*> allowed) {
    return keys(std::vector<std::string>(allowed.begin(), allowed.end()));
  }
  Section& keys(const std::vector<std::string>& allowed) {
    allowed_.insert(allowed.begin(), allowed.end());
    finish_unknown();
    return *this;
  }

  bool has(const std::string& key) const {
    declared(key);
    const YAML::Node& cn = node_;  // const access never inserts the key
    return static_cast<bool>(cn[key]);
  }

  double number(const std::string& key, double def) {
    return has(key) ? number(key) : touch(key, def);
  }
  double number(const std::string& key) {
    const YAML::Node n = get(key);
    double v = 0.0;
    if (!yaml_number(n, v)) fail(key, "expected a finite number, got " + text(n));
    return v;
  }
  double positive(const std::string& key, double def) {
    const double v = number(key, def);
    if (!(v > 0.0)) fail(key, "must be > 0, got " + fmt_g(v));
    return v;
  }
  long integer(const std::string& key, long def) {
    if (!has(key)) return touch(key, def);
    const YAML::Node n = get(key);
    long v = 0;
    if (!yaml_integer(n, v)) fail(key, "expected an integer, got " + text(n));
    return v;
  }
  /// A number in [lo, hi]: the bounds of what carmen models (docs/configuration.md).
  double number_in(const std::string& key, double def, double lo, double hi) {
    const double v = number(key, def);
    if (!(v >= lo && v <= hi))
      fail(key, "must be in [" + fmt_g(lo) + ", " + fmt_g(hi) + "], got " + fmt_g(v));
    return v;
  }
  double number_in(const std::string& key, double lo, double hi) {
    if (!has(key)) get(key);  // missing required key
    return number_in(key, 0.0, lo, hi);
  }
  long integer_in(const std::string& key, long def, long lo, long hi) {
    const long v = integer(key, def);
    if (v < lo || v > hi)
      fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                    std::to_string(v));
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
    if (!yaml_bool(n, v)) fail(key, "expected true or false, got " + text(n));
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
      std::error_code ec;  // a name the system refuses (too long, ...) is this key's error too
      if (!std::filesystem::is_regular_file(p, ec))
        fail(key, "cannot read the file '" + p.string() + "'" + (ec ? ": " + ec.message() : ""));
      return Section(load_yaml_file(p.string()), p.string(), "", p.parent_path().string());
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

  /// Every key must have been read (or declared by keys()): anything left is unknown.
  void finish() const { finish_unknown(); }

  const std::string& file() const { return file_; }

 private:
  void finish_unknown() const {
    for (const auto& kv : node_) {
      const std::string k = kv.first.Scalar();
      if (!used_.count(k) && !allowed_.count(k)) {
        std::string known;
        for (const std::string& a : allowed_) known += (known.empty() ? "" : ", ") + a;
        fail(k, "unknown key" + (known.empty() ? std::string() : " (known here: " + known + ")"));
      }
    }
  }
  void declared(const std::string& key) const {
    if (!allowed_.empty() && !allowed_.count(key))
      throw std::logic_error(file_ + ": the reader of " + (path_.empty() ? "(top level)" : path_) +
                             " reads the undeclared key '" + key + "'");
  }
  template <class T>
  T touch(const std::string& key, T def) {
    declared(key);
    used_.insert(key);
    return def;
  }
  YAML::Node get(const std::string& key) {
    declared(key);
    used_.insert(key);
    const YAML::Node& cn = node_;
    const YAML::Node n = cn[key];
    if (!n) fail(key, "missing required key");
    return n;
  }
  static std::string text(const YAML::Node& n) {
    if (n.IsScalar()) return (n.Tag() == "!" ? "the string '" : "'") + n.Scalar() + "'";
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a mapping";
    return "nothing";
  }

  YAML::Node node_;
  std::string file_, path_, base_dir_;
  std::set<std::string> used_, allowed_;
};

}  // namespace carmen::host::detail
