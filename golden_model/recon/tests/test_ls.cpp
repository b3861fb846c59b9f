#include <gtest/gtest.h>

#include <cmath>

#include "carmen/recon/ls.h"
#include "carmen/sim/simulator.h"

namespace carmen::recon {
namespace {

struct System {
  sim::PupilGrid pupil{sim::TelescopeConfig{}};
  sim::ZernikeBasis zernike{pupil};
  sim::Asterism asterism = sim::ring_asterism(3, 30.0, 90.0);
};

TEST(Ls, ControlMatrixInvertsTheInteractionOnTheControlledSpace) {
  // With weak regularisation, D C D = D for the modes D sees (a generalised inverse):
  // |D C D - D| / |D| is set by the conditioning (1e-6 of the largest eigenvalue) and the
  // few near-invisible modes it damps.
  const System s;
  LsConfig cfg;
  cfg.dms = {{0.0, 0.6}};
  cfg.conditioning = 1e-6;
  const LsModel m = build_ls(s.pupil, s.zernike, s.asterism.guide_stars, s.asterism.target, cfg);
  const Eigen::MatrixXd& d = m.interaction;
  const double rel = (d * m.control * d - d).norm() / d.norm();
  EXPECT_LT(rel, 1e-3);
  // TSVD: exactly a projector on the kept singular vectors.
  cfg.inversion = Inversion::kTsvd;
  const LsModel t = build_ls(s.pupil, s.zernike, s.asterism.guide_stars, s.asterism.target, cfg);
  const Eigen::MatrixXd p = t.interaction * t.control;
  EXPECT_LT((p * p - p).norm(), 1e-8 * p.norm());
}

TEST(Ls, LayerAtAVirtualDmAltitudeIsReconstructedFarBetterThanUncorrected) {
  // One layer at 10 km, the DMs at 0 and 10 km: the LS estimate must remove most of the
  // on-axis Zernike variance (residual < 25% in rms; typically ~15%).
  const System s;
  sim::SimConfig sc;
  sim::AtmosphereConfig atm;
  atm.layers = {{10000.0, 1.0, 0.0, 0.0}};
  const sim::MoaoSimulator simulator(sc, {atm});
  LsConfig cfg;
  cfg.dms = {{0.0, 0.6}, {10000.0, 0.6}};
  cfg.conditioning = 1e-2;
  const LsModel m = build_ls(s.pupil, s.zernike, s.asterism.guide_stars, s.asterism.target, cfg);
  sim::Frame f;
  double err = 0.0, total = 0.0;
  for (int k = 0; k < 200; ++k) {
    simulator.simulate(0, 3, k, f);
    err += (m.reconstructor * f.slopes_arcsec - f.zernikes_nm).squaredNorm();
    total += f.zernikes_nm.squaredNorm();
  }
  EXPECT_LT(std::sqrt(err / total), 0.25);
}

TEST(Ls, SearchPicksTheBestTrialOnCalibrationData) {
  const System s;
  sim::SimConfig sc;
  sim::AtmosphereConfig atm;
  atm.layers = {{0.0, 0.6, 0, 0}, {8000.0, 0.4, 0, 0}};
  const sim::MoaoSimulator simulator(sc, {atm});
  Eigen::MatrixXf x(simulator.nslopes(), 300), y(simulator.nmodes(), 300);
  sim::Frame f;
  for (int k = 0; k < 300; ++k) {
    simulator.simulate(0, 4, k, f);
    x.col(k) = f.slopes_arcsec.cast<float>();
    y.col(k) = f.zernikes_nm.cast<float>();
  }
  LsSearch search;
  search.altitude_sets = {{0.0}, {0.0, 8000.0}};
  search.pitches_m = {0.6};
  search.conditionings = {1e-3, 1e-1};
  const LsSearchResult r =
      search_ls(s.pupil, s.zernike, s.asterism.guide_stars, s.asterism.target, search, x, y);
  ASSERT_EQ(r.trials.size(), 4u);
  double best = 1e300;
  for (const auto& t : r.trials) best = std::min(best, t.rms_error_nm);
  const double chosen =
      std::sqrt((r.model.reconstructor.cast<float>() * x - y).cast<double>().squaredNorm() / 300.0);
  EXPECT_NEAR(chosen, best, 1e-6 * best);
  EXPECT_EQ(r.best.dms.size(), 2u);  // the DM at the layer's altitude wins
}

}  // namespace
}  // namespace carmen::recon
