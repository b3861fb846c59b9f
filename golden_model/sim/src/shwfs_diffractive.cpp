#include "carmen/sim/shwfs_diffractive.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <new>
#include <sstream>
#include <stdexcept>
#include <string>

#include "fast_math.h"
#include "fftw_planner.h"

namespace carmen::sim {

namespace {

[[noreturn]] void bad_config(const std::string& what) {
  throw std::invalid_argument("DiffractiveWfsConfig." + what);
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

void validate(const DiffractiveWfsConfig& c) {
  if (!(c.wavelength_nm > 0.0) || !std::isfinite(c.wavelength_nm))
    bad_config("wavelength_nm must be a positive number (nm), got " + num(c.wavelength_nm));
  if (c.npix < 2) bad_config("npix must be >= 2, got " + std::to_string(c.npix));
  if (!(c.pixel_scale_arcsec > 0.0) || !std::isfinite(c.pixel_scale_arcsec))
    bad_config("pixel_scale_arcsec must be a positive number (arcsec), got " +
               num(c.pixel_scale_arcsec));
  if (c.upsample < 1) bad_config("upsample must be >= 1, got " + std::to_string(c.upsample));
  if (c.binning < 1) bad_config("binning must be >= 1, got " + std::to_string(c.binning));
  if (!(c.photons_per_subap > 0.0) || !std::isfinite(c.photons_per_subap))
    bad_config("photons_per_subap must be a positive number, got " + num(c.photons_per_subap));
  if (!(c.read_noise_e >= 0.0) || !std::isfinite(c.read_noise_e))
    bad_config("read_noise_e must be >= 0 (e- rms), got " + num(c.read_noise_e));
  if (!(c.threshold_fraction >= 0.0 && c.threshold_fraction < 1.0))
    bad_config("threshold_fraction must be in [0, 1), got " + num(c.threshold_fraction));
}

}  // namespace

/// FFTW plans of the pruned M x M forward DFT, as two batches of 1-D transforms: (1) along x
/// of the pf input rows that hold the field (the other rows are zero), in -> tmp; (2) along y
/// of the `window` columns the detector keeps, tmp -> out. 64 instead of 96 1-D FFTs with the
/// defaults. Planned on fftw_malloc'd arrays with the same offsets as the Workspace, so
/// fftw_execute_dft may be given any Workspace. FFTW_ESTIMATE: the plans do not depend on
/// timing, so results are reproducible bit for bit from run to run.
struct DiffractiveShwfs::FftPlan {
  fftw_plan rows = nullptr;
  fftw_plan cols = nullptr;

  FftPlan(int m, int pf, int window, int m0) {
    const std::size_t size = static_cast<std::size_t>(m) * static_cast<std::size_t>(m);
    std::lock_guard<std::mutex> lock(detail::fftw_planner_mutex());
    fftw_complex* in = fftw_alloc_complex(size);
    fftw_complex* tmp = fftw_alloc_complex(size);
    fftw_complex* out = fftw_alloc_complex(size);
    if (in != nullptr && tmp != nullptr && out != nullptr) {
      rows = fftw_plan_many_dft(1, &m, pf, in, nullptr, 1, m, tmp, nullptr, 1, m, FFTW_FORWARD,
                                FFTW_ESTIMATE);
      cols = fftw_plan_many_dft(1, &m, window, tmp + m0, nullptr, m, 1, out + m0, nullptr, m, 1,
                                FFTW_FORWARD, FFTW_ESTIMATE);
    }
    fftw_free(in);
    fftw_free(tmp);
    fftw_free(out);
    if (rows == nullptr || cols == nullptr) {
      destroy();
      throw std::runtime_error("DiffractiveShwfs: FFTW planning failed");
    }
  }
  ~FftPlan() {
    std::lock_guard<std::mutex> lock(detail::fftw_planner_mutex());
    destroy();
  }
  FftPlan(const FftPlan&) = delete;
  FftPlan& operator=(const FftPlan&) = delete;

 private:
  void destroy() {
    if (rows != nullptr) fftw_destroy_plan(rows);
    if (cols != nullptr) fftw_destroy_plan(cols);
    rows = cols = nullptr;
  }
};

/// Per-call scratch. in: pf rows of M (columns >= pf stay zero); tmp: M x M (rows >= pf stay
/// zero); out: M x M (only the window columns are written); phase, sin and cos: pf x pf.
struct DiffractiveShwfs::Workspace {
  fftw_complex* in = nullptr;
  fftw_complex* tmp = nullptr;
  fftw_complex* out = nullptr;
  std::vector<double> phase, sn, cs;

  Workspace(int m, int pf)
      : phase(static_cast<std::size_t>(pf) * pf), sn(phase.size()), cs(phase.size()) {
    const std::size_t size = static_cast<std::size_t>(m) * static_cast<std::size_t>(m);
    in = fftw_alloc_complex(size);
    tmp = fftw_alloc_complex(size);
    out = fftw_alloc_complex(size);
    if (in == nullptr || tmp == nullptr || out == nullptr) {
      release();
      throw std::bad_alloc();
    }
    std::memset(in, 0, sizeof(fftw_complex) * size);
    std::memset(tmp, 0, sizeof(fftw_complex) * size);
  }
  ~Workspace() { release(); }
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

 private:
  void release() {
    fftw_free(in);
    fftw_free(tmp);
    fftw_free(out);
  }
};

DiffractiveShwfs::DiffractiveShwfs(const PupilGrid& pupil, const DiffractiveWfsConfig& cfg)
    : cfg_(cfg) {
  validate(cfg);
  const TelescopeConfig& tel = pupil.config();
  n_ = pupil.n();
  pf_ = tel.pixels_per_subap * cfg.upsample;
  window_ = cfg.npix * cfg.binning;
  nvalid_ = pupil.nvalid();
  dx_fine_m_ = pupil.dx_m() / cfg.upsample;
  phase_per_nm_ = 2.0 * kPi / cfg.wavelength_nm;

  // FFT size from the requested pixel scale: binning * lambda / (M dx_fine) = scale.
  const double lambda_m = cfg.wavelength_nm * 1e-9;
  const double m_real =
      cfg.binning * lambda_m / (dx_fine_m_ * cfg.pixel_scale_arcsec * kArcsecToRad);
  if (!(m_real < 8192.0))
    bad_config("pixel_scale_arcsec = " + num(cfg.pixel_scale_arcsec) + " needs an FFT of size " +
               num(m_real) + " > 8192; increase it");
  m_ = std::max(1, static_cast<int>(std::lround(m_real)));
  actual_scale_arcsec_ = cfg.binning * lambda_m / (m_ * dx_fine_m_) * kRadToArcsec;
  if (std::fabs(actual_scale_arcsec_ / cfg.pixel_scale_arcsec - 1.0) > 0.02)
    bad_config("pixel_scale_arcsec = " + num(cfg.pixel_scale_arcsec) +
               " is not achievable within 2%: the nearest FFT size M = " + std::to_string(m_) +
               " gives " + num(actual_scale_arcsec_) +
               " arcsec (binning * wavelength / (M * dx_fine)); request that value or change "
               "upsample, binning or wavelength_nm");
  if (m_ < window_)
    bad_config(
        "npix * binning = " + std::to_string(window_) + " FFT pixels exceeds the FFT size M = " +
        std::to_string(m_) + " set by pixel_scale_arcsec = " + num(cfg.pixel_scale_arcsec) +
        ": the detector window would see FFT wrap-around; reduce npix or pixel_scale_arcsec, "
        "or increase upsample (field of view npix * scale <= wavelength / dx_fine)");
  if (m_ < 2 * pf_)
    bad_config("pixel_scale_arcsec = " + num(cfg.pixel_scale_arcsec) +
               " gives FFT size M = " + std::to_string(m_) + " < 2 * " + std::to_string(pf_) +
               " fine samples per subaperture: the FFT image would be under Nyquist; the largest "
               "pixel scale is " +
               num(cfg.binning * lambda_m / (2.0 * pf_ * dx_fine_m_) * kRadToArcsec) +
               " arcsec at this binning (binning * wavelength / (2 d))");

  // Bilinear interpolation tables along one axis. Fine sample k sits at coarse coordinate
  // u = (k + 0.5) / upsample - 0.5 (coarse sample j at u = j); clamped to [0, n - 1].
  const int nf = n_ * cfg.upsample;
  interp_i0_.resize(nf);
  interp_w_.resize(nf);
  for (int k = 0; k < nf; ++k) {
    const double u = std::clamp((k + 0.5) / cfg.upsample - 0.5, 0.0, n_ - 1.0);
    const int i0 = std::min(static_cast<int>(std::floor(u)), n_ - 2);
    interp_i0_[k] = i0;
    interp_w_[k] = u - i0;
  }

  // Ramp: the fine sample (a, b) of the subaperture gets the extra phase ramp_[a] + ramp_[b]
  // with ramp_[k] = 2 pi (c - s) k / M. Then FFT sample m holds the far field at
  // (m - c + s) FFT pixels: c = floor(M / 2) centres the spectrum (window contiguous from
  // m0 = c - floor(window / 2)), and the half pixel s = 1/2 (even window; s = 0 for an odd one)
  // puts the optical axis on the window centre, so window sample w (0..window-1) sits at
  // (w + 0.5 - window / 2) FFT pixels.
  const int c = m_ / 2;
  const double s = (window_ % 2 == 0) ? 0.5 : 0.0;
  m0_ = c - window_ / 2;
  ramp_.resize(pf_);
  for (int k = 0; k < pf_; ++k) ramp_[k] = 2.0 * kPi * (c - s) * k / m_;

  // Fine mask: the annulus at the fine sample centres, 1 or 0.
  const double r_out = 0.5 * tel.diameter_m;
  const double r_in = tel.obscuration * r_out;
  auto fine_coord = [&](int k) { return (k + 0.5 - 0.5 * nf) * dx_fine_m_; };
  const std::size_t per_sub = static_cast<std::size_t>(pf_) * pf_;
  mask_.assign(per_sub * nvalid_, 0.0);
  illum_.resize(nvalid_);
  for (int isa = 0; isa < nvalid_; ++isa) {
    const PupilGrid::Subap sa = pupil.valid_subaps()[isa];
    sub_row_.push_back(sa.row);
    sub_col_.push_back(sa.col);
    double* mk = mask_.data() + per_sub * isa;
    double lit = 0.0;
    for (int a = 0; a < pf_; ++a) {
      const double y = fine_coord(sa.row * pf_ + a);
      for (int b = 0; b < pf_; ++b) {
        const double r = std::hypot(fine_coord(sa.col * pf_ + b), y);
        mk[a * pf_ + b] = (r <= r_out && r >= r_in) ? 1.0 : 0.0;
        lit += mk[a * pf_ + b];
      }
    }
    illum_[isa] = lit / static_cast<double>(per_sub);
  }

  // Parseval: sum over the M x M FFT of |F|^2 = M^2 * (number of lit samples), so this scale
  // gives photons_per_subap * illuminated_fraction photons in the whole (uncropped) image.
  photon_scale_ = cfg.photons_per_subap / (static_cast<double>(per_sub) * m_ * m_);

  plan_ = std::make_shared<const FftPlan>(m_, pf_, window_, m0_);
}

double DiffractiveShwfs::illuminated_fraction(int isa) const {
  if (isa < 0 || isa >= nvalid_)
    throw std::out_of_range("DiffractiveShwfs: subaperture index " + std::to_string(isa) +
                            " not in [0, " + std::to_string(nvalid_) + ")");
  return illum_[isa];
}

void DiffractiveShwfs::check_opd(const Map2D& opd_nm) const {
  if (opd_nm.rows() != n_ || opd_nm.cols() != n_)
    throw std::invalid_argument("DiffractiveShwfs: OPD map is " + std::to_string(opd_nm.rows()) +
                                " x " + std::to_string(opd_nm.cols()) + ", the pupil grid is " +
                                std::to_string(n_) + " x " + std::to_string(n_));
}

void DiffractiveShwfs::expected_image(const Map2D& opd_nm, int isa, Workspace& ws,
                                      Map2D& image) const {
  const int fy0 = sub_row_[isa] * pf_;
  const int fx0 = sub_col_[isa] * pf_;

  // Bilinear OPD at the fine samples, as phase (rad), plus the centring ramp.
  bool in_range = true;
  for (int a = 0; a < pf_; ++a) {
    const double wy = interp_w_[fy0 + a];
    const double* r0 = opd_nm.data() + static_cast<std::ptrdiff_t>(interp_i0_[fy0 + a]) * n_;
    const double* r1 = r0 + n_;
    double* ph = ws.phase.data() + static_cast<std::ptrdiff_t>(a) * pf_;
    for (int b = 0; b < pf_; ++b) {
      const int ix = interp_i0_[fx0 + b];
      const double wx = interp_w_[fx0 + b];
      const double lo = r0[ix] + wx * (r0[ix + 1] - r0[ix]);
      const double hi = r1[ix] + wx * (r1[ix + 1] - r1[ix]);
      ph[b] = phase_per_nm_ * (lo + wy * (hi - lo)) + ramp_[a] + ramp_[b];
      in_range = in_range && std::fabs(ph[b]) <= detail::kMaxFastPhase;  // false for NaN too
    }
  }
  const int npf = pf_ * pf_;
  if (in_range) {
    detail::sincos_array(ws.phase.data(), ws.sn.data(), ws.cs.data(), npf);
  } else {
    for (int k = 0; k < npf; ++k) {
      if (!std::isfinite(ws.phase[k]))
        throw std::domain_error("DiffractiveShwfs: non-finite OPD in valid subaperture " +
                                std::to_string(isa));
      ws.sn[k] = std::sin(ws.phase[k]);
      ws.cs[k] = std::cos(ws.phase[k]);
    }
  }

  // Field in the first pf columns of the pf input rows (the padding stays zero).
  const double* mk = mask_.data() + static_cast<std::size_t>(npf) * isa;
  for (int a = 0; a < pf_; ++a) {
    fftw_complex* row = ws.in + static_cast<std::ptrdiff_t>(a) * m_;
    for (int b = 0; b < pf_; ++b) {
      const int k = a * pf_ + b;
      row[b][0] = mk[k] * ws.cs[k];
      row[b][1] = mk[k] * ws.sn[k];
    }
  }

  fftw_execute_dft(plan_->rows, ws.in, ws.tmp);
  fftw_execute_dft(plan_->cols, ws.tmp + m0_, ws.out + m0_);

  // Bin the window (rows and columns m0 .. m0 + window - 1) into npix x npix detector pixels.
  const int bin = cfg_.binning;
  const int npix = cfg_.npix;
  for (int jy = 0; jy < npix; ++jy) {
    double* det = image.data() + static_cast<std::ptrdiff_t>(jy) * npix;
    for (int jx = 0; jx < npix; ++jx) det[jx] = 0.0;
    for (int ty = 0; ty < bin; ++ty) {
      const fftw_complex* row =
          ws.out + static_cast<std::ptrdiff_t>(m0_ + jy * bin + ty) * m_ + m0_;
      for (int jx = 0; jx < npix; ++jx) {
        double acc = 0.0;
        for (int tx = 0; tx < bin; ++tx) {
          const fftw_complex& f = row[jx * bin + tx];
          acc += f[0] * f[0] + f[1] * f[1];
        }
        det[jx] += photon_scale_ * acc;
      }
    }
  }
}

void DiffractiveShwfs::measure(const Map2D& opd_nm, Rng* rng,
                               Eigen::Ref<Eigen::VectorXd> slopes_arcsec) const {
  check_opd(opd_nm);
  if (slopes_arcsec.size() != nslopes())
    throw std::invalid_argument("DiffractiveShwfs::measure: slope vector has " +
                                std::to_string(slopes_arcsec.size()) + " entries, expected " +
                                std::to_string(nslopes()));
  Workspace ws(m_, pf_);
  Map2D image(cfg_.npix, cfg_.npix);
  Map2D read(cfg_.npix, cfg_.npix);
  const std::size_t npix2 = static_cast<std::size_t>(cfg_.npix) * cfg_.npix;
  for (int isa = 0; isa < nvalid_; ++isa) {
    expected_image(opd_nm, isa, ws, image);
    if (rng != nullptr) {
      double* px = image.data();
      for (std::size_t i = 0; i < npix2; ++i) px[i] = static_cast<double>(rng->poisson(px[i]));
      if (cfg_.read_noise_e > 0.0) {
        rng->fill_normal(read.data(), npix2);
        const double* rd = read.data();
        for (std::size_t i = 0; i < npix2; ++i) px[i] += cfg_.read_noise_e * rd[i];
      }
    }
    const Eigen::Vector2d c = centroid(image, cfg_.threshold_fraction);
    slopes_arcsec[isa] = c.x() * actual_scale_arcsec_;
    slopes_arcsec[nvalid_ + isa] = c.y() * actual_scale_arcsec_;
  }
}

Map2D DiffractiveShwfs::subap_image(const Map2D& opd_nm, int isa) const {
  check_opd(opd_nm);
  if (isa < 0 || isa >= nvalid_)
    throw std::out_of_range("DiffractiveShwfs::subap_image: subaperture index " +
                            std::to_string(isa) + " not in [0, " + std::to_string(nvalid_) + ")");
  Workspace ws(m_, pf_);
  Map2D image(cfg_.npix, cfg_.npix);
  expected_image(opd_nm, isa, ws, image);
  return image;
}

Eigen::Vector2d DiffractiveShwfs::centroid(const Map2D& image, double threshold_fraction) {
  if (!(threshold_fraction >= 0.0 && threshold_fraction < 1.0))
    throw std::invalid_argument("DiffractiveShwfs::centroid: threshold_fraction must be in [0, 1)");
  if (image.size() == 0) throw std::invalid_argument("DiffractiveShwfs::centroid: empty image");
  const Eigen::Index ny = image.rows();
  const Eigen::Index nx = image.cols();
  const bool thresholded = threshold_fraction > 0.0;
  double t = 0.0;
  if (thresholded) {
    // A plain loop: Eigen's AVX-512 maxCoeff trips a GCC 12 -Wmaybe-uninitialized false positive.
    double peak = image(0, 0);
    for (Eigen::Index i = 1; i < image.size(); ++i) peak = std::max(peak, image.data()[i]);
    if (!(peak > 0.0)) return Eigen::Vector2d::Zero();
    t = threshold_fraction * peak;
  }
  double sum = 0.0;
  double sx = 0.0;
  double sy = 0.0;
  for (Eigen::Index iy = 0; iy < ny; ++iy) {
    const double y = static_cast<double>(iy) + 0.5 - 0.5 * static_cast<double>(ny);
    for (Eigen::Index ix = 0; ix < nx; ++ix) {
      double v = image(iy, ix);
      if (thresholded) {
        if (v < t) continue;
        v -= t;
      }
      const double x = static_cast<double>(ix) + 0.5 - 0.5 * static_cast<double>(nx);
      sum += v;
      sx += v * x;
      sy += v * y;
    }
  }
  if (!(sum > 0.0)) return Eigen::Vector2d::Zero();
  return Eigen::Vector2d(sx / sum, sy / sum);
}

}  // namespace carmen::sim
