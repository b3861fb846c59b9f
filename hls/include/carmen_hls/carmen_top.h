// The synthesis top function (hls/src/carmen_top.cpp) for the generated configuration.
#ifndef CARMEN_HLS_CARMEN_TOP_H_
#define CARMEN_HLS_CARMEN_TOP_H_

#include "carmen_hls/mlp.h"
#include "carmen_net.h"

void carmen_top(hls::stream<carmen_hls::axis_beat<carmen_net::input_t> >& slopes,
                hls::stream<carmen_hls::axis_beat<carmen_net::output_t> >& zernikes);

#endif  // CARMEN_HLS_CARMEN_TOP_H_
