// Outputs that appear whole or not at all: every file and directory carmen writes (datasets,
// weights, images, manifests, results) is built under a temporary name of its own beside its
// destination and renamed into place only when complete. Temporaries are removed when the
// object owning them is destroyed uncommitted (an error) and, through remove_temporaries(),
// when the process is interrupted (carmen's SIGINT/SIGTERM handler).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace carmen::recon {

/// A temporary file beside `target` (".<name>.<pid>-<n>.tmp" in the same directory, so the
/// rename is atomic and two processes writing the same target never share it). Write to
/// temp(), then commit() renames it over `target`; destroyed uncommitted, it is removed.
class TempFile {
 public:
  explicit TempFile(std::filesystem::path target);
  ~TempFile();
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  const std::filesystem::path& temp() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  /// Renames temp() to target(); std::runtime_error naming target() on failure.
  void commit();

 private:
  std::filesystem::path target_, temp_;
  bool committed_ = false;
};

/// Writes `bytes` through a TempFile; on any failure nothing is left behind and
/// std::runtime_error names the file.
void write_file_atomically(const std::filesystem::path& path, const std::string& bytes);

/// Several files that belong together (weights and their loss curve): each is written to its
/// temporary by add(), and only commit() renames them all, so a failure before it changes none.
class FileSet {
 public:
  void add(const std::filesystem::path& path, const std::string& bytes);
  void commit();

 private:
  std::vector<std::unique_ptr<TempFile>> files_;
};

/// A directory output (a quantised network, an evaluation) built in a temporary directory
/// beside `target` (creating target's missing parents) and swapped in whole by commit(): an
/// existing `target` is replaced in one step (renameat2 RENAME_EXCHANGE), then the old one is
/// removed. Destroyed uncommitted, the temporary directory and everything in it are removed.
class StagedDirectory {
 public:
  explicit StagedDirectory(std::filesystem::path target);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  const std::filesystem::path& path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  void commit();

 private:
  std::filesystem::path target_, temp_;
  bool committed_ = false;
};

/// Removes every temporary file and directory of this process not yet committed or removed:
/// for a signal handler's thread, just before the process exits.
void remove_temporaries();

}  // namespace carmen::recon
