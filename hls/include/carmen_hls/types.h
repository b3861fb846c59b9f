// The one include for CARMEN HLS kernel code: the arbitrary-precision types (ap_int, ap_uint,
// ap_fixed, ap_ufixed) and hls::stream.
//
// By default these are carmen_hls's own compatible headers (hls/include/carmen_hls/ap_compat/),
// bit-accurate for widths up to 64, so the kernels build and run with a plain C++14 compiler.
// Define CARMEN_HLS_VENDOR_HEADERS (and put the Vitis HLS include directory, e.g.
// $XILINX_HLS/include, on the include path) to use the vendor's <ap_fixed.h>, <ap_int.h> and
// <hls_stream.h> instead: Vitis synthesis and co-simulation always do. Kernel code must use only
// the vendor API (never the compat-only carmen_* members) so that both choices compile.
#ifndef CARMEN_HLS_TYPES_H_
#define CARMEN_HLS_TYPES_H_

#ifdef CARMEN_HLS_VENDOR_HEADERS
#include <ap_fixed.h>
#include <ap_int.h>
#include <hls_stream.h>
#else
#ifdef __SYNTHESIS__
#error "Synthesis needs the vendor headers: define CARMEN_HLS_VENDOR_HEADERS (see hls/README.md)"
#endif
#include "carmen_hls/ap_compat/ap_fixed.h"
#include "carmen_hls/ap_compat/ap_int.h"
#include "carmen_hls/ap_compat/hls_stream.h"
#endif

#endif  // CARMEN_HLS_TYPES_H_
