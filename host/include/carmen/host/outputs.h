// The paths a subcommand reads and writes, checked before any work: an output must not be an
// input, lie in an input directory, hold an input it would replace, or be another output; its
// directory must exist and be writable; a directory output must be new, empty or an earlier
// output of the same kind. Every refusal is a ConfigError (exit 2) naming the flag or key.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace carmen::host {

/// A path a subcommand reads: `what` is the flag or key that named it ("--data",
/// "eval.yaml: reconstructors.carmen.weights"). Absent paths and "" are skipped (the reader
/// reports them).
struct InputPath {
  std::string what, path;
};

/// A path a subcommand writes, whole (recon::TempFile, recon::StagedDirectory).
struct OutputPath {
  enum class Kind { kFile, kDirectory };
  OutputPath(std::string what_, std::string path_, Kind kind_ = Kind::kFile,
             std::string marker_ = "")
      : what(std::move(what_)), path(std::move(path_)), kind(kind_), marker(std::move(marker_)) {}
  std::string what, path;
  Kind kind;
  /// A directory output that exists and is not empty must hold this file (the mark of an
  /// earlier output of the same subcommand, which it replaces); "" refuses any non-empty one.
  std::string marker;
};

void check_paths(const std::vector<InputPath>& inputs, const std::vector<OutputPath>& outputs);

}  // namespace carmen::host
