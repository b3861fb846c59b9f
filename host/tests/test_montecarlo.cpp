// The Monte-Carlo engine's scoring against an independent computation from the residual maps:
// the pupil variance of (target OPD - sum c_k Z_k), frame by frame.
#include <gtest/gtest.h>

#include <numeric>
#include <random>

#include "carmen/host/montecarlo.h"
#include "carmen/host/simulate.h"
#include "carmen/recon/linear.h"

namespace carmen::host {
namespace {

Scenario atm2() { return load_scenario(std::string(CARMEN_CONFIG_DIR) + "/sim/atm2.yaml"); }

/// An L+A estimator of modest quality, so that the residual is neither 0 nor the whole OPD.
std::shared_ptr<const recon::Reconstructor> learned(const Scenario& sc) {
  const SampleMatrix s = simulate_samples(sc, 400, 77, 0);
  return std::make_shared<recon::LinearReconstructor>(
      recon::LinearEstimator::learn(s.slopes, s.zernikes, 1e-3));
}

TEST(MonteCarlo, ScoresEqualThePupilVarianceOfTheResidualMaps) {
  const Scenario sc = atm2();
  McOptions o;
  o.frames = 40;
  o.seed = 5;
  o.threads = 2;
  o.psf_frames = 10;
  o.keep_frame_errors = true;
  const MonteCarlo mc(sc, o);
  const auto la = learned(sc);
  // The estimates exactly as the engine scored them (a batched product rounds otherwise than one
  // frame at a time).
  Eigen::MatrixXf la_est(mc.nmodes(), o.frames);
  const McCase r = mc.run({{"uncorrected", nullptr}, {"ideal", nullptr}, {"la", la}},
                          [&](long first, const std::vector<Eigen::MatrixXf>& est) {
                            la_est.middleCols(first, est[2].cols()) = est[2];
                          });
  ASSERT_EQ(r.order.size(), 3u);
  // Independently: the residual map of every frame and its pupil variance.
  const sim::MoaoSimulator sim = make_simulator(sc);
  sim::Frame f;
  double sum[3] = {0, 0, 0};
  for (long k = 0; k < o.frames; ++k) {
    sim.simulate(0, o.seed, static_cast<std::uint64_t>(k), f);
    const Eigen::VectorXd est[3] = {Eigen::VectorXd::Zero(sim.nmodes()), f.zernikes_nm,
                                    la_est.col(k).cast<double>()};
    for (int e = 0; e < 3; ++e) {
      const Eigen::VectorXd v = sim.zernike().gather(f.target_opd_nm * sim.pupil().mask() -
                                                     sim.zernike().synthesize(est[e]));
      const double var = (v.array() - v.mean()).square().mean();
      sum[e] += var;
      // Frame by frame, to rounding (the map's sum over ~2000 samples against a 27 x 27 form).
      EXPECT_NEAR(r.sums[static_cast<std::size_t>(e)].frame_e2[static_cast<std::size_t>(k)], var,
                  1e-9 * f.target_wfe_nm2)
          << r.order[static_cast<std::size_t>(e)] << " frame " << k;
    }
  }
  const double n = static_cast<double>(o.frames);
  for (int e = 0; e < 3; ++e)
    EXPECT_NEAR(wfe(r.sums[static_cast<std::size_t>(e)]).nm, std::sqrt(sum[e] / n),
                1e-9 * std::sqrt(sum[0] / n));
  EXPECT_LT(wfe(r.at("ideal")).nm, wfe(r.at("la")).nm);
  EXPECT_LT(wfe(r.at("la")).nm, wfe(r.at("uncorrected")).nm);
  EXPECT_EQ(r.at("la").frames, 40);
  EXPECT_EQ(r.at("la").psf_frames, 10);
  // A reconstructor against itself: no difference, no error.
  const Wfe same = paired_difference(r.at("la"), r.at("la"));
  EXPECT_EQ(same.nm, 0.0);
  EXPECT_EQ(same.err_nm, 0.0);
}

TEST(MonteCarlo, FramesInMemoryScoreAsTheStreamedRunAndTheThreadCountChangesNothing) {
  const Scenario sc = atm2();
  const auto la = learned(sc);
  McOptions o;
  o.frames = 300;  // more than one block
  o.seed = 6;
  o.psf_frames = 0;
  o.keep_frame_errors = true;
  o.threads = 1;
  const McCase one = MonteCarlo(sc, o).run({{"la", la}});
  o.threads = 2;
  const MonteCarlo mc(sc, o);
  const McCase two = mc.run({{"la", la}});
  EXPECT_EQ(one.sums[0].frame_e2, two.sums[0].frame_e2);
  EXPECT_TRUE(one.sums[0].mode_sum.isApprox(two.sums[0].mode_sum, 1e-12));
  const McFrames f = mc.frames();
  const Eigen::VectorXd e2 = mc.residual_variance(f, la->reconstruct(f.slopes).cast<double>());
  for (Eigen::Index k = 0; k < e2.size(); ++k)
    EXPECT_NEAR(e2(k), two.sums[0].frame_e2[static_cast<std::size_t>(k)], 1e-9 * e2(k)) << k;
}

}  // namespace
}  // namespace carmen::host

namespace carmen::host {
namespace {

TEST(PairedDifference, ItsErrorIsTheSpreadOfTheDifferenceOverRepeatedRuns) {
  // Frames whose e2 share a turbulence strength t (log-normal) and differ by their own terms,
  // with means far apart (like uncorrected against L+A): the error the formula gives for one
  // run of n frames must match the spread of the difference over many independent runs.
  std::mt19937_64 rng(11);
  std::lognormal_distribution<double> strength(0.0, 0.3);
  std::gamma_distribution<double> own(4.0, 0.25);  // mean 1
  const int n = 400, runs = 2000;
  std::vector<double> deltas, errors;
  for (int r = 0; r < runs; ++r) {
    Eigen::VectorXd a(n), b(n);
    for (int k = 0; k < n; ++k) {
      const double t = strength(rng);
      a(k) = 9e4 * t * own(rng);
      b(k) = 6e3 * t * own(rng) + 2e3 * t;
    }
    const Wfe d = paired_difference(a, b);
    deltas.push_back(d.nm);
    errors.push_back(d.err_nm);
  }
  const double mean = std::accumulate(deltas.begin(), deltas.end(), 0.0) / runs;
  double var = 0.0;
  for (double d : deltas) var += (d - mean) * (d - mean);
  const double spread = std::sqrt(var / (runs - 1));
  const double typical = std::accumulate(errors.begin(), errors.end(), 0.0) / runs;
  // 2000 runs: the spread itself is known to about 1.6%; the delta method is first order.
  EXPECT_NEAR(typical / spread, 1.0, 0.06) << "formula " << typical << " nm, spread " << spread;
}

}  // namespace
}  // namespace carmen::host
