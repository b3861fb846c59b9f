// The hls backend's model: the synthesis top carmen_top (hls/src/carmen_top.cpp) in C
// simulation, compiled against one network's carmen_net.h, behind model_api.h's table. Not part
// of carmen's build: carmen compiles it at run time (host/src/model_cache.cpp), beside
// model_build.h, which the builder writes (kModelConfig: the configuration it was compiled
// with). C++14, as an HLS flow compiles the kernel.
#include <cstdio>
#include <string>

#include "carmen_hls/carmen_top.h"
#include "model_api.h"
#include "model_build.h"

namespace {

typedef carmen_net Cfg;

int run(const std::int64_t* in, long frames, std::int64_t* out, carmen_model_stats* stats,
        char* err, int err_size) {
  *stats = carmen_model_stats();
  hls::stream<carmen_hls::axis_beat<Cfg::input_t> > slopes;
  hls::stream<carmen_hls::axis_beat<Cfg::output_t> > zernikes;
  for (long f = 0; f < frames; ++f) {
    for (int i = 0; i < Cfg::n_in; ++i) {
      carmen_hls::axis_beat<Cfg::input_t> beat;
      beat.data = carmen_hls::from_raw<Cfg::input_t>(in[f * Cfg::n_in + i]);
      beat.last = i == Cfg::n_in - 1;
      slopes.write(beat);
    }
    carmen_top(slopes, zernikes);
    for (int m = 0; m < Cfg::n_out; ++m) {
      if (zernikes.empty()) {
        std::snprintf(err, static_cast<std::size_t>(err_size),
                      "frame %ld: carmen_top wrote %d of %d Zernikes", f, m, int(Cfg::n_out));
        return 1;
      }
      const carmen_hls::axis_beat<Cfg::output_t> beat = zernikes.read();
      if (beat.last != (m == Cfg::n_out - 1)) {
        std::snprintf(err, static_cast<std::size_t>(err_size),
                      "frame %ld, Zernike %d: the last flag is off the count", f, m);
        return 1;
      }
      out[f * Cfg::n_out + m] = carmen_hls::to_raw(beat.data);
    }
    if (!slopes.empty() || !zernikes.empty()) {
      std::snprintf(err, static_cast<std::size_t>(err_size),
                    "frame %ld: carmen_top left slopes unread or wrote extra Zernikes", f);
      return 1;
    }
    ++stats->frames;
  }
  return 0;
}

const carmen_hls_model kTable = {CARMEN_MODEL_ABI, kModelConfig, run};

}  // namespace

extern "C" const carmen_hls_model* carmen_hls_model_table(void) { return &kTable; }
