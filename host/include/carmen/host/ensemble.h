// `carmen ensemble`: float networks (carmen train) merged into one wider network that computes
// the mean of their outputs (recon::ensemble), written as a weights file that every other
// subcommand (evaluate, quantize, qstudy, cosim) takes as it takes a trained one.
#pragma once

#include <string>
#include <vector>

namespace carmen::host {

struct EnsembleOptions {
  std::vector<std::string> members;  ///< weights files (carmen train), at least two
  std::string out;                   ///< the merged weights (JSON)
  std::string command;               ///< the command line, for provenance
};

struct EnsembleSummary {
  int members = 0;
  int hidden = 0;  ///< the merged network's hidden units: the members' summed
};

/// Reads every member (a WeightsError naming the file if one is damaged or maps other inputs or
/// outputs than the first), merges them and writes --out whole. The record's
/// training.ensemble lists each member's file, SHA-256, width and training record.
EnsembleSummary run_ensemble(const EnsembleOptions& opt);

}  // namespace carmen::host
