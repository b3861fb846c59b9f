#include "carmen/host/ensemble.h"

#include <nlohmann/json.hpp>

#include "carmen/host/config.h"
#include "carmen/host/outputs.h"
#include "carmen/quant/rom.h"
#include "carmen/recon/mlp.h"
#include "carmen/recon/weights_file.h"

namespace carmen::host {

EnsembleSummary run_ensemble(const EnsembleOptions& opt) {
  if (opt.members.size() < 2)
    throw ConfigError("--weights: an ensemble needs two networks or more; got " +
                      std::to_string(opt.members.size()));
  std::vector<InputPath> inputs;
  for (const std::string& m : opt.members) inputs.push_back({"--weights", m});
  check_paths(inputs, {{"--out", opt.out}});

  std::vector<recon::Mlp> nets;
  nlohmann::json members = nlohmann::json::array();
  for (const std::string& path : opt.members) {
    nlohmann::json record;
    nets.push_back(recon::load_mlp(path, 0, 0, &record));
    if (nets.back().n_in() != nets[0].n_in() || nets.back().n_out() != nets[0].n_out())
      throw recon::WeightsError(
          path + ": architecture: maps " + std::to_string(nets.back().n_in()) + " inputs to " +
          std::to_string(nets.back().n_out()) + " outputs, the first member (" + opt.members[0] +
          ") " + std::to_string(nets[0].n_in()) + " to " + std::to_string(nets[0].n_out()));
    members.push_back({{"file", path},
                       {"sha256", quant::sha256_file(path)},
                       {"hidden", nets.back().n_hidden()},
                       {"training", record.value("training", nlohmann::json())}});
  }
  const recon::Mlp merged = recon::ensemble(nets);
  nlohmann::json record;
  record["training"] = {
      {"ensemble",
       {{"members", members},
        {"merge",
         "the mean of the members' outputs: each folded, hidden layers stacked, w2 side by side "
         "divided by the count, b2 the mean"}}}};
  record["provenance"] = {{"command", opt.command}, {"carmen_version", CARMEN_VERSION}};
  recon::save_mlp(opt.out, merged, record);
  return {static_cast<int>(nets.size()), merged.n_hidden()};
}

}  // namespace carmen::host
