// The cycle model of the CARMEN data path (docs/datapath.md, "Micro-architecture and cycle
// model"): L MAC lanes serve both layers in turn, one multiply-accumulate step per lane per
// cycle. Layer 1 runs output-stationary (G = ceil(n_hidden / L) groups of n_in steps), layer 2
// input-split (n_out outputs of G steps, then an adder tree over the lanes). The RTL is held to
// these numbers exactly; the HLS kernel has the same loop structure. C++14 constexpr.
#ifndef CARMEN_HLS_LATENCY_H_
#define CARMEN_HLS_LATENCY_H_

namespace carmen_hls {

constexpr int ceil_div(int a, int b) { return (a + b - 1) / b; }

/// Bits to index n things: the smallest r with 2^r >= n.
constexpr int clog2(int n) {
  int r = 0;
  while ((1 << r) < n) ++r;
  return r;
}

/// Pipeline depths of the hardware, in cycles.
struct PipelineDepths {
  int mac;  ///< step issued -> its product in the accumulator (weight read, multiply, add)
  int act;  ///< accumulator -> h written (narrowing, sigmoid read, symmetry)
  int out;  ///< reduced sum -> Zernike valid (rescale and round; overflow, output register)
};

/// The depths of rtl/ (its package mirrors them).
constexpr PipelineDepths kRtlDepths{3, 3, 2};

/// The network's shape and the lane count.
struct Shape {
  int n_in, n_hidden, n_out, lanes;
};

constexpr Shape kCarmenShape(int lanes) { return Shape{216, 216, 27, lanes}; }

/// Groups of lanes over the hidden units (layer-1 outputs, layer-2 inputs).
constexpr int groups(Shape s) { return ceil_div(s.n_hidden, s.lanes); }

/// Adder-tree depth of layer 2's reduction over the lanes.
constexpr int reduce_depth(Shape s) { return clog2(s.lanes); }

/// Cycles between layer 1's last step and layer 2's first: layer 2's step (0, G - 1) reads
/// h_l[G - 1], written mac + act cycles after layer 1's last step.
constexpr int bubble_cycles(Shape s, PipelineDepths d) {
  return d.mac + d.act - groups(s) > 0 ? d.mac + d.act - groups(s) : 0;
}

constexpr int layer1_steps(Shape s) { return groups(s) * s.n_in; }
constexpr int layer2_steps(Shape s) { return groups(s) * s.n_out; }

/// Cycles from one frame's first layer-1 step to the next frame's, back to back.
constexpr int interval_cycles(Shape s, PipelineDepths d) {
  return layer1_steps(s) + bubble_cycles(s, d) + layer2_steps(s);
}

/// First slope accepted (cycle 0) to last Zernike valid, slopes arriving every cycle and the
/// output never stalled: steps start at cycle 1, so the last layer-2 step issues at cycle
/// interval_cycles, its product lands mac cycles later, then the tree and the output stage.
constexpr int latency_cycles(Shape s, PipelineDepths d) {
  return interval_cycles(s, d) + d.mac + reduce_depth(s) + d.out;
}

/// The MAC-bound limit: every lane busy on a real weight every cycle.
constexpr int mac_bound_cycles(Shape s) {
  return ceil_div(s.n_in * s.n_hidden, s.lanes) + ceil_div(s.n_hidden * s.n_out, s.lanes);
}

static_assert(interval_cycles(kCarmenShape(8), kRtlDepths) == 6561, "8 lanes: 27 x 243 steps");
static_assert(mac_bound_cycles(kCarmenShape(8)) == 6561, "8 divides 216: no padding");
static_assert(bubble_cycles(kCarmenShape(216), kRtlDepths) == 5, "one group: wait for h");

}  // namespace carmen_hls

#endif  // CARMEN_HLS_LATENCY_H_
