// Frames for the long stress benches (ctest label long) and the integer reference's answer for
// them. Every frame is made from a seed and its block's index alone (sim::Rng streams), so a
// failing block is regenerated exactly from the seed the bench prints. The frames cover the
// whole input word (full scale, beyond it, zeros, alternating signs, random slopes at scales
// from 1/200 of full scale to 4 times it) and boundaries of the narrowings: the input format's
// rounding ties and saturation thresholds, a layer-1 sum exactly on an act_in rounding tie or
// a step of the activation, the last sum that fits act_in beside the first that overflows, and
// two frames one input LSB apart on either side of the output's overflow (no Zernike over,
// then one). The output's rounding ties are met at random only. Frames are grouped in
// segments, each meant to start from reset, so that the sticky saturation flags say something
// about the frames of one segment.
//
// The expected values come from quant::reference_frame (the oracle), checked against
// quant::reference_batch on the same frames: the fixed implementation under stress too. The
// generator steers frames with the contract's layer-1 sum (docs/datapath.md) and checks every
// steered frame against the oracle; it never supplies an expected value.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "carmen/quant/network.h"
#include "carmen/sim/rng.h"

namespace carmen::testbench::stress {

/// What a frame was made to exercise.
enum class Kind {
  kGauss,            ///< normal slopes, sigma 1/200 to 4 times the input's full scale
  kUniformRaw,       ///< input words uniform over the whole format
  kPattern,          ///< all at the maximum, the minimum or zero; alternating; one slope at a limit
  kBeyondFullScale,  ///< slopes 1 to 100 times full scale: the input format saturates
  kInputBoundary,    ///< every slope on an input rounding tie or next to a saturation threshold
  kActInEdge,        ///< one neuron's layer-1 sum on an act_in rounding tie or activation step
  kActInOverflow,    ///< pair: one neuron's sum the last that fits act_in, then the first over
  kOutputOverflow,   ///< pair one input LSB apart: no Zernike overflows the output, then one does
};
inline constexpr int kKinds = 8;
const char* name(Kind k);

/// Frames in segments; a bench resets the core before each segment.
struct Block {
  quant::RawMatrix in;         ///< input raws, n_in x frames
  std::vector<Kind> kind;      ///< per frame
  std::vector<long> segments;  ///< first frame of each segment: ascending, the first 0
  long input_saturations = 0;  ///< slopes the input format clipped (quantize_inputs)
  long misses = 0;             ///< steered frames that missed their target (replaced)
  long segment_end(std::size_t s) const {
    return s + 1 < segments.size() ? segments[s + 1] : static_cast<long>(kind.size());
  }
};

/// Deterministic blocks of stress frames for one network.
class FrameSource {
 public:
  /// `q` must outlive the source. Throws std::invalid_argument if act_in is finer than the
  /// layer-1 sum (the frames steer sums onto act_in's grid).
  FrameSource(const quant::QuantizedNetwork& q, std::uint64_t seed);
  /// Block `index` of `frames` frames: the same whatever was asked before.
  Block block(long index, long frames) const;

 private:
  long ordinary(Kind k, sim::Rng& rng, std::int64_t* x) const;
  bool act_edge(sim::Rng& rng, std::int64_t* x) const;
  bool act_pair(sim::Rng& rng, std::int64_t* fit, std::int64_t* over) const;
  bool pair_end(sim::Rng& rng, bool over, std::vector<std::int64_t>* x) const;
  bool output_pair(sim::Rng& rng, std::int64_t* fit, std::int64_t* over) const;

  const quant::QuantizedNetwork& q_;
  std::uint64_t seed_;
  int shift_ = 0;                    ///< bits of a layer-1 sum below act_in's LSB
  std::vector<std::int64_t> reach_;  ///< largest |layer-1 sum| per neuron, inputs in range
  /// act_in's overflow thresholds (layer-1 sums: the first over above 0, the last below; 0:
  /// out of reach)
  std::int64_t act_over_hi_ = 0, act_over_lo_ = 0;
  /// Directions in input space (raws per unit of distance) that take a Zernike over the output
  std::vector<std::vector<double>> out_dirs_;
  std::vector<std::vector<std::int64_t>> calm_;  ///< frames on which no Zernike overflows
};

/// The integer reference's answer for a block.
struct Expected {
  quant::RawMatrix out;     ///< Zernike raws, n_out x frames
  quant::RawMatrix hidden;  ///< act_out raws, n_hidden x frames
  /// Per frame, the sums that saturated act_in and the Zernikes that saturated the output (the
  /// sticky flags after a frame: any of these since reset).
  std::vector<int> act_in_saturations, output_saturations;
};

/// The oracle on every frame; each segment through reference_batch too, which must give the same
/// words and saturation counts: otherwise `fixed_error` says where first (hex, frame, mode).
Expected expect(const quant::QuantizedNetwork& q, const Block& b, std::string* fixed_error);

/// What a bench ran, for its log.
struct Tally {
  long frames = 0, segments = 0, input_saturations = 0, misses = 0;
  long act_in_saturations = 0, output_saturations = 0;
  /// pairs whose flag was clear after the first frame and set after the second
  long act_flag_edges = 0, out_flag_edges = 0;
  std::array<long, kKinds> per_kind{};
  void add(const Block& b, const Expected& e);
  std::string summary() const;
};

}  // namespace carmen::testbench::stress
