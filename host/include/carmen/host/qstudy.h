// `carmen qstudy`: the quantisation-error study. The float CARMEN network and its quantised
// versions see the same test frames (paired), so a WFE increase of a fraction of a nanometre
// is measured with a Monte-Carlo error far below the WFE's own.
//
// Study config (YAML; paths relative to the file):
//   name: quantisation
//   cases: [../sim/atm1.yaml, ../sim/atm2.yaml, ../sim/atm3.yaml]   # one atmosphere each
//   frames: 4000              # test frames per case
//   calibration_frames: 2000  # per case, other seeds: the ranges of the 'auto' data tensors
//   psf_frames: 400           # per case: long-exposure PSF Strehl of the chosen formats
//   seed: 3000
//   base: ../precision/study_base.yaml   # wide formats, every integer width 'auto'
//   widths:                   # one curve per tensor, the others at the base
//     {input: [6, 8, 10], w1: [...], act_in: [...], act_out: [...], w2: [...], output: [...]}
//   sigmoid: {table: [64, 256, 1024], interp: [16, 64], plan: true}
//   accumulators: [16, 20, 24, 28]  # acc1 / acc2 widths, swept at the chosen formats
//   thresholds: {relative: 0.01, absolute_nm: 0.5}
//   candidates: [../precision/default.yaml, ../precision/up5k.yaml]  # optional: precision
//                             # files measured as they are on the same frames (a build's cost)
//
// A setting passes a threshold when, on every case, its WFE increase plus twice its
// Monte-Carlo error is at most the threshold (relative: of the float network's WFE).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "carmen/host/config.h"
#include "carmen/host/plots.h"
#include "carmen/host/shard.h"
#include "carmen/quant/network.h"

namespace carmen::host {

struct QstudyConfig {
  std::string name, source;
  std::vector<Scenario> cases;
  long frames = 4000;
  long calibration_frames = 2000;
  long psf_frames = 400;
  std::uint64_t seed = 3000;
  quant::Precision base;
  /// Tensor name (input, w1, act_in, act_out, w2, output) and the widths swept.
  std::vector<std::pair<std::string, std::vector<int>>> widths;
  std::vector<int> table_sizes, interp_sizes;
  bool plan = true;
  std::vector<int> accumulator_widths;
  double relative = 0.01;    ///< threshold: fraction of the float WFE
  double absolute_nm = 0.5;  ///< threshold: nm
  /// Precision files measured as they are: the name the study file gives, and the formats.
  std::vector<std::pair<std::string, quant::Precision>> candidates;
};

QstudyConfig load_qstudy(const std::string& path);

struct QstudyOptions {
  std::string config;
  std::string weights;  ///< float CARMEN weights (carmen train)
  std::string out_dir;  ///< quantisation.json, quantisation.md, precision_*.yaml
  std::optional<long> frames;
  int threads = 0;
  bool progress = false;
  std::string command;
  /// Only simulate this shard's test and calibration frames of every case into out_dir
  /// (shard.json, shard.bin); `carmen merge` runs the study on all of them.
  std::optional<ShardSpec> shard;
  Plots plots;  ///< PNGs of the study (scripts/plot_quantisation.py) in out_dir
};

/// The file every study directory holds (its mark for check_paths).
inline constexpr const char kStudyFile[] = "quantisation.json";

/// Runs the study and writes its files into out_dir; returns the JSON written (with
/// opt.shard: the shard's record).
///
/// Shards: the search is adaptive (which formats are measured next depends on the WFE of those
/// measured before, on all frames), so no shard can know its candidates. A shard therefore
/// simulates its slice of the test and calibration frames, and merge puts them together in
/// frame order and runs the same search on them as one run does (the points through the fixed
/// backend, and the PSFs of the chosen formats on the first psf_frames frames, re-simulated):
/// the same numbers bit for bit. Only the simulation is spread over the shards.
nlohmann::json run_qstudy(const QstudyOptions& opt);

/// The shards of one `carmen qstudy --shard` run (checked) -> the study one run writes into
/// opt.out_dir. The study file and weights are re-read from the paths the shards record and
/// must not have changed (their hash). opt gives out_dir, threads, progress and command.
nlohmann::json merge_qstudy(const std::vector<ShardDir>& shards, QstudyOptions opt);

}  // namespace carmen::host
