// `carmen merge`: the N shards of one `--shard I/N` run (carmen/host/shard.h) -> what the run
// without --shard writes. The kind comes from the shards: dataset files (carmen simulate) or
// directories (carmen evaluate, carmen qstudy).
#pragma once

#include <string>
#include <vector>

#include "carmen/host/plots.h"

namespace carmen::host {

struct MergeOptions {
  std::vector<std::string> shards;  ///< in any order
  std::string out;                  ///< a dataset file, or the output directory
  std::string command;              ///< the command line (qstudy records it)
  int threads = 0;                  ///< qstudy: the study's threads
  bool progress = false;
  Plots plots;  ///< evaluate, qstudy: their PNGs in out
};

struct MergeSummary {
  std::string kind;  ///< simulate, evaluate or qstudy
  long shards = 0;
  long frames = 0;  ///< per case
};

/// Checks the set (ConfigError naming the shard and the field: other config, seed, source
/// revision or N, a shard missing or given twice, another kind, --out among the inputs) before
/// any work, then merges.
MergeSummary run_merge(const MergeOptions& opt);

}  // namespace carmen::host
