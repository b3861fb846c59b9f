#include "yaml_section.h"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <regex>
#include <sstream>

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

/// The offset of the first byte of `s` that is not well-formed UTF-8 (Unicode's table 3-7: no
/// overlong forms, surrogates or code points past U+10FFFF), or npos.
std::size_t invalid_utf8_at(const std::string& s) {
  const auto byte = [&](std::size_t k) {
    return k < s.size() ? static_cast<unsigned char>(s[k]) : 0u;
  };
  std::size_t i = 0;
  while (i < s.size()) {
    const unsigned c = byte(i);
    int tail = 0;                   // continuation bytes
    unsigned lo = 0x80, hi = 0xBF;  // the first continuation byte's range
    if (c >= 0xC2 && c <= 0xDF) {
      tail = 1;
    } else if (c >= 0xE0 && c <= 0xEF) {
      tail = 2;
      lo = c == 0xE0 ? 0xA0 : 0x80;
      hi = c == 0xED ? 0x9F : 0xBF;
    } else if (c >= 0xF0 && c <= 0xF4) {
      tail = 3;
      lo = c == 0xF0 ? 0x90 : 0x80;
      hi = c == 0xF4 ? 0x8F : 0xBF;
    } else if (c >= 0x80) {
      return i;
    }
    for (int k = 1; k <= tail; ++k) {
      const unsigned t = byte(i + k);
      if (t < (k == 1 ? lo : 0x80) || t > (k == 1 ? hi : 0xBF)) return i;
    }
    i += 1 + tail;
  }
  return std::string::npos;
}

/// Records where each document of a stream starts, and nothing else.
class DocumentStarts : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& m) override { starts.push_back(m); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
  std::vector<YAML::Mark> starts;
};

/// The stream's first document, which must be its only one. Not YAML::LoadAll: on a token it
/// cannot start a node with (a ',' outside [ ] and { }) yaml-cpp 0.7 yields an empty document
/// without consuming the token, and LoadAll asks again for ever, allocating (a hang, then out
/// of memory). A second document starting where the first did is that token.
YAML::Node only_document(const std::string& text, const std::string& origin) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentStarts docs;
  while (docs.starts.size() < 2 && parser.HandleNextDocument(docs)) {
  }
  if (docs.starts.empty()) throw ConfigError(origin + ": empty file, expected a mapping of keys");
  if (docs.starts.size() > 1 && docs.starts[1].pos == docs.starts[0].pos)
    throw ConfigError(origin + ": YAML syntax error: " + at_line(docs.starts[0]) +
                      ": not the start of a value (a ',' outside [ ] or { }?)");
  if (docs.starts.size() > 1)
    throw ConfigError(origin + ": " + at_line(docs.starts[1]) +
                      ": a second YAML document ('---'); a configuration is one document");
  return YAML::Load(text);
}

}  // namespace

YAML::Node parse_yaml(const std::string& text, const std::string& origin) {
  // yaml-cpp passes any byte through to a string, which the canonical JSON of a scenario (its
  // hash) and results.json then cannot hold.
  if (const std::size_t at = invalid_utf8_at(text); at != std::string::npos)
    throw ConfigError(
        origin + ": line " + std::to_string(1 + std::count(text.begin(), text.begin() + at, '\n')) +
        ": not UTF-8 text (byte " + std::to_string(at) + "); a configuration is UTF-8");
  YAML::Node doc;
  try {
    doc = only_document(text, origin);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": YAML syntax error: " + e.what());
  }
  check_keys(doc, origin);
  return doc;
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
