#include "carmen/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace carmen::sim {

int derive_screen_size(const PupilGrid& pupil, const std::vector<Source>& sources,
                       double max_altitude_m, double min_size_d) {
  const int n = pupil.n();
  const int shift_px =
      static_cast<int>(std::ceil(max_shift_m(sources, max_altitude_m) / pupil.dx_m()));
  const int min_d = static_cast<int>(std::ceil(min_size_d * n));
  int m = std::max(n + 2 * shift_px + 2, min_d);
  for (m = fft_friendly_size(m); (m - n) % 2 != 0; m = fft_friendly_size(m + 1)) {
  }
  return m;
}

MoaoSimulator::MoaoSimulator(const SimConfig& cfg, std::vector<AtmosphereConfig> cases)
    : cfg_(cfg), cases_(std::move(cases)), pupil_(cfg.telescope) {
  if (cases_.empty()) throw std::invalid_argument("simulator: no atmosphere case");
  if (cfg_.asterism.guide_stars.empty())
    throw std::invalid_argument("asterism.guide_stars must not be empty");
  std::vector<Source> all = cfg_.asterism.guide_stars;
  all.push_back(cfg_.asterism.target);
  double hmax = 0.0;
  for (const auto& atm : cases_) {
    validate(atm);
    for (const auto& l : atm.layers) hmax = std::max(hmax, l.altitude_m);
  }
  screen_size_ = derive_screen_size(pupil_, all, hmax, cfg_.screen_min_size_d);

  for (const auto& atm : cases_) {
    const PhaseScreenGenerator* gen = nullptr;
    for (const auto& g : generators_)
      if (g->config().L0_m == atm.L0_m) gen = g.get();
    if (gen == nullptr) {
      ScreenConfig sc;
      sc.size = screen_size_;
      sc.dx_m = pupil_.dx_m();
      sc.r0_m = 1.0;  // unit screens, scaled per layer by r0_layer^(-5/6)
      sc.L0_m = atm.L0_m;
      sc.subharmonic_levels = cfg_.subharmonic_levels;
      generators_.push_back(std::make_unique<PhaseScreenGenerator>(sc));
      gen = generators_.back().get();
    }
    CaseData cd{gen, {}, {}, {}};
    for (const auto& l : atm.layers) {
      if (l.fraction <= 0.0) continue;
      // r0_layer = r0 f^(-3/5); the OPD scales as r0_layer^(-5/6) = r0^(-5/6) f^(1/2).
      cd.scale.push_back(std::sqrt(l.fraction) * std::pow(atm.r0_m, -5.0 / 6.0));
      std::vector<LayerProjection> per_wfs;
      for (const auto& gs : cfg_.asterism.guide_stars)
        per_wfs.emplace_back(pupil_, screen_size_, l.altitude_m, gs);
      cd.wfs_proj.push_back(std::move(per_wfs));
      cd.target_proj.emplace_back(pupil_, screen_size_, l.altitude_m, cfg_.asterism.target);
    }
    case_data_.push_back(std::move(cd));
  }

  zernike_ = std::make_unique<ZernikeBasis>(pupil_, 2, cfg_.jmax);
  if (cfg_.wfs.model == WfsModel::kGeometric) {
    if (cfg_.wfs.noise) throw std::invalid_argument("wfs.noise requires wfs.model: diffractive");
    geometric_ = std::make_unique<GeometricShwfs>(pupil_);
  } else {
    diffractive_ = std::make_unique<DiffractiveShwfs>(pupil_, cfg_.wfs.diffractive);
  }
}

MoaoSimulator::~MoaoSimulator() = default;

void MoaoSimulator::simulate(std::size_t icase, std::uint64_t seed, std::uint64_t frame_id,
                             Frame& frame) const {
  const CaseData& cd = case_data_.at(icase);
  const std::size_t nl = cd.scale.size();
  frame.screens.resize(nl + (nl % 2));
  Rng screen_rng(seed, 2 * frame_id);
  for (std::size_t l = 0; l < nl; l += 2)
    cd.generator->generate_pair(screen_rng, frame.screens[l], frame.screens[l + 1]);

  const int n = pupil_.n();
  const int nsa2 = 2 * pupil_.nvalid();
  frame.slopes_arcsec.resize(nslopes());
  Rng noise_rng(seed, 2 * frame_id + 1);
  for (int iwfs = 0; iwfs < nwfs(); ++iwfs) {
    frame.opd.setZero(n, n);
    for (std::size_t l = 0; l < nl; ++l)
      cd.wfs_proj[l][iwfs].accumulate(frame.screens[l], cd.scale[l], frame.opd);
    auto slopes = frame.slopes_arcsec.segment(iwfs * nsa2, nsa2);
    if (geometric_)
      geometric_->measure(frame.opd, slopes);
    else
      diffractive_->measure(frame.opd, cfg_.wfs.noise ? &noise_rng : nullptr, slopes);
  }
  frame.target_opd_nm.setZero(n, n);
  for (std::size_t l = 0; l < nl; ++l)
    cd.target_proj[l].accumulate(frame.screens[l], cd.scale[l], frame.target_opd_nm);
  const Eigen::VectorXd pupil_opd = zernike_->gather(frame.target_opd_nm);
  frame.zernikes_nm = zernike_->fit_gathered(pupil_opd);
  frame.target_wfe_nm2 = (pupil_opd.array() - pupil_opd.mean()).square().mean();
}

}  // namespace carmen::sim
