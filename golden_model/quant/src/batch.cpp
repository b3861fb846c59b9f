// reference_batch: the integer reference for many frames, the same integers as the scalar
// oracle (reference_frame) by a cheaper route. Each layer's sums run in the narrowest
// arithmetic that is exact for every input in the layer's range (sum_arithmetic), frames in
// chunks that stay in cache; the narrowings are convert()'s steps inline (detail::Narrowing) and
// the activation of a narrow act_in is a table of sigmoid_raw over every act_in value.
#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "carmen/quant/network.h"
#include "narrowing.h"

namespace carmen::quant {

namespace {

constexpr Eigen::Index kChunkFrames = 64;  ///< frames per pass through both layers
constexpr int kPad = 16;                   ///< the packed rows' length is a multiple of this
constexpr int kActTableMaxWidth = 12;      ///< act_in this narrow: the activation is a table
constexpr std::int64_t kInt32Limit = std::int64_t{1} << 31;

struct LayerView {
  const RawMatrix& w;
  const RawVector& b;
  int drop;
  std::int64_t bound;
  const Format& in;  ///< the format of the layer's inputs
};

LayerView layer(const QuantizedNetwork& q, int which) {
  if (which == 1) return {q.w1, q.b1_raw, q.acc1_drop, q.acc1_bound, q.precision.input};
  if (which == 2) return {q.w2, q.b2_raw, q.acc2_drop, q.acc2_bound, q.precision.act_out};
  throw std::invalid_argument("sum_arithmetic: layer must be 1 or 2, got " + std::to_string(which));
}

SumArithmetic choose(const LayerView& l) {
  const std::int64_t max_w = l.w.size() ? l.w.cwiseAbs().maxCoeff() : 0;
  const std::int64_t max_x = std::max(-l.in.raw_min(), l.in.raw_max());
  const bool int16_operands = l.in.raw_min() >= -32768 && l.in.raw_max() <= 32767 &&
                              (l.w.size() == 0 || (l.w.minCoeff() >= -32768 && max_w <= 32767));
  if (l.bound < kInt32Limit) {
    if (l.drop == 0 && int16_operands) return SumArithmetic::kInt16;
    // __int128-free test of max_w * max_x < 2^31 (both below 2^62).
    if (max_x == 0 || max_w < kInt32Limit / max_x) return SumArithmetic::kInt32;
  }
  if (l.drop == 0 && l.bound < (std::int64_t{1} << 53)) return SumArithmetic::kDouble;
  return SumArithmetic::kInt64;
}

int padded(Eigen::Index n) { return static_cast<int>((n + kPad - 1) / kPad * kPad); }

/// One layer's weights packed for its arithmetic, and its sums over a chunk of frames.
class LayerSums {
 public:
  explicit LayerSums(const LayerView& l)
      : arithmetic_(choose(l)),
        rows_(static_cast<int>(l.w.rows())),
        cols_(static_cast<int>(l.w.cols())),
        pad_(padded(l.w.cols())),
        drop_(l.drop),
        b_(l.b) {
    switch (arithmetic_) {
      case SumArithmetic::kInt16:
        w16_ = pack<std::int16_t>(l.w);
        break;
      case SumArithmetic::kInt32:
        w32_ = pack<std::int32_t>(l.w);
        break;
      case SumArithmetic::kDouble:
        wd_ = l.w.cast<double>();
        break;
      case SumArithmetic::kInt64:
        w64_ = l.w.transpose();  // neuron j's weights contiguous: the loop vectorises
        break;
    }
  }

  /// acc (rows x n, column-major) = b + sum_i (w_ji x_i) >> drop for the n frames of x
  /// (cols x n, column-major).
  void operator()(const std::int64_t* x, Eigen::Index n, std::int64_t* acc) const {
    switch (arithmetic_) {
      case SumArithmetic::kInt16:  // nothing dropped
        narrow_sums<std::int16_t, false>(w16_, pack_frames<std::int16_t>(x, n), n, acc);
        break;
      case SumArithmetic::kInt32:
        if (drop_ == 0)
          narrow_sums<std::int32_t, false>(w32_, pack_frames<std::int32_t>(x, n), n, acc);
        else
          narrow_sums<std::int32_t, true>(w32_, pack_frames<std::int32_t>(x, n), n, acc);
        break;
      case SumArithmetic::kDouble: {
        const Eigen::MatrixXd a = wd_ * Eigen::Map<const RawMatrix>(x, cols_, n).cast<double>();
        Eigen::Map<RawMatrix>(acc, rows_, n) = a.cast<std::int64_t>().colwise() + b_;
        break;
      }
      case SumArithmetic::kInt64:
        wide_sums(x, n, acc);
        break;
    }
  }

 private:
  /// Rows of `m` (or frames) as contiguous runs of pad_ values, zero padded.
  template <class T>
  std::vector<T> pack(const RawMatrix& m) const {
    std::vector<T> p(static_cast<std::size_t>(m.rows()) * pad_, T{0});
    for (Eigen::Index j = 0; j < m.rows(); ++j)
      for (Eigen::Index i = 0; i < m.cols(); ++i)
        p[static_cast<std::size_t>(j * pad_ + i)] = static_cast<T>(m(j, i));
    return p;
  }
  template <class T>
  std::vector<T> pack_frames(const std::int64_t* x, Eigen::Index n) const {
    std::vector<T> p(static_cast<std::size_t>(n) * pad_, T{0});
    for (Eigen::Index k = 0; k < n; ++k)
      for (int i = 0; i < cols_; ++i)
        p[static_cast<std::size_t>(k * pad_ + i)] = static_cast<T>(x[k * cols_ + i]);
    return p;
  }

  /// 16- or 32-bit operands, 32-bit sums (exact: the bound is below 2^31), four neurons at a
  /// time so that each frame value loaded serves four products; each product shifted right by
  /// drop_ if Shift. With 16-bit operands and no shift the compiler turns each product pair into
  /// one multiply-add (pmaddwd).
  template <class T, bool Shift>
  void narrow_sums(const std::vector<T>& w, const std::vector<T>& x, Eigen::Index n,
                   std::int64_t* acc) const {
    const int d = Shift ? drop_ : 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      const T* __restrict xk = x.data() + k * pad_;
      std::int64_t* out = acc + k * rows_;
      int j = 0;
      for (; j + 4 <= rows_; j += 4) {
        const T* __restrict w0 = w.data() + static_cast<std::size_t>(j) * pad_;
        const T* __restrict w1 = w0 + pad_;
        const T* __restrict w2 = w1 + pad_;
        const T* __restrict w3 = w2 + pad_;
        std::int32_t s0 = 0, s1 = 0, s2 = 0, s3 = 0;
        for (int i = 0; i < pad_; ++i) {
          const std::int32_t xi = xk[i];
          s0 += (w0[i] * xi) >> d;
          s1 += (w1[i] * xi) >> d;
          s2 += (w2[i] * xi) >> d;
          s3 += (w3[i] * xi) >> d;
        }
        out[j] = s0 + b_(j);
        out[j + 1] = s1 + b_(j + 1);
        out[j + 2] = s2 + b_(j + 2);
        out[j + 3] = s3 + b_(j + 3);
      }
      for (; j < rows_; ++j) {
        const T* __restrict wj = w.data() + static_cast<std::size_t>(j) * pad_;
        std::int32_t s = 0;
        for (int i = 0; i < pad_; ++i) s += (wj[i] * static_cast<std::int32_t>(xk[i])) >> d;
        out[j] = s + b_(j);
      }
    }
  }

  void wide_sums(const std::int64_t* x, Eigen::Index n, std::int64_t* acc) const {
    for (Eigen::Index k = 0; k < n; ++k) {
      const std::int64_t* xk = x + k * cols_;
      for (int j = 0; j < rows_; ++j) {
        const std::int64_t* wj = w64_.col(j).data();
        std::int64_t s = 0;
        for (int i = 0; i < cols_; ++i) s += (wj[i] * xk[i]) >> drop_;
        acc[k * rows_ + j] = s + b_(j);
      }
    }
  }

  SumArithmetic arithmetic_;
  int rows_, cols_, pad_, drop_;
  const RawVector& b_;
  std::vector<std::int16_t> w16_;
  std::vector<std::int32_t> w32_;
  Eigen::MatrixXd wd_;
  RawMatrix w64_;
};

/// The activation of every act_in value, when act_in is narrow and the batch has at least as
/// many activations as the table has entries (building it costs one sigmoid_raw an entry); else
/// none, and each activation is a sigmoid_raw.
std::vector<std::int64_t> activation_table(const QuantizedNetwork& q, Eigen::Index frames) {
  const Format& a = q.precision.act_in;
  std::vector<std::int64_t> t;
  if (a.width > kActTableMaxWidth || (std::int64_t{1} << a.width) > q.n_hidden() * frames) return t;
  for (std::int64_t u = a.raw_min(); u <= a.raw_max(); ++u) t.push_back(sigmoid_raw(q, u));
  return t;
}

void check_inputs(const QuantizedNetwork& q, const RawMatrix& in) {
  if (in.rows() != q.n_in())
    throw std::invalid_argument("reference_batch: " + std::to_string(in.rows()) +
                                " inputs a frame, the network takes " + std::to_string(q.n_in()));
  const Format& f = q.precision.input;
  if (in.size() > 0 && (in.minCoeff() < f.raw_min() || in.maxCoeff() > f.raw_max()))
    throw std::invalid_argument("reference_batch: an input raw is outside " + f.name() +
                                "'s range [" + std::to_string(f.raw_min()) + ", " +
                                std::to_string(f.raw_max()) + "]");
}

}  // namespace

SumArithmetic sum_arithmetic(const QuantizedNetwork& q, int which) {
  return choose(layer(q, which));
}

RawMatrix reference_batch(const QuantizedNetwork& q, const RawMatrix& in, Counters* c) {
  check_inputs(q, in);
  const Precision& p = q.precision;
  const LayerSums sums1(layer(q, 1)), sums2(layer(q, 2));
  const detail::Narrowing to_act_in(q.acc1.frac_bits(), p.act_in);
  const detail::Narrowing to_output(q.acc2.frac_bits(), p.output);
  const std::vector<std::int64_t> act = activation_table(q, in.cols());
  const std::int64_t act_lo = p.act_in.raw_min();
  const Eigen::Index n = in.cols();
  RawMatrix out(q.n_out(), n);
  RawMatrix a1(q.n_hidden(), kChunkFrames), h(q.n_hidden(), kChunkFrames),
      a2(q.n_out(), kChunkFrames);
  long sat_act = 0, sat_out = 0;
  for (Eigen::Index first = 0; first < n; first += kChunkFrames) {
    const Eigen::Index m = std::min(kChunkFrames, n - first);
    sums1(in.col(first).data(), m, a1.data());
    for (Eigen::Index i = 0; i < q.n_hidden() * m; ++i) {
      bool ovf = false;
      const std::int64_t u = to_act_in(a1.data()[i], &ovf);
      sat_act += ovf ? 1 : 0;
      h.data()[i] = act.empty() ? sigmoid_raw(q, u) : act[static_cast<std::size_t>(u - act_lo)];
    }
    sums2(h.data(), m, a2.data());
    std::int64_t* o = out.col(first).data();
    for (Eigen::Index i = 0; i < q.n_out() * m; ++i) {
      bool ovf = false;
      o[i] = to_output(a2.data()[i], &ovf);
      sat_out += ovf ? 1 : 0;
    }
  }
  if (c != nullptr) {
    c->act_in += sat_act;
    c->output += sat_out;
    c->frames += n;
  }
  return out;
}

}  // namespace carmen::quant
