// Throughput of the compat ap_fixed multiply-accumulate: a 216 x 72 dense layer with 16-bit
// weights and inputs into a 37-bit accumulator at the products' fraction (acc += w * x), the
// data path's inner loop (52,488 MACs a frame; >= 5,000 frames/s per core needs <= ~3.8 ns/MAC).
// The int64 baseline does the same sums in plain integers with the same 37-bit wrap.
//
//   build/hls/bench_hls_ap_fixed   (Release; reports ns_per_MAC)
#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>
#include <vector>

#include "carmen_hls/types.h"

namespace {

constexpr int kIn = 216;
constexpr int kOut = 72;

typedef ap_fixed<16, 1, AP_RND_CONV, AP_SAT> weight_t;  // fraction 15
typedef ap_fixed<16, 3, AP_RND_CONV, AP_SAT> input_t;   // fraction 13
typedef ap_fixed<37, 9> acc_t;                          // fraction 28 = 15 + 13: exact sums
typedef ap_fixed<16, 5, AP_RND_CONV, AP_SAT> out_t;

struct Problem {
  std::vector<weight_t> w;  // row-major, kOut x kIn
  std::vector<input_t> x;
  std::vector<acc_t> b;
  Problem() : w(kOut * kIn), x(kIn), b(kOut) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> uw(-0.5, 0.5), ux(-3.5, 3.5), ub(-1.0, 1.0);
    for (weight_t& v : w) v = uw(rng);
    for (input_t& v : x) v = ux(rng);
    for (acc_t& v : b) v = ub(rng);
  }
};

/// y = W x + b, narrowed to out_t (AP_RND_CONV, AP_SAT).
void dense(const Problem& p, out_t* y) {
  for (int o = 0; o < kOut; ++o) {
    acc_t acc = p.b[o];
    const weight_t* row = &p.w[static_cast<std::size_t>(o) * kIn];
    for (int i = 0; i < kIn; ++i) acc += row[i] * p.x[i];
    y[o] = acc;
  }
}

void BM_DenseApFixed(benchmark::State& state) {
  const Problem p;
  out_t y[kOut];
  for (auto _ : state) {
    dense(p, y);
    benchmark::DoNotOptimize(y);
    benchmark::ClobberMemory();
  }
  state.counters["ns_per_MAC"] = benchmark::Counter(
      kIn * kOut, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_DenseApFixed);

/// The same arithmetic on plain integers: int16 raw words, an int64 sum wrapped to 37 bits.
void BM_DenseInt64Baseline(benchmark::State& state) {
  const Problem p;
  std::vector<int16_t> w(p.w.size()), x(p.x.size());
  std::vector<int64_t> b(p.b.size());
  for (std::size_t k = 0; k < w.size(); ++k) w[k] = static_cast<int16_t>(p.w[k].range().to_int());
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = static_cast<int16_t>(p.x[k].range().to_int());
  for (std::size_t k = 0; k < b.size(); ++k) b[k] = p.b[k].range().to_int64();
  int64_t y[kOut];
  for (auto _ : state) {
    for (int o = 0; o < kOut; ++o) {
      int64_t acc = b[static_cast<std::size_t>(o)];
      const int16_t* row = &w[static_cast<std::size_t>(o) * kIn];
      for (int i = 0; i < kIn; ++i) {
        acc = static_cast<int64_t>(static_cast<uint64_t>(acc + int64_t{row[i]} * x[i]) << 27) >> 27;
      }
      y[o] = acc;
    }
    benchmark::DoNotOptimize(y);
    benchmark::ClobberMemory();
  }
  state.counters["ns_per_MAC"] = benchmark::Counter(
      kIn * kOut, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_DenseInt64Baseline);

}  // namespace

BENCHMARK_MAIN();
