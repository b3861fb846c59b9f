// The quantised CARMEN network and its bit-accurate integer reference.
//
// Data path (the contract is docs/datapath.md):
//   x  = slopes quantised to `input`                      (host side)
//   a1 = W1 x + b1, integer sum                           (accumulator 1, frac F_in + F_w1
//                                                          unless narrowed: acc1_width)
//   u  = a1 narrowed to `act_in`                          (quantisation + overflow of act_in)
//   h  = sigmoid(u) in `act_out`                          (table, interpolated table or PLAN)
//   a2 = W2 h + b2, integer sum                           (accumulator 2, frac F_h + F_w2)
//   z  = a2 narrowed to `output`                          (Zernikes, nm)
// The float model's input and output scaling are folded into W1, b1, W2, b2 (Mlp::folded), so
// the hardware sees slopes in arcsec and produces Zernikes in nm.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "carmen/quant/fixed.h"
#include "carmen/recon/mlp.h"

namespace carmen::quant {

using RawMatrix = Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic>;
using RawVector = Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>;

/// How the hidden activation sigmoid(u) is made from u in act_in (docs/datapath.md). The values
/// are the data path's codes (carmen/quant/contract.h spells them).
enum class SigmoidMethod {
  /// `size` entries over |u| in [0, range): entry k is sigmoid at the bin centre
  /// (k + 0.5) range / size; u reads entry min(|u| div step, size - 1).
  kTable = 0,
  /// `size` + 1 entries at the bin edges k range / size; linear interpolation between the two
  /// entries around |u|, the product rounded half up (AP_RND); |u| >= range reads the last.
  kInterp = 1,
  /// PLAN (Amin, Curtis & Hayes-Gill 1997): four segments with power-of-two slopes, no table.
  kPlan = 2,
};

/// Every method computes |u| and uses sigmoid(-u) = 1 - sigmoid(u) for u < 0. Indexing the
/// magnitude (a floor of a non-negative number) keeps the bins symmetric about 0: a naive
/// (int)(u size / range) of a signed u truncates towards zero and makes the bin at 0 twice as
/// wide.
struct Sigmoid {
  SigmoidMethod method = SigmoidMethod::kTable;
  int size = 1024;     ///< table bins, a power of two (unused by kPlan)
  int range_log2 = 3;  ///< range = 2^range_log2 (8: sigmoid(8) = 0.99966)
  /// Throws std::invalid_argument unless size and range_log2 are ones quantize accepts (a
  /// power of two >= 2, [-8, 8]; kPlan uses neither).
  void check() const;
  /// Throws std::invalid_argument unless act_in's fraction resolves the method: kPlan's
  /// breakpoint 2.375 needs 3 fractional bits, a table's step 2^range_log2 / size needs
  /// log2(size) - range_log2 (a coarser act_in would index it by a negative shift).
  void check_act_in(const Format& act_in) const;
};

/// Which integer bits are derived ("auto") instead of given: weights from their largest
/// |value| (exact, no headroom needed: they are the stored values), data tensors from the
/// largest |value| seen on calibration frames times 2^headroom_bits; a saturating act_in never
/// gets more integer bits than the sigmoid distinguishes (2^range_log2 for the table, twice that
/// for the interpolated table, 8 for PLAN), beyond which saturation changes no output.
struct AutoIntBits {
  bool input = false, w1 = true, act_in = false, w2 = true, output = false;
  int headroom_bits = 1;
  bool needs_calibration() const { return input || act_in || output; }
};

struct Precision {
  Format input{true, 16, 3, Quant::kRndConv, Overflow::kSat};     ///< slopes, arcsec
  Format w1{true, 16, 0, Quant::kRndConv, Overflow::kSat};        ///< int bits: auto
  Format act_in{true, 16, 5, Quant::kRndConv, Overflow::kSat};    ///< sigmoid input
  Format act_out{false, 16, 0, Quant::kRndConv, Overflow::kSat};  ///< sigmoid output
  Format w2{true, 16, 0, Quant::kRndConv, Overflow::kSat};        ///< int bits: auto
  Format output{true, 16, 12, Quant::kRndConv, Overflow::kSat};   ///< Zernikes, nm
  /// Biases are stored at their accumulator's fraction, this wide; 0: as wide as the
  /// accumulator (always enough: the overflow proof counts the biases).
  int bias_width = 0;
  /// Accumulator widths; 0 = exact (every product bit kept). A narrower accumulator keeps its
  /// integer bits (from the overflow proof) and drops fraction bits: each product is truncated
  /// (AP_TRN, an arithmetic shift) to the accumulator's fraction before it is added.
  int acc1_width = 0, acc2_width = 0;
  AutoIntBits auto_int;
  Sigmoid sigmoid;
};

/// Saturation counts of one run: how often each narrowing step clipped.
struct Counters {
  long input = 0, act_in = 0, output = 0;
  long frames = 0;
};

struct QuantizedNetwork {
  Precision precision;
  Format acc1, acc2;  ///< derived: exact accumulators, widths proven sufficient
  Format b1, b2;      ///< derived: the biases at their accumulator's fraction
  int acc1_drop = 0, acc2_drop = 0;  ///< product bits truncated before accumulation
  RawMatrix w1, w2;   ///< raw integers (n_hidden x n_in, n_out x n_hidden)
  RawVector b1_raw, b2_raw;
  RawVector sigmoid;  ///< table entries, act_out raw (size, size + 1 or none: see the method)
  /// Largest |accumulator| any input in range can reach (raw), per layer: the proof.
  std::int64_t acc1_bound = 0, acc2_bound = 0;
  int n_in() const { return static_cast<int>(w1.cols()); }
  int n_hidden() const { return static_cast<int>(w1.rows()); }
  int n_out() const { return static_cast<int>(w2.rows()); }
};

/// Quantises a float network (its scaling folded first). `calibration` (slopes in arcsec,
/// frames as columns) sets the integer bits of the data tensors marked auto; it may be null
/// when none is. Throws std::invalid_argument for an impossible precision, a missing
/// calibration, or accumulators that cannot be proven free of overflow within 62 bits for
/// every input in range.
QuantizedNetwork quantize(const recon::Mlp& net, const Precision& p,
                          const Eigen::MatrixXf* calibration = nullptr);

/// The precision with every 'auto' integer width resolved (weights from the folded network,
/// data tensors from the calibration frames), as quantize() resolves it.
Precision resolve(const recon::Mlp& net, const Precision& p, const Eigen::MatrixXf* calibration);

/// The activation of the contract on one act_in raw value: act_out raw.
std::int64_t sigmoid_raw(const QuantizedNetwork& q, std::int64_t u);

/// Largest |sigmoid_raw(u) - sigmoid(u)| over every act_in value u (exhaustive up to 2^22
/// values, a uniform stride beyond), in units of 1.
double sigmoid_max_error(const QuantizedNetwork& q);

std::string to_string(SigmoidMethod m);
/// "table", "interp" or "plan"; throws std::invalid_argument otherwise.
SigmoidMethod parse_sigmoid_method(const std::string& s);

/// Slopes (arcsec) to input raws, counting saturations.
RawMatrix quantize_inputs(const QuantizedNetwork& q, const Eigen::Ref<const Eigen::MatrixXf>& x,
                          Counters* c = nullptr);

/// The oracle: one frame, plain loops over 64-bit integers. `hidden`, if given, receives the
/// n_hidden activations (act_out raw), for benches that report the first differing neuron.
void reference_frame(const QuantizedNetwork& q, const std::int64_t* in, std::int64_t* out,
                     Counters* c = nullptr, std::int64_t* hidden = nullptr);

/// The arithmetic in which reference_batch computes a layer's sums: the narrowest that is
/// exact for every input in the layer's range, as the formats, the weights and the proven bound
/// (QuantizedNetwork::acc1_bound, acc2_bound) decide. Every choice gives the oracle's integers.
enum class SumArithmetic {
  kInt16,   ///< 16-bit operands, 32-bit sums: nothing dropped, the bound below 2^31
  kInt32,   ///< 32-bit products (each shifted by the dropped bits), 32-bit sums
  kDouble,  ///< a double GEMM: nothing dropped, the bound below 2^53
  kInt64,   ///< 64-bit loops: everything else
};
/// `layer`: 1 or 2 (std::invalid_argument otherwise).
SumArithmetic sum_arithmetic(const QuantizedNetwork& q, int layer);

/// The same arithmetic for a batch (frames as columns), fast: each layer's sums in its
/// sum_arithmetic, the frames in cache-sized chunks. The inputs must be raws of the input
/// format (std::invalid_argument otherwise: the narrow arithmetic relies on their range).
RawMatrix reference_batch(const QuantizedNetwork& q, const RawMatrix& in, Counters* c = nullptr);

/// The memory layout of a layer's weights over `lanes` MAC lanes: output neuron j belongs to
/// lane j mod L as its (j div L)-th neuron; lane l's bank holds, neuron after neuron, the n_in
/// weights in input order: bank_l[k n_in + i] = W[k L + l][i], k < ceil(n_out / L). Neurons
/// past n_out (when L does not divide it) are zero padding.
std::vector<RawVector> weight_banks(const RawMatrix& w, int lanes);

/// The layout of a layer whose lanes split the inputs instead (layer 2: lane l holds inputs
/// i = k L + l and each output is the sum of the lanes' partial sums): lane l's bank holds,
/// output after output, its ceil(n_in / L) weights, bank_l[m G + k] = W[m][k L + l] with
/// G = ceil(n_in / L); inputs past n_in are zero padding.
std::vector<RawVector> input_banks(const RawMatrix& w, int lanes);

/// Raw outputs to nm.
Eigen::MatrixXd output_nm(const QuantizedNetwork& q, const RawMatrix& out);

}  // namespace carmen::quant
