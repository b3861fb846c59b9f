// bench_recon: inference of the reconstructors (float) and of the integer reference, one core.
//   single frame (CARMEN 216-216-27, folded scaling, no allocation): target <= 1.5 us, beside
//   the time to stream W1 once (its floor on one core)
//   batched (frames as columns): target >= 800,000 frames/s
//   integer reference batched, default formats: target >= 250,000 frames/s, beside the double
//   GEMM probe of the same network (its sums alone in double precision)
// Weights are random: the cost does not depend on their values.
#include <benchmark/benchmark.h>

#include <vector>

#include "carmen/host/quantize.h"
#include "carmen/quant/network.h"
#include "carmen/recon/linear.h"
#include "carmen/recon/mlp.h"
#include "carmen/sim/rng.h"

namespace {

using namespace carmen;

Eigen::MatrixXf random_slopes(int rows, int cols) {
  sim::Rng rng(3, 4);
  Eigen::MatrixXf m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(0.2 * rng.normal());
  return m;
}

/// One frame at a time (real time: with two threads the helper's work is not the caller's CPU
/// time). Arg: the engine's threads (2: the helper spins between the back-to-back frames).
void BM_CarmenSingleFrame(benchmark::State& state) {
  recon::FrameEngine engine(recon::Mlp(216, 216, 27, 1), static_cast<int>(state.range(0)));
  const Eigen::MatrixXf x = random_slopes(216, 64);
  Eigen::VectorXf y(27);
  int k = 0;
  for (auto _ : state) {
    engine.predict(x.col(k++ & 63).data(), y.data());
    benchmark::DoNotOptimize(y.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(engine.threads() == 1 ? "1 thread" : "2 threads");
}
BENCHMARK(BM_CarmenSingleFrame)->Arg(1)->Arg(2)->UseRealTime();

/// The floor of one thread's first layer: W1's padded 224 x 216 floats streamed once and summed
/// (no multiply, no reuse), the bytes the frame engine must read from the core's cache.
void BM_W1StreamProbe(benchmark::State& state) {
  const Eigen::MatrixXf w = random_slopes(224, 216);
  for (auto _ : state) benchmark::DoNotOptimize(w.sum());
  state.SetBytesProcessed(state.iterations() * w.size() * static_cast<long>(sizeof(float)));
}
BENCHMARK(BM_W1StreamProbe);

void BM_CarmenBatched(benchmark::State& state) {
  const recon::Mlp net = recon::Mlp(216, 216, 27, 1).folded();
  const Eigen::MatrixXf x = random_slopes(216, static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(net.predict(x).data());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_CarmenBatched)->Arg(256)->Arg(1024)->Arg(4096)->Unit(benchmark::kMicrosecond);

void BM_LinearBatched(benchmark::State& state) {
  const Eigen::MatrixXf x = random_slopes(216, 4096);
  const recon::LinearEstimator e = recon::LinearEstimator::learn(x, random_slopes(27, 4096), 1e-6);
  for (auto _ : state) benchmark::DoNotOptimize(e.predict(x).data());
  state.SetItemsProcessed(state.iterations() * 4096);
}
BENCHMARK(BM_LinearBatched)->Unit(benchmark::kMicrosecond);

/// A CARMEN-shaped network (slopes ~0.2 arcsec: input scale 5; outputs ~180 nm) quantised with
/// configs/precision/default.yaml (0: the shipped default; products truncated in layer 2) or the
/// built-in 16-bit formats with exact accumulators (1).
quant::QuantizedNetwork quantized_network(int which = 0) {
  recon::Mlp net(216, 216, 27, 1);
  net.scaling.in_scale.setConstant(5.0f);
  net.scaling.out_scale = 1.0f / 180.0f;
  return quant::quantize(net, which == 0 ? host::load_precision(CARMEN_CONFIG_DIR
                                                                "/precision/default.yaml")
                                         : quant::Precision{});
}

void BM_IntegerReferenceBatched(benchmark::State& state) {
  // The bit-accurate integer reference (target >= 250,000 frames/s for the default formats).
  const quant::QuantizedNetwork q = quantized_network(static_cast<int>(state.range(0)));
  const quant::RawMatrix in = quant::quantize_inputs(q, random_slopes(216, 1024));
  for (auto _ : state) benchmark::DoNotOptimize(quant::reference_batch(q, in).data());
  state.SetItemsProcessed(state.iterations() * 1024);
  state.SetLabel(state.range(0) == 0 ? "default.yaml" : "16-bit exact");
}
BENCHMARK(BM_IntegerReferenceBatched)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_DoubleGemmProbe(benchmark::State& state) {
  // The baseline of the integer reference, run beside it: the same network's two layers as
  // plain double GEMMs of its integers (exact, as products and sums stay below 2^53), with no
  // narrowing, no activation and no truncated products. Not the reference's arithmetic: what
  // the sums alone cost in double precision.
  const quant::QuantizedNetwork q = quantized_network();
  const Eigen::MatrixXd in = quant::quantize_inputs(q, random_slopes(216, 1024)).cast<double>();
  const Eigen::MatrixXd w1 = q.w1.cast<double>(), w2 = q.w2.cast<double>();
  const Eigen::MatrixXd h = Eigen::MatrixXd::Constant(216, 1024, 64.0);
  for (auto _ : state) {
    const Eigen::MatrixXd a1 = w1 * in;
    benchmark::DoNotOptimize(a1.data());
    const Eigen::MatrixXd a2 = w2 * h;
    benchmark::DoNotOptimize(a2.data());
  }
  state.SetItemsProcessed(state.iterations() * 1024);
}
BENCHMARK(BM_DoubleGemmProbe)->Unit(benchmark::kMicrosecond);

void BM_IntegerReferenceScalar(benchmark::State& state) {
  const quant::QuantizedNetwork q = quantized_network();
  const quant::RawMatrix in = quant::quantize_inputs(q, random_slopes(216, 64));
  std::vector<std::int64_t> out(27);
  int k = 0;
  for (auto _ : state) {
    quant::reference_frame(q, in.col(k++ & 63).data(), out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_IntegerReferenceScalar);

}  // namespace

BENCHMARK_MAIN();
