// The C interface between carmen and the hardware models it builds at run time (host/src/
// model_cache.cpp): each model is a shared library, opened with dlopen, exporting one function
// that returns its table. A model carries the parameters it was built for, so that the host can
// refuse a network it was not built for, field by field. Plain C types only: the library and
// carmen are compiled separately.
#ifndef CARMEN_MODEL_API_H_
#define CARMEN_MODEL_API_H_

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/// Bumped whenever a table below changes; carmen refuses a model of another version.
#define CARMEN_MODEL_ABI 1

/// The frame as the model's ports see it, and the cycle model's interval (what bounds a run:
/// a core that takes far longer has stalled, an error rather than a hang).
typedef struct {
  int n_in, n_out;    /* slopes and Zernikes per frame */
  int in_width;       /* bits of a slope word */
  int out_width;      /* bits of a Zernike word */
  int out_signed;     /* Zernike words sign-extend */
  long long interval_cycles;  /* carmen_hls::interval_cycles of the network on its lanes */
} carmen_model_frame;

/// What a run measured (rtl models; the hls model fills only frames).
typedef struct {
  long frames;                  /* frames whose Zernikes came out */
  long long cycles;             /* cycles clocked */
  long long first_latency;      /* first slope accepted -> frame 0's last Zernike valid */
  long long interval;           /* frame 0's last Zernike -> frame 1's (0 with one frame) */
  int act_sat, out_sat;         /* sticky saturation flags at the end */
  int frame_err, load_err;      /* sticky framing flags at the end */
} carmen_model_stats;

/// The RTL model: a Verilated carmen_core, clocked by carmen_tb::CoreDriver.
typedef struct {
  int abi;
  /// carmen_core's parameters it was verilated with (quant::verilator_parameter_file of the
  /// network, images left out), and the weight RAM (carmen_pkg::WeightRam* code).
  const char* parameters;
  int weight_ram;
  /// A model instance (own VerilatedContext), reset, its weights not yet loaded. fst: a waveform
  /// file, or null. Returns null and fills err on failure.
  void* (*open)(const carmen_model_frame* frame, const char* fst, char* err, int err_size);
  void (*close)(void* model);
  /// Streams the words through the weight-load port; 0 on success.
  int (*load)(void* model, const uint64_t* words, long n, char* err, int err_size);
  /// Streams `frames` frames of input raws (n_in each, frame after frame) back to back and
  /// takes the Zernikes (n_out each); stops tracing after trace_frames frames (-1: never). 0 on
  /// success; a protocol breach, an RTL error or a stalled core is an error with a message.
  int (*run)(void* model, const int64_t* in, long frames, int64_t* out, long trace_frames,
             carmen_model_stats* stats, char* err, int err_size);
  /// The bare clocking loop of testbench/tests/bench_rtl_speed.cpp on the same model, slopes
  /// offered every cycle and the output never stalled, for `cycles` cycles over the frames
  /// given (round and round, going on from where the last call stopped): what the backend's
  /// own speed is compared with. Returns the Zernikes that came out. The core is left mid-frame:
  /// an instance used for this is used for nothing else.
  long long (*clock_bare)(void* model, const int64_t* in, long frames, long long cycles);
} carmen_rtl_model;

/// The HLS model: the synthesis top carmen_top in C simulation, compiled against one network's
/// carmen_net.h (its formats, lanes and ROM contents).
typedef struct {
  int abi;
  /// quant::hls_config_header of the network it was compiled with (no comment lines).
  const char* config;
  /// Streams the frames through carmen_top; 0 on success.
  int (*run)(const int64_t* in, long frames, int64_t* out, carmen_model_stats* stats, char* err,
             int err_size);
} carmen_hls_model;

const carmen_rtl_model* carmen_rtl_model_table(void);
const carmen_hls_model* carmen_hls_model_table(void);

#ifdef __cplusplus
}
#endif

#endif  // CARMEN_MODEL_API_H_
