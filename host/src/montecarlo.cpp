#include "carmen/host/montecarlo.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "carmen/host/simulate.h"
#include "carmen/sim/psf.h"
#include "parallel.h"

namespace carmen::host {

namespace {

/// One block of simulated frames: what every entry is run on and scored against.
struct Block {
  long first = 0, count = 0;
  Eigen::MatrixXf slopes;
  Eigen::MatrixXd truth;
  Eigen::VectorXd fit_nm2;
  std::vector<sim::Map2D> opd;  ///< the target OPD inside the pupil, for the PSF frames only
};

}  // namespace

struct MonteCarlo::Impl {
  Impl(const Scenario& sc, const McOptions& o)
      : opt(o),
        simulator(make_simulator(sc)),
        imager(simulator.pupil(), sc.psf),
        gram(simulator.zernike().gram()),
        threads(detail::resolve_threads(o.threads)) {}

  long psf_frames() const { return opt.psf_frames < 0 ? opt.frames : std::min(opt.psf_frames, opt.frames); }
  long first() const { return opt.first; }
  long end() const { return opt.count < 0 ? opt.frames : opt.first + opt.count; }

  /// Frames [first, first + count); the PSF frames among them keep their OPD when with_opd.
  Block simulate(long first, long count, bool with_opd) const {
    Block b;
    b.first = first;
    b.count = count;
    const int nm = simulator.nmodes();
    b.slopes.resize(simulator.nslopes(), count);
    b.truth.resize(nm, count);
    b.fit_nm2.resize(count);
    const long with_psf = with_opd ? std::clamp(psf_frames() - first, 0L, count) : 0L;
    b.opd.resize(static_cast<std::size_t>(with_psf));
    std::vector<sim::Frame> frames(static_cast<std::size_t>(threads));
    detail::parallel_for(count, threads, [&](int t, long k) {
      sim::Frame& f = frames[static_cast<std::size_t>(t)];
      simulator.simulate(0, opt.seed, static_cast<std::uint64_t>(first + k), f);
      b.slopes.col(k) = f.slopes_arcsec.cast<float>();
      b.truth.col(k) = f.zernikes_nm;
      b.fit_nm2(k) = f.target_wfe_nm2 - f.zernikes_nm.dot(gram * f.zernikes_nm);
      if (k < with_psf) b.opd[static_cast<std::size_t>(k)] = f.target_opd_nm * simulator.pupil().mask();
    });
    return b;
  }

  /// Adds one entry's scores of the block into `s` (thread t's share of its frames) and, if
  /// given, each frame's e2 into frame_e2 (indexed by frame: threads write disjoint elements).
  /// The PSFs are add_psfs'.
  void score(const Block& b, const Eigen::MatrixXd& est, int t, McSums& s,
             std::vector<double>* frame_e2) const {
    const long lo = b.count * t / threads, hi = b.count * (t + 1) / threads;
    for (long k = lo; k < hi; ++k) {
      const Eigen::VectorXd d = b.truth.col(k) - est.col(k);
      const double e2 = b.fit_nm2(k) + d.dot(gram * d);
      s.exact.var.add(e2);
      s.exact.var2.add(e2 * e2);
      for (Eigen::Index i = 0; i < d.size(); ++i)
        s.exact.mode[static_cast<std::size_t>(i)].add(d(i) * d(i));
      ++s.frames;
      if (frame_e2 != nullptr) (*frame_e2)[static_cast<std::size_t>(b.first + k - first())] = e2;
    }
  }

  /// An entry's estimates of the block's frames. A reconstructor sees the whole aligned block
  /// [b0, b1) that holds them, the frames outside this run's slice as zero slopes: a matrix
  /// product rounds a column otherwise in another shape or position, never with other values.
  /// Adds the long-exposure PSF of one entry's estimates of the block's PSF frames into `s`:
  /// `threads` frames imaged side by side, then their pixels added by the threads, each its own
  /// pixel range, so that there is one exact accumulator per entry, not one per thread.
  void add_psfs(const Block& b, const Eigen::MatrixXd& est, McSums& s) const {
    const long n = static_cast<long>(b.opd.size());
    std::vector<sim::Map2D> img(static_cast<std::size_t>(threads));
    for (long k0 = 0; k0 < n; k0 += threads) {
      const long m = std::min<long>(threads, n - k0);
      detail::parallel_for(m, threads, [&](int, long j) {
        const auto k = static_cast<std::size_t>(k0 + j);
        img[static_cast<std::size_t>(j)] =
            imager.psf(b.opd[k] - simulator.zernike().synthesize(est.col(k0 + j)));
      });
      const auto npix = static_cast<long>(img[0].size());
      if (s.exact.psf.empty()) {
        s.exact.psf_size = static_cast<int>(img[0].rows());
        s.exact.psf.resize(static_cast<std::size_t>(npix));
      }
      detail::parallel_for(threads, threads, [&](int t, long) {
        const long lo = npix * t / threads, hi = npix * (t + 1) / threads;
        for (long j = 0; j < m; ++j) {
          const double* px = img[static_cast<std::size_t>(j)].data();
          for (long i = lo; i < hi; ++i) s.exact.psf[static_cast<std::size_t>(i)].add(px[i]);
        }
      });
      s.psf_frames += m;
    }
  }

  Eigen::MatrixXd estimate(const McEntry& e, const Block& b, long b0, long b1) const {
    if (e.recon && b.first == b0 && b.count == b1 - b0)
      return e.recon->reconstruct(b.slopes).cast<double>();
    if (e.recon) {
      Eigen::MatrixXf padded = Eigen::MatrixXf::Zero(b.slopes.rows(), b1 - b0);
      padded.middleCols(b.first - b0, b.count) = b.slopes;
      return e.recon->reconstruct(padded).middleCols(b.first - b0, b.count).cast<double>();
    }
    if (e.name == "uncorrected") return Eigen::MatrixXd::Zero(b.truth.rows(), b.count);
    if (e.name == "ideal") return b.truth;
    throw std::invalid_argument("montecarlo: entry '" + e.name + "' has no reconstructor");
  }

  McOptions opt;
  sim::MoaoSimulator simulator;
  sim::PsfImager imager;
  Eigen::MatrixXd gram;
  int threads;
};

/// a += b element by element; an empty `a` takes b's size.
void add_exact(ExactSums& a, const ExactSums& b) {
  if (b.empty()) return;
  if (a.empty()) a.resize(b.size());
  if (a.size() != b.size()) throw std::logic_error("McSums::merge: sums of different sizes");
  for (std::size_t i = 0; i < a.size(); ++i) a[i].add(b[i]);
}

void McSums::merge(const McSums& o) {
  frames += o.frames;
  exact.var.add(o.exact.var);
  exact.var2.add(o.exact.var2);
  add_exact(exact.mode, o.exact.mode);
  add_exact(exact.psf, o.exact.psf);
  if (exact.psf_size == 0) exact.psf_size = o.exact.psf_size;
  psf_frames += o.psf_frames;
  frame_e2.insert(frame_e2.end(), o.frame_e2.begin(), o.frame_e2.end());
  round();
}

void McSums::round() {
  var_sum = exact.var.value();
  var_sum2 = exact.var2.value();
  mode_sum.resize(static_cast<Eigen::Index>(exact.mode.size()));
  for (std::size_t i = 0; i < exact.mode.size(); ++i)
    mode_sum(static_cast<Eigen::Index>(i)) = exact.mode[i].value();
  psf_sum.resize(exact.psf_size, exact.psf_size);
  for (std::size_t i = 0; i < exact.psf.size(); ++i) psf_sum.data()[i] = exact.psf[i].value();
}

Wfe wfe(const McSums& s) {
  const double n = static_cast<double>(s.frames);
  const double mean = s.var_sum / n;
  const double var_err = std::sqrt(std::max(0.0, s.var_sum2 / n - mean * mean) / (n - 1.0));
  Wfe w;
  w.nm = std::sqrt(mean);
  w.err_nm = var_err / (2.0 * w.nm);  // delta method: d sqrt(v) = dv / (2 sqrt(v))
  return w;
}

Wfe paired_difference(const McSums& a, const McSums& b) {
  if (a.frame_e2.size() != b.frame_e2.size() || a.frame_e2.empty() ||
      a.frame_e2.size() != static_cast<std::size_t>(a.frames) ||
      b.frame_e2.size() != static_cast<std::size_t>(b.frames))
    throw std::logic_error("paired_difference: both need every frame's error kept");
  // Copied into Eigen's aligned storage: a vectorised sum starts with scalar steps up to the
  // first aligned element, so over a std::vector's (16-byte aligned) data its rounding would
  // depend on where the allocator put it, and differ between a run and a merge of shards.
  const Eigen::VectorXd ea = Eigen::Map<const Eigen::VectorXd>(
      a.frame_e2.data(), static_cast<Eigen::Index>(a.frame_e2.size()));
  const Eigen::VectorXd eb = Eigen::Map<const Eigen::VectorXd>(
      b.frame_e2.data(), static_cast<Eigen::Index>(b.frame_e2.size()));
  return paired_difference(ea, eb);
}

Wfe paired_difference(const Eigen::Ref<const Eigen::VectorXd>& ea,
                      const Eigen::Ref<const Eigen::VectorXd>& eb) {
  const double wa = std::sqrt(ea.mean()), wb = std::sqrt(eb.mean());
  // The delta method: sqrt(mean A) - sqrt(mean B) varies to first order as the mean of
  // a_k / (2 wa) - b_k / (2 wb), whose frames are independent; paired, the frames' own variance
  // cancels in each term's difference. One reconstructor against itself: u = 0, 0 +- 0.
  const Eigen::VectorXd u = ea / (2.0 * wa) - eb / (2.0 * wb);
  const double n = static_cast<double>(u.size());
  const double sd = std::sqrt((u.array() - u.mean()).square().sum() / (n - 1.0));
  return {wa - wb, sd / std::sqrt(n)};
}

const McSums& McCase::at(const std::string& name) const {
  for (std::size_t k = 0; k < order.size(); ++k)
    if (order[k] == name) return sums[k];
  throw std::out_of_range("no reconstructor '" + name + "' in this case");
}

MonteCarlo::MonteCarlo(const Scenario& sc, const McOptions& opt) {
  if (sc.cases.size() != 1)
    throw ConfigError(sc.source + ": holds " + std::to_string(sc.cases.size()) +
                      " atmosphere cases; a Monte-Carlo case needs exactly one");
  if (opt.frames < 2) throw ConfigError("a Monte-Carlo case needs at least 2 frames");
  if (opt.first < 0 || opt.first >= opt.frames || opt.count == 0 || opt.count < -1 ||
      (opt.count > 0 && opt.first + opt.count > opt.frames))
    throw std::invalid_argument("montecarlo: frames [" + std::to_string(opt.first) + ", +" +
                                std::to_string(opt.count) + ") are not inside the run's " +
                                std::to_string(opt.frames));
  impl_ = std::make_unique<Impl>(sc, opt);
}

MonteCarlo::~MonteCarlo() = default;

int MonteCarlo::nslopes() const { return impl_->simulator.nslopes(); }
const sim::MoaoSimulator& MonteCarlo::simulator() const { return impl_->simulator; }
int MonteCarlo::nmodes() const { return impl_->simulator.nmodes(); }

McCase MonteCarlo::run(
    const std::vector<McEntry>& entries,
    const std::function<void(long, const std::vector<Eigen::MatrixXf>&)>& on_block) const {
  const Impl& m = *impl_;
  const std::size_t ne = entries.size();
  const long count = m.end() - m.first();
  // Per thread and entry, so that no sum is shared between threads.
  std::vector<std::vector<McSums>> part(static_cast<std::size_t>(m.threads),
                                        std::vector<McSums>(ne));
  for (auto& per_thread : part)
    for (McSums& s : per_thread)
      s.exact.mode.resize(static_cast<std::size_t>(m.simulator.nmodes()));
  std::vector<std::vector<double>> frame_e2(
      ne, std::vector<double>(m.opt.keep_frame_errors ? static_cast<std::size_t>(count) : 0));
  if (m.opt.progress) m.opt.progress(0, count);  // the clock of its rate starts here
  // The blocks of the whole run that hold this slice's frames.
  for (long b0 = m.first() / kBlockFrames * kBlockFrames; b0 < m.end(); b0 += kBlockFrames) {
    const long b1 = std::min(b0 + kBlockFrames, m.opt.frames);
    const long lo = std::max(b0, m.first()), hi = std::min(b1, m.end());
    const Block b = m.simulate(lo, hi - lo, true);
    std::vector<Eigen::MatrixXd> est(ne);
    for (std::size_t e = 0; e < ne; ++e) est[e] = m.estimate(entries[e], b, b0, b1);
    if (on_block) {
      std::vector<Eigen::MatrixXf> f(ne);
      for (std::size_t e = 0; e < ne; ++e) f[e] = est[e].cast<float>();
      on_block(lo, f);
    }
    detail::parallel_for(m.threads, m.threads, [&](int t, long) {
      for (std::size_t e = 0; e < ne; ++e)
        m.score(b, est[e], t, part[static_cast<std::size_t>(t)][e],
                m.opt.keep_frame_errors ? &frame_e2[e] : nullptr);
    });
    for (std::size_t e = 0; e < ne; ++e) m.add_psfs(b, est[e], part[0][e]);
    if (m.opt.progress) m.opt.progress(hi - m.first(), count);
  }
  McCase c;
  c.pixel_scale_arcsec = m.imager.pixel_scale_arcsec();
  c.wavelength_nm = m.imager.config().wavelength_nm;
  for (std::size_t e = 0; e < ne; ++e) {
    McSums total = part[0][e];
    for (std::size_t t = 1; t < part.size(); ++t) total.merge(part[t][e]);
    total.round();
    total.frame_e2 = std::move(frame_e2[e]);
    c.order.push_back(entries[e].name);
    c.sums.push_back(std::move(total));
  }
  return c;
}

McFrames MonteCarlo::frames() const {
  const Block b = impl_->simulate(impl_->first(), impl_->end() - impl_->first(), false);
  return {b.slopes, b.truth, b.fit_nm2};
}

Eigen::VectorXd MonteCarlo::residual_variance(const McFrames& f,
                                              const Eigen::MatrixXd& estimates) const {
  const Eigen::MatrixXd d = f.truth - estimates;
  return f.fit_nm2 + (impl_->gram * d).cwiseProduct(d).colwise().sum().transpose();
}

}  // namespace carmen::host
