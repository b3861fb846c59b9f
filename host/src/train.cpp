#include "carmen/host/train.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "carmen/host/dataset.h"
#include "carmen/host/outputs.h"
#include "carmen/recon/atomic_file.h"
#include "carmen/recon/weights_file.h"
#include "parallel.h"

namespace carmen::host {

namespace {

const char* optimizer_name(recon::Optimizer o) {
  return o == recon::Optimizer::kSgd ? "sgd" : "adam";
}

std::string curve_csv(const recon::TrainResult& r) {
  std::ostringstream out;
  out << "epoch,train_loss,validation_loss,train_rmse_nm,validation_rmse_nm,learning_rate,"
         "seconds\n";
  for (const auto& e : r.curve)
    out << e.epoch << ',' << e.train_loss << ',' << e.validation_loss << ',' << e.train_rmse_nm
        << ',' << e.validation_rmse_nm << ',' << e.learning_rate << ',' << e.seconds << '\n';
  return out.str();
}

/// The first frame of each of the dataset's atmosphere cases among its frames (a shard holds a
/// slice of the run's frames).
std::vector<long> case_groups(const Dataset& d, const std::string& path) {
  std::vector<long> first;
  try {
    const nlohmann::json& meta = d.header.meta;
    const long offset =
        meta.contains("shard") ? meta.at("shard").at("frames").at("first").get<long>() : 0;
    for (const auto& c : meta.at("cases")) {
      const long f = c.at("first_frame").get<long>() - offset;
      const long lo = std::max(f, 0L),
                 hi = std::min(f + c.at("frames").get<long>(), d.header.frames);
      if (lo < hi && !first.empty() && lo <= first.back())
        throw DatasetError(path + ": bad header: cases: case " + c.value("name", std::string()) +
                           " does not follow the one before it");
      if (lo < hi) first.push_back(lo);
    }
  } catch (const nlohmann::json::exception& e) {
    throw DatasetError(path + ": bad header: cases: " + e.what());
  }
  if (!first.empty() && first.front() != 0)
    throw DatasetError(path + ": bad header: cases: frame 0 belongs to none");
  if (first.size() < 2)
    throw DatasetError(path + ": --validation-by case needs 2 atmosphere cases or more; it holds " +
                       std::to_string(first.size()));
  return first;
}

}  // namespace

std::string curve_path(const TrainOptions& opt) {
  if (!opt.curve.empty()) return opt.curve;
  const std::filesystem::path p(opt.out);
  return (p.parent_path() / (p.stem().string() + ".curve.csv")).string();
}

TrainSummary run_train(const TrainOptions& opt) {
  check_paths({{"--data", opt.data}}, {{"--out", opt.out}, {"--curve", curve_path(opt)}});
  const auto t0 = std::chrono::steady_clock::now();
  const Dataset d = read_dataset(opt.data);
  const long n = d.header.frames;
  if (n < 10) throw DatasetError(opt.data + ": only " + std::to_string(n) + " frames");
  // Row-major frames x n storage is column-major n x frames: one sample per column.
  const Eigen::Map<const recon::MatrixXf> x(d.slopes.data(), d.header.nslopes, n);
  const Eigen::Map<const recon::MatrixXf> y(d.zernikes.data(), d.header.nmodes, n);

  recon::Mlp net(d.header.nslopes, opt.hidden, d.header.nmodes, opt.train.seed);
  auto progress = [&](const recon::EpochStats& e) {
    if (opt.on_epoch) return opt.on_epoch(e);
    if (!opt.progress) return;
    std::fprintf(stderr,
                 "train: epoch %3d  loss %.5f / %.5f  rms error %.2f / %.2f nm per mode  "
                 "lr %.2g  %.2f s\n",
                 e.epoch, e.train_loss, e.validation_loss, e.train_rmse_nm, e.validation_rmse_nm,
                 e.learning_rate, e.seconds);
  };
  TrainSummary s;
  recon::TrainConfig cfg = opt.train;
  cfg.threads = detail::resolve_threads(cfg.threads);
  if (opt.validation_by_case) cfg.group_first = case_groups(d, opt.data);
  s.result = recon::train(net, x, y, cfg, progress);
  const auto& best = s.result.curve.at(static_cast<std::size_t>(s.result.best_epoch - 1));
  s.best_validation_rmse_nm = best.validation_rmse_nm;
  s.no_correction_rmse_nm =
      std::sqrt(y.cast<double>().squaredNorm() / static_cast<double>(y.size()));

  nlohmann::json curve = nlohmann::json::array();
  for (const auto& e : s.result.curve)
    curve.push_back({{"epoch", e.epoch},
                     {"train_loss", e.train_loss},
                     {"validation_loss", e.validation_loss},
                     {"validation_rmse_nm", e.validation_rmse_nm}});
  const auto& t = opt.train;
  nlohmann::json record;
  record["training"] = {{"optimizer", optimizer_name(t.optimizer)},
                        {"batch", t.batch},
                        {"learning_rate", t.learning_rate},
                        {"max_epochs", t.max_epochs},
                        {"patience", t.patience},
                        {"lr_decay", t.lr_decay},
                        {"validation_fraction", t.validation_fraction},
                        {"validation_by", opt.validation_by_case ? "case" : "frame"},
                        {"seed", t.seed},
                        {"train_samples", s.result.train_samples},
                        {"validation_samples", s.result.validation_samples},
                        {"epochs_run", s.result.curve.size()},
                        {"best_epoch", s.result.best_epoch},
                        {"best_validation_rmse_nm", s.best_validation_rmse_nm},
                        {"loss", "0.5 * sum over modes of ((y - t) * out_scale)^2, per sample"},
                        {"curve", curve}};
  record["provenance"] = {
      {"dataset", opt.data},
      {"dataset_config_hash", d.header.meta.value("config_hash", "")},
      {"dataset_name", d.header.meta.value("/scenario/name"_json_pointer, std::string())},
      {"dataset_frames", n},
      {"dataset_noise", d.header.meta.value("noise", false)},
      {"command", opt.command},
      {"carmen_version", CARMEN_VERSION}};
  // Both or neither: a failure writing the curve leaves an earlier weights file as it was.
  recon::FileSet files;
  files.add(opt.out, recon::mlp_file_text(net, record));
  files.add(curve_path(opt), curve_csv(s.result));
  files.commit();
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace carmen::host
