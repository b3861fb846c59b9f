// The CARMEN multi-layer perceptron: slopes -> one sigmoid hidden layer -> linear outputs
// (on-axis Zernike coefficients), with explicit input and output scaling, and its training.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "carmen/sim/rng.h"

namespace carmen::recon {

/// Samples are columns (n_features x n_samples), float: a dataset's row-major frames x n
/// storage is exactly this layout, so datasets map without copying.
using MatrixXf = Eigen::MatrixXf;
using VectorXf = Eigen::VectorXf;

/// Affine maps between physical units and the network's normalised units:
///   input:  x_n = (x - in_offset) .* in_scale        (slopes, arcsec -> dimensionless)
///   output: y   = y_n / out_scale + out_offset       (dimensionless -> Zernikes, nm)
/// One output scale for all modes, so that the training loss is proportional to the WFE^2 of
/// the modes in nm (a per-mode scale would weight the small high-order modes up).
struct Scaling {
  VectorXf in_offset, in_scale;
  VectorXf out_offset;
  float out_scale = 1.0f;

  /// Input mean/std per feature and the output mean per mode with one rms scale, from data.
  static Scaling fit(const Eigen::Ref<const MatrixXf>& x, const Eigen::Ref<const MatrixXf>& y);
};

class Mlp {
 public:
  Mlp() = default;
  /// Weights drawn uniform in +-sqrt(3 / fan_in) (unit-variance pre-activations for
  /// unit-variance inputs), biases 0, identity scaling.
  Mlp(int n_in, int n_hidden, int n_out, std::uint64_t seed);

  int n_in() const { return static_cast<int>(w1.cols()); }
  int n_hidden() const { return static_cast<int>(w1.rows()); }
  int n_out() const { return static_cast<int>(w2.rows()); }

  /// Physical in, physical out: slopes (n_in x N, arcsec) -> Zernikes (n_out x N, nm).
  MatrixXf predict(const Eigen::Ref<const MatrixXf>& slopes) const;
  /// Normalised in, normalised out (what training sees).
  void forward_normalised(const Eigen::Ref<const MatrixXf>& xn, MatrixXf& hidden,
                          MatrixXf& yn) const;

  /// The same function with the scaling folded into the weights and biases (identity
  /// scaling): W1' = W1 diag(in_scale), b1' = b1 - W1' in_offset, W2' = W2 / out_scale,
  /// b2' = b2 / out_scale + out_offset. What inference (and the hardware) runs.
  Mlp folded() const;

  /// Throws std::invalid_argument naming the tensor if the shapes are inconsistent.
  void check() const;

  MatrixXf w1;  ///< n_hidden x n_in
  VectorXf b1;  ///< n_hidden
  MatrixXf w2;  ///< n_out x n_hidden
  VectorXf b2;  ///< n_out
  Scaling scaling;
};

/// The ensemble of `members` (de Cos Juez et al. 2012 average several networks) as one wider
/// network computing the mean of their outputs: each member folded (identity scaling), their
/// hidden layers stacked (W1 and b1 one above the other), W2 side by side divided by the count,
/// b2 the mean. Exact up to float rounding, so the data path runs an ensemble as it runs any
/// network of that width. Throws std::invalid_argument if there are none or their inputs or
/// outputs differ (naming the member by its index).
Mlp ensemble(const std::vector<Mlp>& members);

/// One frame at a time with the lowest latency: the folded network, both layers' rows padded
/// to a multiple of 16 (a 27-row matrix-vector product wastes most of each vector), no
/// allocation after construction. Both layers run in tiles of up to 14 vector registers of
/// rows (224 rows with AVX-512, 112 with AVX2) whose accumulators stay in registers across the
/// column loop, so each weight is read once and no partial sum goes through memory. Each
/// matrix is stored tile after tile, each tile's columns contiguous, so a thread reads its
/// weights in address order: for the paper's size the frame is then bound by streaming W1's
/// 194 kB and W2's 23 kB from the core's L2 cache (bench_recon's BM_W1StreamProbe times W1).
///
/// threads = 2 splits the first layer's rows in two halves, one for the calling thread and one
/// for a helper thread of the engine's own, each streaming its half of W1 from its core's
/// cache: the same sums in the same order (the outputs are the same bits as with one thread).
/// It pays only where a hand-off between the cores costs much less than half the first layer
/// (bench_recon's BM_CarmenSingleFrame/2 beside /1). The helper spins for `spin` after each
/// frame (frames closer together than that find it awake, as a real-time controller's
/// dedicated core would be), then sleeps until the next one, which then waits for it to wake
/// (tens of microseconds). A network of at most 16 hidden units keeps one thread.
/// Not thread-safe (it owns its scratch vectors): one caller at a time.
class FrameEngine {
 public:
  explicit FrameEngine(const Mlp& net, int threads = 1,
                       std::chrono::microseconds spin = std::chrono::microseconds(200));
  ~FrameEngine();
  FrameEngine(const FrameEngine&) = delete;
  FrameEngine& operator=(const FrameEngine&) = delete;
  /// slopes: n_in floats (arcsec) -> zernikes: n_out floats (nm).
  void predict(const float* slopes, float* zernikes);
  int n_in() const { return static_cast<int>(w1_.cols); }
  int n_out() const { return n_out_; }
  int threads() const { return helper_ ? 2 : 1; }

 private:
  /// Rows [row, row + rows) of a tiled matrix.
  struct Tile {
    Eigen::Index row, rows;
  };
  /// A matrix stored tile after tile, each tile column-major with its own rows, so a thread
  /// reads its tiles in address order: tiles of at most 14 vector registers of rows, none
  /// across `split` (tile t at w[t.row * cols]).
  struct Tiled {
    Tiled() = default;
    Tiled(const MatrixXf& m, Eigen::Index split);
    std::size_t tiles_before(Eigen::Index row) const;
    VectorXf w;
    std::vector<Tile> tiles;
    Eigen::Index cols = 0;
  };
  struct Helper;
  /// y = W x over W's tiles [first, last); layer 2 keeps several columns in flight, layer 1
  /// sums each row over the columns in order (the same bits whatever the tiles).
  static void multiply(const Tiled& w, bool layer2, const float* x, float* y, std::size_t first,
                       std::size_t last);
  /// hidden_ for w1_'s tiles [first, last) (contiguous rows): sigmoid(W1 x + b1)
  void layer1_tiles(const float* slopes, std::size_t first, std::size_t last);

  Tiled w1_, w2_;  ///< rows padded to a multiple of 16
  VectorXf b1_, b2_, hidden_, out_;
  int n_hidden_, n_out_;
  std::size_t split_tile_ = 0;  ///< the helper's first tile of W1
  std::unique_ptr<Helper> helper_;
};

/// Logistic sigmoid 1 / (1 + exp(-z)), elementwise.
void sigmoid_inplace(Eigen::Ref<MatrixXf> z);

enum class Optimizer {
  /// The paper's plain backpropagation: per-sample updates (batch 1). The paper's learning
  /// rate 0.03 diverges on the first epoch with our standardised inputs (unit variance per
  /// slope; the paper's normalisation is not given): 0.01 is stable.
  kSgd,
  kAdam,  ///< mini-batch Adam (Kingma & Ba 2015)
};

/// Training computes a batch's gradient over blocks of this many hidden units (the last block
/// the rest: 216 is four of 48 and one of 24), which its threads share. The blocks depend on the
/// network alone and no block's result is added to another's, so the weights are the same bits
/// at any thread count. A multiple of 24 rows, the row tile of Eigen's AVX2 float kernel: the
/// blocked products cost about what one product did (bench_train).
inline constexpr int kGradientBlockRows = 48;

struct TrainConfig {
  Optimizer optimizer = Optimizer::kAdam;
  int batch = 128;              ///< samples per update (SGD: the paper's 1)
  double learning_rate = 1e-3;  ///< Adam default; the paper's SGD uses 0.03
  int max_epochs = 200;
  int patience = 10;  ///< stop after this many epochs without a better validation
  double validation_fraction = 0.1;
  /// Empty: the validation split holds out a seeded random validation_fraction of the samples.
  /// Otherwise the samples form groups (a dataset's atmosphere cases: profiles), group g being
  /// samples [group_first[g], group_first[g + 1]) (the last to the end; ascending from 0), and
  /// the split holds out that fraction of whole groups (at least one), seeded: validation then
  /// measures profiles the training never saw, not other frames of the same profiles.
  std::vector<long> group_first;
  double lr_decay = 0.5;   ///< learning rate factor after patience/2 epochs of no gain
  std::uint64_t seed = 1;  ///< initial weights, split and shuffling
  int threads = 1;         ///< sharing each batch's gradient blocks (kGradientBlockRows)
};

struct EpochStats {
  int epoch;
  double train_loss;  ///< mean 0.5 * sum of squared normalised errors per sample
  double validation_loss;
  double train_rmse_nm;  ///< rms error per mode in nm on the training split
  double validation_rmse_nm;
  double learning_rate;
  double seconds;
};

struct TrainResult {
  std::vector<EpochStats> curve;
  int best_epoch = 0;
  std::size_t train_samples = 0, validation_samples = 0;
};

/// The samples train() learns on and holds out for validation (cfg.validation_fraction, by
/// sample or by cfg.group_first's groups), drawn from `rng`, train's own stream.
struct TrainSplit {
  std::vector<Eigen::Index> train, validation;
};
TrainSplit split_samples(std::size_t n, const TrainConfig& cfg, sim::Rng& rng);

/// Trains `net` on slopes x (n_in x N, arcsec) and truth y (n_out x N, nm). The hidden size is
/// net's (the input size if net is empty); the weights are re-initialised from cfg.seed. The
/// scaling is fitted on the training split. Keeps the weights of the best validation epoch.
/// `progress` is called after every epoch.
TrainResult train(Mlp& net, const Eigen::Ref<const MatrixXf>& x,
                  const Eigen::Ref<const MatrixXf>& y, const TrainConfig& cfg,
                  const std::function<void(const EpochStats&)>& progress = {});

/// Gradient of the normalised loss 0.5/B sum (yn - tn)^2 on one batch (for tests and train).
struct Gradient {
  MatrixXf w1, w2;
  VectorXf b1, b2;
  double loss = 0.0;  ///< 0.5 * sum of squared errors, summed over the batch
};
void gradient(const Mlp& net, const Eigen::Ref<const MatrixXf>& xn,
              const Eigen::Ref<const MatrixXf>& tn, Gradient& g);

}  // namespace carmen::recon
