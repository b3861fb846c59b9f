#include "fuzz.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <vector>

#include "carmen/host/errors.h"

namespace carmen::fuzz {

namespace fs = std::filesystem;

namespace {

void remove_scratch() {
  std::error_code ec;
  fs::remove_all(scratch_dir(), ec);
}

}  // namespace

[[noreturn]] void harness_failure(const std::string& what) {
  std::fprintf(stderr, "fuzz harness: %s\n", what.c_str());
  std::abort();
}

const fs::path& scratch_dir() {
  static const fs::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern =
        std::string(tmp != nullptr && *tmp ? tmp : "/tmp") + "/carmen-fuzz-XXXXXX";
    std::vector<char> name(pattern.begin(), pattern.end());
    name.push_back('\0');
    if (mkdtemp(name.data()) == nullptr) harness_failure("cannot create " + pattern);
    return fs::path(name.data());
  }();
  static const bool registered = std::atexit(remove_scratch) == 0;
  if (!registered) harness_failure("cannot register the scratch directory's removal");
  return dir;
}

void write_file(const fs::path& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) harness_failure("cannot write " + path.string());
}

void write_file(const fs::path& path, const std::string& bytes) {
  write_file(path, reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

const fs::path& configs_copy() {
  static const fs::path dir = [] {
    const fs::path d = scratch_dir() / "configs";
    std::error_code ec;
    fs::copy(CARMEN_CONFIG_DIR, d, fs::copy_options::recursive, ec);
    if (ec) harness_failure("cannot copy " CARMEN_CONFIG_DIR ": " + ec.message());
    return d;
  }();
  return dir;
}

void expect_bad_input_only(const std::function<void()>& read) {
  try {
    read();
  } catch (const std::exception& e) {
    if (host::bad_input_kind(e) == nullptr) throw;
  }
}

}  // namespace carmen::fuzz
