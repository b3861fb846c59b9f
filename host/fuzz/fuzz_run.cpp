// The run file (carmen run --config): load_run_config on a file in a copy of configs/run/,
// then the files it names read as carmen run reads them before its first stage (the training
// scenario, the precision, the evaluation).
#include "carmen/host/evaluate.h"
#include "carmen/host/quantize.h"
#include "carmen/host/run.h"
#include "fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace carmen;
  const auto path = fuzz::configs_copy() / "run" / "fuzz.yaml";
  fuzz::write_file(path, data, size);
  fuzz::expect_bad_input_only([&] {
    const host::RunConfig cfg = host::load_run_config(path.string());
    if (!cfg.training.scenario.empty()) host::load_scenario(cfg.training.scenario);
    if (cfg.quantize) host::load_precision(cfg.quantize->precision);
    if (cfg.evaluation) host::load_evaluation(cfg.evaluation->config);
  });
  return 0;
}
