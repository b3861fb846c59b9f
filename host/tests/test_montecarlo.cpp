// The Monte-Carlo engine's scoring against an independent computation from the residual maps:
// the pupil variance of (target OPD - sum c_k Z_k), frame by frame.
#include <gtest/gtest.h>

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
