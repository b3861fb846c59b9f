#include "embedded_files.h"

#include <stdexcept>

#include "carmen/recon/atomic_file.h"

namespace carmen::host::detail {

namespace {

const char* find(const EmbeddedFile* files, std::size_t count, const std::string& name) {
  for (std::size_t k = 0; k < count; ++k)
    if (name == files[k].name) return files[k].contents;
  throw std::logic_error("carmen was built without the file " + name);
}

}  // namespace

const char* embedded_file(const std::string& name) {
  return find(kEmbeddedFiles, kEmbeddedFileCount, name);
}

const char* data_file(const std::string& name) { return find(kDataFiles, kDataFileCount, name); }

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
