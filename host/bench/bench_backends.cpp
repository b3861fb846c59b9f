// bench_backends: frames per second of each backend (float, fixed, hls, rtl) on one network,
// slopes in arcsec to Zernikes in nm, and beside the rtl backend the bare clocking loop of
// bench_rtl_speed on the same model, so that the backend's overhead is a ratio measured in one
// run. The network: CARMEN-shaped (the default scenario's frame), random weights with a trained
// network's scaling, quantised at configs/precision/default.yaml on 4 lanes, the weights in
// SPRAM: the UP5K configuration (testbench's up5k_l4). The hls and rtl models are built (or
// taken from the cache) before anything is timed; every figure is that of a fresh process.
// One model instance: the rtl figure is per core.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <memory>

#include "carmen/host/backend.h"
#include "carmen/host/quantize.h"
#include "carmen/host/simulate.h"
#include "carmen/recon/weights_file.h"
#include "carmen_hls/latency.h"

namespace {

using namespace carmen;
namespace fs = std::filesystem;

constexpr long kFrames = 200;

/// The network directory and the slopes every backend runs (made once, before any timing).
struct Setup {
  fs::path dir;
  recon::Mlp net;
  Eigen::MatrixXf slopes;
  Setup() {
    const sim::MoaoSimulator probe = host::make_simulator(host::default_scenario());
    net = recon::Mlp(probe.nslopes(), probe.nslopes(), probe.nmodes(), 11);
    net.scaling.in_scale.setConstant(5.0f);
    net.scaling.out_scale = 1.0f / 180.0f;
    dir = fs::temp_directory_path() / ("carmen_bench_backends_" + std::to_string(getpid()));
    fs::create_directories(dir);
    recon::save_mlp((dir / "net.json").string(), net, {});
    host::QuantizeOptions q;
    q.weights = (dir / "net.json").string();
    q.precision = std::string(CARMEN_CONFIG_DIR) + "/precision/default.yaml";
    q.out_dir = (dir / "net").string();
    q.lanes = 4;
    q.command = "bench_backends";
    host::run_quantize(q);
    slopes = host::saturating_slopes(host::default_scenario(), kFrames, 5);
  }
  ~Setup() { fs::remove_all(dir); }
};

Setup& setup() {
  static Setup s;
  return s;
}

host::BackendOptions options() {
  host::BackendOptions o;
  o.weight_ram = "spram";
  o.threads = 1;
  return o;
}

void report(benchmark::State& state, long frames_per_iteration) {
  state.counters["frames/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * frames_per_iteration), benchmark::Counter::kIsRate);
}

void BM_Float(benchmark::State& state) {
  const recon::MlpReconstructor r(setup().net);
  for (auto _ : state) benchmark::DoNotOptimize(r.reconstruct(setup().slopes).data());
  report(state, kFrames);
}
BENCHMARK(BM_Float)->Unit(benchmark::kMillisecond);

void run_backend(benchmark::State& state, host::BackendKind kind) {
  const auto b = host::open_backend(kind, (setup().dir / "net").string(), options());
  for (auto _ : state) benchmark::DoNotOptimize(b->reconstruct(setup().slopes).data());
  report(state, kFrames);
  if (kind == host::BackendKind::kRtl) {
    const host::RtlCycles c = host::rtl_cycles(*b);
    state.counters["cycles/s"] = benchmark::Counter(
        static_cast<double>(c.cycles), benchmark::Counter::kIsRate);
  }
}

void BM_Fixed(benchmark::State& state) { run_backend(state, host::BackendKind::kFixed); }
void BM_Hls(benchmark::State& state) { run_backend(state, host::BackendKind::kHls); }
void BM_Rtl(benchmark::State& state) { run_backend(state, host::BackendKind::kRtl); }
BENCHMARK(BM_Fixed)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Hls)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Rtl)->Unit(benchmark::kMillisecond)->Iterations(3);

/// The same model, clocked by the bare loop of bench_rtl_speed: one iteration is one frame's
/// interval of cycles.
void BM_RtlBareLoop(benchmark::State& state) {
  const auto b = host::open_backend(host::BackendKind::kRtl, (setup().dir / "net").string(),
                                    options());
  const quant::RawMatrix in = quant::quantize_inputs(b->network().q, setup().slopes);
  const quant::FrameShape f = quant::frame_shape(b->network().q);
  const long long per_frame = carmen_hls::interval_cycles(
      {f.n_in, f.n_hidden, f.n_out, b->network().lanes}, carmen_hls::kRtlDepths);
  long long clocked = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(host::rtl_clock_bare(*b, in, kFrames * per_frame));
    clocked += kFrames * per_frame;
  }
  state.counters["frames/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * kFrames), benchmark::Counter::kIsRate);
  state.counters["cycles/s"] =
      benchmark::Counter(static_cast<double>(clocked), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RtlBareLoop)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
