// Drives a Verilated carmen_core through its ports, cycle by cycle: reset, the weight-load port,
// and the slope and Zernike streams (AXI4-Stream valid/ready, optionally with random stalls),
// counting cycles and recording every breach of the stream protocol seen from outside. Used by
// the benches (testbench/tests/core_bench.h, which turns breaches into test failures) and by the
// rtl backend's model (host/models/rtl_model.cpp, compiled by carmen at run time), so that the
// hardware is driven one way everywhere. Header-only, C++17, needs Verilator's headers only.
#pragma once

#include <verilated.h>
#include <verilated_fst_c.h>

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

namespace carmen_tb {

/// xorshift64*: stall patterns and test slopes (fast, seeded, no std distributions).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed * 0x9e3779b97f4a7c15ULL + 1) {}
  std::uint64_t next() {
    s_ ^= s_ >> 12;
    s_ ^= s_ << 25;
    s_ ^= s_ >> 27;
    return s_ * 0x2545f4914f6cdd1dULL;
  }
  /// true with probability percent / 100
  bool percent(int percent) { return percent >= 100 || static_cast<int>(next() % 100) < percent; }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t s_;
};

/// The frame as the ports see it.
struct PortShape {
  int n_in = 0, n_out = 0;  ///< slopes and Zernikes per frame
  int in_width = 0;         ///< bits of a slope word
  int out_width = 0;        ///< bits of a Zernike word
  bool out_signed = true;   ///< Zernike words sign-extend
};

/// One Zernike taken from the core.
struct Zernike {
  long long cycle;   ///< cycle it was valid and taken (0 = first slope accepted)
  std::int64_t raw;  ///< sign-extended word
  bool last;         ///< m_last_o
  bool act_sat;      ///< sticky act_in saturation flag at that cycle
  bool out_sat;      ///< sticky output saturation flag at that cycle
};

/// How the driver offers slopes and takes Zernikes.
struct StreamOptions {
  int valid_percent = 100;  ///< chance per cycle that the next slope is offered
  int ready_percent = 100;  ///< chance per cycle that m_ready_i is high
  /// Every this many Zernikes taken, hold m_ready_i low for long_stall_cycles (0: never): long
  /// enough to fill the output FIFO and back-pressure the input.
  long long long_stall_every = 0;
  long long long_stall_cycles = 0;
  std::uint64_t seed = 1;
  bool record_slope_cycles = false;  ///< fill StreamResult::slope_cycles
  /// Take every Zernike before returning; false: return once the last slope is in, the frames
  /// still in flight (their Zernikes come out during a load() that follows).
  bool drain = true;
};

struct StreamResult {
  std::vector<Zernike> zernikes;
  std::vector<long long> slope_cycles;  ///< cycle each slope was accepted (if recorded)
  long long cycles = 0;                 ///< cycles driven
  long long input_stalls = 0;           ///< cycles with s_valid_i && !s_ready_o
  long long output_stalls = 0;          ///< cycles with m_valid_o && !m_ready_i
  bool frame_err = false;               ///< frame_err_o at the end
  bool rtl_error = false;               ///< an RTL assertion or $fatal fired
  std::vector<std::string> violations;  ///< stream-protocol breaches seen from outside
};

/// What a weight load took.
struct LoadResult {
  long long waited = 0;           ///< cycles w_valid_i was high before the first word went in
  long long cycles = 0;           ///< cycles from the first word accepted to the last
  std::size_t words = 0;          ///< words accepted
  std::vector<Zernike> zernikes;  ///< Zernikes taken meanwhile (frames still in flight)
  bool load_err = false;          ///< load_err_o afterwards
  bool rtl_error = false;
  std::vector<std::string> violations;
};

/// \tparam Model  a Verilated carmen_core (or a model with its ports)
template <class Model>
class CoreDriver {
 public:
  /// `trace`, if not null, receives a dump at every half cycle.
  CoreDriver(Model& m, VerilatedContext& ctx, const PortShape& shape,
             VerilatedFstC* trace = nullptr)
      : m_(m), ctx_(ctx), shape_(shape), trace_(trace) {
    m_.clk_i = 0;
    m_.rst_ni = 1;
    m_.s_valid_i = 0;
    m_.s_data_i = 0;
    m_.s_last_i = 0;
    m_.m_ready_i = 0;
    m_.w_valid_i = 0;
    m_.w_data_i = 0;
    m_.w_last_i = 0;
    eval();
  }

  void set_trace(VerilatedFstC* trace) { trace_ = trace; }
  long long cycle() const { return cycle_; }
  bool error() const { return ctx_.gotError(); }

  /// Evaluates the model with the inputs as set, dumps the trace, advances the time by one
  /// step (every evaluation its own time in the waveform).
  void eval() {
    m_.eval();
    if (trace_ != nullptr) trace_->dump(ctx_.time());
    ctx_.timeInc(1);
  }

  /// Settle the inputs, then one rising edge.
  void tick() {
    m_.clk_i = 0;
    eval();
    m_.clk_i = 1;
    eval();
    ++cycle_;
  }

  /// Asserts rst_ni for `cycles` cycles (asynchronously, mid-cycle), then releases it.
  void reset(int cycles = 3) {
    m_.s_valid_i = 0;
    m_.m_ready_i = 0;
    m_.rst_ni = 0;
    eval();
    for (int c = 0; c < cycles; ++c) tick();
    m_.rst_ni = 1;
    eval();
  }

  /// Cycles until s_ready_o rises, at most `limit`.
  int wait_ready(int limit = 1000) {
    int n = 0;
    m_.clk_i = 0;
    eval();
    while (!m_.s_ready_o && n < limit) {
      tick();
      m_.clk_i = 0;
      eval();
      ++n;
    }
    return n;
  }

  /// Streams the words into the weight-load port (offered from the first cycle, one a cycle),
  /// taking Zernikes meanwhile; w_last_i on word last_at (-1: the last word). Call it between
  /// frames: with no frame partly sent, a pending load must hold every slope off.
  LoadResult load(const std::vector<std::uint64_t>& words, long long max_cycles,
                  long last_at = -1) {
    const std::size_t last = last_at < 0 ? words.size() - 1 : static_cast<std::size_t>(last_at);
    LoadResult r;
    long long n = 0, first = -1;
    m_.s_valid_i = 0;
    while (r.words < words.size() && n < max_cycles && !error()) {
      m_.w_valid_i = 1;
      m_.w_data_i = static_cast<std::remove_reference_t<decltype(m_.w_data_i)>>(words[r.words]);
      m_.w_last_i = r.words == last;
      m_.m_ready_i = 1;
      m_.clk_i = 0;
      eval();
      // The core registers the request: from the cycle after w_valid_i rises, no new frame.
      if (n > 0 && m_.s_ready_o)
        r.violations.push_back("slopes open while a load is pending, cycle " +
                               std::to_string(cycle_));
      if (m_.m_valid_o) r.zernikes.push_back(taken(cycle_));
      if (m_.w_ready_o) {
        if (first < 0) first = cycle_;
        ++r.words;
      }
      if (first < 0) ++r.waited;
      m_.clk_i = 1;
      eval();
      ++cycle_;
      ++n;
    }
    r.cycles = cycle_ - first;
    m_.w_valid_i = 0;
    m_.w_last_i = 0;
    m_.m_ready_i = 0;
    r.load_err = m_.load_err_o != 0;
    r.rtl_error = error();
    return r;
  }

  /// Streams `frames` frames of input raws (n_in per frame, frame after frame) and takes every
  /// Zernike (or, without opt.drain, those out by the last slope); cycles count from the first
  /// slope accepted. Stops on an RTL error or when max_cycles pass.
  StreamResult stream(const std::int64_t* in, long frames, const StreamOptions& opt,
                      long long max_cycles) {
    StreamResult r;
    Rng rng(opt.seed);
    const long total = frames * shape_.n_in;
    const std::size_t want = static_cast<std::size_t>(frames) * shape_.n_out;
    const std::uint64_t in_mask = mask(shape_.in_width);
    r.zernikes.reserve(want);
    long next = 0;
    int slope = 0;  // next % n_in
    bool offered = false;
    long long t0 = -1, stall_left = 0;
    bool prev_stalled = false;
    std::uint64_t prev_data = 0;
    bool prev_last = false;
    while ((opt.drain ? r.zernikes.size() < want : next < total) && r.cycles < max_cycles &&
           !error()) {
      if (!offered && next < total && rng.percent(opt.valid_percent)) {
        offered = true;
        m_.s_data_i = static_cast<std::remove_reference_t<decltype(m_.s_data_i)>>(
            static_cast<std::uint64_t>(in[next]) & in_mask);
        m_.s_last_i = slope == shape_.n_in - 1;
      }
      m_.s_valid_i = offered;
      bool ready = rng.percent(opt.ready_percent);
      if (stall_left > 0) {
        ready = false;
        --stall_left;
      }
      m_.m_ready_i = ready;
      m_.clk_i = 0;
      eval();
      // What this cycle transfers (the edge below takes it).
      const bool accepted = offered && m_.s_ready_o;
      const bool valid = m_.m_valid_o;
      if (offered && !accepted && t0 >= 0) ++r.input_stalls;
      if (valid && !ready) ++r.output_stalls;
      // AXI4-Stream, checked from outside: a stalled Zernike stays, unchanged.
      if (prev_stalled) check_held(prev_data, prev_last, r);
      prev_stalled = valid && !ready;
      if (prev_stalled) {
        prev_data = static_cast<std::uint64_t>(m_.m_data_o);
        prev_last = m_.m_last_o;
      }
      if (accepted && t0 < 0) t0 = cycle_;
      if (accepted && opt.record_slope_cycles) r.slope_cycles.push_back(cycle_ - t0);
      if (valid && ready) {
        r.zernikes.push_back(taken(cycle_ - t0));
        if (opt.long_stall_every > 0 &&
            static_cast<long long>(r.zernikes.size()) % opt.long_stall_every == 0)
          stall_left = opt.long_stall_cycles;
      }
      m_.clk_i = 1;
      eval();
      ++cycle_;
      ++r.cycles;
      if (accepted) {
        ++next;
        offered = false;
        if (++slope == shape_.n_in) slope = 0;
      }
    }
    m_.s_valid_i = 0;
    m_.m_ready_i = 0;
    r.frame_err = m_.frame_err_o != 0;
    r.rtl_error = error();
    return r;
  }

 private:
  static std::uint64_t mask(int width) {
    return width >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << width) - 1;
  }
  /// The Zernike on the output port now, sign-extended.
  Zernike taken(long long cycle) const {
    std::uint64_t word = static_cast<std::uint64_t>(m_.m_data_o) & mask(shape_.out_width);
    if (shape_.out_signed && ((word >> (shape_.out_width - 1)) & 1))
      word |= ~mask(shape_.out_width);
    return {cycle, static_cast<std::int64_t>(word), m_.m_last_o != 0, m_.act_sat_o != 0,
            m_.out_sat_o != 0};
  }
  void check_held(std::uint64_t data, bool last, StreamResult& r) const {
    if (r.violations.size() >= 10) return;  // the first few say it all
    const std::string at = ", cycle " + std::to_string(cycle_);
    if (!m_.m_valid_o) r.violations.push_back("m_valid_o dropped while stalled" + at);
    if (static_cast<std::uint64_t>(m_.m_data_o) != data)
      r.violations.push_back("m_data_o changed while stalled" + at);
    if (static_cast<bool>(m_.m_last_o) != last)
      r.violations.push_back("m_last_o changed while stalled" + at);
  }

  Model& m_;
  VerilatedContext& ctx_;
  PortShape shape_;
  VerilatedFstC* trace_;
  long long cycle_ = 0;  ///< rising edges since construction
};

}  // namespace carmen_tb
