// Internal to carmen::host: files compiled into the carmen binary (host/embed_files.cmake), so
// that a moved or installed carmen still has its default scenario, its plot scripts and the
// sources it builds hardware models from.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace carmen::host::detail {

struct EmbeddedFile {
  const char* name;  ///< its path in the source tree ("rtl/carmen_core.sv")
  const char* contents;
};

extern const EmbeddedFile kEmbeddedFiles[];
extern const std::size_t kEmbeddedFileCount;
/// Identifies the set: the first 16 hex digits of the SHA-256 of every name and contents.
extern const char kEmbeddedFilesHash[];

/// A second set, not in kEmbeddedFilesHash (no model depends on it): the data `carmen hwmodel`
/// reads (docs/results/hardware.json, configs/devices.yaml, configs/precision/default.yaml).
extern const EmbeddedFile kDataFiles[];
extern const std::size_t kDataFileCount;
extern const char kDataFilesHash[];

/// The contents of an embedded file; throws std::logic_error when none has that name.
const char* embedded_file(const std::string& name);
/// The same for the data set (kDataFiles).
const char* data_file(const std::string& name);

/// Writes every embedded file whose name starts with `prefix` into `dir`, under its name with
/// the prefix taken off ("rtl/" -> dir/carmen_core.sv).
void write_embedded(const std::string& prefix, const std::filesystem::path& dir);

}  // namespace carmen::host::detail
