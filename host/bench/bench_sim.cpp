// bench_sim: simulator throughput per core (one thread) on the paper's atm2 case.
//   geometric frame: 4 layers, 3 WFS + target, geometric slopes, Zernike fit (target >= 1500/s)
//   diffractive noisy frame: the same with the 20x20-pixel Shack-Hartmann model (>= 150/s)
// and the parts of a frame, so a regression can be located. Frames per second are reported
// as items_per_second.
#include <benchmark/benchmark.h>

#include <memory>

#include "carmen/host/config.h"
#include "carmen/sim/psf.h"

namespace {

using namespace carmen;

std::unique_ptr<sim::MoaoSimulator> make_simulator(bool noisy) {
  host::Scenario sc = host::load_scenario(std::string(CARMEN_CONFIG_DIR) + "/sim/atm2.yaml");
  if (noisy) {
    sc.sim.wfs.model = sim::WfsModel::kDiffractive;
    sc.sim.wfs.noise = true;
  }
  return std::make_unique<sim::MoaoSimulator>(
      sc.sim, std::vector<sim::AtmosphereConfig>{sc.cases.at(0).atmosphere});
}

void BM_GeometricFrameAtm2(benchmark::State& state) {
  const auto simulator = make_simulator(false);
  sim::Frame frame;
  std::uint64_t id = 0;
  for (auto _ : state) {
    simulator->simulate(0, 1, id++, frame);
    benchmark::DoNotOptimize(frame.zernikes_nm.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GeometricFrameAtm2)->Unit(benchmark::kMicrosecond);

void BM_DiffractiveNoisyFrameAtm2(benchmark::State& state) {
  const auto simulator = make_simulator(true);
  sim::Frame frame;
  std::uint64_t id = 0;
  for (auto _ : state) {
    simulator->simulate(0, 1, id++, frame);
    benchmark::DoNotOptimize(frame.slopes_arcsec.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DiffractiveNoisyFrameAtm2)->Unit(benchmark::kMicrosecond);

void BM_ScreenPair(benchmark::State& state) {
  sim::ScreenConfig sc;
  sc.size = static_cast<int>(state.range(0));
  sc.dx_m = 0.075;
  const sim::PhaseScreenGenerator gen(sc);
  sim::Rng rng(1, 0);
  sim::Map2D a, b;
  for (auto _ : state) {
    gen.generate_pair(rng, a, b);
    benchmark::DoNotOptimize(a.data());
  }
  state.SetItemsProcessed(2 * state.iterations());
}
BENCHMARK(BM_ScreenPair)->Arg(112)->Arg(120)->Unit(benchmark::kMicrosecond);

void BM_ZernikeFit(benchmark::State& state) {
  const sim::PupilGrid pupil(sim::TelescopeConfig{});
  const sim::ZernikeBasis basis(pupil);
  const sim::Map2D opd = sim::Map2D::Random(pupil.n(), pupil.n());
  for (auto _ : state) benchmark::DoNotOptimize(basis.fit(opd).data());
}
BENCHMARK(BM_ZernikeFit)->Unit(benchmark::kMicrosecond);

void BM_DiffractiveWfsNoisy(benchmark::State& state) {
  const sim::PupilGrid pupil(sim::TelescopeConfig{});
  const sim::DiffractiveShwfs wfs(pupil, sim::DiffractiveWfsConfig{});
  const sim::Map2D opd = 100.0 * sim::Map2D::Random(pupil.n(), pupil.n());
  Eigen::VectorXd s(wfs.nslopes());
  sim::Rng rng(1, 1);
  for (auto _ : state) {
    wfs.measure(opd, &rng, s);
    benchmark::DoNotOptimize(s.data());
  }
}
BENCHMARK(BM_DiffractiveWfsNoisy)->Unit(benchmark::kMicrosecond);

void BM_PsfH(benchmark::State& state) {
  const sim::PupilGrid pupil(sim::TelescopeConfig{});
  const sim::PsfImager imager(pupil, sim::PsfConfig{});
  const sim::Map2D opd = 100.0 * sim::Map2D::Random(pupil.n(), pupil.n());
  for (auto _ : state) benchmark::DoNotOptimize(imager.psf(opd).data());
}
BENCHMARK(BM_PsfH)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
