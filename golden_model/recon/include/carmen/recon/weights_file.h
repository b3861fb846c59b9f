// CARMEN float weights as JSON: architecture, scaling, weights, training record, provenance.
//
//   {"format": "carmen-mlp", "version": 1,
//    "architecture": {"inputs": 216, "hidden": 216, "outputs": 27, "hidden_activation":
//                     "sigmoid", "output_activation": "linear"},
//    "units": {"inputs": "arcsec", "outputs": "nm"},
//    "scaling": {"in_offset": [216], "in_scale": [216], "out_offset": [27], "out_scale": s},
//    "weights": {"w1": [216 rows of 216], "b1": [216], "w2": [27 rows of 216], "b2": [27]},
//    "training": {...}, "provenance": {...}}
// Each float is written as the shortest decimal that reads back to it, so a save-load round
// trip is exact.
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "carmen/recon/mlp.h"

namespace carmen::recon {

/// A user error in a weight file: names the file and the field.
class WeightsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The weight file's text. `record` holds "training" and "provenance" objects, stored verbatim.
std::string mlp_file_text(const Mlp& net, const nlohmann::json& record);

/// Writes mlp_file_text atomically (temporary file, then rename); WeightsError names the file.
void save_mlp(const std::string& path, const Mlp& net, const nlohmann::json& record);

/// Reads and checks a weight file: format, version, every tensor's shape against the
/// architecture, finite values. `expect_inputs` / `expect_outputs` (if > 0) must match too.
Mlp load_mlp(const std::string& path, int expect_inputs = 0, int expect_outputs = 0,
                    nlohmann::json* record = nullptr);

}  // namespace carmen::recon
