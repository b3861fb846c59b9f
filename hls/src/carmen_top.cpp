// The synthesis top of the CARMEN data path: one frame of slopes in, one Zernike vector out,
// both AXI4-Stream, free-running (no block-level control). Compile it with the carmen_net.h
// that `carmen quantize --out DIR` wrote on the include path (-I DIR): the formats, the lane
// count and the ROM contents all come from there.
#include "carmen_hls/carmen_top.h"

#include "carmen_hls/mlp.h"

void carmen_top(hls::stream<carmen_hls::axis_beat<carmen_net::input_t> >& slopes,
                hls::stream<carmen_hls::axis_beat<carmen_net::output_t> >& zernikes) {
  CARMEN_HLS_PRAGMA(HLS INTERFACE mode = axis port = slopes)
  CARMEN_HLS_PRAGMA(HLS INTERFACE mode = axis port = zernikes)
  CARMEN_HLS_PRAGMA(HLS INTERFACE mode = ap_ctrl_none port = return )
  // One ROM bank per lane, as docs/datapath.md lays them out: layer 1 by neuron (dimension 1),
  // layer 2 by input (dimension 2).
  CARMEN_HLS_PRAGMA(HLS ARRAY_PARTITION variable = carmen_net_w1 cyclic factor =
                        carmen_net::lanes dim = 1)
  CARMEN_HLS_PRAGMA(HLS ARRAY_PARTITION variable = carmen_net_w2 cyclic factor =
                        carmen_net::lanes dim = 2)
  CARMEN_HLS_PRAGMA(HLS ARRAY_PARTITION variable = carmen_net_b1 cyclic factor = carmen_net::lanes)
  carmen_hls::carmen_mlp<carmen_net>(slopes, zernikes, carmen_net_w1, carmen_net_b1,
                                     carmen_net_sigmoid, carmen_net_w2, carmen_net_b2);
}
