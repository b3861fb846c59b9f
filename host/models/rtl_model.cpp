// The rtl backend's model: carmen_core verilated for one network's parameters, clocked by
// carmen_tb::CoreDriver, behind model_api.h's table. Not part of carmen's build: carmen
// compiles it at run time with Verilator (host/src/model_cache.cpp), beside model_build.h, which
// the builder writes (the parameters and the weight RAM). Verilated with --trace-fst, as the
// benches' models are: a waveform is written only when open() is given a file.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "Vcarmen_core.h"
#include "carmen_tb/core_driver.h"
#include "model_api.h"
#include "model_build.h"

namespace {

using Driver = carmen_tb::CoreDriver<Vcarmen_core>;

struct Instance {
  VerilatedContext ctx;
  std::unique_ptr<Vcarmen_core> core;
  std::unique_ptr<VerilatedFstC> trace;
  std::unique_ptr<Driver> driver;
  carmen_model_frame frame{};
  long bare_next = 0;  ///< clock_bare's place in its frames (it streams on from call to call)
  int bare_slope = 0;
};

void fail(char* err, int size, const std::string& msg) {
  if (err != nullptr && size > 0) std::snprintf(err, static_cast<std::size_t>(size), "%s", msg.c_str());
}

/// Reset, and wait for the core to open its slope input.
bool restart(Instance& m, char* err, int err_size) {
  m.driver->reset();
  if (m.driver->wait_ready(4 * 1024) >= 4 * 1024) {
    fail(err, err_size, "s_ready_o did not rise after reset");
    return false;
  }
  return true;
}

void* open_model(const carmen_model_frame* frame, const char* fst, char* err, int err_size) {
  auto m = std::make_unique<Instance>();
  m->frame = *frame;
  m->ctx.fatalOnError(false);  // an RTL error is reported to carmen, not abort()
  m->ctx.randReset(0);
  if (fst != nullptr) m->ctx.traceEverOn(true);
  m->core = std::make_unique<Vcarmen_core>(&m->ctx, "core");
  if (fst != nullptr) {
    m->trace = std::make_unique<VerilatedFstC>();
    m->core->trace(m->trace.get(), 99);
    m->trace->open(fst);
  }
  const carmen_tb::PortShape shape{frame->n_in, frame->n_out, frame->in_width, frame->out_width,
                                   frame->out_signed != 0};
  m->driver = std::make_unique<Driver>(*m->core, m->ctx, shape, m->trace.get());
  if (!restart(*m, err, err_size)) return nullptr;
  return m.release();
}

void close_model(void* p) {
  auto* m = static_cast<Instance*>(p);
  m->core->final();
  if (m->trace) m->trace->close();
  delete m;
}

int load(void* p, const std::uint64_t* words, long n, char* err, int err_size) {
  auto& m = *static_cast<Instance*>(p);
  const std::vector<std::uint64_t> w(words, words + n);
  const carmen_tb::LoadResult r = m.driver->load(w, 4 * static_cast<long long>(n) + 100000);
  if (!r.violations.empty()) return fail(err, err_size, r.violations.front()), 1;
  if (r.rtl_error) return fail(err, err_size, "the RTL reported an error during the load"), 1;
  if (r.words != w.size())
    return fail(err, err_size, "the weight load stalled after " + std::to_string(r.words) +
                                   " of " + std::to_string(n) + " words"), 1;
  if (r.load_err) return fail(err, err_size, "load_err_o: the last flag was off the count"), 1;
  if (m.driver->wait_ready(4 * 1024) >= 4 * 1024)
    return fail(err, err_size, "s_ready_o did not rise after the weight load"), 1;
  return 0;
}

/// The cycles a run may take: twice the cycle model's interval per frame, plus the pipeline's
/// fill (a stalled core is an error, not a hang).
long long cycle_limit(const carmen_model_frame& f, long frames) {
  return 2 * (frames + 2) * f.interval_cycles + 10000;
}

int run_part(Instance& m, const std::int64_t* in, long frames, std::int64_t* out,
             carmen_model_stats* stats, bool first_part, char* err, int err_size) {
  const carmen_tb::StreamResult r =
      m.driver->stream(in, frames, carmen_tb::StreamOptions{}, cycle_limit(m.frame, frames));
  if (!r.violations.empty()) return fail(err, err_size, r.violations.front()), 1;
  if (r.rtl_error) return fail(err, err_size, "the RTL reported an error (on stderr)"), 1;
  const std::size_t want = static_cast<std::size_t>(frames) * m.frame.n_out;
  if (r.zernikes.size() != want)
    return fail(err, err_size, "only " + std::to_string(r.zernikes.size()) + " of " +
                                   std::to_string(want) + " Zernikes in " +
                                   std::to_string(r.cycles) + " cycles"), 1;
  for (std::size_t k = 0; k < want; ++k) {
    out[k] = r.zernikes[k].raw;
    if (r.zernikes[k].last != (static_cast<int>(k % m.frame.n_out) == m.frame.n_out - 1))
      return fail(err, err_size, "m_last_o off the count at Zernike " + std::to_string(k)), 1;
  }
  stats->frames += frames;
  stats->cycles += r.cycles;
  if (first_part) {
    const std::size_t n_out = static_cast<std::size_t>(m.frame.n_out);
    stats->first_latency = r.zernikes[n_out - 1].cycle;
    stats->interval = frames > 1 ? r.zernikes[2 * n_out - 1].cycle - r.zernikes[n_out - 1].cycle : 0;
  }
  const carmen_tb::Zernike& last = r.zernikes.back();
  stats->act_sat = last.act_sat;
  stats->out_sat = last.out_sat;
  stats->frame_err = r.frame_err;
  stats->load_err = m.core->load_err_o;
  return 0;
}

int run(void* p, const std::int64_t* in, long frames, std::int64_t* out, long trace_frames,
        carmen_model_stats* stats, char* err, int err_size) {
  auto& m = *static_cast<Instance*>(p);
  *stats = carmen_model_stats{};
  if (frames < 1) return 0;
  // The traced frames first (at least two, so that the interval is measured and shows), then
  // the trace closed and the rest streamed on.
  long first = frames;
  if (m.trace && trace_frames >= 0) first = std::min(frames, std::max(2L, trace_frames));
  if (run_part(m, in, first, out, stats, true, err, err_size) != 0) return 1;
  if (m.trace && trace_frames >= 0) {
    m.trace->close();
    m.trace.reset();
    m.driver->set_trace(nullptr);
  }
  if (first < frames)
    return run_part(m, in + first * m.frame.n_in, frames - first, out + first * m.frame.n_out,
                    stats, false, err, err_size);
  return 0;
}

long long clock_bare(void* p, const std::int64_t* in, long frames, long long cycles) {
  auto& m = *static_cast<Instance*>(p);
  Vcarmen_core& c = *m.core;
  const long total = frames * m.frame.n_in;
  const std::uint64_t mask = (std::uint64_t{1} << m.frame.in_width) - 1;
  c.s_valid_i = 1;
  c.m_ready_i = 1;
  long next = m.bare_next % total;
  int slope = m.bare_slope;
  long long zernikes = 0;
  for (long long k = 0; k < cycles; ++k) {
    c.s_data_i = static_cast<std::uint64_t>(in[next]) & mask;
    c.s_last_i = slope == m.frame.n_in - 1;
    c.clk_i = 0;
    c.eval();
    m.ctx.timeInc(1);
    const bool accepted = c.s_ready_o;
    zernikes += c.m_valid_o;
    c.clk_i = 1;
    c.eval();
    m.ctx.timeInc(1);
    if (accepted) {
      if (++next == total) next = 0;
      if (++slope == m.frame.n_in) slope = 0;
    }
  }
  // The slope on offer stays on offer (AXI4-Stream): the next call goes on from here.
  m.bare_next = next;
  m.bare_slope = slope;
  return zernikes;
}

const carmen_rtl_model kTable = {CARMEN_MODEL_ABI, kModelParameters, kModelWeightRam, open_model,
                                 close_model,      load,             run,             clock_bare};

}  // namespace

extern "C" const carmen_rtl_model* carmen_rtl_model_table(void) { return &kTable; }
