// bench_train: seconds per epoch of CARMEN training (216-216-27, Adam) on N samples, printed
// as one JSON line for scripts/bench_train.py, which runs PyTorch on the same shapes, batch,
// optimiser and epochs in the same run and prints the ratio. Random data: the cost of an
// epoch does not depend on the values.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "carmen/recon/mlp.h"
#include "carmen/sim/rng.h"

int main(int argc, char** argv) {
  using namespace carmen;
  const long n = argc > 1 ? std::atol(argv[1]) : 155000;
  const int epochs = argc > 2 ? std::atoi(argv[2]) : 3;
  const int batch = argc > 3 ? std::atoi(argv[3]) : 128;
  const int threads = argc > 4 ? std::atoi(argv[4]) : 1;
  if (n < 100 || epochs < 1 || batch < 1 || threads < 1) {
    std::fprintf(stderr, "usage: bench_train [samples] [epochs] [batch] [threads]\n");
    return 2;
  }
  sim::Rng rng(1, 2);
  Eigen::MatrixXf x(216, n), y(27, n);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = static_cast<float>(rng.normal());
  for (Eigen::Index i = 0; i < y.size(); ++i) y.data()[i] = static_cast<float>(rng.normal());
  recon::Mlp net(216, 216, 27, 1);
  recon::TrainConfig cfg;
  cfg.batch = batch;
  cfg.max_epochs = epochs;
  cfg.patience = epochs + 1;
  cfg.validation_fraction = 0.0;  // time the training passes only, as the PyTorch loop does
  cfg.threads = threads;
  const auto t0 = std::chrono::steady_clock::now();
  const recon::TrainResult r = recon::train(net, x, y, cfg);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double epoch_sum = 0.0;
  for (const auto& e : r.curve) epoch_sum += e.seconds;
  std::printf(
      "{\"samples\": %ld, \"epochs\": %d, \"batch\": %d, \"threads\": %d, "
      "\"seconds_per_epoch\": %.4f, \"total_seconds\": %.3f}\n",
      n, epochs, batch, threads, epoch_sum / static_cast<double>(r.curve.size()), total);
  return 0;
}
