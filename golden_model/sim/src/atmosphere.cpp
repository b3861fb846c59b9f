#include "carmen/sim/atmosphere.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

#include "fftw_planner.h"

namespace carmen::sim {

namespace {

// (24/5 Gamma(6/5))^(5/6): the constant behind 6.88 in D(r) = 6.88 (r/r0)^(5/3).
double kolmogorov_k() { return std::pow(24.0 / 5.0 * std::tgamma(6.0 / 5.0), 5.0 / 6.0); }

/// PSD prefactor: Gamma(11/6)^2 / (2 pi^(11/3)) * (24/5 Gamma(6/5))^(5/6) = 0.022896.
double psd_constant() {
  return std::pow(std::tgamma(11.0 / 6.0), 2) / (2.0 * std::pow(kPi, 11.0 / 3.0)) * kolmogorov_k();
}

/// Covariance prefactor: Gamma(11/6) / (2^(5/6) pi^(8/3)) * (24/5 Gamma(6/5))^(5/6).
double covariance_constant() {
  return std::tgamma(11.0 / 6.0) / (std::pow(2.0, 5.0 / 6.0) * std::pow(kPi, 8.0 / 3.0)) *
         kolmogorov_k();
}

/// Per-thread FFT buffer, grown on demand (fftw_malloc'd so its alignment matches the plan's).
struct FftBuffer {
  fftw_complex* data = nullptr;
  std::size_t capacity = 0;
  ~FftBuffer() { fftw_free(data); }
  fftw_complex* get(std::size_t n) {
    if (n > capacity) {
      fftw_free(data);
      data = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * n));
      if (data == nullptr) throw std::bad_alloc();
      capacity = n;
    }
    return data;
  }
};

}  // namespace

void validate(const AtmosphereConfig& atm) {
  if (!(atm.r0_m > 0.0) || !std::isfinite(atm.r0_m))
    throw std::invalid_argument("atmosphere.r0_m must be a positive number, got " +
                                std::to_string(atm.r0_m));
  if (!(atm.L0_m > 0.0))
    throw std::invalid_argument("atmosphere.L0_m must be a positive number, got " +
                                std::to_string(atm.L0_m));
  if (atm.layers.empty()) throw std::invalid_argument("atmosphere.layers must not be empty");
  double sum = 0.0;
  for (std::size_t i = 0; i < atm.layers.size(); ++i) {
    const auto& l = atm.layers[i];
    const std::string where = "atmosphere.layers[" + std::to_string(i) + "]";
    if (!(l.fraction >= 0.0 && l.fraction <= 1.0))
      throw std::invalid_argument(where + ".fraction must be in [0, 1], got " +
                                  std::to_string(l.fraction));
    if (!(l.altitude_m >= 0.0) || !std::isfinite(l.altitude_m))
      throw std::invalid_argument(where + ".altitude_m must be >= 0, got " +
                                  std::to_string(l.altitude_m));
    sum += l.fraction;
  }
  if (std::fabs(sum - 1.0) > 1e-6)
    throw std::invalid_argument("atmosphere.layers[*].fraction must sum to 1, got " +
                                std::to_string(sum));
}

double von_karman_psd(double f_per_m, double r0_m, double L0_m) {
  return psd_constant() * std::pow(r0_m, -5.0 / 3.0) *
         std::pow(f_per_m * f_per_m + 1.0 / (L0_m * L0_m), -11.0 / 6.0);
}

double von_karman_variance(double r0_m, double L0_m) {
  return covariance_constant() * std::pow(L0_m / r0_m, 5.0 / 3.0) * std::pow(2.0, -1.0 / 6.0) *
         std::tgamma(5.0 / 6.0);
}

double von_karman_structure_function(double r_m, double r0_m, double L0_m) {
  if (r_m <= 0.0) return 0.0;
  const double x = 2.0 * kPi * r_m / L0_m;
  const double cov = covariance_constant() * std::pow(L0_m / r0_m, 5.0 / 3.0) *
                     std::pow(x, 5.0 / 6.0) * std::cyl_bessel_k(5.0 / 6.0, x);
  return 2.0 * (von_karman_variance(r0_m, L0_m) - cov);
}

double von_karman_pupil_variance(double d_m, double eps, double r0_m, double L0_m) {
  // Midpoint rule in log f over [1e-9, 1e3] / D, 400 points per decade; below x = pi D f =
  // 1e-3 the filter is its series (1 + eps^2) x^2 / 4 (1 - A^2 cancels in double there).
  auto airy = [](double x) { return 2.0 * std::cyl_bessel_j(1.0, x) / x; };
  const double lo = std::log(1e-9 / d_m), hi = std::log(1e3 / d_m);
  const int steps = 12 * 400;
  const double h = (hi - lo) / steps;
  double sum = 0.0;
  for (int i = 0; i < steps; ++i) {
    const double f = std::exp(lo + (i + 0.5) * h);
    const double x = kPi * d_m * f;
    double filter;
    if (x < 1e-3) {
      filter = (1.0 + eps * eps) * x * x / 4.0;
    } else {
      const double a =
          (airy(x) - eps * eps * (eps > 0.0 ? airy(eps * x) : 0.0)) / (1.0 - eps * eps);
      filter = 1.0 - a * a;
    }
    sum += von_karman_psd(f, r0_m, L0_m) * filter * 2.0 * kPi * f * f * h;
  }
  return sum;
}

int fft_friendly_size(int n) {
  for (int m = std::max(n, 1);; ++m) {
    int r = m;
    for (int p : {2, 3, 5, 7})
      while (r % p == 0) r /= p;
    if (r == 1) return m;
  }
}

PhaseScreenGenerator::PhaseScreenGenerator(const ScreenConfig& cfg) : cfg_(cfg) {
  if (cfg.size < 4) throw std::invalid_argument("screen size must be >= 4");
  if (!(cfg.dx_m > 0.0)) throw std::invalid_argument("screen dx_m must be > 0");
  if (!(cfg.r0_m > 0.0)) throw std::invalid_argument("screen r0_m must be > 0");
  if (!(cfg.L0_m > 0.0)) throw std::invalid_argument("screen L0_m must be > 0");
  if (cfg.subharmonic_levels < 0 || cfg.subharmonic_levels > 8)
    throw std::invalid_argument("screen subharmonic_levels must be in [0, 8]");

  const int m = cfg.size;
  if (m < 2 * (2 * kRefinedRings + 1))
    throw std::invalid_argument("screen size too small for the low-frequency refinement");
  const double df = 1.0 / (m * cfg.dx_m);
  // The OPD (nm) of a 500 nm phase of 1 rad.
  const double nm_per_rad = kR0WavelengthNm / (2.0 * kPi);
  auto amplitude = [&](double fx, double fy, double cell) {
    return std::sqrt(von_karman_psd(std::hypot(fx, fy), cfg.r0_m, cfg.L0_m)) * cell * nm_per_rad;
  };
  const int refined = cfg.subharmonic_levels > 0 ? kRefinedRings : 0;
  amp_.resize(static_cast<Eigen::Index>(m) * m);
  for (int ky = 0; ky < m; ++ky) {
    const int fy_index = ky <= m / 2 ? ky : ky - m;
    for (int kx = 0; kx < m; ++kx) {
      const int fx_index = kx <= m / 2 ? kx : kx - m;
      const bool direct = std::abs(fx_index) <= refined && std::abs(fy_index) <= refined;
      amp_(ky * m + kx) = direct ? 0.0 : amplitude(fx_index * df, fy_index * df, df);
    }
  }
  // Level 1 covers the central (2R+1)^2 cells at df/3; each further level the centre cell of
  // the previous one at a third of its spacing.
  int total_k = 0;
  for (int level = 1; level <= cfg.subharmonic_levels; ++level)
    total_k += level == 1 ? 3 * (2 * refined + 1) : 3;
  ey_re_.resize(m, total_k);
  ey_im_.resize(m, total_k);
  ex_re_.resize(total_k, m);
  ex_im_.resize(total_k, m);
  for (int level = 1, offset = 0; level <= cfg.subharmonic_levels; ++level) {
    const int k = level == 1 ? 3 * (2 * refined + 1) : 3;
    const double w = df / std::pow(3.0, level);
    const int c = k / 2;
    LowLevel lv{Eigen::ArrayXXd::Zero(k, k), offset};
    for (int iy = 0; iy < k; ++iy)
      for (int ix = 0; ix < k; ++ix)
        if (iy != c || ix != c) lv.amp(iy, ix) = amplitude((ix - c) * w, (iy - c) * w, w);
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < m; ++j) {
        const double arg = 2.0 * kPi * (i - c) * w * (j + 0.5 - 0.5 * m) * cfg.dx_m;
        ey_re_(j, offset + i) = ex_re_(offset + i, j) = std::cos(arg);
        ey_im_(j, offset + i) = ex_im_(offset + i, j) = std::sin(arg);
      }
    low_.push_back(std::move(lv));
    offset += k;
  }

  std::lock_guard<std::mutex> lock(detail::fftw_planner_mutex());
  const std::size_t n = static_cast<std::size_t>(m) * m;
  fftw_complex* buf = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * n));
  fftw_complex* out = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * n));
  // FFTW_ESTIMATE: the plan is a pure function of the size, so the same seed gives the same
  // bits on every run (FFTW_MEASURE may pick different algorithms, hence different roundings).
  // Out of place: an in-place 2-D transform spends ~5% of a frame in FFTW's copies.
  plan_ = fftw_plan_dft_2d(m, m, buf, out, FFTW_BACKWARD, FFTW_ESTIMATE);
  fftw_free(buf);
  fftw_free(out);
  if (plan_ == nullptr) throw std::runtime_error("FFTW could not plan a screen FFT");
}

PhaseScreenGenerator::~PhaseScreenGenerator() {
  std::lock_guard<std::mutex> lock(detail::fftw_planner_mutex());
  fftw_destroy_plan(static_cast<fftw_plan>(plan_));
}

void PhaseScreenGenerator::generate_pair(Rng& rng, Map2D& a, Map2D& b) const {
  const int m = cfg_.size;
  const std::size_t n = static_cast<std::size_t>(m) * m;
  thread_local FftBuffer buffer, result;
  fftw_complex* c = buffer.get(n);
  fftw_complex* out = result.get(n);
  double* raw = reinterpret_cast<double*>(c);
  rng.fill_normal(raw, 2 * n);
  for (std::size_t k = 0; k < n; ++k) {
    raw[2 * k] *= amp_(k);
    raw[2 * k + 1] *= amp_(k);
  }
  fftw_execute_dft(static_cast<fftw_plan>(plan_), c, out);

  a.resize(m, m);
  b.resize(m, m);
  const double* res = reinterpret_cast<const double*>(out);
  for (std::size_t k = 0; k < n; ++k) {
    a.data()[k] = res[2 * k];
    b.data()[k] = res[2 * k + 1];
  }
  // Low frequencies: a + i b += sum_{ky,kx} c_{ky,kx} exp(i 2 pi (fy y + fx x)) over all
  // levels, = ey (m x K) * T with T = blockdiag(C_level) * ex (K x m), in real arithmetic.
  const Eigen::Index total_k = ex_re_.rows();
  Eigen::MatrixXd t_re(total_k, m), t_im(total_k, m);
  for (const LowLevel& lv : low_) {
    const Eigen::Index k = lv.amp.rows();
    Eigen::MatrixXd c_re(k, k), c_im(k, k);
    for (Eigen::Index iy = 0; iy < k; ++iy)
      for (Eigen::Index ix = 0; ix < k; ++ix) {
        double re, im;
        rng.normal_pair(re, im);
        c_re(iy, ix) = lv.amp(iy, ix) * re;
        c_im(iy, ix) = lv.amp(iy, ix) * im;
      }
    const auto exr = ex_re_.middleRows(lv.offset, k);
    const auto exi = ex_im_.middleRows(lv.offset, k);
    t_re.middleRows(lv.offset, k).noalias() = c_re * exr - c_im * exi;
    t_im.middleRows(lv.offset, k).noalias() = c_re * exi + c_im * exr;
  }
  // a and b are row-major (iy, ix): as column-major matrices they are the transposes.
  Eigen::Map<Eigen::MatrixXd> at(a.data(), m, m), bt(b.data(), m, m);
  at.noalias() += t_re.transpose() * ey_re_.transpose();
  at.noalias() -= t_im.transpose() * ey_im_.transpose();
  bt.noalias() += t_im.transpose() * ey_re_.transpose();
  bt.noalias() += t_re.transpose() * ey_im_.transpose();
}

}  // namespace carmen::sim
