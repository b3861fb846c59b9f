// The four implementations of CARMEN behind one interface (recon::Reconstructor: slopes in
// arcsec in, on-axis Zernikes in nm out):
//   float  the golden MLP (recon::MlpReconstructor, from float weights);
//   fixed  the integer reference (quant::reference_batch);
//   hls    the synthesis top carmen_top of hls/ in C simulation;
//   rtl    the Verilated carmen_core, fed cycle by cycle through its streaming ports, its weights
//          streamed in through the weight-load port from the ROM images, the cycles counted.
// The three fixed-point ones run a `carmen quantize` directory; slopes go to and Zernikes come
// from fixed point exactly as docs/datapath.md says (quant::quantize_inputs, quant::output_nm).
// hls and rtl run models carmen builds for the directory's network (cached; host/src/
// model_cache.h) or prebuilt ones.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "carmen/quant/manifest.h"
#include "carmen/recon/reconstructor.h"
#include "carmen_hls/latency.h"

namespace carmen::host {

enum class BackendKind { kFloat, kFixed, kHls, kRtl };

/// "float", "fixed", "hls", "rtl"; parse_backend throws ConfigError naming `option` (the
/// option or key it came from) and listing them.
std::string to_string(BackendKind k);
BackendKind parse_backend(const std::string& name, const std::string& option = "backend");
/// A comma-separated list ("fixed,hls,rtl"), each once.
std::vector<BackendKind> parse_backends(const std::string& list,
                                        const std::string& option = "backends");

/// A weight RAM's code (quant::kWeightRams: "banks", "spram", "spram_pairs"); ConfigError
/// naming `option`.
int parse_weight_ram(const std::string& name, const std::string& option = "weight_ram");

/// The iCE40 SPRAM a lane keeps its W1 and W2 banks in (--weight-ram spram, carmen_spram), or a
/// lane pair its W1 bytes and the even lane's W2 (spram_pairs): 16K words of 16 bits.
inline constexpr int kSpramWords = 16384, kSpramBits = 16;

/// The cycle model's shape of a network on its lanes (carmen_hls/latency.h).
carmen_hls::Shape cycle_shape(const quant::LaidOutNetwork& net);

struct BackendOptions {
  std::string model_cache;  ///< where built models are kept (empty: the default cache)
  std::string hls_model;    ///< a prebuilt HLS model directory (empty: built or cached)
  std::string rtl_model;    ///< a prebuilt RTL model directory
  /// Where the RTL keeps its weights (quant::kWeightRams): "banks" (block RAM) or "spram" (one
  /// iCE40 SPRAM of 16K x 16 bits per lane: the weights at most 16 bits wide, a lane's W1 and W2
  /// banks at most 16,384 words together; a network that breaks either is refused).
  std::string weight_ram = "banks";
  int threads = 1;          ///< rtl: model instances run side by side
  std::string fst;          ///< rtl: a waveform of the first fst_frames frames (one instance)
  long fst_frames = 2;      ///< at least 2: the interval between frames shows
  bool progress = true;     ///< a line on stderr when a model is built
};

/// What the rtl backend measured on the hardware model: the latency and interval of its last
/// run (measured on the first instance's share of the frames, streamed back to back from an
/// idle core; the interval on the first share of at least two frames), and totals since it
/// was opened.
struct RtlCycles {
  long long first_latency = 0;  ///< first slope accepted -> the first frame's last Zernike valid
  long long interval = 0;       ///< one frame's last Zernike -> the next one's
  bool interval_measured = false;  ///< a share of the last run had two frames or more
  long long cycles = 0;         ///< every cycle clocked, all instances
  long frames = 0;              ///< every frame run
  bool act_sat = false, out_sat = false;  ///< sticky saturation flags seen
};

/// A fixed-point implementation: input raws -> output raws, and, through the contract's
/// conversions, slopes -> Zernikes.
class FixedPointBackend : public recon::Reconstructor {
 public:
  explicit FixedPointBackend(quant::LaidOutNetwork net) : net_(std::move(net)) {}
  /// input raws (n_in x frames) -> output raws (n_out x frames).
  virtual quant::RawMatrix run(const quant::RawMatrix& in) const = 0;
  /// quant::quantize_inputs, run, quant::output_nm.
  Eigen::MatrixXf reconstruct(const Eigen::Ref<const Eigen::MatrixXf>& slopes) const override;
  /// Saturations counted since the backend was made: the input's by every backend (the host
  /// quantises the slopes), act_in's and the output's by the fixed backend (the RTL has sticky
  /// flags, RtlCycles). Not thread-safe: one backend per thread when counting.
  const quant::Counters& saturation() const { return counters_; }
  virtual BackendKind kind() const = 0;
  /// The model directory it runs (hls, rtl; empty for fixed).
  virtual std::string model_dir() const { return ""; }
  const quant::LaidOutNetwork& network() const { return net_; }

 protected:
  mutable quant::Counters counters_;

 private:
  quant::LaidOutNetwork net_;
};

/// A fixed-point backend for a `carmen quantize` directory (kind fixed, hls or rtl). Throws
/// quant::ManifestError / RomError for a bad directory, ConfigError for a prebuilt model of
/// another network (naming the field) or bad options, std::runtime_error when a model cannot
/// be built.
std::unique_ptr<FixedPointBackend> open_backend(BackendKind kind, const std::string& net_dir,
                                                const BackendOptions& opt = {});
/// The same for a directory already read (`net_dir` names it in messages).
std::unique_ptr<FixedPointBackend> open_backend(BackendKind kind, quant::LaidOutNetwork net,
                                                const std::string& net_dir,
                                                const BackendOptions& opt = {});

/// The fixed backend (the integer reference) of a network in memory.
std::unique_ptr<FixedPointBackend> fixed_backend(quant::LaidOutNetwork net);

/// The rtl backend's cycle counts of its last run (throws std::logic_error for another kind).
RtlCycles rtl_cycles(const FixedPointBackend& backend);

/// The bare clocking loop of bench_rtl_speed on the rtl backend's own model, for `cycles`
/// cycles: returns the Zernikes that came out. For a benchmark of the backend's overhead: an
/// instance of its own, opened and loaded at the first call, clocked on from call to call.
long long rtl_clock_bare(const FixedPointBackend& backend, const quant::RawMatrix& in,
                         long long cycles);

}  // namespace carmen::host
