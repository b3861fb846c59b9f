// bench_rtl_speed: Verilator simulation speed of carmen_core, on one core, for every verilated
// configuration (rtl_configs.h) twice, side by side: BM_CoreSpeed/<name>/checked, the model every
// bench runs (assertions on, tracing compiled in), and BM_CoreSpeed/<name>/speed, the same RTL
// verilated without either (test_rtl_core's SpeedCore suite holds it bit- and cycle-exact).
// Frames stream back to back (s_valid_i and m_ready_i always high) from a block of slopes
// quantised beforehand; the stimulus is timed with the model, the Zernikes are counted but
// compared with nothing, nothing is traced. One iteration is one clock cycle. Targets (issue
// 14), of the speed models: up5k_l4 at >= 10 million cycles/s, default_l8 at >= 8 million, no
// configuration below 2 million.
#include <benchmark/benchmark.h>
#include <verilated.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "carmen/quant/manifest.h"
#include "core_bench.h"
#include "rtl_configs.h"

namespace carmen::testbench {
namespace {

/// Frames streamed round and round: bench_slopes' mild, extreme and saturating frames, so that
/// the narrowing and saturation paths run as often as in the bit-exact bench.
constexpr long kFrames = 200;

/// Setup (not timed): reset, the weights through the load port where no image initialises them
/// (SPRAM), the slopes as the port's raw words. Timed: the bare cycles, each inputs set, clk_i
/// low and eval, clk_i high and eval, as the driver clocks the core but with nothing else.
template <class Config>
void BM_CoreSpeed(benchmark::State& state) {
  using Model = typename Config::Model;
  using InWord = std::remove_reference_t<decltype(std::declval<Model&>().s_data_i)>;

  const quant::LaidOutNetwork dir = quant::read_network(Config::kDir);
  const quant::QuantizedNetwork& net = dir.q;
  const quant::RawMatrix raw = quant::quantize_inputs(net, bench_slopes(net.n_in(), kFrames, 11));
  const int in_width = net.precision.input.width;
  const std::uint64_t in_mask =
      in_width >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << in_width) - 1;
  std::vector<InWord> in(static_cast<std::size_t>(raw.size()));
  for (std::size_t k = 0; k < in.size(); ++k)
    in[k] = static_cast<InWord>(static_cast<std::uint64_t>(raw.data()[k]) & in_mask);

  VerilatedContext ctx;
  ctx.fatalOnError(false);  // an RTL error skips the benchmark (checked below), not abort()
  ctx.randReset(0);
  const auto model = std::make_unique<Model>(&ctx, "core");
  Model& m = *model;
  if (m.threads() != 1) {
    state.SkipWithError("the verilated model is multi-threaded: the figure is per core");
    return;
  }
  // The benches' power-up, reset and weight load (where no image initialises the weights),
  // through the driver they use.
  carmen_tb::CoreDriver<Model> driver(m, ctx, port_shape(net));
  driver.reset();
  const int limit = dir.lanes + 4;
  if (driver.wait_ready(limit) >= limit) {
    state.SkipWithError("s_ready_o did not rise after reset");
    return;
  }
  if constexpr (Config::kWeightsByPort) {
    const std::vector<std::uint64_t> words = quant::load_words(net, dir.lanes);
    const carmen_tb::LoadResult l =
        driver.load(words, 2 * static_cast<long long>(words.size()) + 100);
    if (l.words < words.size() || l.load_err || driver.wait_ready(limit) >= limit) {
      state.SkipWithError("the weight load did not finish, or load_err_o");
      return;
    }
  }
  if (ctx.gotError()) {
    state.SkipWithError("the RTL reported an error during the setup");
    return;
  }

  m.s_valid_i = 1;
  m.m_ready_i = 1;
  std::size_t next = 0;
  int slope = 0;  // next % n_in (the block holds whole frames)
  long long zernikes = 0;
  for (auto _ : state) {
    m.s_data_i = in[next];
    m.s_last_i = slope == net.n_in() - 1;
    m.clk_i = 0;
    m.eval();
    ctx.timeInc(1);
    const bool accepted = m.s_ready_o;
    zernikes += m.m_valid_o;  // m_ready_i high: every valid Zernike is taken at this edge
    m.clk_i = 1;
    m.eval();
    ctx.timeInc(1);
    if (accepted) {
      if (++next == in.size()) next = 0;
      if (++slope == net.n_in()) slope = 0;
    }
  }
  m.final();
  if (ctx.gotError()) {
    state.SkipWithError("the RTL reported an error while streaming");
    return;
  }

  const double cycles = static_cast<double>(state.iterations());
  const double frames = static_cast<double>(zernikes) / net.n_out();
  state.counters["cycles/s"] = benchmark::Counter(cycles, benchmark::Counter::kIsRate);
  state.counters["frames/s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  // The pipeline's fill included: tends to the cycle model's interval_cycles as the run grows.
  state.counters["cycles_per_frame"] = frames > 0 ? cycles / frames : 0.0;
}

/// Registers BM_CoreSpeed for each configuration of rtl_configs.h's Configs and its speed model
/// (SpeedConfigs, in the same order), side by side: the lists follow CARMEN_RTL_ONLY, so no
/// name is typed in here.
template <class Checked, class Speed>
struct RegisterAll;
template <class... Config, class... SpeedConfig>
struct RegisterAll<::testing::Types<Config...>, ::testing::Types<SpeedConfig...>> {
  static void run() {
    static_assert(sizeof...(Config) == sizeof...(SpeedConfig), "one speed model a configuration");
    ((benchmark::RegisterBenchmark(
          (std::string("BM_CoreSpeed/") + Config::kName + "/checked").c_str(),
          BM_CoreSpeed<Config>),
      benchmark::RegisterBenchmark(
          (std::string("BM_CoreSpeed/") + SpeedConfig::kName + "/speed").c_str(),
          BM_CoreSpeed<SpeedConfig>)),
     ...);
  }
};

}  // namespace
}  // namespace carmen::testbench

int main(int argc, char** argv) {
  carmen::testbench::RegisterAll<carmen::testbench::Configs,
                                 carmen::testbench::SpeedConfigs>::run();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
