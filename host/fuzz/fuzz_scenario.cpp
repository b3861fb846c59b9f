// Scenario YAML (carmen simulate --config, every scenario an evaluation, a study or a run
// names, and the JSON one a dataset's header holds): load_scenario_text, section files resolved
// against a copy of configs/sim/, then the frame's slope count and the canonical JSON and hash
// every dataset stores.
#include "carmen/host/config.h"
#include "fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace carmen;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string base = (fuzz::configs_copy() / "sim").string();
  fuzz::expect_bad_input_only([&] {
    const host::Scenario s = host::load_scenario_text(text, base + "/fuzz.yaml", base);
    host::scenario_slopes(s);
    host::config_hash(s);
  });
  return 0;
}
