#include "stress_frames.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "carmen/quant/rom.h"

namespace carmen::testbench::stress {
namespace {

using quant::QuantizedNetwork;
using quant::RawMatrix;

constexpr std::array<const char*, kKinds> kNames = {
    "gauss",          "uniform_raw", "pattern",         "beyond_full_scale",
    "input_boundary", "act_in_edge", "act_in_overflow", "output_overflow"};

/// Steered frames start from mild slopes (this fraction of full scale): nothing else saturates.
constexpr double kSteerBase = 1.0 / 50;
/// Attempts at a steered frame before an ordinary one takes its place (counted as a miss).
constexpr int kSteerAttempts = 3;
/// The last LSBs of a steered sum: moves of up to kPairMoves LSBs of pairs among the kPairInputs
/// inputs of the smallest weights.
constexpr std::int64_t kPairMoves = 256;
constexpr int kPairInputs = 8;
/// How far output pairs look along a direction (inputs mostly at their limits there), and how
/// many frames they try for each end (one with no Zernike over the output, one with).
constexpr double kFar = 8.0;
constexpr int kPairAttempts = 64;
constexpr int kCalmFrames = 16, kCalmTries = 4096;

std::uint64_t below(sim::Rng& rng, std::uint64_t n) { return rng() % n; }

std::int64_t clamp_input(const QuantizedNetwork& q, std::int64_t v) {
  return std::clamp(v, q.precision.input.raw_min(), q.precision.input.raw_max());
}

/// Slopes (arcsec) into input raws, counting the slopes the input format clipped.
long quantize_column(const QuantizedNetwork& q, const Eigen::MatrixXf& slopes, std::int64_t* x) {
  quant::Counters c;
  const RawMatrix raw = quant::quantize_inputs(q, slopes, &c);
  std::copy(raw.data(), raw.data() + raw.size(), x);
  return c.input;
}

long gauss(const QuantizedNetwork& q, sim::Rng& rng, double scale, std::int64_t* x) {
  const Eigen::Index n = q.n_in();
  const double sigma = scale * quant::to_double(q.precision.input.raw_max(), q.precision.input);
  Eigen::MatrixXf s(n, 1);
  for (Eigen::Index i = 0; i < n; ++i) s(i, 0) = static_cast<float>(sigma * rng.normal());
  return quantize_column(q, s, x);
}

long gauss_any_scale(const QuantizedNetwork& q, sim::Rng& rng, std::int64_t* x) {
  static constexpr double kScales[] = {1.0 / 200, 1.0 / 50, 1.0 / 15, 1.0 / 4, 1.0, 4.0};
  return gauss(q, rng, kScales[below(rng, std::size(kScales))], x);
}

void uniform_raw(const QuantizedNetwork& q, sim::Rng& rng, std::int64_t* x) {
  const quant::Format& f = q.precision.input;
  const auto span = static_cast<std::uint64_t>(f.raw_max() - f.raw_min()) + 1;
  for (int i = 0; i < q.n_in(); ++i)
    x[i] = f.raw_min() + static_cast<std::int64_t>(below(rng, span));
}

/// Full scale, zero and alternating signs, in the input's raw words: all at the maximum, the
/// minimum or zero, alternating maximum and minimum (either first), one slope at the maximum or
/// the minimum and the rest zero, or alternating at a random magnitude.
void pattern(const QuantizedNetwork& q, sim::Rng& rng, std::int64_t* x) {
  const std::int64_t hi = q.precision.input.raw_max(), lo = q.precision.input.raw_min();
  const int n = q.n_in();
  const auto pick = static_cast<std::size_t>(below(rng, 8));
  const auto at = static_cast<int>(below(rng, static_cast<std::uint64_t>(n)));
  const std::int64_t mag =
      1 + static_cast<std::int64_t>(below(rng, static_cast<std::uint64_t>(hi)));
  for (int i = 0; i < n; ++i) {
    const bool odd = i % 2 != 0, one = i == at;
    const std::int64_t v[] = {
        hi, lo, 0, odd ? lo : hi, odd ? hi : lo, one ? hi : 0, one ? lo : 0, odd ? -mag : mag};
    x[i] = v[pick];
  }
}

long beyond_full_scale(const QuantizedNetwork& q, sim::Rng& rng, std::int64_t* x) {
  const double fs = quant::to_double(q.precision.input.raw_max(), q.precision.input);
  Eigen::MatrixXf s(q.n_in(), 1);
  for (int i = 0; i < q.n_in(); ++i)
    s(i, 0) = static_cast<float>((rng.uniform() < 0.5 ? -fs : fs) * (1.0 + 99.0 * rng.uniform()));
  return quantize_column(q, s, x);
}

/// Slopes on the input format's rounding ties (k + 1/2 LSB) and at its saturation thresholds:
/// the limits, half an LSB beyond them (a tie that rounds out) and one LSB beyond.
long input_boundary(const QuantizedNetwork& q, sim::Rng& rng, std::int64_t* x) {
  const quant::Format& f = q.precision.input;
  const double lsb = f.lsb(), hi = static_cast<double>(f.raw_max());
  const double lo = static_cast<double>(f.raw_min());
  const double edges[] = {hi, hi + 0.5, hi + 1.0, lo, lo - 0.5, lo - 1.0, 0.5, -0.5};
  const auto span = static_cast<std::uint64_t>(f.raw_max() - f.raw_min());
  Eigen::MatrixXf s(q.n_in(), 1);
  for (int i = 0; i < q.n_in(); ++i) {
    const double v = rng.uniform() < 0.5 ? edges[below(rng, std::size(edges))]
                                         : lo + static_cast<double>(below(rng, span)) + 0.5;
    s(i, 0) = static_cast<float>(v * lsb);  // exact: input formats are narrower than a float
  }
  return quantize_column(q, s, x);
}

/// Layer 1's sum for neuron j as the contract defines it (docs/datapath.md): for steering a
/// frame only; every steered frame is checked against the oracle (check_steered).
std::int64_t layer1_sum(const QuantizedNetwork& q, int j, const std::int64_t* x) {
  std::int64_t acc = q.b1_raw(j);
  for (int i = 0; i < q.n_in(); ++i) acc += (q.w1(j, i) * x[i]) >> q.acc1_drop;
  return acc;
}

/// The generator's layer-1 sums against the oracle on a steered frame: a disagreement is a bench
/// bug.
void check_steered(const QuantizedNetwork& q, const std::int64_t* x) {
  std::vector<std::int64_t> h(static_cast<std::size_t>(q.n_hidden()));
  std::vector<std::int64_t> z(static_cast<std::size_t>(q.n_out()));
  quant::reference_frame(q, x, z.data(), nullptr, h.data());
  for (int j = 0; j < q.n_hidden(); ++j) {
    const std::int64_t u =
        quant::convert(layer1_sum(q, j, x), q.acc1.frac_bits(), q.precision.act_in);
    if (quant::sigmoid_raw(q, u) != h[static_cast<std::size_t>(j)])
      throw std::logic_error("stress frames: the steering sum of neuron " + std::to_string(j) +
                             " disagrees with quant::reference_frame");
  }
}

/// Whether some Zernike of frame x overflows the output format (the oracle says).
bool output_overflows(const QuantizedNetwork& q, const std::int64_t* x) {
  std::vector<std::int64_t> z(static_cast<std::size_t>(q.n_out()));
  quant::Counters c;
  quant::reference_frame(q, x, z.data(), &c);
  return c.output > 0;
}

/// Moves the inputs of x (raws, kept in range) until neuron j's layer-1 sum is exactly
/// `target`: all inputs along their weights' signs, then each input by what it can do, largest
/// weight first, then the last LSBs by pairs of inputs of small weights (pair_search). Returns
/// whether the sum is the target.
class Steer {
 public:
  Steer(const QuantizedNetwork& q, int j, std::int64_t* x)
      : q_(q), j_(j), x_(x), acc_(layer1_sum(q, j, x)) {}

  bool to(std::int64_t target) {
    const double unit = std::ldexp(1.0, -q_.acc1_drop);  // a product's weight in the sum
    double total = 0.0;
    for (int i = 0; i < q_.n_in(); ++i) total += std::abs(static_cast<double>(w(i))) * unit;
    if (total == 0.0) return acc_ == target;
    const auto step = std::llround(static_cast<double>(target - acc_) / total);
    for (int i = 0; i < q_.n_in(); ++i) set(i, x_[i] + (w(i) < 0 ? -step : step));
    std::vector<int> order(static_cast<std::size_t>(q_.n_in()));
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return mag(a) > mag(b); });
    for (int pass = 0; pass < 2; ++pass)
      for (int i : order)
        if (acc_ != target && w(i) != 0)
          set(i, x_[i] + std::llround(static_cast<double>(target - acc_) /
                                      (static_cast<double>(w(i)) * unit)));
    if (acc_ != target) pair_search(order, target);
    return layer1_sum(q_, j_, x_) == target;
  }

 private:
  std::int64_t w(int i) const { return q_.w1(j_, i); }
  std::int64_t mag(int i) const { return std::abs(w(i)); }
  std::int64_t term(int i, std::int64_t v) const { return (w(i) * v) >> q_.acc1_drop; }
  void set(int i, std::int64_t v) {
    v = clamp_input(q_, v);
    acc_ += term(i, v) - term(i, x_[i]);
    x_[i] = v;
  }
  /// The last LSBs: input a (of the smallest weights) moved by p in [-kPairMoves, kPairMoves],
  /// input b by the q (one of three) that comes closest, until the sum is the target.
  void pair_search(const std::vector<int>& order, std::int64_t target) {
    const double unit = std::ldexp(1.0, -q_.acc1_drop);
    int tried_a = 0;
    for (auto a = order.rbegin(); a != order.rend() && tried_a < kPairInputs; ++a) {
      if (mag(*a) == 0) continue;
      ++tried_a;
      const std::int64_t xa = x_[*a];
      int tried_b = 0;
      for (auto b = a + 1; b != order.rend() && tried_b < kPairInputs; ++b, ++tried_b) {
        const std::int64_t xb = x_[*b];
        for (std::int64_t p = -kPairMoves; p <= kPairMoves; ++p) {
          set(*a, xa + p);
          const auto q0 = std::llround(static_cast<double>(target - acc_) /
                                       (static_cast<double>(w(*b)) * unit));
          for (std::int64_t q = q0 - 1; q <= q0 + 1 && acc_ != target; ++q) set(*b, xb + q);
          if (acc_ == target) return;
          set(*b, xb);
        }
        set(*a, xa);
      }
    }
  }

  const QuantizedNetwork& q_;
  int j_;
  std::int64_t* x_;
  std::int64_t acc_;
};

/// A target for neuron j's layer-1 sum on an act_in edge, within [-reach, reach]: the sum of an
/// act_in value where the activation steps (sigmoid_raw(u) != sigmoid_raw(u - 1)) or of the
/// value below it, or a rounding tie of the narrowing (or one off it), half and half; a tie
/// where no step is left above the value drawn.
std::int64_t edge_target(const QuantizedNetwork& q, sim::Rng& rng, int shift, std::int64_t reach) {
  const quant::Format& a = q.precision.act_in;
  const std::int64_t unit = std::int64_t{1} << shift;  // a sum's LSBs in one act_in LSB
  const std::int64_t u_hi = std::max<std::int64_t>(0, std::min(a.raw_max(), reach / unit - 1));
  const std::int64_t u_lo = std::max(a.raw_min(), -u_hi);
  const std::int64_t u =
      u_lo + static_cast<std::int64_t>(below(rng, static_cast<std::uint64_t>(u_hi - u_lo) + 1));
  if (shift == 0 || rng.uniform() < 0.5) {
    for (std::int64_t v = u; v <= u_hi; ++v)
      if (quant::sigmoid_raw(q, v) != quant::sigmoid_raw(q, v - 1))
        return (v - static_cast<std::int64_t>(below(rng, 2))) * unit;
  }
  static constexpr std::int64_t kOff[] = {-1, 0, 0, 1};
  return u * unit + unit / 2 + (shift > 0 ? kOff[below(rng, std::size(kOff))] : 0);
}

/// Picks a neuron whose sum can reach `need` (in magnitude) comfortably; -1 if none can.
int neuron_reaching(const std::vector<std::int64_t>& reach, sim::Rng& rng, std::int64_t need) {
  const auto n = static_cast<std::uint64_t>(reach.size());
  for (std::uint64_t tries = 0; tries < 4 * n; ++tries) {
    const auto j = static_cast<int>(below(rng, n));
    if (reach[static_cast<std::size_t>(j)] >= need + need / 4) return j;
  }
  return -1;
}

/// Where reference_batch on frames [first, ...) differs from the oracle: the first word in hex
/// (frame, kind, mode), or the saturation counts; "" if nowhere.
std::string batch_difference(const QuantizedNetwork& q, const Block& b, const Expected& e,
                             long first, const RawMatrix& got, const quant::Counters& batch,
                             const quant::Counters& oracle) {
  const int width = q.precision.output.width;
  for (Eigen::Index f = 0; f < got.cols(); ++f)
    for (Eigen::Index m = 0; m < got.rows(); ++m)
      if (got(m, f) != e.out(m, first + f))
        return "frame " + std::to_string(first + f) + " (" +
               name(b.kind[static_cast<std::size_t>(first + f)]) + ") mode " + std::to_string(m) +
               ": reference_batch 0x" + quant::to_hex(got(m, f), width) + ", reference_frame 0x" +
               quant::to_hex(e.out(m, first + f), width);
  if (batch.act_in != oracle.act_in || batch.output != oracle.output)
    return "frames " + std::to_string(first) + "-" + std::to_string(first + got.cols() - 1) +
           ": reference_batch counts " + std::to_string(batch.act_in) + " act_in and " +
           std::to_string(batch.output) + " output saturations, reference_frame " +
           std::to_string(oracle.act_in) + " and " + std::to_string(oracle.output);
  return "";
}

}  // namespace

const char* name(Kind k) { return kNames[static_cast<std::size_t>(k)]; }

FrameSource::FrameSource(const QuantizedNetwork& q, std::uint64_t seed) : q_(q), seed_(seed) {
  shift_ = q.acc1.frac_bits() - q.precision.act_in.frac_bits();
  if (shift_ < 0 || shift_ > 60)
    throw std::invalid_argument("stress frames: act_in " + q.precision.act_in.name() +
                                " is finer than the layer-1 sum, which the frames steer");
  const std::int64_t in_mag = std::max(q.precision.input.raw_max(), -q.precision.input.raw_min());
  for (int j = 0; j < q.n_hidden(); ++j) {
    std::int64_t r = std::abs(q.b1_raw(j));
    for (int i = 0; i < q.n_in(); ++i) r += (std::abs(q.w1(j, i)) * in_mag) >> q.acc1_drop;
    reach_.push_back(r);
  }
  // The overflow thresholds of act_in: the first sum above 0 that overflows, the last below.
  const auto over = [&](std::int64_t a) {
    bool o = false;
    quant::convert(a, q.acc1.frac_bits(), q.precision.act_in, &o);
    return o;
  };
  const std::int64_t top = *std::max_element(reach_.begin(), reach_.end());
  for (int side = 0; side < 2; ++side) {
    std::int64_t in = 0, out = side == 0 ? top : -top;  // over(in) is false
    if (!over(out)) continue;
    while (std::abs(out - in) > 1) {
      const std::int64_t mid = in + (out - in) / 2;
      (over(mid) ? out : in) = mid;
    }
    (side == 0 ? act_over_hi_ : act_over_lo_) = out;
  }
  // Directions in input space that take a Zernike over the output format: per mode, the
  // linearised network's row (W2 W1) and its negative, scaled to a third of full scale, kept
  // where kFar times it (inputs mostly at their limits) overflows.
  const Eigen::MatrixXd lin = q.w2.cast<double>() * q.w1.cast<double>();
  const double third = static_cast<double>(q.precision.input.raw_max()) / 3;
  std::vector<std::int64_t> x(static_cast<std::size_t>(q.n_in()));
  for (int m = 0; m < q.n_out(); ++m) {
    const double peak = lin.row(m).cwiseAbs().maxCoeff();
    for (const double sign : {1.0, -1.0}) {
      if (peak == 0.0) break;
      std::vector<double> dir(x.size());
      for (std::size_t i = 0; i < x.size(); ++i) {
        dir[i] = sign * third * lin(m, static_cast<Eigen::Index>(i)) / peak;
        x[i] = clamp_input(q, std::llround(kFar * dir[i]));
      }
      if (output_overflows(q, x.data())) out_dirs_.push_back(std::move(dir));
    }
  }
  // Frames on which no Zernike overflows, where output pairs start: kCalmFrames of slopes at
  // any scale, from kCalmTries at most (some networks overflow at zero input).
  sim::Rng rng(seed, ~std::uint64_t{0});
  for (int t = 0; t < kCalmTries && static_cast<int>(calm_.size()) < kCalmFrames; ++t) {
    gauss_any_scale(q, rng, x.data());
    if (!output_overflows(q, x.data())) calm_.push_back(x);
  }
  // Kept only where some neuron's sum gets there with a quarter to spare (neuron_reaching).
  for (std::int64_t* t : {&act_over_hi_, &act_over_lo_}) {
    const std::int64_t need = std::abs(*t) + std::abs(*t) / 4;
    if (std::none_of(reach_.begin(), reach_.end(), [&](std::int64_t r) { return r >= need; }))
      *t = 0;
  }
}

long FrameSource::ordinary(Kind k, sim::Rng& rng, std::int64_t* x) const {
  switch (k) {
    case Kind::kGauss:
      return gauss_any_scale(q_, rng, x);
    case Kind::kUniformRaw:
      uniform_raw(q_, rng, x);
      return 0;
    case Kind::kPattern:
      pattern(q_, rng, x);
      return 0;
    case Kind::kBeyondFullScale:
      return beyond_full_scale(q_, rng, x);
    default:
      return input_boundary(q_, rng, x);
  }
}

bool FrameSource::act_edge(sim::Rng& rng, std::int64_t* x) const {
  const auto j = static_cast<int>(below(rng, static_cast<std::uint64_t>(q_.n_hidden())));
  const std::int64_t target = edge_target(q_, rng, shift_, reach_[static_cast<std::size_t>(j)] / 2);
  gauss(q_, rng, kSteerBase, x);
  if (!Steer(q_, j, x).to(target)) return false;
  check_steered(q_, x);
  return true;
}

bool FrameSource::act_pair(sim::Rng& rng, std::int64_t* fit, std::int64_t* over) const {
  const bool hi = act_over_hi_ != 0 && (act_over_lo_ == 0 || rng.uniform() < 0.5);
  const std::int64_t t_over = hi ? act_over_hi_ : act_over_lo_;
  const int j = neuron_reaching(reach_, rng, std::abs(t_over));
  if (j < 0) return false;
  gauss(q_, rng, kSteerBase, fit);
  if (!Steer(q_, j, fit).to(hi ? t_over - 1 : t_over + 1)) return false;
  std::copy(fit, fit + q_.n_in(), over);
  if (!Steer(q_, j, over).to(t_over)) return false;
  check_steered(q_, fit);
  check_steered(q_, over);
  return true;
}

/// A frame on which some Zernike overflows (`over`) or none does: far along one of the
/// directions found at construction, with noise, input words at random or beyond full scale
/// (for `over`); one of the calm frames found at construction with mild noise, or slopes at any
/// scale (for none); false after kPairAttempts without one.
bool FrameSource::pair_end(sim::Rng& rng, bool over, std::vector<std::int64_t>* x) const {
  for (int attempt = 0; attempt < kPairAttempts; ++attempt) {
    const double u = rng.uniform();
    if (over && !out_dirs_.empty() && u < 0.5) {
      const std::vector<double>& dir = out_dirs_[below(rng, out_dirs_.size())];
      const double noise = 0.5 * static_cast<double>(q_.precision.input.raw_max()) / 3;
      for (std::size_t i = 0; i < dir.size(); ++i)
        (*x)[i] = clamp_input(q_, std::llround(kFar * (dir[i] + noise * rng.normal())));
    } else if (over) {
      u < 0.75 ? uniform_raw(q_, rng, x->data()) : void(beyond_full_scale(q_, rng, x->data()));
    } else if (!calm_.empty() && u < 0.75) {
      gauss(q_, rng, kSteerBase, x->data());
      const std::vector<std::int64_t>& c = calm_[below(rng, calm_.size())];
      for (std::size_t i = 0; i < c.size(); ++i) (*x)[i] = clamp_input(q_, c[i] + (*x)[i]);
    } else {
      gauss_any_scale(q_, rng, x->data());
    }
    if (output_overflows(q_, x->data()) == over) return true;
  }
  return false;
}

bool FrameSource::output_pair(sim::Rng& rng, std::int64_t* fit, std::int64_t* over) const {
  // From a frame with no Zernike over towards one with some, halved down to frames an
  // LSB or so apart, then one LSB of one input at a time: the first frame with a Zernike over.
  const auto n = static_cast<std::size_t>(q_.n_in());
  std::vector<std::int64_t> lo(n), hi(n), x(n), near(n), far(n);
  if (!pair_end(rng, false, &near) || !pair_end(rng, true, &far)) return false;
  lo = near;
  hi = far;
  const auto apart = [&] {
    std::int64_t d = 0;
    for (std::size_t i = 0; i < n; ++i) d += std::abs(hi[i] - lo[i]);
    return d;
  };
  double t_lo = 0.0, t_hi = 1.0;
  for (int it = 0; it < 60 && apart() > 1; ++it) {
    const double t = 0.5 * (t_lo + t_hi);
    for (std::size_t i = 0; i < n; ++i)
      x[i] = near[i] + std::llround(t * static_cast<double>(far[i] - near[i]));
    const bool o = output_overflows(q_, x.data());
    (o ? t_hi : t_lo) = t;
    (o ? hi : lo).swap(x);
  }
  x = lo;
  for (std::size_t i = 0; i < n; ++i) {
    while (x[i] != hi[i]) {
      std::copy(x.begin(), x.end(), fit);
      x[i] += hi[i] > x[i] ? 1 : -1;
      if (output_overflows(q_, x.data())) {
        std::copy(x.begin(), x.end(), over);
        return true;
      }
    }
  }
  return false;  // not reached: hi overflows
}

Block FrameSource::block(long index, long frames) const {
  sim::Rng rng(seed_, static_cast<std::uint64_t>(index));
  const int n = q_.n_in();
  // Segments in random order: 1.5% of the frames in act_in pairs, 1% in output pairs, the rest
  // in runs of up to 400 ordinary and act_in edge frames.
  enum Segment { kRun, kActPair, kOutPair };
  const bool act_pairs = act_over_hi_ != 0 || act_over_lo_ != 0;
  std::vector<std::pair<Segment, long>> plan(act_pairs ? frames * 3 / 400 : 0, {kActPair, 2});
  plan.insert(plan.end(), frames / 200, {kOutPair, 2});
  for (long left = frames - 2 * static_cast<long>(plan.size()); left > 0;) {
    const long len = std::min<long>(left, 1 + static_cast<long>(below(rng, 400)));
    plan.push_back({kRun, len});
    left -= len;
  }
  for (std::size_t i = plan.size(); i > 1; --i) std::swap(plan[i - 1], plan[below(rng, i)]);

  Block b;
  b.in.resize(n, frames);
  long f = 0;
  const auto fallback = [&](long count) {  // a steered frame missed: ordinary ones instead
    for (long k = 0; k < count; ++k, ++f) {
      b.input_saturations += gauss_any_scale(q_, rng, b.in.col(f).data());
      b.kind.push_back(Kind::kGauss);
    }
    ++b.misses;
  };
  for (const auto& [segment, len] : plan) {
    b.segments.push_back(f);
    if (segment != kRun) {
      const Kind k = segment == kActPair ? Kind::kActInOverflow : Kind::kOutputOverflow;
      bool ok = false;
      for (int a = 0; a < kSteerAttempts && !ok; ++a)
        ok = segment == kActPair ? act_pair(rng, b.in.col(f).data(), b.in.col(f + 1).data())
                                 : output_pair(rng, b.in.col(f).data(), b.in.col(f + 1).data());
      if (!ok) {
        fallback(2);
        continue;
      }
      b.kind.insert(b.kind.end(), 2, k);
      f += 2;
      continue;
    }
    for (long k = 0; k < len; ++k) {
      // gauss 35%, uniform_raw, pattern, beyond_full_scale, input_boundary 10% each, the rest
      // (25%) act_in edges
      const auto r = below(rng, 100);
      if (r >= 75) {
        bool ok = false;
        for (int a = 0; a < kSteerAttempts && !ok; ++a) ok = act_edge(rng, b.in.col(f).data());
        if (!ok) {
          fallback(1);
          continue;
        }
        b.kind.push_back(Kind::kActInEdge);
        ++f;
        continue;
      }
      const Kind kind = r < 35   ? Kind::kGauss
                        : r < 45 ? Kind::kUniformRaw
                        : r < 55 ? Kind::kPattern
                        : r < 65 ? Kind::kBeyondFullScale
                                 : Kind::kInputBoundary;
      b.input_saturations += ordinary(kind, rng, b.in.col(f).data());
      b.kind.push_back(kind);
      ++f;
    }
  }
  return b;
}

Expected expect(const QuantizedNetwork& q, const Block& b, std::string* fixed_error) {
  const long frames = b.in.cols();
  Expected e;
  e.out.resize(q.n_out(), frames);
  e.hidden.resize(q.n_hidden(), frames);
  e.act_in_saturations.assign(static_cast<std::size_t>(frames), 0);
  e.output_saturations.assign(static_cast<std::size_t>(frames), 0);
  fixed_error->clear();
  for (std::size_t s = 0; s < b.segments.size(); ++s) {
    const long first = b.segments[s], end = b.segment_end(s);
    quant::Counters oracle;
    for (long f = first; f < end; ++f) {
      quant::Counters c;
      quant::reference_frame(q, b.in.col(f).data(), e.out.col(f).data(), &c,
                             e.hidden.col(f).data());
      e.act_in_saturations[static_cast<std::size_t>(f)] = static_cast<int>(c.act_in);
      e.output_saturations[static_cast<std::size_t>(f)] = static_cast<int>(c.output);
      oracle.act_in += c.act_in;
      oracle.output += c.output;
    }
    quant::Counters batch;
    const RawMatrix got = quant::reference_batch(q, b.in.middleCols(first, end - first), &batch);
    if (fixed_error->empty()) *fixed_error = batch_difference(q, b, e, first, got, batch, oracle);
  }
  return e;
}

void Tally::add(const Block& b, const Expected& e) {
  frames += b.in.cols();
  segments += static_cast<long>(b.segments.size());
  input_saturations += b.input_saturations;
  misses += b.misses;
  for (const int n : e.act_in_saturations) act_in_saturations += n;
  for (const int n : e.output_saturations) output_saturations += n;
  for (const Kind k : b.kind) ++per_kind[static_cast<std::size_t>(k)];
  for (std::size_t s = 0; s < b.segments.size(); ++s) {
    const auto f = static_cast<std::size_t>(b.segments[s]);
    if (b.segment_end(s) - b.segments[s] != 2) continue;
    const auto edge = [&](const std::vector<int>& n) { return n[f] == 0 && n[f + 1] > 0; };
    if (b.kind[f] == Kind::kActInOverflow && edge(e.act_in_saturations)) ++act_flag_edges;
    if (b.kind[f] == Kind::kOutputOverflow && edge(e.output_saturations)) ++out_flag_edges;
  }
}

std::string Tally::summary() const {
  std::ostringstream s;
  s << frames << " frames in " << segments << " segments (";
  for (int k = 0; k < kKinds; ++k)
    s << (k ? ", " : "") << per_kind[static_cast<std::size_t>(k)] << " " << name(Kind(k));
  s << "); saturated: " << input_saturations << " input slopes, " << act_in_saturations
    << " act_in sums, " << output_saturations << " Zernikes; flags rising exactly at the "
    << "threshold: " << act_flag_edges << " act_in pairs, " << out_flag_edges
    << " output pairs; steered frames that missed: " << misses;
  return s.str();
}

}  // namespace carmen::testbench::stress
