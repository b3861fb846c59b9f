// C-simulation throughput of the HLS top function (carmen_hls::carmen_mlp) with the default
// formats and 8 lanes: 52,488 multiply-accumulates a frame (target: 5,000 frames/s per core).
#include <benchmark/benchmark.h>

#include "carmen_hls/mlp.h"
#include "carmen_net.h"

namespace {

typedef carmen_net Cfg;

void BM_HlsTopCsim(benchmark::State& state) {
  hls::stream<carmen_hls::axis_beat<Cfg::input_t> > in;
  hls::stream<carmen_hls::axis_beat<Cfg::output_t> > out;
  int frame = 0;
  for (auto _ : state) {
    for (int i = 0; i < Cfg::n_in; ++i) {
      carmen_hls::axis_beat<Cfg::input_t> beat;
      beat.data = 0.01 * ((i * 7 + frame) % 50 - 25);
      beat.last = i == Cfg::n_in - 1;
      in.write(beat);
    }
    carmen_hls::carmen_mlp<Cfg>(in, out, carmen_net_w1, carmen_net_b1, carmen_net_sigmoid,
                                carmen_net_w2, carmen_net_b2);
    for (int m = 0; m < Cfg::n_out; ++m) benchmark::DoNotOptimize(out.read().data);
    ++frame;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["MAC/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * Cfg::n_hidden * (Cfg::n_in + Cfg::n_out),
      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HlsTopCsim)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
