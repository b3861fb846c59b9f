// The MOAO Monte-Carlo frame: independent von Karman layers seen by the guide-star WFSs and by
// the target, the WFS slopes and the target's Zernike coefficients.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "carmen/sim/atmosphere.h"
#include "carmen/sim/geometry.h"
#include "carmen/sim/pupil.h"
#include "carmen/sim/shwfs.h"
#include "carmen/sim/shwfs_diffractive.h"
#include "carmen/sim/zernike.h"

namespace carmen::sim {

enum class WfsModel { kGeometric, kDiffractive };

struct WfsConfig {
  WfsModel model = WfsModel::kGeometric;
  /// Photon and read noise (diffractive model only).
  bool noise = false;
  DiffractiveWfsConfig diffractive;
};

struct SimConfig {
  TelescopeConfig telescope;
  Asterism asterism = ring_asterism(3, 30.0, 90.0);
  WfsConfig wfs;
  int subharmonic_levels = 3;
  /// Screen side at least this many telescope diameters (periodic FFT screens have wrong
  /// covariance at separations close to the screen size; 2 D keeps every pupil baseline below
  /// half the period). The size also always holds every footprint at the highest layer.
  double screen_min_size_d = 2.0;
  int jmax = 28;  ///< Zernike modes 2..jmax on axis (Noll)
};

/// One frame's results and the scratch space that computes it; reuse it across frames.
struct Frame {
  Eigen::VectorXd slopes_arcsec;  ///< nwfs * 2 * nsa, in the order of shwfs.h
  Eigen::VectorXd zernikes_nm;    ///< modes 2..jmax of the target OPD
  Map2D target_opd_nm;            ///< the target's OPD (n x n; values outside the pupil are
                                  ///< the screens', not zero: multiply by the mask)
  double target_wfe_nm2 = 0.0;    ///< piston-removed variance of the target OPD over the pupil
  std::vector<Map2D> screens;     ///< scratch: one per layer
  Map2D opd;                      ///< scratch
};

/// Simulates frames of one or more atmospheric cases (profiles) on one optical system.
/// Screens are sized once for all cases. A frame is a pure function of (case, seed, frame_id):
/// screens come from Rng(seed, 2 frame_id), WFS noise from Rng(seed, 2 frame_id + 1), so the
/// output does not depend on which thread computes which frame.
class MoaoSimulator {
 public:
  MoaoSimulator(const SimConfig& cfg, std::vector<AtmosphereConfig> cases);
  ~MoaoSimulator();

  const SimConfig& config() const { return cfg_; }
  const PupilGrid& pupil() const { return pupil_; }
  const ZernikeBasis& zernike() const { return *zernike_; }
  int nwfs() const { return static_cast<int>(cfg_.asterism.guide_stars.size()); }
  int nslopes() const { return nwfs() * 2 * pupil_.nvalid(); }
  int nmodes() const { return zernike_->nmode(); }
  int screen_size() const { return screen_size_; }
  std::size_t ncases() const { return cases_.size(); }
  const AtmosphereConfig& atmosphere(std::size_t icase) const { return cases_.at(icase); }

  /// Thread-safe: `frame` is the only state written.
  void simulate(std::size_t icase, std::uint64_t seed, std::uint64_t frame_id, Frame& frame) const;

 private:
  struct CaseData {
    const PhaseScreenGenerator* generator;
    std::vector<double> scale;                           ///< per used layer: sqrt(f) r0^(-5/6)
    std::vector<std::vector<LayerProjection>> wfs_proj;  ///< [layer][wfs]
    std::vector<LayerProjection> target_proj;            ///< [layer]
  };
  SimConfig cfg_;
  std::vector<AtmosphereConfig> cases_;
  PupilGrid pupil_;
  int screen_size_;
  std::vector<std::unique_ptr<PhaseScreenGenerator>> generators_;
  std::vector<CaseData> case_data_;
  std::unique_ptr<ZernikeBasis> zernike_;
  std::unique_ptr<GeometricShwfs> geometric_;
  std::unique_ptr<DiffractiveShwfs> diffractive_;
};

/// The screen size (samples) that holds every source footprint at `max_altitude_m` plus one
/// sample of interpolation margin, at least `min_size_d` diameters, FFT-friendly, and of the
/// same parity as the pupil so that an unshifted pupil falls on screen samples.
int derive_screen_size(const PupilGrid& pupil, const std::vector<Source>& sources,
                       double max_altitude_m, double min_size_d);

}  // namespace carmen::sim
