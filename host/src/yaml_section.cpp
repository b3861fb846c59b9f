#include "yaml_section.h"

#include <cerrno>
#include <cstdlib>
#include <regex>

#include "carmen/recon/input_file.h"

namespace carmen::host::detail {

namespace {

std::string at_line(const YAML::Mark& m) { return "line " + std::to_string(m.line + 1); }

/// Duplicate and non-string keys anywhere below `n` (yaml-cpp keeps both entries of a
/// duplicate, and a lookup finds the first, so the second would be silently ignored).
void check_keys(const YAML::Node& n, const std::string& origin) {
  if (n.IsSequence()) {
    for (const auto& e : n) check_keys(e, origin);
    return;
  }
  if (!n.IsMap()) return;
  std::set<std::string> seen;
  for (const auto& kv : n) {
    if (!kv.first.IsScalar())
      throw ConfigError(origin + ": " + at_line(kv.first.Mark()) +
                        ": a key must be a plain name, not a list or a mapping");
    if (!seen.insert(kv.first.Scalar()).second)
      throw ConfigError(origin + ": " + at_line(kv.first.Mark()) + ": duplicate key '" +
                        kv.first.Scalar() + "'");
    check_keys(kv.second, origin);
  }
}

bool plain_scalar(const YAML::Node& n) { return n.IsScalar() && n.Tag() != "!"; }

}  // namespace

YAML::Node parse_yaml(const std::string& text, const std::string& origin) {
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": YAML syntax error: " + e.what());
  }
  if (docs.empty()) throw ConfigError(origin + ": empty file, expected a mapping of keys");
  if (docs.size() > 1)
    throw ConfigError(origin + ": " + at_line(docs[1].Mark()) +
                      ": a second YAML document ('---'); a configuration is one document");
  check_keys(docs[0], origin);
  return docs[0];
}

YAML::Node load_yaml_file(const std::string& path) {
  try {
    return parse_yaml(recon::read_input_file(path), path);
  } catch (const recon::InputFileError& e) {
    throw ConfigError(e.what());
  }
}

bool yaml_integer(const YAML::Node& n, long& out) {
  if (!plain_scalar(n)) return false;
  static const std::regex dec("[-+]?[0-9]+"), oct("0o[0-7]+"), hex("0x[0-9a-fA-F]+");
  const std::string& s = n.Scalar();
  const char* digits = s.c_str();
  int base = 10;
  if (std::regex_match(s, oct)) {
    base = 8;
    digits += 2;
  } else if (std::regex_match(s, hex)) {
    base = 16;
    digits += 2;
  } else if (!std::regex_match(s, dec)) {
    return false;
  }
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(digits, &end, base);
  if (errno == ERANGE || *end != '\0') return false;
  out = v;
  return true;
}

bool yaml_number(const YAML::Node& n, double& out) {
  long i = 0;
  if (yaml_integer(n, i)) {
    out = static_cast<double>(i);
    return true;
  }
  if (!plain_scalar(n)) return false;
  static const std::regex real("[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?");
  const std::string& s = n.Scalar();
  if (!std::regex_match(s, real)) return false;
  errno = 0;
  const double v = std::strtod(s.c_str(), nullptr);
  if (errno == ERANGE || !std::isfinite(v)) return false;
  out = v;
  return true;
}

bool yaml_bool(const YAML::Node& n, bool& out) {
  if (!plain_scalar(n)) return false;
  const std::string& s = n.Scalar();
  if (s == "true" || s == "True" || s == "TRUE") {
    out = true;
    return true;
  }
  if (s == "false" || s == "False" || s == "FALSE") {
    out = false;
    return true;
  }
  return false;
}

}  // namespace carmen::host::detail
