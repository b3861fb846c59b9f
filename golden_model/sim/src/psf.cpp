#include "carmen/sim/psf.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

#include "fftw_planner.h"

namespace carmen::sim {

namespace {

struct FftwFree {
  void operator()(fftw_complex* p) const { fftw_free(p); }
};
using FftwBuffer = std::unique_ptr<fftw_complex[], FftwFree>;

FftwBuffer fftw_buffer(int count) {
  auto* p = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * count));
  if (p == nullptr) throw std::bad_alloc();
  return FftwBuffer(p);
}

void destroy_plan(fftw_plan plan) {
  if (plan == nullptr) return;
  std::lock_guard<std::mutex> lock(detail::fftw_planner_mutex());
  fftw_destroy_plan(plan);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// PsfImager

/// The 2-D transform is split into two batched, contiguous 1-D stages so that the
/// (1 - 1/padding) of rows that are all zero are never transformed and no stage is strided:
///   1. the n pupil rows (an n x size buffer, zero-padded beyond column n), in place;
///   2. blocks of `block` columns of the stage-1 result, transposed into a block x size buffer
///      (zero beyond n) and transformed in place, then squared straight into the image. The
///      block keeps stage 2's working set in L1/L2 instead of a size x size buffer (800 kB at
///      the default size, larger than L2 on the development machine).
/// Both are FFTW_FORWARD (exp(-i ...)) and planned with FFTW_ESTIMATE, so results are
/// bit-reproducible from run to run (FFTW_MEASURE picks algorithms by timing, which changes
/// the rounding); for these contiguous batches MEASURE gained under 10%. A strided column
/// stage was 2-3x slower under ESTIMATE, and letting FFTW write the transpose itself (output
/// stride = size) doubled the time at power-of-two sizes through cache-set conflicts.
struct PsfImager::Plans {
  fftw_plan rows = nullptr;  ///< stage 1: n transforms of length size, contiguous
  fftw_plan cols = nullptr;  ///< stage 2: `block` transforms of length size, contiguous
  Plans() = default;
  Plans(const Plans&) = delete;
  Plans& operator=(const Plans&) = delete;
  ~Plans() {
    destroy_plan(rows);
    destroy_plan(cols);
  }
};

PsfImager::PsfImager(const PupilGrid& pupil, const PsfConfig& cfg) : cfg_(cfg), n_(pupil.n()) {
  if (cfg.padding < 2)
    throw std::invalid_argument("PsfConfig.padding must be >= 2 (Nyquist sampling), got " +
                                std::to_string(cfg.padding));
  if (!(cfg.wavelength_nm > 0.0) || !std::isfinite(cfg.wavelength_nm))
    throw std::invalid_argument("PsfConfig.wavelength_nm must be > 0, got " +
                                std::to_string(cfg.wavelength_nm));
  size_ = cfg.padding * n_;
  pixel_scale_arcsec_ =
      cfg.wavelength_nm * 1e-9 / (cfg.padding * pupil.diameter_m()) * kRadToArcsec;

  const Map2D& mask = pupil.mask();
  double amplitude_sum = 0.0;
  for (int iy = 0; iy < n_; ++iy)
    for (int ix = 0; ix < n_; ++ix) {
      if (mask(iy, ix) == 0.0) continue;
      pupil_index_.push_back(iy * n_ + ix);
      buffer_index_.push_back(iy * size_ + ix);  // row iy of the n x size stage-1 buffer
      amplitude_.push_back(mask(iy, ix));
      amplitude_sum += mask(iy, ix);
    }
  if (!(amplitude_sum > 0.0)) throw std::invalid_argument("PsfImager: the pupil mask is empty");
  // The diffraction-limited field's transform peaks at zero frequency at sum(A): normalise by
  // its square so that the diffraction-limited peak is 1.
  norm_ = 1.0 / (amplitude_sum * amplitude_sum);

  // Stage-2 block: the largest divisor of size not above kMaxBlock (size = padding * n has
  // the divisor padding >= 2, so blocks are never single rows unless size is tiny).
  constexpr int kMaxBlock = 16;
  block_ = 1;
  for (int b = 2; b <= std::min(kMaxBlock, size_); ++b)
    if (size_ % b == 0) block_ = b;

  auto plans = std::make_shared<Plans>();
  // Planning arrays only fix the alignment: FFTW_ESTIMATE does not touch them, and every call
  // executes on its own fftw_malloc'd (equally aligned) buffers.
  FftwBuffer pupil_rows = fftw_buffer(n_ * size_);
  FftwBuffer focal = fftw_buffer(block_ * size_);
  {
    std::lock_guard<std::mutex> lock(detail::fftw_planner_mutex());
    const int len[1] = {size_};
    plans->rows =
        fftw_plan_many_dft(1, len, n_, pupil_rows.get(), nullptr, 1, size_, pupil_rows.get(),
                           nullptr, 1, size_, FFTW_FORWARD, FFTW_ESTIMATE);
    plans->cols = fftw_plan_many_dft(1, len, block_, focal.get(), nullptr, 1, size_, focal.get(),
                                     nullptr, 1, size_, FFTW_FORWARD, FFTW_ESTIMATE);
  }
  if (plans->rows == nullptr || plans->cols == nullptr)
    throw std::runtime_error("PsfImager: FFTW could not plan a " + std::to_string(size_) +
                             "-point transform");
  plans_ = std::move(plans);
}

Map2D PsfImager::psf(const Map2D& opd_nm) const {
  Map2D out(size_, size_);
  image(opd_nm, out, false);
  return out;
}

void PsfImager::accumulate(const Map2D& opd_nm, Map2D& sum) const {
  if (sum.size() == 0) sum = Map2D::Zero(size_, size_);
  if (sum.rows() != size_ || sum.cols() != size_)
    throw std::invalid_argument("PsfImager::accumulate: sum is " + std::to_string(sum.rows()) +
                                "x" + std::to_string(sum.cols()) + ", images are " +
                                std::to_string(size_) + "x" + std::to_string(size_));
  image(opd_nm, sum, true);
}

void PsfImager::image(const Map2D& opd_nm, Map2D& out, bool add) const {
  if (opd_nm.rows() != n_ || opd_nm.cols() != n_)
    throw std::invalid_argument("PsfImager: OPD map is " + std::to_string(opd_nm.rows()) + "x" +
                                std::to_string(opd_nm.cols()) + ", pupil is " + std::to_string(n_) +
                                "x" + std::to_string(n_));
  // Stage 1: the pupil field, row by row, zero-padded to size columns.
  FftwBuffer rows = fftw_buffer(n_ * size_);
  std::fill_n(&rows[0][0], 2 * static_cast<std::size_t>(n_) * size_, 0.0);
  const double k_rad_per_nm = 2.0 * kPi / cfg_.wavelength_nm;
  const double* opd = opd_nm.data();
  for (std::size_t i = 0; i < pupil_index_.size(); ++i) {
    const double phase = k_rad_per_nm * opd[pupil_index_[i]];
    rows[buffer_index_[i]][0] = amplitude_[i] * std::cos(phase);
    rows[buffer_index_[i]][1] = amplitude_[i] * std::sin(phase);
  }
  fftw_execute_dft(plans_->rows, rows.get(), rows.get());

  // Stage 2, block by block of image columns. The fftshift: image pixel p holds frequency
  // index (p - size/2) mod size, so zero frequency (the optical axis) lands on pixel size/2
  // for even and odd sizes; with h = size/2 and lead = size - h, pixels [0, h) come from
  // indices [lead, size) and pixels [h, size) from [0, lead).
  const int h = size_ / 2;
  const int lead = size_ - h;
  FftwBuffer focal = fftw_buffer(block_ * size_);
  double* img = out.data();
  for (int px0 = 0; px0 < size_; px0 += block_) {
    // focal[b][iy] = rows[iy][kx(px0 + b)], zero-padded in iy to size.
    for (int b = 0; b < block_; ++b) {
      const int px = px0 + b;
      const int kx = px < h ? px + lead : px - h;
      fftw_complex* dst = focal.get() + static_cast<std::ptrdiff_t>(b) * size_;
      for (int iy = 0; iy < n_; ++iy) {
        dst[iy][0] = rows[iy * size_ + kx][0];
        dst[iy][1] = rows[iy * size_ + kx][1];
      }
      std::fill_n(&dst[n_][0], 2 * static_cast<std::size_t>(size_ - n_), 0.0);
    }
    fftw_execute_dft(plans_->cols, focal.get(), focal.get());  // focal[b][ky] = F(ky, kx)
    for (int py = 0; py < size_; ++py) {
      const int ky = py < h ? py + lead : py - h;
      double* dst = img + static_cast<std::ptrdiff_t>(py) * size_ + px0;
      for (int b = 0; b < block_; ++b) {
        const double* f = focal[b * size_ + ky];
        const double v = norm_ * (f[0] * f[0] + f[1] * f[1]);
        dst[b] = add ? dst[b] + v : v;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Metrics

namespace {

/// The image's band-limited interpolant, azimuthally reduced about the axis pixel c:
///   I(x) = sum_k C_k exp(i 2 pi k.(x - c) / N),  C_k = DFT(I)_k exp(i 2 pi k.c / N) / N^2,
/// with k in the symmetric range. Terms with equal |k|^2 are summed into one group (value g,
/// angular wavenumber q = 2 pi |k| / N per pixel), since the azimuthal average of a plane
/// wave is J0(q r) and its integral over a disc of radius r is 2 pi r J1(q r) / q.
class RadialSpectrum {
 public:
  RadialSpectrum(const Map2D& image, int c) {
    const int size = static_cast<int>(image.rows());
    FftwBuffer buf = fftw_buffer(size * size);
    for (int i = 0; i < size * size; ++i) {
      buf[i][0] = image.data()[i];
      buf[i][1] = 0.0;
    }
    fftw_plan plan;
    {
      std::lock_guard<std::mutex> lock(detail::fftw_planner_mutex());
      plan = fftw_plan_dft_2d(size, size, buf.get(), buf.get(), FFTW_FORWARD, FFTW_ESTIMATE);
    }
    if (plan == nullptr) throw std::runtime_error("measure_psf: FFTW could not plan the image");
    fftw_execute(plan);
    destroy_plan(plan);

    const int h = size / 2;
    const int dmax = 2 * h * h;
    std::vector<double> group(static_cast<std::size_t>(dmax) + 1, 0.0);
    std::vector<char> used(group.size(), 0);
    const double inv_n2 = 1.0 / (static_cast<double>(size) * size);
    for (int iy = 0; iy < size; ++iy) {
      const int ky = iy <= h ? iy : size - iy;  // |signed frequency|; index h is Nyquist
      for (int ix = 0; ix < size; ++ix) {
        const int kx = ix <= h ? ix : size - ix;
        // exp(i 2 pi k.c / N) with the phase reduced mod N exactly in integers.
        const long turn = (static_cast<long>(ix) * c + static_cast<long>(iy) * c) % size;
        const double angle = 2.0 * kPi * static_cast<double>(turn) / size;
        const fftw_complex& f = buf[iy * size + ix];
        const int d = kx * kx + ky * ky;
        group[d] += (f[0] * std::cos(angle) - f[1] * std::sin(angle)) * inv_n2;
        used[d] = 1;
      }
    }
    // Drop groups below 1e-12 of the mean (group 0): their sum is < 1e-12 * N^2/8 * mean,
    // i.e. < 1.3e-13 of the total energy, and is mostly FFT rounding noise anyway.
    const double floor = 1e-12 * std::abs(group[0]);
    for (int d = 0; d <= dmax; ++d) {
      if (!used[d] || (d > 0 && std::abs(group[d]) < floor)) continue;
      q_.push_back(2.0 * kPi * std::sqrt(static_cast<double>(d)) / size);
      g_.push_back(group[d]);
    }
  }

  /// Azimuthal average of the interpolant at radius r (pixels).
  double profile(double r) const {
    double s = 0.0;
    for (std::size_t i = 0; i < q_.size(); ++i)
      s += g_[i] * (q_[i] == 0.0 ? 1.0 : std::cyl_bessel_j(0.0, q_[i] * r));
    return s;
  }

  /// Integral of the interpolant over the disc of radius r (pixels) about the axis, in image
  /// units times pixel area; equals the image sum as r covers the whole period.
  double energy(double r) const {
    double s = 0.0;
    for (std::size_t i = 0; i < q_.size(); ++i)
      s += g_[i] *
           (q_[i] == 0.0 ? kPi * r * r : 2.0 * kPi * r * std::cyl_bessel_j(1.0, q_[i] * r) / q_[i]);
    return s;
  }

 private:
  std::vector<double> q_;  ///< angular wavenumber per pixel of each |k| group
  std::vector<double> g_;  ///< summed, axis-referred spectrum of the group
};

/// Root of f in [lo, hi] where f(lo) and f(hi) have opposite signs: false position with the
/// Illinois modification (superlinear on smooth f, never leaves the bracket), to tol.
template <typename F>
double solve_bracketed(F f, double lo, double hi, double flo, double fhi, double tol) {
  int stale = 0;  // +1: lo kept twice in a row, -1: hi kept twice in a row
  for (int iter = 0; iter < 200 && hi - lo > tol; ++iter) {
    double x = (lo * fhi - hi * flo) / (fhi - flo);
    if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
    const double fx = f(x);
    if (fx == 0.0) return x;
    if ((fx < 0.0) == (flo < 0.0)) {
      lo = x;
      flo = fx;
      if (stale == -1) fhi *= 0.5;
      stale = -1;
    } else {
      hi = x;
      fhi = fx;
      if (stale == 1) flo *= 0.5;
      stale = 1;
    }
  }
  return 0.5 * (lo + hi);
}

/// Radius (pixels) in [0, rmax] where f changes sign, starting the search from [lo, hi] and
/// widening it in half-pixel steps; NaN if f keeps its sign at rmax. f(0) must be >= 0 for
/// decreasing f (or <= 0 for increasing f): the caller passes sign = +1 or -1 accordingly.
template <typename F>
double find_radius(F f, double lo, double hi, double rmax, double sign) {
  constexpr double kStepPx = 0.5;
  constexpr double kTolPx = 1e-6;
  lo = std::clamp(lo, 0.0, rmax);
  hi = std::clamp(hi, lo, rmax);
  double flo = sign * f(lo);
  while (flo < 0.0 && lo > 0.0) {
    lo = std::max(0.0, lo - kStepPx);
    flo = sign * f(lo);
  }
  if (flo < 0.0) return std::numeric_limits<double>::quiet_NaN();
  double fhi = sign * f(hi);
  while (fhi >= 0.0 && hi < rmax) {
    hi = std::min(rmax, hi + kStepPx);
    fhi = sign * f(hi);
  }
  if (fhi >= 0.0) return std::numeric_limits<double>::quiet_NaN();
  return solve_bracketed([&](double r) { return sign * f(r); }, lo, hi, flo, fhi, kTolPx);
}

}  // namespace

PsfMetrics measure_psf(const Map2D& psf, double pixel_scale_arcsec) {
  if (psf.size() == 0 || psf.rows() != psf.cols())
    throw std::invalid_argument("measure_psf: the image must be square and non-empty, got " +
                                std::to_string(psf.rows()) + "x" + std::to_string(psf.cols()));
  if (!(pixel_scale_arcsec > 0.0))
    throw std::invalid_argument("measure_psf: pixel_scale_arcsec must be > 0");
  const double total = psf.sum();
  if (!(total > 0.0) || !std::isfinite(total))
    throw std::invalid_argument("measure_psf: the image total must be finite and > 0");

  const int size = static_cast<int>(psf.rows());
  const int c = size / 2;         // optical axis pixel, both axes
  const int rmax = size - 1 - c;  // largest circle about c inside the image (pixels)

  PsfMetrics m;
  m.strehl = psf.maxCoeff();

  // Pixel-domain 1-pixel bins: the display profile, and brackets for the exact solves.
  const int nbin = static_cast<int>(std::ceil(std::sqrt(2.0) * (c + 1))) + 1;
  std::vector<double> bin_sum(nbin, 0.0);
  std::vector<int> bin_count(nbin, 0);
  for (int iy = 0; iy < size; ++iy)
    for (int ix = 0; ix < size; ++ix) {
      const int b = static_cast<int>(std::floor(std::hypot(ix - c, iy - c) + 0.5));
      bin_sum[b] += psf(iy, ix);
      ++bin_count[b];
    }
  m.radius_arcsec.resize(rmax + 1);
  m.profile.resize(rmax + 1);
  for (int b = 0; b <= rmax; ++b) {
    m.radius_arcsec(b) = b * pixel_scale_arcsec;
    m.profile(b) = bin_sum[b] / bin_count[b];
  }

  const RadialSpectrum spectrum(psf, c);

  // FWHM: first radius where the azimuthal average drops to half its central value.
  m.fwhm_arcsec = std::numeric_limits<double>::quiet_NaN();
  const double half = 0.5 * spectrum.profile(0.0);
  if (half > 0.0) {
    int b = 1;
    while (b < rmax && m.profile(b) >= half) ++b;
    const double r =
        find_radius([&](double x) { return spectrum.profile(x) - half; }, b - 1.0, b, rmax, 1.0);
    m.fwhm_arcsec = 2.0 * r * pixel_scale_arcsec;
  }

  // e50d: radius whose disc holds half the image total.
  double cumulative = 0.0;
  int b50 = 0;
  for (; b50 < nbin; ++b50) {
    cumulative += bin_sum[b50];
    if (cumulative >= 0.5 * total) break;
  }
  const double r50 = find_radius([&](double x) { return spectrum.energy(x) - 0.5 * total; },
                                 b50 - 1.0, b50 + 1.0, rmax, -1.0);
  m.e50d_arcsec = 2.0 * r50 * pixel_scale_arcsec;
  return m;
}

double rms_nm(const Map2D& opd_nm, const Map2D& mask) {
  if (opd_nm.rows() != mask.rows() || opd_nm.cols() != mask.cols())
    throw std::invalid_argument("rms_nm: OPD map and mask differ in shape");
  double sum = 0.0;
  Eigen::Index count = 0;
  for (Eigen::Index i = 0; i < opd_nm.size(); ++i)
    if (mask.data()[i] != 0.0) {
      sum += opd_nm.data()[i];
      ++count;
    }
  if (count == 0) throw std::invalid_argument("rms_nm: the mask is empty");
  const double mean = sum / static_cast<double>(count);
  double sum2 = 0.0;
  for (Eigen::Index i = 0; i < opd_nm.size(); ++i)
    if (mask.data()[i] != 0.0) sum2 += (opd_nm.data()[i] - mean) * (opd_nm.data()[i] - mean);
  return std::sqrt(sum2 / static_cast<double>(count));
}

}  // namespace carmen::sim
