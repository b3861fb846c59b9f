// `carmen train`: dataset -> CARMEN weights (JSON) + loss curve (CSV).
#pragma once

#include <functional>
#include <string>

#include "carmen/recon/mlp.h"

namespace carmen::host {

struct TrainOptions {
  std::string data;   ///< dataset from `carmen simulate`
  std::string out;    ///< weights JSON
  std::string curve;  ///< loss-curve CSV (default: <out without .json>.curve.csv)
  int hidden = 216;   ///< hidden neurons (the paper: as many as inputs)
  /// The validation split holds out frames at random (false) or whole atmosphere cases of the
  /// dataset (true: profiles the training never saw; recon::TrainConfig::group_first).
  bool validation_by_case = false;
  recon::TrainConfig train;
  bool progress = true;  ///< one line per epoch on stderr (unless on_epoch is set)
  /// Called after each epoch instead of the line (carmen run draws a bar with it).
  std::function<void(const recon::EpochStats&)> on_epoch;
  std::string command;   ///< the command line, for provenance
};

struct TrainSummary {
  recon::TrainResult result;
  double seconds = 0.0;
  double best_validation_rmse_nm = 0.0;
  double no_correction_rmse_nm = 0.0;  ///< rms of the targets per mode: predicting zeros
};

/// Where the loss curve goes: opt.curve, or beside opt.out.
std::string curve_path(const TrainOptions& opt);

/// Trains and writes the weights and the curve together (both or neither).
TrainSummary run_train(const TrainOptions& opt);

}  // namespace carmen::host
