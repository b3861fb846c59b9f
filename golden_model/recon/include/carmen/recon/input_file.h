// Opening the files carmen reads (configurations, datasets, weights, manifests, images,
// vectors): one check, so that a missing file, a directory or a device where a file is
// expected gets the same clear message from every reader.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

namespace carmen::recon {

/// A file that cannot be read as an input; the message names the file. Readers rethrow it as
/// their own error type.
struct InputFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Throws InputFileError unless `path` is a regular file (or a symbolic link to one).
void check_input_file(const std::filesystem::path& path);

/// The whole of a regular file; InputFileError if it is not one or cannot be read.
std::string read_input_file(const std::filesystem::path& path);

}  // namespace carmen::recon
