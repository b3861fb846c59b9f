#include "carmen/host/backend.h"

#include <mutex>
#include <thread>

#include "carmen/host/config.h"
#include "carmen/quant/contract.h"
#include "model_cache.h"
#include "parallel.h"

namespace carmen::host {

namespace {

constexpr BackendKind kKinds[] = {BackendKind::kFloat, BackendKind::kFixed, BackendKind::kHls,
                                  BackendKind::kRtl};

class FixedBackend : public FixedPointBackend {
 public:
  using FixedPointBackend::FixedPointBackend;
  quant::RawMatrix run(const quant::RawMatrix& in) const override {
    return quant::reference_batch(network().q, in, &counters_);
  }
  BackendKind kind() const override { return BackendKind::kFixed; }
};

void check_frames(const quant::LaidOutNetwork& net, const quant::RawMatrix& in) {
  if (in.rows() != net.q.n_in())
    throw std::invalid_argument("backend: frames of " + std::to_string(in.rows()) +
                                " inputs, the network takes " + std::to_string(net.q.n_in()));
}

class HlsBackend : public FixedPointBackend {
 public:
  HlsBackend(quant::LaidOutNetwork net, const std::string& dir, const detail::ModelPlace& place)
      : FixedPointBackend(std::move(net)), lib_(detail::hls_model(network(), dir, place)) {}
  quant::RawMatrix run(const quant::RawMatrix& in) const override {
    check_frames(network(), in);
    quant::RawMatrix out(network().q.n_out(), in.cols());
    carmen_model_stats stats;
    char err[512] = "";
    if (lib_->hls()->run(in.data(), static_cast<long>(in.cols()), out.data(), &stats, err,
                         sizeof err) != 0)
      throw std::runtime_error("hls backend (" + lib_->dir() + "): " + err);
    return out;
  }
  BackendKind kind() const override { return BackendKind::kHls; }
  std::string model_dir() const override { return lib_->dir(); }

 private:
  std::shared_ptr<detail::ModelLibrary> lib_;
};

/// A network whose lane's weights do not fit its SPRAM (kSpramWords, kSpramBits) is refused
/// here, naming the field, before any model is built. With SPRAM pairs (carmen_weights) two
/// lanes' W1 words share an SPRAM word: at most 8 bits each, and an even lane count.
void check_spram(const quant::LaidOutNetwork& net, const std::string& dir,
                 const std::string& weight_ram) {
  const std::string manifest = dir + "/" + quant::kManifestFile;
  const std::string option = " (--weight-ram " + weight_ram + ")";
  const bool pairs =
      parse_weight_ram(weight_ram) == quant::code(quant::WeightRam::kIce40SpramPairs);
  for (quant::Tensor t : {quant::Tensor::kW1, quant::Tensor::kW2}) {
    const int bits = pairs && t == quant::Tensor::kW1 ? kSpramBits / 2 : kSpramBits;
    if (quant::format(net.q, t).width > bits)
      throw ConfigError(manifest + ": formats." + quant::spec(t).name + ": " +
                        quant::format(net.q, t).name() + " is wider than the " +
                        std::to_string(bits) + " bits an SPRAM word gives it" + option);
  }
  if (pairs && net.lanes % 2 != 0)
    throw ConfigError(manifest + ": lanes: " + std::to_string(net.lanes) + " lanes do not pair up" +
                      option);
  const carmen_hls::Shape s = cycle_shape(net);
  const long words = static_cast<long>(carmen_hls::groups(s)) * (s.n_in + s.n_out);
  if (words > kSpramWords)
    throw ConfigError(manifest + ": lanes: " + std::to_string(net.lanes) + " lanes leave " +
                      std::to_string(words) + " weights to each, more than an SPRAM's " +
                      std::to_string(kSpramWords) + " words" + option);
}

/// The RTL model, `threads` instances side by side, each loaded with the network's weights
/// through its weight-load port; a run splits the frames between them.
class RtlBackend : public FixedPointBackend {
 public:
  RtlBackend(quant::LaidOutNetwork net, const std::string& dir, const BackendOptions& opt,
             const detail::ModelPlace& place);
  ~RtlBackend() override {
    for (void* m : instances_) table_->close(m);
    if (bare_ != nullptr) table_->close(bare_);
  }
  quant::RawMatrix run(const quant::RawMatrix& in) const override;
  BackendKind kind() const override { return BackendKind::kRtl; }
  std::string model_dir() const override { return lib_->dir(); }
  RtlCycles cycles() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return cycles_;
  }
  long long clock_bare(const quant::RawMatrix& in, long long n) const;

 private:
  void* open_instance(const char* fst) const;
  /// Takes a run's statistics into cycles_.
  void account(const std::vector<carmen_model_stats>& stats) const;
  std::shared_ptr<detail::ModelLibrary> lib_;
  const carmen_rtl_model* table_;
  carmen_model_frame frame_{};
  std::vector<std::uint64_t> words_;
  std::vector<void*> instances_;
  mutable void* bare_ = nullptr;  ///< the instance clock_bare drives (never back in order)
  long fst_frames_ = -1;
  mutable std::mutex mutex_;
  mutable RtlCycles cycles_;
};

RtlBackend::RtlBackend(quant::LaidOutNetwork net, const std::string& dir,
                       const BackendOptions& opt, const detail::ModelPlace& place)
    : FixedPointBackend(std::move(net)) {
  const quant::QuantizedNetwork& q = network().q;
  const int ram = parse_weight_ram(opt.weight_ram, "--weight-ram");
  if (ram != quant::code(quant::WeightRam::kBanks)) check_spram(network(), dir, opt.weight_ram);
  lib_ = detail::rtl_model(network(), dir, ram, place);
  table_ = lib_->rtl();
  frame_ = {q.n_in(),
            q.n_out(),
            q.precision.input.width,
            q.precision.output.width,
            q.precision.output.is_signed ? 1 : 0,
            carmen_hls::interval_cycles(cycle_shape(network()), carmen_hls::kRtlDepths)};
  words_ = quant::load_words(q, network().lanes);
  // A waveform shows consecutive frames of one instance; more instances than hardware threads
  // gain nothing (capped, with a note).
  const int n = opt.fst.empty() ? detail::resolve_threads(std::max(1, opt.threads)) : 1;
  if (!opt.fst.empty()) fst_frames_ = opt.fst_frames;
  try {
    for (int k = 0; k < n; ++k)
      instances_.push_back(open_instance(k == 0 && !opt.fst.empty() ? opt.fst.c_str() : nullptr));
  } catch (...) {
    for (void* m : instances_) table_->close(m);  // the destructor does not run
    throw;
  }
}

void* RtlBackend::open_instance(const char* fst) const {
  char err[512] = "";
  void* m = table_->open(&frame_, fst, err, sizeof err);
  if (m == nullptr) throw std::runtime_error("rtl backend (" + lib_->dir() + "): " + err);
  if (table_->load(m, words_.data(), static_cast<long>(words_.size()), err, sizeof err) != 0) {
    table_->close(m);
    throw std::runtime_error("rtl backend (" + lib_->dir() + "), weight load: " + err);
  }
  return m;
}

quant::RawMatrix RtlBackend::run(const quant::RawMatrix& in) const {
  check_frames(network(), in);
  std::lock_guard<std::mutex> lock(mutex_);
  const long frames = static_cast<long>(in.cols());
  quant::RawMatrix out(network().q.n_out(), in.cols());
  const long parts = std::min<long>(static_cast<long>(instances_.size()), std::max(1L, frames));
  std::vector<carmen_model_stats> stats(static_cast<std::size_t>(parts));
  std::vector<std::string> errors(static_cast<std::size_t>(parts));
  auto work = [&](long k) {
    const long lo = frames * k / parts, hi = frames * (k + 1) / parts;
    char err[512] = "";
    if (table_->run(instances_[static_cast<std::size_t>(k)], in.data() + lo * frame_.n_in,
                    hi - lo, out.data() + lo * frame_.n_out, fst_frames_,
                    &stats[static_cast<std::size_t>(k)], err, sizeof err) != 0)
      errors[static_cast<std::size_t>(k)] = err;
  };
  std::vector<std::thread> pool;
  for (long k = 1; k < parts; ++k) pool.emplace_back(work, k);
  work(0);
  for (auto& t : pool) t.join();
  for (std::size_t k = 0; k < stats.size(); ++k) {
    if (errors[k].empty() && (stats[k].frame_err || stats[k].load_err))
      errors[k] = stats[k].frame_err ? "frame_err_o rose: the core lost count of the slopes"
                                     : "load_err_o rose: the core lost count of the load words";
    if (!errors[k].empty())
      throw std::runtime_error("rtl backend (" + lib_->dir() + "): " + errors[k]);
  }
  account(stats);
  return out;
}

void RtlBackend::account(const std::vector<carmen_model_stats>& stats) const {
  cycles_.first_latency = stats[0].first_latency;
  cycles_.interval_measured = false;
  for (const carmen_model_stats& s : stats) {
    if (!cycles_.interval_measured && s.frames >= 2) {
      cycles_.interval = s.interval;
      cycles_.interval_measured = true;
    }
    cycles_.cycles += s.cycles;
    cycles_.frames += s.frames;
    cycles_.act_sat = cycles_.act_sat || s.act_sat;
    cycles_.out_sat = cycles_.out_sat || s.out_sat;
  }
}

long long RtlBackend::clock_bare(const quant::RawMatrix& in, long long n) const {
  check_frames(network(), in);
  std::lock_guard<std::mutex> lock(mutex_);
  if (bare_ == nullptr) bare_ = open_instance(nullptr);
  return table_->clock_bare(bare_, in.data(), static_cast<long>(in.cols()), n);
}

const RtlBackend& as_rtl(const FixedPointBackend& b) {
  const auto* r = dynamic_cast<const RtlBackend*>(&b);
  if (r == nullptr) throw std::logic_error("not the rtl backend: " + to_string(b.kind()));
  return *r;
}

}  // namespace

std::string to_string(BackendKind k) {
  switch (k) {
    case BackendKind::kFloat:
      return "float";
    case BackendKind::kFixed:
      return "fixed";
    case BackendKind::kHls:
      return "hls";
    case BackendKind::kRtl:
      return "rtl";
  }
  return "?";
}

BackendKind parse_backend(const std::string& name, const std::string& option) {
  std::string names;
  for (BackendKind k : kKinds) {
    if (to_string(k) == name) return k;
    names += (names.empty() ? "" : ", ") + to_string(k);
  }
  throw ConfigError(option + ": unknown backend '" + name + "' (the backends: " + names + ")");
}

std::vector<BackendKind> parse_backends(const std::string& list, const std::string& option) {
  std::vector<BackendKind> out;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const BackendKind k = parse_backend(list.substr(start, comma - start), option);
    for (BackendKind seen : out)
      if (seen == k) throw ConfigError(option + ": backend '" + to_string(k) + "' given twice");
    out.push_back(k);
    start = comma + 1;
  }
  return out;
}

Eigen::MatrixXf FixedPointBackend::reconstruct(
    const Eigen::Ref<const Eigen::MatrixXf>& slopes) const {
  return quant::output_nm(net_.q, run(quant::quantize_inputs(net_.q, slopes, &counters_)))
      .cast<float>();
}

std::unique_ptr<FixedPointBackend> fixed_backend(quant::LaidOutNetwork net) {
  return std::make_unique<FixedBackend>(std::move(net));
}

int parse_weight_ram(const std::string& name, const std::string& option) {
  for (const auto& w : quant::kWeightRams)
    if (name == w.name) return quant::code(w.mode);
  throw ConfigError(option + ": '" + name + "' is no weight RAM (" +
                    quant::spellings(quant::kWeightRams) + ")");
}

carmen_hls::Shape cycle_shape(const quant::LaidOutNetwork& net) {
  const quant::FrameShape f = quant::frame_shape(net.q);
  return {f.n_in, f.n_hidden, f.n_out, net.lanes};
}

std::unique_ptr<FixedPointBackend> open_backend(BackendKind kind, const std::string& net_dir,
                                                const BackendOptions& opt) {
  return open_backend(kind, quant::read_network(net_dir), net_dir, opt);
}

std::unique_ptr<FixedPointBackend> open_backend(BackendKind kind, quant::LaidOutNetwork net,
                                                const std::string& net_dir,
                                                const BackendOptions& opt) {
  detail::ModelPlace place{opt.model_cache, "", opt.progress};
  switch (kind) {
    case BackendKind::kFixed:
      return fixed_backend(std::move(net));
    case BackendKind::kHls:
      place.prebuilt = opt.hls_model;
      return std::make_unique<HlsBackend>(std::move(net), net_dir, place);
    case BackendKind::kRtl:
      place.prebuilt = opt.rtl_model;
      return std::make_unique<RtlBackend>(std::move(net), net_dir, opt, place);
    case BackendKind::kFloat:
      break;
  }
  throw ConfigError("the float backend runs float weights (carmen train), not a quantised "
                    "network directory");
}

RtlCycles rtl_cycles(const FixedPointBackend& backend) { return as_rtl(backend).cycles(); }

long long rtl_clock_bare(const FixedPointBackend& backend, const quant::RawMatrix& in,
                         long long cycles) {
  return as_rtl(backend).clock_bare(in, cycles);
}

}  // namespace carmen::host
