#include "carmen/recon/mlp.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include "carmen/sim/rng.h"

namespace carmen::recon {

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Adam state for one tensor.
struct AdamSlot {
  MatrixXf m, v;
  void init(Eigen::Index rows, Eigen::Index cols) {
    m = MatrixXf::Zero(rows, cols);
    v = MatrixXf::Zero(rows, cols);
  }
  template <class Param, class Grad>
  void step(Param& p, const Grad& g, float lr, float c1, float c2) {
    constexpr float kBeta1 = 0.9f, kBeta2 = 0.999f, kEps = 1e-8f;
    m = kBeta1 * m + (1.0f - kBeta1) * g;
    v = kBeta2 * v + (1.0f - kBeta2) * g.cwiseProduct(g);
    // Bias-corrected: p -= lr * (m / c1) / (sqrt(v / c2) + eps).
    p.array() -= lr * (m.array() / c1) / ((v.array() / c2).sqrt() + kEps);
  }
};

/// Workers that stay alive for the whole training and run one task per batch: spawning threads
/// per batch (~1000 batches an epoch) costs more than the data-parallel gradient saves.
class BatchPool {
 public:
  explicit BatchPool(int threads) : threads_(threads) {
    for (int t = 1; t < threads_; ++t) workers_.emplace_back([this, t] { loop(t); });
  }
  ~BatchPool() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
      ++generation_;
    }
    cv_.notify_all();
    for (auto& w : workers_) w.join();
  }
  /// Runs task(t) for t = 0 .. threads-1 (t = 0 on the caller) and waits for all.
  void run(const std::function<void(int)>& task) {
    {
      std::lock_guard<std::mutex> lock(m_);
      task_ = &task;
      pending_ = threads_ - 1;
      ++generation_;
    }
    cv_.notify_all();
    task(0);
    std::unique_lock<std::mutex> lock(m_);
    done_.wait(lock, [this] { return pending_ == 0; });
  }

 private:
  void loop(int t) {
    long seen = 0;
    for (;;) {
      const std::function<void(int)>* task;
      {
        std::unique_lock<std::mutex> lock(m_);
        cv_.wait(lock, [&] { return generation_ != seen; });
        seen = generation_;
        if (stop_) return;
        task = task_;
      }
      (*task)(t);
      {
        std::lock_guard<std::mutex> lock(m_);
        --pending_;
      }
      done_.notify_one();
    }
  }
  int threads_;
  std::vector<std::thread> workers_;
  std::mutex m_;
  std::condition_variable cv_, done_;
  const std::function<void(int)>* task_ = nullptr;
  long generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
};

/// Normalised copy of the columns `idx` of x and y.
void gather(const Eigen::Ref<const MatrixXf>& x, const Eigen::Ref<const MatrixXf>& y,
            const Scaling& s, const std::vector<Eigen::Index>& idx, std::size_t first,
            std::size_t count, MatrixXf& xn, MatrixXf& yn) {
  xn.resize(x.rows(), static_cast<Eigen::Index>(count));
  yn.resize(y.rows(), static_cast<Eigen::Index>(count));
  for (std::size_t k = 0; k < count; ++k) {
    const Eigen::Index c = idx[first + k];
    xn.col(static_cast<Eigen::Index>(k)) =
        ((x.col(c) - s.in_offset).array() * s.in_scale.array()).matrix();
    yn.col(static_cast<Eigen::Index>(k)) = (y.col(c) - s.out_offset) * s.out_scale;
  }
}

/// Mean normalised loss of the network on the columns `idx` (chunked forward passes).
double evaluate(const Mlp& net, const Eigen::Ref<const MatrixXf>& x,
                const Eigen::Ref<const MatrixXf>& y, const std::vector<Eigen::Index>& idx) {
  if (idx.empty()) return 0.0;
  constexpr std::size_t kChunk = 4096;
  MatrixXf xn, tn, h, yn;
  double loss = 0.0;
  for (std::size_t first = 0; first < idx.size(); first += kChunk) {
    const std::size_t count = std::min(kChunk, idx.size() - first);
    gather(x, y, net.scaling, idx, first, count, xn, tn);
    net.forward_normalised(xn, h, yn);
    loss += 0.5 * static_cast<double>((yn - tn).squaredNorm());
  }
  return loss / static_cast<double>(idx.size());
}

/// The gradient of a batch (samples are columns) over blocks of kGradientBlockRows hidden
/// units, which the threads share (thread t takes blocks t, t + threads, ...). Every product is
/// computed on a block whose shape depends on the network and the batch alone, and each block
/// writes its own rows of w1 and b1 and its own columns of w2, so nothing is added across
/// threads: the gradient is the same bits at any thread count. Two passes over the blocks: the
/// hidden activations, then, from the output error of the whole batch, each block's gradient.
class BatchGradient {
 public:
  /// Block b is the hidden units [edges[b], edges[b + 1]).
  static std::vector<Eigen::Index> block_edges(int n_hidden) {
    std::vector<Eigen::Index> edges;
    for (int r = 0; r < n_hidden; r += kGradientBlockRows) edges.push_back(r);
    edges.push_back(n_hidden);
    return edges;
  }

  BatchGradient(int n_hidden, int threads)
      : edges_(block_edges(n_hidden)),
        threads_(std::min(threads, static_cast<int>(edges_.size()) - 1)),
        pool_(threads_) {}

  /// The gradient on normalised inputs xn and targets tn.
  const Gradient& operator()(const Mlp& net, const Eigen::Ref<const MatrixXf>& xn,
                             const Eigen::Ref<const MatrixXf>& tn) {
    h_.resize(net.n_hidden(), xn.cols());
    dz_.resize(net.n_hidden(), xn.cols());
    g_.w1.resize(net.w1.rows(), net.w1.cols());
    g_.b1.resize(net.b1.size());
    g_.w2.resize(net.w2.rows(), net.w2.cols());
    for_blocks(xn.cols(), [&](Eigen::Index r0, Eigen::Index rows) {
      auto h = h_.middleRows(r0, rows);
      h.noalias() = net.w1.middleRows(r0, rows) * xn;
      h.colwise() += net.b1.segment(r0, rows);
      sigmoid_inplace(h);
    });
    xnt_ = xn.transpose();  // a column-major operand: each block's product packs it faster
    e_.noalias() = net.w2 * h_;
    e_.colwise() += net.b2;
    e_ -= tn;
    g_.loss = 0.5 * static_cast<double>(e_.squaredNorm());
    g_.b2 = e_.rowwise().sum();
    for_blocks(xn.cols(), [&](Eigen::Index r0, Eigen::Index rows) {
      const auto h = h_.middleRows(r0, rows);
      auto dz = dz_.middleRows(r0, rows);
      // Back through the sigmoid: d/dz sigmoid = h (1 - h).
      dz.noalias() = net.w2.middleCols(r0, rows).transpose() * e_;
      dz = (dz.array() * h.array() * (1.0f - h.array())).matrix();
      g_.w1.middleRows(r0, rows).noalias() = dz * xnt_;
      g_.b1.segment(r0, rows) = dz.rowwise().sum();
      g_.w2.middleCols(r0, rows).noalias() = e_ * h.transpose();
    });
    return g_;
  }

 private:
  /// Below this many samples a block's products are too short to be worth waking the threads
  /// for (SGD's single samples); which thread takes a block never changes its bits.
  static constexpr Eigen::Index kParallelSamples = 16;

  /// fn(first row, rows) for every block, on the threads if the batch is large enough.
  void for_blocks(Eigen::Index samples,
                  const std::function<void(Eigen::Index, Eigen::Index)>& fn) {
    const int blocks = static_cast<int>(edges_.size()) - 1;
    const std::function<void(int)> work = [&](int t) {
      for (int b = t; b < blocks; b += threads_) fn(edges_[b], edges_[b + 1] - edges_[b]);
    };
    if (threads_ > 1 && samples >= kParallelSamples) {
      pool_.run(work);
    } else {
      for (int b = 0; b < blocks; ++b) fn(edges_[b], edges_[b + 1] - edges_[b]);
    }
  }

  std::vector<Eigen::Index> edges_;
  int threads_;
  BatchPool pool_;
  MatrixXf xnt_, h_, e_, dz_;  ///< inputs transposed, hidden activations, output and hidden errors
  Gradient g_;
};

}  // namespace

Scaling Scaling::fit(const Eigen::Ref<const MatrixXf>& x, const Eigen::Ref<const MatrixXf>& y) {
  if (x.cols() < 2 || x.cols() != y.cols())
    throw std::invalid_argument("scaling: need at least 2 samples with matching x and y");
  Scaling s;
  const Eigen::VectorXd xm = x.cast<double>().rowwise().mean();
  const Eigen::VectorXd xv =
      (x.cast<double>().colwise() - xm).array().square().rowwise().mean().matrix();
  s.in_offset = xm.cast<float>();
  s.in_scale =
      xv.unaryExpr([](double v) { return v > 0.0 ? 1.0 / std::sqrt(v) : 1.0; }).cast<float>();
  const Eigen::VectorXd ym = y.cast<double>().rowwise().mean();
  s.out_offset = ym.cast<float>();
  const double yrms = std::sqrt((y.cast<double>().colwise() - ym).array().square().mean());
  s.out_scale = static_cast<float>(yrms > 0.0 ? 1.0 / yrms : 1.0);
  return s;
}

Mlp::Mlp(int n_in, int n_hidden, int n_out, std::uint64_t seed) {
  if (n_in < 1 || n_hidden < 1 || n_out < 1)
    throw std::invalid_argument("mlp: layer sizes must be >= 1");
  sim::Rng rng(seed, 0x4d4c50);  // "MLP"
  auto init = [&](int rows, int cols) {
    const double a = std::sqrt(3.0 / cols);
    MatrixXf w(rows, cols);
    for (int j = 0; j < cols; ++j)
      for (int i = 0; i < rows; ++i) w(i, j) = static_cast<float>(a * (2.0 * rng.uniform() - 1.0));
    return w;
  };
  w1 = init(n_hidden, n_in);
  b1 = VectorXf::Zero(n_hidden);
  w2 = init(n_out, n_hidden);
  b2 = VectorXf::Zero(n_out);
  scaling.in_offset = VectorXf::Zero(n_in);
  scaling.in_scale = VectorXf::Ones(n_in);
  scaling.out_offset = VectorXf::Zero(n_out);
  scaling.out_scale = 1.0f;
}

void Mlp::check() const {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("mlp: " + what);
  };
  need(w1.size() > 0 && w2.size() > 0, "empty weights");
  need(b1.size() == w1.rows(), "b1 has " + std::to_string(b1.size()) + " entries, w1 has " +
                                   std::to_string(w1.rows()) + " rows");
  need(w2.cols() == w1.rows(), "w2 has " + std::to_string(w2.cols()) +
                                   " columns, the hidden "
                                   "layer has " +
                                   std::to_string(w1.rows()) + " neurons");
  need(b2.size() == w2.rows(), "b2 has " + std::to_string(b2.size()) + " entries, w2 has " +
                                   std::to_string(w2.rows()) + " rows");
  need(scaling.in_offset.size() == w1.cols() && scaling.in_scale.size() == w1.cols(),
       "input scaling does not match the " + std::to_string(w1.cols()) + " inputs");
  need(scaling.out_offset.size() == w2.rows(),
       "output scaling does not match the " + std::to_string(w2.rows()) + " outputs");
  need(w1.allFinite() && w2.allFinite() && b1.allFinite() && b2.allFinite(), "non-finite weights");
}

void sigmoid_inplace(Eigen::Ref<MatrixXf> z) { z = (1.0f + (-z.array()).exp()).inverse().matrix(); }

void Mlp::forward_normalised(const Eigen::Ref<const MatrixXf>& xn, MatrixXf& hidden,
                             MatrixXf& yn) const {
  hidden.noalias() = w1 * xn;
  hidden.colwise() += b1;
  sigmoid_inplace(hidden);
  yn.noalias() = w2 * hidden;
  yn.colwise() += b2;
}

MatrixXf Mlp::predict(const Eigen::Ref<const MatrixXf>& slopes) const {
  if (slopes.rows() != n_in())
    throw std::invalid_argument("mlp: " + std::to_string(slopes.rows()) +
                                " inputs given, the network takes " + std::to_string(n_in()));
  const bool identity = (scaling.in_offset.array() == 0.0f).all() &&
                        (scaling.in_scale.array() == 1.0f).all() &&
                        (scaling.out_offset.array() == 0.0f).all() && scaling.out_scale == 1.0f;
  MatrixXf out(n_out(), slopes.cols());
  // Column blocks small enough that the hidden activations stay in cache.
  constexpr Eigen::Index kBlock = 256;
  MatrixXf xn, h, yn;
  for (Eigen::Index c0 = 0; c0 < slopes.cols(); c0 += kBlock) {
    const Eigen::Index m = std::min(kBlock, slopes.cols() - c0);
    if (identity) {
      h.noalias() = w1 * slopes.middleCols(c0, m);
      h.colwise() += b1;
      sigmoid_inplace(h);
      out.middleCols(c0, m).noalias() = w2 * h;
      out.middleCols(c0, m).colwise() += b2;
    } else {
      xn = ((slopes.middleCols(c0, m).colwise() - scaling.in_offset).array().colwise() *
            scaling.in_scale.array())
               .matrix();
      forward_normalised(xn, h, yn);
      out.middleCols(c0, m) =
          ((yn.array() / scaling.out_scale).colwise() + scaling.out_offset.array()).matrix();
    }
  }
  return out;
}

Mlp Mlp::folded() const {
  check();
  Mlp f;
  f.w1 = w1 * scaling.in_scale.asDiagonal();
  f.b1 = b1 - f.w1 * scaling.in_offset;
  f.w2 = w2 / scaling.out_scale;
  f.b2 = b2 / scaling.out_scale + scaling.out_offset;
  f.scaling.in_offset = VectorXf::Zero(n_in());
  f.scaling.in_scale = VectorXf::Ones(n_in());
  f.scaling.out_offset = VectorXf::Zero(n_out());
  f.scaling.out_scale = 1.0f;
  return f;
}

Mlp ensemble(const std::vector<Mlp>& members) {
  if (members.empty()) throw std::invalid_argument("ensemble: no members");
  const int n_in = members[0].n_in(), n_out = members[0].n_out();
  int hidden = 0;
  for (std::size_t k = 0; k < members.size(); ++k) {
    members[k].check();
    if (members[k].n_in() != n_in || members[k].n_out() != n_out)
      throw std::invalid_argument("ensemble: member " + std::to_string(k) + " maps " +
                                  std::to_string(members[k].n_in()) + " inputs to " +
                                  std::to_string(members[k].n_out()) + " outputs, member 0 " +
                                  std::to_string(n_in) + " to " + std::to_string(n_out));
    hidden += members[k].n_hidden();
  }
  const float share = 1.0f / static_cast<float>(members.size());
  Mlp e = members[0].folded();
  e.w1.resize(hidden, n_in);
  e.b1.resize(hidden);
  e.w2.resize(n_out, hidden);
  e.b2.setZero();
  int row = 0;
  for (const Mlp& m : members) {
    const Mlp f = m.folded();
    e.w1.middleRows(row, f.n_hidden()) = f.w1;
    e.b1.segment(row, f.n_hidden()) = f.b1;
    e.w2.middleCols(row, f.n_hidden()) = f.w2 * share;
    e.b2 += f.b2 * share;
    row += f.n_hidden();
  }
  return e;
}

namespace {

/// Floats in one vector register of the build's target: the frame engine's accumulators.
#if defined(__AVX512F__)
constexpr int kVectorFloats = 16;
#else
constexpr int kVectorFloats = 8;
#endif
/// Accumulators of a tile: with the broadcast slope they fit 16 vector registers, so nothing
/// spills (AVX-512 has 32, AVX2 16).
constexpr int kTileVectors = 14;
constexpr int kFrameTileRows = kTileVectors * kVectorFloats;
typedef float VectorF __attribute__((vector_size(4 * kVectorFloats)));

/// out[0..V * kVectorFloats) = W x for one tile: W column-major with exactly those rows (w: the
/// tile's first weight, its columns contiguous, so the tile streams through memory in order).
/// Each column costs V loads and multiply-adds. C > 1 sums columns j = c mod C into C separate
/// accumulators, added at the end: a tile of few vectors then keeps enough multiply-adds in
/// flight to hide their latency. With C = 1 each sum runs over the columns in order.
template <int V, int C>
void gemv_tile(const float* __restrict w, const float* __restrict x, float* __restrict out,
               Eigen::Index cols) {
  static_assert(V * C <= kTileVectors, "the accumulators in registers");
  VectorF acc[C][V] = {};
  auto column = [&](Eigen::Index j, VectorF* sum) {
    const VectorF b = VectorF{} + x[j];
    const float* col = w + j * V * kVectorFloats;
#pragma GCC unroll 16
    for (int v = 0; v < V; ++v) {
      VectorF wv;
      std::memcpy(&wv, col + kVectorFloats * v, sizeof wv);
      sum[v] += wv * b;
    }
  };
  Eigen::Index j = 0;
  for (; j + C <= cols; j += C) {
#pragma GCC unroll 8
    for (int c = 0; c < C; ++c) column(j + c, acc[c]);
  }
  for (; j < cols; ++j) column(j, acc[0]);
  for (int c = 1; c < C; ++c) {
    for (int v = 0; v < V; ++v) acc[0][v] += acc[c][v];
  }
  std::memcpy(out, acc[0], sizeof acc[0]);
}

using TileKernel = void (*)(const float*, const float*, float*, Eigen::Index);
/// Columns in flight for a tile of V vectors in the second layer: about eight accumulators.
constexpr int split_columns(int v) { return v == 1 ? 8 : v == 2 ? 4 : v <= 4 ? 2 : 1; }
template <bool Split, int V>
constexpr TileKernel tile_kernel() {
  constexpr int columns = Split ? split_columns(V) : 1;
  return &gemv_tile<V, columns>;
}
template <bool Split, int... I>
constexpr std::array<TileKernel, sizeof...(I)> tile_kernels(std::integer_sequence<int, I...>) {
  return {tile_kernel<Split, I + 1>()...};
}
/// [V - 1]: the kernel of a tile of V vectors. The first layer's sums run in column order
/// whatever the tiles (the same bits with one thread or two); the second layer's, which the
/// calling thread alone computes, keep more columns in flight.
constexpr auto kLayer1Kernels =
    tile_kernels<false>(std::make_integer_sequence<int, kTileVectors>{});
constexpr auto kLayer2Kernels = tile_kernels<true>(std::make_integer_sequence<int, kTileVectors>{});

}  // namespace

/// The helper thread of a two-thread engine: it computes hidden rows [split_, end) of the frame
/// whose number `go` carries, and says so in `done`. `go` and `sleeping` are sequentially
/// consistent: predict() stores go then reads sleeping, the helper stores sleeping then reads
/// go, so at least one of them sees the other's store (it is woken or does not sleep).
struct FrameEngine::Helper {
  std::atomic<std::uint64_t> go{0}, done{0};
  std::atomic<bool> sleeping{false}, stop{false};
  const float* slopes = nullptr;  // written before go, read after it (release / acquire)
  std::mutex m;
  std::condition_variable cv;
  std::chrono::microseconds spin;
  std::thread thread;
};

FrameEngine::FrameEngine(const Mlp& net, int threads, std::chrono::microseconds spin)
    : n_hidden_(net.n_hidden()), n_out_(net.n_out()) {
  if (threads != 1 && threads != 2)
    throw std::invalid_argument("FrameEngine: threads must be 1 or 2, got " +
                                std::to_string(threads));
  const Mlp f = net.folded();
  auto pad16 = [](Eigen::Index n) { return (n + 15) / 16 * 16; };
  const Eigen::Index rows = pad16(n_hidden_);
  // Two threads only with at least two 16-row units to share.
  const bool two = threads == 2 && rows >= 32;
  const Eigen::Index split = two ? pad16(rows / 2) : rows;
  MatrixXf w1 = MatrixXf::Zero(rows, f.n_in());
  w1.topRows(n_hidden_) = f.w1;
  w1_ = Tiled(w1, split);
  split_tile_ = w1_.tiles_before(split);
  b1_ = VectorXf::Zero(rows);
  b1_.head(n_hidden_) = f.b1;
  // The next layer reads the real hidden units only (not the padding's sigmoid(0)).
  MatrixXf w2 = MatrixXf::Zero(pad16(n_out_), n_hidden_);
  w2.topRows(n_out_) = f.w2;
  w2_ = Tiled(w2, w2.rows());
  b2_ = VectorXf::Zero(w2.rows());
  b2_.head(n_out_) = f.b2;
  hidden_.resize(rows);
  out_.resize(w2.rows());
  if (!two) return;
  helper_ = std::make_unique<Helper>();
  helper_->spin = spin;
  helper_->thread = std::thread([this] {
    Helper& h = *helper_;
    std::uint64_t seen = 0;
    for (;;) {
      const auto until = std::chrono::steady_clock::now() + h.spin;
      while (h.go.load(std::memory_order_acquire) == seen && !h.stop.load() &&
             std::chrono::steady_clock::now() < until) {
      }
      if (h.go.load(std::memory_order_acquire) == seen && !h.stop.load()) {
        std::unique_lock<std::mutex> lock(h.m);
        h.sleeping = true;
        h.cv.wait(lock, [&] { return h.go.load() != seen || h.stop; });
        h.sleeping = false;
      }
      if (h.stop) return;
      seen = h.go.load(std::memory_order_acquire);
      layer1_tiles(h.slopes, split_tile_, w1_.tiles.size());
      h.done.store(seen, std::memory_order_release);
    }
  });
}

FrameEngine::~FrameEngine() {
  if (!helper_) return;
  {
    std::lock_guard<std::mutex> lock(helper_->m);
    helper_->stop = true;
  }
  helper_->cv.notify_one();
  helper_->thread.join();
}

FrameEngine::Tiled::Tiled(const MatrixXf& m, Eigen::Index split) : cols(m.cols()) {
  for (Eigen::Index r = 0; r < m.rows();) {
    const Eigen::Index end = r < split ? split : m.rows();
    const Eigen::Index n = std::min<Eigen::Index>(kFrameTileRows, end - r);
    tiles.push_back({r, n});
    r += n;
  }
  w.resize(m.size());
  for (const Tile& t : tiles)
    Eigen::Map<MatrixXf>(w.data() + t.row * cols, t.rows, cols) = m.middleRows(t.row, t.rows);
}

std::size_t FrameEngine::Tiled::tiles_before(Eigen::Index row) const {
  std::size_t k = 0;
  while (k < tiles.size() && tiles[k].row < row) ++k;
  return k;
}

void FrameEngine::multiply(const Tiled& w, bool layer2, const float* x, float* y, std::size_t first,
                           std::size_t last) {
  const auto& kernels = layer2 ? kLayer2Kernels : kLayer1Kernels;
  for (std::size_t k = first; k < last; ++k) {
    const Tile& t = w.tiles[k];
    kernels[t.rows / kVectorFloats - 1](w.w.data() + t.row * w.cols, x, y + t.row, w.cols);
  }
}

void FrameEngine::layer1_tiles(const float* slopes, std::size_t first, std::size_t last) {
  if (first == last) return;
  multiply(w1_, false, slopes, hidden_.data(), first, last);
  const Tile &a = w1_.tiles[first], &z = w1_.tiles[last - 1];
  auto h = hidden_.segment(a.row, z.row + z.rows - a.row);
  h = (1.0f + (-(h + b1_.segment(a.row, h.size())).array()).exp()).inverse().matrix();
}

void FrameEngine::predict(const float* slopes, float* zernikes) {
  if (helper_) {
    Helper& h = *helper_;
    h.slopes = slopes;
    const std::uint64_t frame = h.go.load(std::memory_order_relaxed) + 1;
    h.go.store(frame);
    if (h.sleeping.load()) {
      std::lock_guard<std::mutex> lock(h.m);  // it waits on the condition, or is about to
      h.cv.notify_one();
    }
    layer1_tiles(slopes, 0, split_tile_);
    while (h.done.load(std::memory_order_acquire) != frame) {
    }
  } else {
    layer1_tiles(slopes, 0, w1_.tiles.size());
  }
  multiply(w2_, true, hidden_.data(), out_.data(), 0, w2_.tiles.size());
  Eigen::Map<VectorXf>(zernikes, n_out_) = out_.head(n_out_) + b2_.head(n_out_);
}

void gradient(const Mlp& net, const Eigen::Ref<const MatrixXf>& xn,
              const Eigen::Ref<const MatrixXf>& tn, Gradient& g) {
  g = BatchGradient(net.n_hidden(), 1)(net, xn, tn);
}

namespace {

/// Fisher-Yates on train's stream.
void shuffle(std::vector<Eigen::Index>& v, sim::Rng& rng) {
  for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng() % i]);
}

}  // namespace

TrainSplit split_samples(std::size_t n, const TrainConfig& cfg, sim::Rng& rng) {
  TrainSplit s;
  if (cfg.group_first.empty()) {  // a seeded permutation, the first validation_fraction held out
    std::vector<Eigen::Index> perm(n);
    std::iota(perm.begin(), perm.end(), Eigen::Index{0});
    shuffle(perm, rng);
    const auto n_val =
        static_cast<std::ptrdiff_t>(cfg.validation_fraction * static_cast<double>(n));
    s.validation.assign(perm.begin(), perm.begin() + n_val);
    s.train.assign(perm.begin() + n_val, perm.end());
    return s;
  }
  const std::vector<long>& g = cfg.group_first;
  for (std::size_t k = 0; k < g.size(); ++k)
    if ((k == 0 && g[0] != 0) || (k > 0 && g[k] <= g[k - 1]) || g[k] >= static_cast<long>(n))
      throw std::invalid_argument("train: group_first must ascend from 0 within the samples");
  if (g.size() < 2) throw std::invalid_argument("train: a split by groups needs 2 groups or more");
  std::vector<Eigen::Index> order(g.size());
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  shuffle(order, rng);
  const auto groups = static_cast<long>(g.size());
  const long n_val = std::clamp(std::lround(cfg.validation_fraction * static_cast<double>(groups)),
                                cfg.validation_fraction > 0.0 ? 1L : 0L, groups - 1);
  std::vector<char> held(g.size(), 0);
  for (long k = 0; k < n_val; ++k)
    held[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])] = 1;
  for (std::size_t k = 0; k < g.size(); ++k) {
    const long end = k + 1 < g.size() ? g[k + 1] : static_cast<long>(n);
    for (long i = g[k]; i < end; ++i) (held[k] ? s.validation : s.train).push_back(i);
  }
  return s;
}

TrainResult train(Mlp& net, const Eigen::Ref<const MatrixXf>& x,
                  const Eigen::Ref<const MatrixXf>& y, const TrainConfig& cfg,
                  const std::function<void(const EpochStats&)>& progress) {
  if (x.cols() != y.cols()) throw std::invalid_argument("train: x and y sample counts differ");
  if (x.cols() < 4) throw std::invalid_argument("train: need at least 4 samples");
  if (!(cfg.validation_fraction >= 0.0 && cfg.validation_fraction < 1.0))
    throw std::invalid_argument("train: validation_fraction must be in [0, 1)");
  if (cfg.batch < 1) throw std::invalid_argument("train: batch must be >= 1");
  if (!(cfg.learning_rate > 0.0)) throw std::invalid_argument("train: learning rate must be > 0");
  if (cfg.threads < 1) throw std::invalid_argument("train: threads must be >= 1");

  const int n_hidden = net.w1.rows() > 0 ? net.n_hidden() : static_cast<int>(x.rows());
  net = Mlp(static_cast<int>(x.rows()), n_hidden, static_cast<int>(y.rows()), cfg.seed);

  sim::Rng rng(cfg.seed, 0x53504c4954);  // "SPLIT"
  TrainSplit parts = split_samples(static_cast<std::size_t>(x.cols()), cfg, rng);
  std::vector<Eigen::Index>& tr = parts.train;
  const std::vector<Eigen::Index>& val = parts.validation;

  // Scaling from the training split only.
  {
    MatrixXf xt(x.rows(), static_cast<Eigen::Index>(tr.size()));
    MatrixXf yt(y.rows(), static_cast<Eigen::Index>(tr.size()));
    for (std::size_t k = 0; k < tr.size(); ++k) {
      xt.col(static_cast<Eigen::Index>(k)) = x.col(tr[k]);
      yt.col(static_cast<Eigen::Index>(k)) = y.col(tr[k]);
    }
    net.scaling = Scaling::fit(xt, yt);
  }

  TrainResult result;
  result.train_samples = tr.size();
  result.validation_samples = val.size();
  AdamSlot aw1, ab1, aw2, ab2;
  aw1.init(net.w1.rows(), net.w1.cols());
  ab1.init(net.b1.rows(), 1);
  aw2.init(net.w2.rows(), net.w2.cols());
  ab2.init(net.b2.rows(), 1);
  double adam_c1 = 1.0, adam_c2 = 1.0;

  Mlp best = net;
  double best_loss = std::numeric_limits<double>::infinity();
  int since_best = 0;
  double lr = cfg.learning_rate;
  BatchGradient batch_gradient(net.n_hidden(), cfg.threads);
  MatrixXf xb, tb;
  const double to_nm = 1.0 / net.scaling.out_scale;

  for (int epoch = 1; epoch <= cfg.max_epochs; ++epoch) {
    const double t0 = now_s();
    shuffle(tr, rng);
    double train_loss = 0.0;
    for (std::size_t first = 0; first < tr.size(); first += cfg.batch) {
      const std::size_t count = std::min<std::size_t>(cfg.batch, tr.size() - first);
      gather(x, y, net.scaling, tr, first, count, xb, tb);
      const Gradient& g = batch_gradient(net, xb, tb);
      train_loss += g.loss;
      const float scale = 1.0f / static_cast<float>(count);  // mean over the batch
      if (cfg.optimizer == Optimizer::kSgd) {
        const float step = static_cast<float>(lr) * scale;
        net.w1 -= step * g.w1;
        net.b1 -= step * g.b1;
        net.w2 -= step * g.w2;
        net.b2 -= step * g.b2;
      } else {
        adam_c1 *= 0.9;
        adam_c2 *= 0.999;
        const float c1 = static_cast<float>(1.0 - adam_c1), c2 = static_cast<float>(1.0 - adam_c2);
        const float flr = static_cast<float>(lr);
        aw1.step(net.w1, scale * g.w1, flr, c1, c2);
        ab1.step(net.b1, scale * g.b1, flr, c1, c2);
        aw2.step(net.w2, scale * g.w2, flr, c1, c2);
        ab2.step(net.b2, scale * g.b2, flr, c1, c2);
      }
    }
    train_loss /= static_cast<double>(tr.size());
    if (!std::isfinite(train_loss))
      throw std::runtime_error("train: the loss diverged at epoch " + std::to_string(epoch) +
                               " (learning rate " + std::to_string(lr) + " too large?)");
    const double val_loss = val.empty() ? train_loss : evaluate(net, x, y, val);
    EpochStats st{epoch,
                  train_loss,
                  val_loss,
                  std::sqrt(2.0 * train_loss / net.n_out()) * to_nm,
                  std::sqrt(2.0 * val_loss / net.n_out()) * to_nm,
                  lr,
                  now_s() - t0};
    result.curve.push_back(st);
    if (progress) progress(st);
    if (val_loss < best_loss) {
      best_loss = val_loss;
      best = net;
      result.best_epoch = epoch;
      since_best = 0;
    } else {
      ++since_best;
      if (since_best >= cfg.patience) break;
      if (cfg.patience >= 2 && since_best % std::max(1, cfg.patience / 2) == 0) lr *= cfg.lr_decay;
    }
  }
  net = best;
  return result;
}

}  // namespace carmen::recon
