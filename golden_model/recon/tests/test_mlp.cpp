#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <set>
#include <vector>

#include "carmen/recon/mlp.h"
#include "carmen/sim/rng.h"

namespace carmen::recon {
namespace {

MatrixXf random_matrix(int rows, int cols, std::uint64_t seed, double scale = 1.0) {
  sim::Rng rng(seed, 1);
  MatrixXf m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = static_cast<float>(scale * rng.normal());
  return m;
}

double loss_of(const Mlp& net, const MatrixXf& xn, const MatrixXf& tn) {
  MatrixXf h, y;
  net.forward_normalised(xn, h, y);
  return 0.5 * (y - tn).cast<double>().squaredNorm();
}

TEST(Mlp, GradientMatchesCentralFiniteDifferences) {
  // Float network: central differences with step 1e-2 have a truncation error ~ step^2 * f'''
  // and a rounding error ~ 1e-7 * loss / step; both are below 1e-3 of the typical gradient
  // entry here, so 2% relative (plus an absolute floor) is a real check of the algebra.
  Mlp net(5, 7, 3, 42);
  net.b1 = random_matrix(7, 1, 3, 0.3).col(0);
  net.b2 = random_matrix(3, 1, 4, 0.3).col(0);
  const MatrixXf xn = random_matrix(5, 9, 5);
  const MatrixXf tn = random_matrix(3, 9, 6);
  Gradient g;
  gradient(net, xn, tn, g);
  EXPECT_NEAR(g.loss, loss_of(net, xn, tn), 1e-5 * g.loss);
  const float h = 1e-2f;
  auto check = [&](auto& param, const auto& grad, const char* name) {
    for (Eigen::Index i = 0; i < param.size(); ++i) {
      const float saved = param.data()[i];
      param.data()[i] = saved + h;
      const double up = loss_of(net, xn, tn);
      param.data()[i] = saved - h;
      const double down = loss_of(net, xn, tn);
      param.data()[i] = saved;
      const double fd = (up - down) / (2.0 * h);
      EXPECT_NEAR(grad.data()[i], fd, 0.02 * std::fabs(fd) + 2e-3) << name << "[" << i << "]";
    }
  };
  check(net.w1, g.w1, "w1");
  check(net.b1, g.b1, "b1");
  check(net.w2, g.w2, "w2");
  check(net.b2, g.b2, "b2");
}

TEST(Mlp, LearnsAKnownNonlinearFunction) {
  // y = (sin(x0) + x1^2 - 1, x0 x1) on x ~ N(0, 1): a linear model cannot do better than the
  // variance of the nonlinear parts (rmse ~0.9); 32 sigmoid units get well below 0.1.
  const int n = 8000;
  MatrixXf x = random_matrix(2, n, 7);
  MatrixXf y(2, n);
  for (int i = 0; i < n; ++i) {
    y(0, i) = std::sin(x(0, i)) + x(1, i) * x(1, i) - 1.0f;
    y(1, i) = x(0, i) * x(1, i);
  }
  Mlp net(2, 32, 2, 1);
  TrainConfig cfg;
  cfg.batch = 32;
  cfg.learning_rate = 3e-3;
  cfg.max_epochs = 150;
  cfg.patience = 15;
  const TrainResult r = train(net, x, y, cfg);
  const MatrixXf pred = net.predict(x);
  const double rmse =
      std::sqrt((pred - y).cast<double>().squaredNorm() / static_cast<double>(y.size()));
  EXPECT_LT(rmse, 0.1) << "after " << r.curve.size() << " epochs";
  ASSERT_FALSE(r.curve.empty());
  EXPECT_LT(r.curve.back().train_loss, r.curve.front().train_loss);
  EXPECT_GE(r.best_epoch, 1);
}

TEST(Mlp, PaperSgdReducesTheLossToo) {
  // Plain per-sample backpropagation with the paper's learning rate 0.03 on a linear target:
  // after 5 epochs the validation error must have dropped well below the output rms (1).
  const int n = 3000;
  const MatrixXf x = random_matrix(6, n, 8);
  const MatrixXf a = random_matrix(3, 6, 9, 0.5);
  const MatrixXf y = a * x;
  Mlp net(6, 12, 3, 2);
  TrainConfig cfg;
  cfg.optimizer = Optimizer::kSgd;
  cfg.batch = 1;
  cfg.learning_rate = 0.03;
  cfg.max_epochs = 5;
  const TrainResult r = train(net, x, y, cfg);
  const double rms = std::sqrt(y.cast<double>().squaredNorm() / static_cast<double>(y.size()));
  EXPECT_LT(r.curve.back().validation_rmse_nm, 0.1 * rms);
}

TEST(Mlp, TrainingGivesTheSameBitsWhateverTheThreadCount) {
  // Three blocks of hidden units, the last one short: shared by 2 threads unevenly, by 3 one
  // each; more threads than blocks leave some idle. Batches of 128 and 100, each epoch's last
  // one smaller (540 training samples); SGD's single samples run on the caller alone.
  const int hidden = 2 * kGradientBlockRows + 6;
  const MatrixXf x = random_matrix(12, 600, 10);
  const MatrixXf y = random_matrix(5, 600, 11);
  for (const int batch : {128, 100, 1}) {
    TrainConfig cfg;
    cfg.max_epochs = 3;
    cfg.batch = batch;
    if (batch == 1) cfg.optimizer = Optimizer::kSgd;
    Mlp one(12, hidden, 5, 0);
    const TrainResult r1 = train(one, x, y, cfg);
    for (const int threads : {2, 3, 4, 7}) {
      cfg.threads = threads;
      Mlp net(12, hidden, 5, 0);
      const TrainResult r = train(net, x, y, cfg);
      EXPECT_TRUE(net.w1 == one.w1 && net.b1 == one.b1 && net.w2 == one.w2 && net.b2 == one.b2)
          << "batch " << batch << ", " << threads << " threads: largest weight difference "
          << (net.w1 - one.w1).cwiseAbs().maxCoeff();
      ASSERT_EQ(r.curve.size(), r1.curve.size());
      for (std::size_t e = 0; e < r.curve.size(); ++e)
        EXPECT_EQ(r.curve[e].train_loss, r1.curve[e].train_loss)
            << "batch " << batch << ", " << threads << " threads, epoch " << e + 1;
    }
  }
}

TEST(Mlp, ShapeMismatchIsRejected) {
  Mlp net(4, 8, 2, 0);
  EXPECT_NO_THROW(net.check());
  net.b1.resize(7);
  try {
    net.check();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("b1"), std::string::npos) << e.what();
  }
  Mlp ok(4, 8, 2, 0);
  EXPECT_THROW(ok.predict(MatrixXf::Zero(5, 3)), std::invalid_argument);
}

TEST(Mlp, FoldedNetworkComputesTheSameFunction) {
  Mlp net(6, 9, 4, 3);
  net.b1 = random_matrix(9, 1, 14).col(0);
  net.scaling.in_offset = random_matrix(6, 1, 15).col(0);
  net.scaling.in_scale = random_matrix(6, 1, 16).col(0).cwiseAbs();
  net.scaling.out_offset = random_matrix(4, 1, 17).col(0);
  net.scaling.out_scale = 0.37f;
  const MatrixXf x = random_matrix(6, 50, 18);
  const MatrixXf a = net.predict(x);
  const Mlp f = net.folded();
  const MatrixXf b = f.predict(x);
  // Float reassociation only: a few ulp of the output scale.
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-5f * (a.cwiseAbs().maxCoeff() + 1.0f));
  FrameEngine engine(net);
  Eigen::VectorXf one(4);
  engine.predict(x.col(7).data(), one.data());
  EXPECT_LT((one - b.col(7)).cwiseAbs().maxCoeff(), 1e-5f * (b.cwiseAbs().maxCoeff() + 1.0f));
}

TEST(Mlp, EnsemblePredictsTheMeanOfItsMembers) {
  std::vector<Mlp> members;
  for (int k = 0; k < 3; ++k) {
    Mlp net(6, 5 + 2 * k, 4, 30 + k);
    net.b1 = random_matrix(net.n_hidden(), 1, 40 + k).col(0);
    net.b2 = random_matrix(4, 1, 50 + k).col(0);
    net.scaling.in_offset = random_matrix(6, 1, 60 + k).col(0);
    net.scaling.in_scale = random_matrix(6, 1, 70 + k).col(0).cwiseAbs();
    net.scaling.out_offset = random_matrix(4, 1, 80 + k).col(0);
    net.scaling.out_scale = 0.2f + 0.1f * static_cast<float>(k);
    members.push_back(net);
  }
  const Mlp e = ensemble(members);
  EXPECT_EQ(e.n_hidden(), 5 + 7 + 9);
  const MatrixXf x = random_matrix(6, 40, 90);
  MatrixXf mean = MatrixXf::Zero(4, 40);
  for (const Mlp& m : members) mean += m.predict(x) / 3.0f;
  const MatrixXf got = e.predict(x);
  EXPECT_LT((got - mean).cwiseAbs().maxCoeff(), 1e-5f * (mean.cwiseAbs().maxCoeff() + 1.0f));
  // One member is that member, folded.
  const MatrixXf one = ensemble({members[1]}).predict(x);
  EXPECT_LT((one - members[1].predict(x)).cwiseAbs().maxCoeff(),
            1e-5f * (mean.cwiseAbs().maxCoeff() + 1.0f));
}

TEST(Mlp, EnsembleRefusesNoMembersAndMembersOfOtherShapes) {
  EXPECT_THROW(ensemble({}), std::invalid_argument);
  try {
    ensemble({Mlp(6, 5, 4, 1), Mlp(6, 5, 3, 2)});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("member 1"), std::string::npos) << e.what();
  }
}

/// The paper's size: 216 hidden units (padded to 224) fill one tile with AVX-512, two with
/// AVX2, and two threads take half each. 300 (padded to 304) leaves a thread a last tile
/// shorter than the others.
TEST(Mlp, FrameEngineMatchesBatchedPredictionAtThePaperSize) {
  for (int hidden : {216, 300}) {
    Mlp net(216, hidden, 27, 5);
    net.b1 = random_matrix(hidden, 1, 19, 0.5).col(0);
    net.scaling.in_scale.setConstant(4.0f);
    net.scaling.out_scale = 0.01f;
    const MatrixXf x = random_matrix(216, 20, 20, 0.2);
    const MatrixXf ref = net.predict(x);
    for (int threads : {1, 2}) {
      FrameEngine engine(net, threads);
      Eigen::VectorXf y(27);
      for (int k = 0; k < 20; ++k) {
        engine.predict(x.col(k).data(), y.data());
        EXPECT_LT((y - ref.col(k)).cwiseAbs().maxCoeff(),
                  1e-4f * (ref.cwiseAbs().maxCoeff() + 1.0f))
            << hidden << " hidden units, " << threads << " threads, frame " << k;
      }
    }
  }
}

/// Two threads sum the same rows in the same order: the same bits as one, frame after frame,
/// whether the helper is awake (no spin: it sleeps between frames) or spinning; a network of
/// 16 hidden units keeps one thread.
TEST(Mlp, FrameEngineOnTwoThreadsGivesTheSameBits) {
  Mlp net(216, 216, 27, 6);
  net.b1 = random_matrix(216, 1, 21, 0.5).col(0);
  const MatrixXf x = random_matrix(216, 50, 22, 0.2);
  FrameEngine one(net);
  ASSERT_EQ(one.threads(), 1);
  for (auto spin : {std::chrono::microseconds(0), std::chrono::microseconds(1000)}) {
    FrameEngine two(net, 2, spin);
    ASSERT_EQ(two.threads(), 2);
    Eigen::VectorXf a(27), b(27);
    for (int k = 0; k < 50; ++k) {
      one.predict(x.col(k).data(), a.data());
      two.predict(x.col(k).data(), b.data());
      ASSERT_EQ(std::memcmp(a.data(), b.data(), sizeof(float) * 27), 0) << "frame " << k;
    }
  }
  EXPECT_EQ(FrameEngine(Mlp(4, 9, 3, 1), 2).threads(), 1);
  EXPECT_THROW(FrameEngine(net, 3), std::invalid_argument);
}

TEST(Scaling, NormalisesInputsPerFeatureAndOutputsWithOneScale) {
  MatrixXf x = random_matrix(3, 5000, 12);
  x.row(1) = x.row(1) * 5.0f + MatrixXf::Constant(1, 5000, 2.0f);
  MatrixXf y = random_matrix(2, 5000, 13);
  y.row(0) *= 3.0f;
  const Scaling s = Scaling::fit(x, y);
  EXPECT_NEAR(s.in_offset(1), 2.0f, 0.2f);
  EXPECT_NEAR(s.in_scale(1), 0.2f, 0.01f);
  // One rms over both modes: sqrt((9 + 1) / 2).
  EXPECT_NEAR(1.0f / s.out_scale, std::sqrt(5.0f), 0.1f);
}

}  // namespace
}  // namespace carmen::recon

namespace carmen::recon {
namespace {

TEST(TrainSplit, ByGroupsHoldsOutWholeGroupsTheFractionOfThem) {
  TrainConfig cfg;
  cfg.validation_fraction = 0.3;
  cfg.group_first = {0, 10, 25, 40, 41, 70, 90};  // 7 groups of 10, 15, 15, 1, 29, 20, 10
  const std::size_t n = 100;
  std::set<std::vector<Eigen::Index>> distinct;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    sim::Rng rng(seed, 1);
    const TrainSplit s = split_samples(n, cfg, rng);
    std::vector<int> side(n, -1);
    for (Eigen::Index i : s.train) side[static_cast<std::size_t>(i)] = 0;
    for (Eigen::Index i : s.validation) side[static_cast<std::size_t>(i)] = 1;
    EXPECT_EQ(s.train.size() + s.validation.size(), n) << seed;
    EXPECT_EQ(std::count(side.begin(), side.end(), -1), 0) << seed;
    int held = 0;
    for (std::size_t g = 0; g < cfg.group_first.size(); ++g) {
      const auto lo = static_cast<std::size_t>(cfg.group_first[g]);
      const std::size_t hi =
          g + 1 < cfg.group_first.size() ? static_cast<std::size_t>(cfg.group_first[g + 1]) : n;
      for (std::size_t i = lo; i < hi; ++i) EXPECT_EQ(side[i], side[lo]) << "group " << g;
      held += side[lo];
    }
    EXPECT_EQ(held, 2) << seed;  // round(0.3 x 7)
    distinct.insert(s.validation);
  }
  EXPECT_GT(distinct.size(), 3u);  // the seed chooses the groups
  sim::Rng rng(1, 1);
  cfg.group_first = {0, 10, 10};
  EXPECT_THROW(split_samples(n, cfg, rng), std::invalid_argument);
  cfg.group_first = {5, 10};
  EXPECT_THROW(split_samples(n, cfg, rng), std::invalid_argument);
  cfg.group_first.clear();  // by sample: the fraction of the samples
  EXPECT_EQ(split_samples(n, cfg, rng).validation.size(), 30u);
}

}  // namespace
}  // namespace carmen::recon
