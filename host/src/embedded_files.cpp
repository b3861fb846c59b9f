#include "embedded_files.h"

#include <stdexcept>

#include "carmen/recon/atomic_file.h"

namespace carmen::host::detail {

const char* embedded_file(const std::string& name) {
  for (std::size_t k = 0; k < kEmbeddedFileCount; ++k)
    if (name == kEmbeddedFiles[k].name) return kEmbeddedFiles[k].contents;
  throw std::logic_error("carmen was built without the file " + name);
}

void write_embedded(const std::string& prefix, const std::filesystem::path& dir) {
  for (std::size_t k = 0; k < kEmbeddedFileCount; ++k) {
    const std::string name = kEmbeddedFiles[k].name;
    if (name.rfind(prefix, 0) != 0) continue;
    const std::filesystem::path path = dir / name.substr(prefix.size());
    std::filesystem::create_directories(path.parent_path());
    recon::write_file_atomically(path, kEmbeddedFiles[k].contents);
  }
}

}  // namespace carmen::host::detail
