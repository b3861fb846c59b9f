// The quantised CARMEN network and its bit-accurate integer reference.
//
// Data path (the contract is docs/datapath.md):
//   x  = slopes quantised to `input`                      (host side)
//   a1 = W1 x + b1, exact integer sum                     (accumulator 1, frac F_in + F_w1)
//   u  = a1 narrowed to `act_in`                          (quantisation + overflow of act_in)
//   h  = sigmoid table(u) in `act_out`                    (symmetric table, see SigmoidTable)
//   a2 = W2 h + b2, exact integer sum                     (accumulator 2, frac F_out_h + F_w2)
//   z  = a2 narrowed to `output`                          (Zernikes, nm)
// The float model's input and output scaling are folded into W1, b1, W2, b2 (Mlp::folded), so
// the hardware sees slopes in arcsec and produces Zernikes in nm.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "carmen/quant/fixed.h"
#include "carmen/recon/mlp.h"

namespace carmen::quant {

using RawMatrix = Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic>;
using RawVector = Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>;

/// sigmoid(u) by a table of `size` entries over |u| in [0, range): entry k is sigmoid at the
/// bin centre (k + 0.5) range/size in act_out. u >= 0 reads entry min(|u| / step, size-1);
/// u < 0 uses the symmetry sigmoid(-u) = 1 - sigmoid(u). Indexing the magnitude (a floor of a
/// non-negative number) keeps the bins symmetric about 0: a naive (int)(u size / range) of a
/// signed u truncates towards zero and makes the bin at 0 twice as wide.
struct SigmoidTable {
  int size = 1024;     ///< a power of two
  int range_log2 = 3;  ///< range = 2^range_log2 (8: sigmoid(8) = 0.99966)
};

struct Precision {
  Format input{true, 16, 3, Quant::kRndConv, Overflow::kSat};     ///< slopes, arcsec
  Format w1{true, 16, 0, Quant::kRndConv, Overflow::kSat};        ///< int bits: auto
  Format act_in{true, 16, 5, Quant::kRndConv, Overflow::kSat};    ///< sigmoid input
  Format act_out{false, 16, 0, Quant::kRndConv, Overflow::kSat};  ///< sigmoid output
  Format w2{true, 16, 0, Quant::kRndConv, Overflow::kSat};        ///< int bits: auto
  Format output{true, 16, 12, Quant::kRndConv, Overflow::kSat};   ///< Zernikes, nm
  int bias_width = 32;  ///< biases are stored at their accumulator's fraction, this wide
  bool auto_weight_int_bits = true;  ///< w1/w2 integer bits from the largest |weight|
  SigmoidTable sigmoid;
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
  RawMatrix w1, w2;   ///< raw integers (n_hidden x n_in, n_out x n_hidden)
  RawVector b1_raw, b2_raw;
  RawVector sigmoid;  ///< table entries, act_out raw
  /// Largest |accumulator| any input in range can reach (raw), per layer: the proof.
  std::int64_t acc1_bound = 0, acc2_bound = 0;
  int n_in() const { return static_cast<int>(w1.cols()); }
  int n_hidden() const { return static_cast<int>(w1.rows()); }
  int n_out() const { return static_cast<int>(w2.rows()); }
};

/// Quantises a float network (its scaling folded first). Throws std::invalid_argument if the
/// accumulators cannot be proven free of overflow within 62 bits for every input in range.
QuantizedNetwork quantize(const recon::Mlp& net, const Precision& p);

/// Slopes (arcsec) to input raws, counting saturations.
RawMatrix quantize_inputs(const QuantizedNetwork& q, const Eigen::Ref<const Eigen::MatrixXf>& x,
                          Counters* c = nullptr);

/// The oracle: one frame, plain loops over 64-bit integers.
void reference_frame(const QuantizedNetwork& q, const std::int64_t* in, std::int64_t* out,
                     Counters* c = nullptr);

/// The same arithmetic for a batch (frames as columns), fast: the sums run as double GEMMs,
/// exact because the accumulator bounds (< 2^53) are proven at quantisation, falling back to
/// 64-bit integer products when they are not.
RawMatrix reference_batch(const QuantizedNetwork& q, const RawMatrix& in, Counters* c = nullptr);

/// The memory layout of a layer's weights over `lanes` MAC lanes: output neuron j belongs to
/// lane j mod L as its (j div L)-th neuron; lane l's bank holds, neuron after neuron, the n_in
/// weights in input order: bank_l[k n_in + i] = W[k L + l][i], k < ceil(n_out / L). Neurons
/// past n_out (when L does not divide it) are zero padding.
std::vector<RawVector> weight_banks(const RawMatrix& w, int lanes);

/// Raw outputs to nm.
Eigen::MatrixXd output_nm(const QuantizedNetwork& q, const RawMatrix& out);

}  // namespace carmen::quant
