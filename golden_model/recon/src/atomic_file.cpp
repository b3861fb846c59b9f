#include "carmen/recon/atomic_file.h"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>

namespace carmen::recon {

namespace fs = std::filesystem;

namespace {

/// The temporaries alive in this process, for remove_temporaries().
struct Registry {
  std::mutex mutex;
  std::set<fs::path> paths;
};

Registry& registry() {
  static Registry* r = new Registry;  // never destroyed: a signal may come during exit
  return *r;
}

void enlist(const fs::path& p) {
  std::lock_guard<std::mutex> lock(registry().mutex);
  registry().paths.insert(p);
}

void delist(const fs::path& p) {
  std::lock_guard<std::mutex> lock(registry().mutex);
  registry().paths.erase(p);
}

/// ".<name>.<pid>-<n>.tmp" beside `target`.
fs::path temp_name(const fs::path& target) {
  static std::atomic<unsigned long> counter{0};
  const fs::path name = target.filename();
  if (name.empty() || name == "." || name == "..")
    throw std::runtime_error(target.string() + ": not a file or directory name");
  return target.parent_path() / ("." + name.string() + "." + std::to_string(::getpid()) + "-" +
                                 std::to_string(counter++) + ".tmp");
}

/// Writes `bytes` to f's temporary; std::runtime_error naming f's target on failure.
void write_temp(const TempFile& f, const std::string& bytes) {
  std::ofstream out(f.temp(), std::ios::binary);
  out << bytes;
  out.close();
  if (!out)
    throw std::runtime_error(f.target().string() +
                             ": write failed (no such directory, no permission or disk full)");
}

}  // namespace

TempFile::TempFile(fs::path target) : target_(std::move(target)), temp_(temp_name(target_)) {
  enlist(temp_);
}

TempFile::~TempFile() {
  if (committed_) return;
  std::error_code ec;
  fs::remove(temp_, ec);
  delist(temp_);
}

void TempFile::commit() {
  std::error_code ec;
  fs::rename(temp_, target_, ec);
  if (ec) throw std::runtime_error(target_.string() + ": cannot write it: " + ec.message());
  committed_ = true;
  delist(temp_);
}

void write_file_atomically(const fs::path& path, const std::string& bytes) {
  TempFile f(path);
  write_temp(f, bytes);
  f.commit();
}

void FileSet::add(const fs::path& path, const std::string& bytes) {
  files_.push_back(std::make_unique<TempFile>(path));
  write_temp(*files_.back(), bytes);
}

void FileSet::commit() {
  for (auto& f : files_) f->commit();
}

StagedDirectory::StagedDirectory(fs::path target)
    : target_(std::move(target)), temp_(temp_name(target_)) {
  enlist(temp_);
  std::error_code ec;
  if (!temp_.parent_path().empty()) fs::create_directories(temp_.parent_path(), ec);
  fs::create_directory(temp_, ec);
  if (ec) {
    delist(temp_);
    throw std::runtime_error(target_.string() +
                             ": cannot create a directory beside it: " + ec.message());
  }
}

StagedDirectory::~StagedDirectory() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(temp_, ec);
  delist(temp_);
}

void StagedDirectory::commit() {
  std::error_code ec;
  const bool replace = fs::is_directory(fs::symlink_status(target_, ec));
  if (replace) {
    if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0)
      throw std::runtime_error(target_.string() + ": cannot replace it: " + std::strerror(errno));
    committed_ = true;  // temp_ now holds the old directory
    fs::remove_all(temp_, ec);
  } else {
    fs::rename(temp_, target_, ec);
    if (ec) throw std::runtime_error(target_.string() + ": cannot create it: " + ec.message());
    committed_ = true;
  }
  delist(temp_);
}

void remove_temporaries() {
  std::lock_guard<std::mutex> lock(registry().mutex);
  std::error_code ec;
  for (const fs::path& p : registry().paths) fs::remove_all(p, ec);
  registry().paths.clear();
}

}  // namespace carmen::recon
