// `carmen run`: the whole flow as one job, with a report.
//
// A run file (configs/run/default.yaml, embedded; configs/run/paper.yaml) names the stages,
// each optional, with paths relative to the file:
//   training:   {scenario: FILE, frames, epochs, hidden, optimizer, batch, lr, patience,
//                validation, seed}   the set is simulated and CARMEN trained on it; or
//               {weights: FILE}      CARMEN's weights as given (no training)
//   quantize:   {precision: FILE, lanes: L}              the ROM images (carmen quantize)
//   evaluation: {config: FILE, frames, hardware: [fixed, hls, rtl]}
//               the evaluation file's reconstructors, CARMEN in float and, on the same frames,
//               its quantised network through the hardware backends (carmen evaluate)
//   cosim:      {frames: N, backends: [fixed, hls, rtl]}   bit for bit and cycles (carmen cosim)
// Stages run in the order training, quantize, evaluation, cosim, each into its own folder of
// the output directory (training/, net/, evaluation/, cosim/), then report.md and run.json.
// Each finished stage leaves stages/<stage>.json: the hash of its inputs (its settings, the
// files it read, the outputs of the stages it used, the seed and carmen's source revision)
// and the SHA-256 of every file it wrote; a re-run reuses a stage whose record matches and
// whose files are intact, and reruns the rest (`--force`: every stage).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "carmen/host/backend.h"
#include "carmen/recon/mlp.h"

namespace carmen::host {

struct RunConfig {
  std::string name;
  std::string source;  ///< the run file ("<embedded default>" for the embedded one)
  struct Training {
    std::string scenario;        ///< single-layer training set to simulate and train on
    std::optional<long> frames;  ///< frames per altitude (overrides the scenario's)
    int hidden = 216;
    recon::TrainConfig train;
    std::string weights;  ///< instead of training: these weights
  } training;
  struct Quantize {
    std::string precision;
    int lanes = 4;
  };
  std::optional<Quantize> quantize;
  struct Evaluation {
    std::string config;
    std::optional<long> frames;
    std::vector<BackendKind> hardware;
  };
  std::optional<Evaluation> evaluation;
  struct Cosim {
    long frames = 500;
    std::string backends = "fixed,hls,rtl";
  };
  std::optional<Cosim> cosim;
};

/// Reads a run file; throws ConfigError naming the file and key (unknown keys, a stage that
/// needs one that is missing).
RunConfig load_run_config(const std::string& path);

struct RunOptions {
  std::string config;  ///< run file; empty: the embedded default, written to OUT/config/
  std::string out_dir = "carmen-out";
  std::optional<std::uint64_t> seed;  ///< every stage's seed derived from it (else the files')
  std::string model_cache;            ///< the hls and rtl models' cache (empty: the default)
  int threads = 0;                    ///< 0: all cores
  bool force = false;                 ///< rerun every stage
  bool quiet = false;                 ///< no progress, no stage lines
  std::string command;
};

/// Runs the flow and writes OUT/; returns run.json (what ran, each stage's record and
/// summary). run.json's "passed" is false when the co-simulation found a mismatch.
nlohmann::json run_flow(const RunOptions& opt);

/// report.md from run.json and the stages' outputs it names (results, manifest, cosim report).
std::string render_run_report(const nlohmann::json& run);

}  // namespace carmen::host
