#include "carmen/host/outputs.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include "carmen/host/config.h"

namespace carmen::host {

namespace fs = std::filesystem;

namespace {

/// The absolute path with symbolic links of its existing part resolved, no trailing separator;
/// a path the system refuses (a name too long, a loop of links) is bad input of `what`.
fs::path normal(const std::string& what, const std::string& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(p), ec);
  if (ec) throw ConfigError(what + " " + p + ": " + ec.message());
  if (!c.has_filename()) c = c.parent_path();
  return c;
}

/// `inner` is `outer` or lies below it.
bool within(const fs::path& inner, const fs::path& outer) {
  const auto [a, b] = std::mismatch(outer.begin(), outer.end(), inner.begin(), inner.end());
  return a == outer.end();
}

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return a == b || (fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec));
}

[[noreturn]] void refuse(const OutputPath& o, const std::string& why) {
  throw ConfigError(o.what + " " + o.path + ": " + why);
}

void check_against_input(const OutputPath& o, const fs::path& out, const InputPath& in) {
  std::error_code ec;
  const fs::path p = normal(in.what, in.path);
  if (same_file(out, p)) refuse(o, "is also an input (" + in.what + "): give another path");
  if (fs::is_directory(p, ec) && within(out, p))
    refuse(o, "is inside the input directory " + in.path + " (" + in.what + "): give another path");
  if (o.kind == OutputPath::Kind::kDirectory && within(p, out))
    refuse(o, "holds the input " + in.path + " (" + in.what +
                  "), which writing it would replace: give another path");
}

void check_location(const OutputPath& o, const fs::path& out) {
  std::error_code ec;
  const fs::file_status st = fs::status(out, ec);
  if (o.kind == OutputPath::Kind::kFile && fs::is_directory(st))
    refuse(o, "is a directory: give a file name");
  if (o.kind == OutputPath::Kind::kDirectory) {
    if (fs::exists(st) && !fs::is_directory(st)) refuse(o, "is a file: give a directory");
    if (fs::is_directory(st) && !fs::is_empty(out, ec) &&
        (o.marker.empty() || !fs::exists(out / o.marker, ec)))
      refuse(o, "holds files that are not an earlier output of this command" +
                    (o.marker.empty() ? std::string() : " (no " + o.marker + ")") +
                    ", which writing it would replace: give a new or empty directory");
  }
  // A directory output creates its missing parents; a file needs its directory.
  fs::path parent = out.parent_path();
  if (o.kind == OutputPath::Kind::kDirectory)
    while (!fs::exists(parent, ec) && parent.has_parent_path() && parent != parent.parent_path())
      parent = parent.parent_path();
  if (!fs::is_directory(parent, ec))
    refuse(o, "its directory " + parent.string() + " does not exist");
  if (::access(parent.c_str(), W_OK | X_OK) != 0)
    refuse(o, "cannot write in its directory " + parent.string() + " (permissions)");
}

}  // namespace

void check_paths(const std::vector<InputPath>& inputs, const std::vector<OutputPath>& outputs) {
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const OutputPath& o = outputs[k];
    if (o.path.empty()) continue;
    const fs::path out = normal(o.what, o.path);
    std::error_code ec;
    for (const InputPath& in : inputs)
      if (!in.path.empty() && fs::exists(in.path, ec)) check_against_input(o, out, in);
    for (std::size_t j = 0; j < k; ++j) {
      if (outputs[j].path.empty()) continue;
      const fs::path other = normal(outputs[j].what, outputs[j].path);
      if (same_file(out, other) || within(out, other) || within(other, out))
        throw ConfigError(o.what + " " + o.path + " and " + outputs[j].what + " " +
                          outputs[j].path + " name the same place: give two paths apart");
    }
    check_location(o, out);
  }
}

}  // namespace carmen::host
