// Internal to carmen::host: the memory and disk a piece of work would need, checked before it
// starts, so that a size too large for this machine is refused naming what asked for it
// instead of ending in std::bad_alloc or a full disk.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "carmen/host/config.h"

namespace carmen::host::detail {

inline std::string gib(double bytes) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3g GiB", bytes / (1024.0 * 1024.0 * 1024.0));
  return buf;
}

/// Refuses (ConfigError) work needing more than 80% of this machine's memory.
inline void check_memory(double bytes, const std::string& what) {
  const double total = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) *
                       static_cast<double>(::sysconf(_SC_PAGE_SIZE));
  if (bytes > 0.8 * total)
    throw ConfigError(what + " would need about " + gib(bytes) + " of memory; this machine has " +
                      gib(total));
}

/// Refuses (ConfigError) an output of `bytes` that the file system holding `path` has no room
/// for.
inline void check_disk(double bytes, const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  std::filesystem::path dir = std::filesystem::absolute(path).parent_path();
  while (!std::filesystem::exists(dir, ec) && dir.has_parent_path() && dir != dir.parent_path())
    dir = dir.parent_path();
  const std::filesystem::space_info s = std::filesystem::space(dir, ec);
  if (!ec && bytes > static_cast<double>(s.available))
    throw ConfigError(what + " would write about " + gib(bytes) + "; " + dir.string() + " has " +
                      gib(static_cast<double>(s.available)) + " free");
}

}  // namespace carmen::host::detail
