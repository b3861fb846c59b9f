#include "carmen/host/merge.h"

#include <filesystem>

#include "carmen/host/config.h"
#include "carmen/host/evaluate.h"
#include "carmen/host/outputs.h"
#include "carmen/host/qstudy.h"
#include "carmen/host/shard.h"
#include "carmen/host/simulate.h"

namespace carmen::host {

namespace fs = std::filesystem;

MergeSummary run_merge(const MergeOptions& opt) {
  if (opt.shards.empty()) throw ConfigError("merge: give the shards to merge");
  if (opt.out.empty()) throw ConfigError("merge: --out: give the output path");
  MergeSummary sum;
  sum.shards = static_cast<long>(opt.shards.size());
  // Dataset shards are files; evaluate and qstudy shards directories.
  std::error_code ec;
  const bool files = !fs::is_directory(opt.shards.front(), ec);
  for (const std::string& s : opt.shards) {
    const fs::file_status st = fs::status(s, ec);
    if (!fs::exists(st))
      throw ConfigError(s + ": " +
                        (ec && ec != std::errc::no_such_file_or_directory
                             ? "cannot be read: " + ec.message()
                             : std::string("no such shard")));
    if (fs::is_directory(st) == files)
      throw ConfigError(s + ": a " + (files ? "directory" : "file") + ", " + opt.shards.front() +
                        " a " + (files ? "file" : "directory") +
                        ": shards of one kind only (datasets, or evaluate or qstudy outputs)");
  }
  std::vector<InputPath> inputs;
  for (const std::string& s : opt.shards) inputs.push_back({"shard", s});
  if (files) {
    check_paths(inputs, {{"--out", opt.out}});
    const SimulateSummary s = merge_datasets(opt.shards, opt.out);
    sum.kind = "simulate";
    sum.frames = s.frames;
    return sum;
  }
  std::vector<ShardDir> dirs;
  std::vector<std::pair<std::string, ShardInfo>> infos;
  for (const std::string& s : opt.shards) {
    dirs.push_back(read_shard_dir(s));
    infos.emplace_back(s + "/shard.json", dirs.back().info);
  }
  std::vector<ShardDir> ordered;
  for (std::size_t k : check_shard_set(infos)) ordered.push_back(std::move(dirs[k]));
  sum.kind = ordered.front().info.kind;
  sum.frames = ordered.front().info.total_frames;
  if (sum.kind == "evaluate") {
    check_paths(inputs, {{"--out", opt.out, OutputPath::Kind::kDirectory, kResultsFile}});
    merge_evaluate(ordered, opt.out, opt.plots);
  } else if (sum.kind == "qstudy") {
    check_paths(inputs, {{"--out", opt.out, OutputPath::Kind::kDirectory, kStudyFile}});
    QstudyOptions q;
    q.out_dir = opt.out;
    q.threads = opt.threads;
    q.progress = opt.progress;
    q.command = opt.command;
    q.plots = opt.plots;
    merge_qstudy(ordered, q);
  } else {
    throw ConfigError(infos.front().first + ": shard.kind " + sum.kind +
                      " is not a directory's (evaluate or qstudy)");
  }
  return sum;
}

}  // namespace carmen::host
