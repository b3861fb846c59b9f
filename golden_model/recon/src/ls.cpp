#include "carmen/recon/ls.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "carmen/sim/shwfs.h"

namespace carmen::recon {

namespace {

struct Actuator {
  double x, y;  ///< position on the DM plane (m)
};

std::vector<Actuator> actuator_grid(double radius_m, double pitch_m) {
  const int half = static_cast<int>(std::ceil(radius_m / pitch_m));
  std::vector<Actuator> acts;
  for (int iy = -half; iy <= half; ++iy)
    for (int ix = -half; ix <= half; ++ix) {
      const double x = ix * pitch_m, y = iy * pitch_m;
      if (std::hypot(x, y) <= radius_m) acts.push_back({x, y});
    }
  return acts;
}

double tent(double d, double pitch) { return std::max(0.0, 1.0 - std::fabs(d) / pitch); }

/// OPD (nm) on the pupil grid of one actuator of unit stroke, seen through a layer shift.
void influence_map(const sim::PupilGrid& pupil, const Actuator& a, double pitch, double shift_x,
                   double shift_y, sim::Map2D& map) {
  const int n = pupil.n();
  map.setZero(n, n);
  for (int iy = 0; iy < n; ++iy) {
    const double wy = tent(pupil.coord_m(iy) + shift_y - a.y, pitch);
    if (wy == 0.0) continue;
    for (int ix = 0; ix < n; ++ix)
      map(iy, ix) = wy * tent(pupil.coord_m(ix) + shift_x - a.x, pitch);
  }
}

}  // namespace

LsModel build_ls(const sim::PupilGrid& pupil, const sim::ZernikeBasis& zernike,
                 const std::vector<sim::Source>& guide_stars, const sim::Source& target,
                 const LsConfig& cfg) {
  if (cfg.dms.empty()) throw std::invalid_argument("ls: at least one virtual DM");
  if (!(cfg.conditioning > 0.0)) throw std::invalid_argument("ls: conditioning must be > 0");
  std::vector<sim::Source> all = guide_stars;
  all.push_back(target);
  const sim::GeometricShwfs wfs(pupil);
  const int per_wfs = wfs.nslopes();
  const int nslopes = per_wfs * static_cast<int>(guide_stars.size());

  std::vector<std::vector<Actuator>> grids;
  int nact = 0;
  LsModel m;
  for (const auto& dm : cfg.dms) {
    if (!(dm.pitch_m > 0.0) || dm.altitude_m < 0.0)
      throw std::invalid_argument("ls: DM pitch must be > 0 and altitude >= 0");
    const double radius =
        0.5 * pupil.diameter_m() + sim::max_shift_m(all, dm.altitude_m) + dm.pitch_m;
    grids.push_back(actuator_grid(radius, dm.pitch_m));
    m.actuators_per_dm.push_back(static_cast<int>(grids.back().size()));
    nact += m.actuators_per_dm.back();
  }
  m.interaction.resize(nslopes, nact);
  m.projection.resize(zernike.nmode(), nact);
  sim::Map2D map;
  Eigen::VectorXd s(per_wfs);
  int col = 0;
  for (std::size_t d = 0; d < cfg.dms.size(); ++d) {
    const double h = cfg.dms[d].altitude_m, p = cfg.dms[d].pitch_m;
    for (const Actuator& a : grids[d]) {
      for (std::size_t w = 0; w < guide_stars.size(); ++w) {
        const double sx = h * guide_stars[w].x_arcsec * sim::kArcsecToRad;
        const double sy = h * guide_stars[w].y_arcsec * sim::kArcsecToRad;
        influence_map(pupil, a, p, sx, sy, map);
        wfs.measure(map, s);
        m.interaction.block(static_cast<Eigen::Index>(w) * per_wfs, col, per_wfs, 1) = s;
      }
      influence_map(pupil, a, p, h * target.x_arcsec * sim::kArcsecToRad,
                    h * target.y_arcsec * sim::kArcsecToRad, map);
      m.projection.col(col) = zernike.fit(map);
      ++col;
    }
  }

  invert_ls(m, cfg.conditioning, cfg.inversion);
  return m;
}

void invert_ls(LsModel& m, double conditioning, Inversion inversion) {
  if (!(conditioning > 0.0)) throw std::invalid_argument("ls: conditioning must be > 0");
  const Eigen::MatrixXd dtd = m.interaction.transpose() * m.interaction;
  if (inversion == Inversion::kTikhonov) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(dtd, Eigen::EigenvaluesOnly);
    const double mu = conditioning * eig.eigenvalues().maxCoeff();
    Eigen::MatrixXd reg = dtd;
    reg.diagonal().array() += mu;
    m.control = reg.ldlt().solve(m.interaction.transpose());
  } else {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m.interaction,
                                                Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd sv = svd.singularValues();
    const double cut = std::sqrt(conditioning) * sv(0);
    Eigen::VectorXd inv = Eigen::VectorXd::Zero(sv.size());
    for (Eigen::Index i = 0; i < sv.size(); ++i)
      if (sv(i) > cut) inv(i) = 1.0 / sv(i);
    m.control = svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
  }
  m.reconstructor = m.projection * m.control;
}

LinearEstimator ls_estimator(const LsModel& m) {
  return LinearEstimator::from_matrix(m.reconstructor,
                                      Eigen::VectorXd::Zero(m.reconstructor.rows()));
}

std::string describe(const LsConfig& cfg) {
  std::ostringstream os;
  os << "DMs at";
  for (const auto& dm : cfg.dms) os << " " << dm.altitude_m << " m";
  os << ", pitch " << cfg.dms.front().pitch_m << " m, "
     << (cfg.inversion == Inversion::kTikhonov ? "Tikhonov " : "TSVD ") << cfg.conditioning;
  return os.str();
}

LsSearchResult search_ls(const sim::PupilGrid& pupil, const sim::ZernikeBasis& zernike,
                         const std::vector<sim::Source>& guide_stars, const sim::Source& target,
                         const LsSearch& search, const Eigen::Ref<const Eigen::MatrixXf>& slopes,
                         const Eigen::Ref<const Eigen::MatrixXf>& truth) {
  if (slopes.cols() != truth.cols() || slopes.cols() < 1)
    throw std::invalid_argument("ls search: calibration slopes and truth do not match");
  LsSearchResult out;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& alts : search.altitude_sets)
    for (double pitch : search.pitches_m) {
      LsConfig cfg;
      cfg.inversion = search.inversion;
      cfg.dms.clear();
      for (double h : alts) cfg.dms.push_back({h, pitch});
      // Geometry (interaction, projection) once per DM set; the inverse per conditioning.
      cfg.conditioning = search.conditionings.at(0);
      LsModel m = build_ls(pupil, zernike, guide_stars, target, cfg);
      for (double c : search.conditionings) {
        cfg.conditioning = c;
        invert_ls(m, c, cfg.inversion);
        const Eigen::MatrixXf r = m.reconstructor.cast<float>();
        const double err = std::sqrt((r * slopes - truth).cast<double>().squaredNorm() /
                                     static_cast<double>(slopes.cols()));
        out.trials.push_back({cfg, err});
        if (err < best) {
          best = err;
          out.best = cfg;
          out.model = m;
        }
      }
    }
  return out;
}

}  // namespace carmen::recon
