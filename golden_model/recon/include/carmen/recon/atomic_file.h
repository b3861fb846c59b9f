// Whole-file output that never leaves a partial file behind: every file carmen writes (images,
// manifests, results, weights) goes through here.
#pragma once

#include <filesystem>
#include <string>

namespace carmen::recon {

/// Writes `bytes` to "<path>.partial", then renames it to `path`; on any failure the partial
/// file is removed and std::runtime_error names the file.
void write_file_atomically(const std::filesystem::path& path, const std::string& bytes);

}  // namespace carmen::recon
