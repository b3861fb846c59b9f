#include "carmen/host/hwmodel.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <regex>
#include <sstream>

#include "carmen/host/backend.h"
#include "carmen/host/config.h"
#include "carmen/host/quantize.h"
#include "carmen/sim/pupil.h"
#include "embedded_files.h"
#include "yaml_section.h"

namespace carmen::host {

namespace {

constexpr char kHardwareJson[] = "docs/results/hardware.json";
constexpr char kDevicesYaml[] = "configs/devices.yaml";
constexpr char kDefaultPrecision[] = "configs/precision/default.yaml";

/// Bits of a non-negative integer: the smallest b with v < 2^b.
int bit_length(long long v) {
  int b = 0;
  while (v >> b) ++b;
  return b;
}

long ceil_div(long a, long b) { return (a + b - 1) / b; }

/// The width an exact accumulator needs for n products x w plus a bias, for any weights of the
/// formats: |x| <= 2^(W_x - 1) signed (2^W_x - 1 unsigned), |w| <= 2^(W_w - 1), the bias
/// counted as one more such term (the quantiser's proof, docs/datapath.md, gives the width of
/// the weights actually stored, at most this).
int exact_accumulator_width(const quant::Format& x, const quant::Format& w, int n) {
  const int x_bits = x.is_signed ? x.width - 1 : x.width;
  return x_bits + (w.width - 1) + bit_length(n + 1LL) + 1;
}

}  // namespace

Widths widths(const quant::Precision& p, int n_in, int n_hidden) {
  Widths w;
  w.input = p.input.width;
  w.w1 = p.w1.width;
  w.act_out = p.act_out.width;
  w.act_out_signed = p.act_out.is_signed;
  w.w2 = p.w2.width;
  w.output = p.output.width;
  w.acc1_bound = p.acc1_width == 0;
  w.acc2_bound = p.acc2_width == 0;
  const int acc1 = w.acc1_bound ? exact_accumulator_width(p.input, p.w1, n_in) : p.acc1_width;
  const int acc2 = w.acc2_bound ? exact_accumulator_width(p.act_out, p.w2, n_hidden) : p.acc2_width;
  // Biases sit at their accumulator's format, bias_width wide (0: as wide as the accumulator).
  w.b1 = p.bias_width > 0 ? p.bias_width : acc1;
  w.b2 = p.bias_width > 0 ? p.bias_width : acc2;
  switch (p.sigmoid.method) {
    case quant::SigmoidMethod::kTable:
      w.sigmoid_entries = p.sigmoid.size;
      w.sigmoid_ports = 1;
      break;
    case quant::SigmoidMethod::kInterp:  // a dual-port table: two copies in rtl/carmen_act.sv
      w.sigmoid_entries = p.sigmoid.size + 1;
      w.sigmoid_ports = 2;
      break;
    case quant::SigmoidMethod::kPlan:
      break;
  }
  return w;
}

std::vector<Memory> memories(const carmen_hls::Shape& s, const Widths& w) {
  const long g = carmen_hls::groups(s);
  // rtl/: carmen_weights (each lane's W1 and W2 banks), carmen_act (a lane's table),
  // carmen_core (h: every lane's h_l[k] side by side in word k; the slope double buffer, b1, b2,
  // the output FIFO of one Zernike and its last flag a word).
  std::vector<Memory> m = {
      {"W1 bank", g * s.n_in, w.w1, s.lanes, 1, false},
      {"W2 bank", g * s.n_out, w.w2, s.lanes, 2, false},
  };
  if (w.sigmoid_entries > 0)
    m.push_back({"sigmoid table", w.sigmoid_entries, w.act_out, s.lanes * w.sigmoid_ports});
  m.push_back({"h", g, w.act_out * s.lanes, 1});
  m.push_back({"slope buffer", 2L * s.n_in, w.input, 1});
  m.push_back({"b1", s.n_hidden, w.b1, 1});
  m.push_back({"b2", s.n_out, w.b2, 1});
  m.push_back({"output FIFO", s.n_out, w.output + 1, 1, false, true});
  return m;
}

namespace {

/// One depth x width configuration of a RAM block.
struct Aspect {
  long depth;
  int width;
};
constexpr Aspect kRamb18[] = {{16384, 1}, {8192, 2}, {4096, 4}, {2048, 9}, {1024, 18}, {512, 36}};
constexpr Aspect kRamb36[] = {{32768, 1}, {16384, 2}, {8192, 4}, {4096, 9},
                              {2048, 18}, {1024, 36}, {512, 72}};
constexpr Aspect kEbr[] = {{256, 16}, {512, 8}, {1024, 4}, {2048, 2}};
/// Yosys put every xc7 memory of at most 2 kbit in distributed RAM (the sigmoid table, 1,792
/// bits) and every larger one in block RAM (a 216 x 12 W1 bank, 2,592 bits).
constexpr long kLutramMaxBits = 2048;

template <std::size_t N>
long blocks(const Memory& m, const Aspect (&aspects)[N]) {
  long best = LONG_MAX;
  for (const Aspect& a : aspects)
    best = std::min(best, ceil_div(m.depth, a.depth) * ceil_div(m.width, a.width));
  return best;
}

}  // namespace

RamBlocks ram_blocks_xc7(const std::vector<Memory>& mems) {
  RamBlocks r;
  for (const Memory& m : mems) {
    if (m.depth <= 1) continue;  // a register
    if (m.async_read || m.depth * m.width <= kLutramMaxBits) {
      // RAM32M: 32 x 6 (simple dual port), RAM64M: 64 x 3.
      if (m.depth <= 32)
        r.ram32m += m.copies * ceil_div(m.width, 6);
      else
        r.ram64m += m.copies * ceil_div(m.depth, 64) * ceil_div(m.width, 3);
    } else if (blocks(m, kRamb18) == 1) {
      r.ramb18 += m.copies;
    } else {
      r.ramb36 += m.copies * blocks(m, kRamb36);
    }
  }
  return r;
}

RamBlocks ram_blocks_ice40(const std::vector<Memory>& mems, int lanes, int weight_ram) {
  using quant::WeightRam;
  const bool pairs = weight_ram == quant::code(WeightRam::kIce40SpramPairs);
  const bool spram = pairs || weight_ram == quant::code(WeightRam::kIce40Spram);
  RamBlocks r;
  r.spram_pairs = pairs;
  long w1_width = 0, w2_width = 0;
  for (const Memory& m : mems) {
    if (spram && m.weight_layer != 0) {
      (m.weight_layer == 1 ? w1_width : w2_width) = m.width;
      // One SPRAM (or more) holds a lane's W1 bank and then its W2 bank (carmen_weights); with
      // pairs, word a holds W1 word a of both lanes, and only the even lane's W2 follows: the
      // odd lanes' W2 banks are block RAMs.
      r.spram_words_per_lane += m.depth;
      if (pairs && m.weight_layer == 2) r.ebr += (m.copies / 2) * blocks(m, kEbr);
    } else if (m.depth > 1 && !m.async_read) {  // registers and logic otherwise
      r.ebr += m.copies * blocks(m, kEbr);
    }
  }
  if (!spram) return r;
  const long word = pairs ? std::max(2 * w1_width, w2_width) : std::max(w1_width, w2_width);
  r.spram_per_lane =
      static_cast<int>(ceil_div(r.spram_words_per_lane, kSpramWords) * ceil_div(word, kSpramBits));
  const long rams = pairs ? lanes / 2 : lanes;  // SPRAM positions, each read every cycle
  r.spram = rams * r.spram_per_lane;
  r.spram_read_bits = rams * word;
  return r;
}

namespace {

/// Multiplier operands of a lane: slope or h against a W1 or W2 weight, as signed numbers.
void operands(const Widths& w, int* a, int* b) {
  *a = std::max(w.input, w.act_out + (w.act_out_signed ? 0 : 1));
  *b = std::max(w.w1, w.w2);
}

}  // namespace

int dsp_per_lane_xc7(const Widths& w) {
  int a = 0, b = 0;
  operands(w, &a, &b);
  return static_cast<int>(
      std::min(ceil_div(a, 25) * ceil_div(b, 18), ceil_div(a, 18) * ceil_div(b, 25)));
}

int dsp_per_lane_ice40(const Widths& w) {
  int a = 0, b = 0;
  operands(w, &a, &b);
  return static_cast<int>(ceil_div(a, 16) * ceil_div(b, 16));
}

// -------------------------------------------------------------------------------------------
// The synthesised points and the device table
// -------------------------------------------------------------------------------------------
namespace {

long sum_cells(const nlohmann::json& cells, const std::regex& kind) {
  long n = 0;
  for (const auto& [k, v] : cells.items())
    if (std::regex_match(k, kind)) n += v.get<long>();
  return n;
}

/// a + b x through the points, least squares of the relative residuals (weights 1 / y^2), so
/// that the small configurations count as much as the large one.
void fit_line(const std::vector<double>& x, const std::vector<double>& y, double* a, double* b) {
  double s = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double w = 1.0 / (y[i] * y[i]);
    s += w, sx += w * x[i], sy += w * y[i], sxx += w * x[i] * x[i], sxy += w * x[i] * y[i];
  }
  *b = (s * sxy - sx * sy) / (s * sxx - sx * sx);
  *a = (sy - *b * sx) / s;
}

/// carmen_pkg's name of a weight arrangement (hardware.json) -> the contract's (SystemSize).
std::string weight_ram_name(const std::string& rtl, const std::string& point) {
  for (const auto& w : quant::kWeightRams)
    if (rtl == w.rtl) return w.name;
  throw ConfigError("results[" + point + "].weight_ram: '" + rtl +
                    "' is no carmen_pkg WeightRam* name");
}

void read_points(const nlohmann::json& results, ResourceModel& m) {
  const std::regex lut("LUT[1-6]"), ff("FD[CPRSE]+");  // as scripts/hardware_report.py counts
  for (const auto& r : results) {
    ResourceModel::Point p;
    p.name = r.at("name").get<std::string>();
    p.target = r.at("target").get<std::string>();
    p.lanes = r.at("lanes").get<int>();
    p.cells = r.at("cells");
    p.schedule = r.at("schedule");
    p.precision = r.at("precision").get<std::string>();
    p.weight_ram = weight_ram_name(r.at("weight_ram").get<std::string>(), p.name);
    // The model scales the builds at one precision, the first's (the default formats); a build
    // at other formats (up5k_l8: 8-bit w1, an SPRAM a lane pair) is estimated like the others
    // (test_hwmodel) but not fitted.
    if (m.precision.empty()) m.precision = p.precision;
    p.fitted = p.precision == m.precision;
    if (p.target == "xc7") {
      p.luts = sum_cells(r.at("cells"), lut);
      p.ffs = sum_cells(r.at("cells"), ff);
      if (p.fitted) m.xc7_clock_mhz = r.at("clock_mhz").get<double>();
    } else if (p.target == "ice40") {
      p.logic_cells = r.at("device_use").at("ICESTORM_LC").at(0).get<long>();
      if (p.fitted) {
        m.ice40_logic_cells = static_cast<double>(p.logic_cells);
        m.ice40_lanes = p.lanes;
        m.up5k_fmax_mhz = r.at("fmax_mhz").get<double>();
      }
    }
    m.points.push_back(p);
  }
}

}  // namespace

ResourceModel resource_model(const std::string& json_text, const std::string& name) {
  ResourceModel m;
  try {
    read_points(nlohmann::json::parse(json_text).at("results"), m);
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(name + ": " + e.what());
  }
  std::vector<double> lanes, luts, ffs;
  for (const auto& p : m.points)
    if (p.fitted && p.target == "xc7") {
      lanes.push_back(p.lanes);
      luts.push_back(static_cast<double>(p.luts));
      ffs.push_back(static_cast<double>(p.ffs));
    }
  if (lanes.size() < 2 || m.ice40_lanes == 0)
    throw ConfigError(name + ": needs two xc7 points and an ice40 point, has " +
                      std::to_string(m.points.size()) + " points");
  fit_line(lanes, luts, &m.lut_a, &m.lut_b);
  fit_line(lanes, ffs, &m.ff_a, &m.ff_b);
  return m;
}

const ResourceModel& default_resource_model() {
  static const ResourceModel m = resource_model(detail::embedded_file(kHardwareJson), kHardwareJson);
  return m;
}

DeviceTable device_table(const std::string& yaml_text, const std::string& name) {
  detail::Section top(detail::parse_yaml(yaml_text, name), name, "", ".");
  top.keys({"devices", "offchip"});
  DeviceTable t;
  for (detail::Section& s : top.list("devices")) {
    Device d;
    d.name = s.string("name", "");
    d.part = s.string("part", d.name);
    d.family = s.string("family", "");
    if (d.family == "ice40") {
      d.logic_cells = s.integer_at_least("logic_cells", 0, 1);
      d.spram = s.integer_at_least("spram", 0, 0);
      d.ebr = s.integer_at_least("ebr", 0, 0);
    } else if (d.family == "xc7") {
      d.luts = s.integer_at_least("luts", 0, 1);
      d.flip_flops = s.integer_at_least("flip_flops", 0, 1);
      d.ramb36 = s.integer_at_least("ramb36", 0, 0);
    } else {
      s.fail("family", "expected ice40 or xc7, got '" + d.family + "'");
    }
    d.dsp = s.integer_at_least("dsp", 0, 0);
    if (d.name.empty()) s.fail("name", "missing");
    s.finish();
    t.devices.push_back(d);
  }
  for (detail::Section& s : top.list("offchip")) {
    s.keys({"name", "gbit_per_s"});
    t.offchip.push_back({s.string("name", ""), s.positive("gbit_per_s", 0)});
    s.finish();
  }
  top.finish();
  return t;
}

const DeviceTable& default_device_table() {
  static const DeviceTable t = device_table(detail::embedded_file(kDevicesYaml), kDevicesYaml);
  return t;
}

// -------------------------------------------------------------------------------------------
// The estimate
// -------------------------------------------------------------------------------------------
int valid_subapertures(int nsub, double obscuration) {
  sim::TelescopeConfig t;
  t.nsub = nsub;
  t.obscuration = obscuration;
  try {
    return sim::PupilGrid(t).nvalid();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("--subaps, --obscuration: ") + e.what());
  }
}

double Use::ratio() const { return have > 0 ? need / static_cast<double>(have) : HUGE_VAL; }

bool DeviceFit::fits() const {
  return std::all_of(uses.begin(), uses.end(), [](const Use& u) { return u.fits(); });
}

std::vector<Use> DeviceFit::over() const {
  std::vector<Use> o;
  for (const Use& u : uses)
    if (!u.fits()) o.push_back(u);
  std::stable_sort(o.begin(), o.end(),
                   [](const Use& a, const Use& b) { return a.ratio() > b.ratio(); });
  return o;
}

namespace {

[[noreturn]] void bad(const std::string& option, const std::string& msg) {
  throw ConfigError(option + ": " + msg);
}

std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

void check_count(const std::string& option, long v) {
  if (v < 1) bad(option, "must be >= 1, got " + std::to_string(v));
}

/// Whether the cycle model (int arithmetic) can count a frame of this shape: its interval and
/// latency, with room for the bubble and the pipeline's depths.
bool cycles_fit(const carmen_hls::Shape& s) {
  const long long g = (static_cast<long long>(s.n_hidden) + s.lanes - 1) / s.lanes;
  return g * (s.n_in + s.n_out) + 64 <= INT_MAX;
}

bool mac_bound_fits(const carmen_hls::Shape& s) {
  return static_cast<long long>(s.n_in) * s.n_hidden + s.lanes <= INT_MAX &&
         static_cast<long long>(s.n_hidden) * s.n_out + s.lanes <= INT_MAX;
}

/// Checks the sizes, fills in what derives; the valid subapertures per WFS into *nvalid.
SystemSize resolve(const SystemSize& in, const ResourceModel& model, int* nvalid) {
  SystemSize s = in;
  check_count("--wfs", s.nwfs);
  check_count("--subaps", s.nsub);
  if (!(s.obscuration >= 0 && s.obscuration < 1))
    bad("--obscuration", "must be in [0, 1), got " + num(s.obscuration));
  *nvalid = 0;
  if (s.slopes) {
    check_count("--slopes", *s.slopes);
  } else {
    *nvalid = valid_subapertures(s.nsub, s.obscuration);
    const long long n = 2LL * s.nwfs * *nvalid;
    if (n > INT_MAX) bad("--wfs, --subaps", std::to_string(n) + " slopes a frame: too many");
    s.slopes = static_cast<int>(n);
  }
  if (!s.hidden) s.hidden = s.slopes;
  check_count("--hidden", *s.hidden);
  check_count("--modes", s.modes);
  check_count("--lanes", s.lanes);
  if (s.lanes > *s.hidden)
    bad("--lanes", std::to_string(s.lanes) + " lanes for " + std::to_string(*s.hidden) +
                       " hidden units: at most one lane a hidden unit");
  if (!s.clock_mhz) s.clock_mhz = model.up5k_fmax_mhz;
  if (!(*s.clock_mhz > 0 && std::isfinite(*s.clock_mhz)))
    bad("--clock-mhz", "must be > 0, got " + num(*s.clock_mhz));
  if (!(s.loop_rate_hz > 0 && std::isfinite(s.loop_rate_hz)))
    bad("--loop-rate-hz", "must be > 0, got " + num(s.loop_rate_hz));
  return s;
}

quant::Precision precision_of(const std::string& file) {
  if (file.empty()) return parse_precision(detail::embedded_file(kDefaultPrecision), kDefaultPrecision);
  return load_precision(file);
}

/// The cycle model's figures (carmen_hls/latency.h at the RTL's depths) and the fewest lanes
/// that meet the loop rate.
void schedule(HwEstimate& e) {
  const carmen_hls::Shape& s = e.shape;
  const carmen_hls::PipelineDepths d = carmen_hls::kRtlDepths;
  if (!cycles_fit(s))
    bad("--lanes", std::to_string(s.lanes) +
                       " lanes: a frame takes more cycles than the cycle "
                       "model (carmen_hls/latency.h, int) counts; use more lanes");
  e.groups = carmen_hls::groups(s);
  e.interval_cycles = carmen_hls::interval_cycles(s, d);
  e.latency_cycles = carmen_hls::latency_cycles(s, d);
  if (mac_bound_fits(s)) e.mac_bound_cycles = carmen_hls::mac_bound_cycles(s);
  const double clock_hz = *e.size.clock_mhz * 1e6;
  e.latency_us = e.latency_cycles / *e.size.clock_mhz;
  e.frames_per_second = clock_hz / e.interval_cycles;
  for (int lanes = 1; lanes <= s.n_hidden; ++lanes) {
    const carmen_hls::Shape t{s.n_in, s.n_hidden, s.n_out, lanes};
    if (cycles_fit(t) && clock_hz / carmen_hls::interval_cycles(t, d) >= e.size.loop_rate_hz) {
      e.lanes_needed = lanes;
      break;
    }
  }
}

/// The iCE40 weight arrangement's code, checked against its limits (carmen_weights;
/// ConfigError naming the option).
int checked_weight_ram(const HwEstimate& e) {
  const int ram = parse_weight_ram(e.size.weight_ram, "--weight-ram");
  const bool pairs = ram == quant::code(quant::WeightRam::kIce40SpramPairs);
  if (ram == quant::code(quant::WeightRam::kBanks)) return ram;
  const std::string option = "--weight-ram " + e.size.weight_ram;
  if (pairs && e.widths.w1 > kSpramBits / 2)
    bad(option, "W1 has " + std::to_string(e.widths.w1) + " bits (" + e.precision_file +
                    "), a lane pair shares an SPRAM word: at most " +
                    std::to_string(kSpramBits / 2));
  if (pairs && e.shape.lanes % 2 != 0)
    bad(option, std::to_string(e.shape.lanes) + " lanes do not pair up (--lanes)");
  if (std::max(e.widths.w1, e.widths.w2) > kSpramBits)
    bad(option, "a weight wider than an SPRAM word's " + std::to_string(kSpramBits) + " bits (" +
                    e.precision_file + ")");
  return ram;
}

void memory_and_bandwidth(HwEstimate& e) {
  const carmen_hls::Shape& s = e.shape;
  const Widths& w = e.widths;
  const int weight_ram = checked_weight_ram(e);
  e.memories = memories(s, w);
  e.xc7 = ram_blocks_xc7(e.memories);
  e.ice40 = ram_blocks_ice40(e.memories, s.lanes, weight_ram);
  e.dsp_per_lane_xc7 = dsp_per_lane_xc7(w);
  e.dsp_per_lane_ice40 = dsp_per_lane_ice40(w);
  const long long n_in = s.n_in, n_hidden = s.n_hidden, n_out = s.n_out;
  e.macs = n_in * n_hidden + n_hidden * n_out;
  e.weight_bits = n_in * n_hidden * w.w1 + n_hidden * n_out * w.w2 + n_hidden * w.b1 +
                  n_out * w.b2 + static_cast<long long>(w.sigmoid_entries) * w.act_out;
  e.stored_bits = 0;
  for (const Memory& m : e.memories)
    e.stored_bits += static_cast<long long>(m.depth) * m.width * m.copies;
  e.weight_read_bits_per_cycle = s.lanes * std::max(w.w1, w.w2);
  e.weight_read_gbit_per_s = e.weight_read_bits_per_cycle * *e.size.clock_mhz / 1e3;
  e.offchip_gbit_per_s = static_cast<double>(e.weight_bits) * e.size.loop_rate_hz / 1e9;
}

std::vector<Use> ice40_uses(const HwEstimate& e, const ResourceModel& model, const Device& d) {
  const int lanes = e.shape.lanes;
  std::vector<Use> u = {
      {"logic cells", std::round(model.logic_cells(lanes)), d.logic_cells},
      {"DSP (SB_MAC16)", static_cast<double>(lanes * e.dsp_per_lane_ice40), d.dsp},
      {"EBR", static_cast<double>(e.ice40.ebr), d.ebr},
  };
  if (e.ice40.spram_per_lane == 0) {  // banks: the weights in EBR, read every cycle
    u.push_back({"RAM read bits a cycle", static_cast<double>(e.weight_read_bits_per_cycle),
                 d.ebr * kSpramBits});
    return u;
  }
  u.push_back({"SPRAM", static_cast<double>(e.ice40.spram), d.spram});
  // carmen_weights gives a lane (a lane pair) one SPRAM for its banks (check_spram).
  u.push_back({e.ice40.spram_pairs ? "SPRAM a lane pair (RTL)" : "SPRAM a lane (RTL)",
               static_cast<double>(e.ice40.spram_per_lane), 1});
  u.push_back({"RAM read bits a cycle", static_cast<double>(e.ice40.spram_read_bits),
               d.spram * kSpramBits});
  return u;
}

std::vector<Use> xc7_uses(const HwEstimate& e, const ResourceModel& model, const Device& d) {
  const int lanes = e.shape.lanes;
  return {
      {"LUT", std::round(model.luts(lanes)) + static_cast<double>(e.xc7.lutram_luts()), d.luts},
      {"FF", std::round(model.ffs(lanes)), d.flip_flops},
      {"DSP48E1", static_cast<double>(static_cast<long>(lanes) * e.dsp_per_lane_xc7), d.dsp},
      {"RAMB36", static_cast<double>(e.xc7.ramb36_equivalent()), d.ramb36},
      // A RAMB36 reads at most 72 bits a cycle (simple dual port).
      {"RAM read bits a cycle", static_cast<double>(e.weight_read_bits_per_cycle), d.ramb36 * 72},
  };
}

}  // namespace

std::vector<DeviceFit> fit_devices(const HwEstimate& e, const ResourceModel& model,
                                   const std::vector<Device>& devices) {
  std::vector<DeviceFit> out;
  for (const Device& d : devices)
    out.push_back({d, d.family == "ice40" ? ice40_uses(e, model, d) : xc7_uses(e, model, d)});
  return out;
}

namespace {

/// The cost of a structure the data path cannot run yet (ProposedStructure's schedule).
ProposedStructure propose(const HwEstimate& e) {
  const carmen_hls::Shape& s = e.shape;
  const long long lanes = s.lanes;
  const auto groups = [&](long long units) { return (units + lanes - 1) / lanes; };
  ProposedStructure p;
  std::vector<long long> widths{s.n_in, s.n_hidden};
  if (e.size.hidden2) widths.push_back(*e.size.hidden2);
  for (std::size_t k = 1; k < widths.size(); ++k) {  // hidden layers, by output neuron
    p.macs += widths[k - 1] * widths[k];
    p.words_per_lane += groups(widths[k]) * widths[k - 1];
  }
  const long long last = widths.back();
  p.macs += last * s.n_out;  // the output layer, by input
  p.words_per_lane += groups(last) * s.n_out;
  if (e.size.skip) {
    p.macs += static_cast<long long>(s.n_in) * s.n_out;
    p.words_per_lane += groups(s.n_in) * s.n_out;
  }
  p.cycles = p.words_per_lane;
  p.frames_per_second = *e.size.clock_mhz * 1e6 / static_cast<double>(p.cycles);
  p.fits_spram_a_lane = p.words_per_lane <= kSpramWords;
  for (std::size_t k = 0; k < widths.size(); ++k) p.layers += std::to_string(widths[k]) + "-";
  p.layers += std::to_string(s.n_out) + (e.size.skip ? " + skip" : "");
  if (e.size.hidden2)
    p.hardware_work.push_back(
        "a second hidden layer: its weight banks and biases, the first layer's activations "
        "(unsigned act_out words) as its MAC input, a second pass through the sigmoid unit, a "
        "buffer for its activations, a three-phase schedule in carmen_hls/latency.h and rtl/, "
        "its formats in the quantiser and the integer reference");
  if (e.size.skip)
    p.hardware_work.push_back(
        "a skip path: the output layer reading the slopes (signed input words, not unsigned "
        "activations) from the slope buffer after the hidden layer, a bank of W_s a lane, its "
        "format in the quantiser and the integer reference");
  return p;
}

}  // namespace

HwEstimate estimate(const SystemSize& size, const std::string& device, const ResourceModel& model,
                    const DeviceTable& table) {
  if (size.hidden2) check_count("--hidden2", *size.hidden2);
  HwEstimate e;
  e.size = resolve(size, model, &e.nvalid);
  e.precision_file = size.precision.empty() ? kDefaultPrecision : size.precision;
  e.shape = {*e.size.slopes, *e.size.hidden, e.size.modes, e.size.lanes};
  e.widths = widths(precision_of(size.precision), e.shape.n_in, e.shape.n_hidden);
  schedule(e);
  memory_and_bandwidth(e);
  std::vector<Device> chosen;
  std::string names;
  for (const Device& d : table.devices) {
    if (device.empty() || d.name == device) chosen.push_back(d);
    names += (names.empty() ? "" : ", ") + d.name;
  }
  if (chosen.empty()) bad("--device", "unknown device '" + device + "' (have " + names + ")");
  e.devices = fit_devices(e, model, chosen);
  e.offchip = table.offchip;
  if (size.hidden2 || size.skip) e.proposed = propose(e);
  return e;
}

// -------------------------------------------------------------------------------------------
// Rendering
// -------------------------------------------------------------------------------------------
namespace {

nlohmann::json memories_json(const HwEstimate& e) {
  nlohmann::json m = nlohmann::json::array();
  for (const Memory& x : e.memories)
    m.push_back({{"name", x.name},
                 {"depth", x.depth},
                 {"width_bits", x.width},
                 {"copies", x.copies},
                 {"bits", static_cast<long long>(x.depth) * x.width * x.copies}});
  return {{"network_weight_bits", e.weight_bits},
          {"stored_bits", e.stored_bits},
          {"memories", m},
          {"xc7",
           {{"RAMB36E1", e.xc7.ramb36},
            {"RAMB18E1", e.xc7.ramb18},
            {"RAMB36_equivalent", e.xc7.ramb36_equivalent()},
            {"RAM64M", e.xc7.ram64m},
            {"RAM32M", e.xc7.ram32m}}},
          {"ice40",
           {{"weight_ram", e.size.weight_ram},
            {"SB_SPRAM256KA", e.ice40.spram},
            {"spram_per_lane", e.ice40.spram_per_lane},
            {"spram_words_per_lane", e.ice40.spram_words_per_lane},
            {"spram_read_bits_per_cycle", e.ice40.spram_read_bits},
            {"SB_RAM40_4K", e.ice40.ebr}}}};
}

nlohmann::json devices_json(const HwEstimate& e) {
  nlohmann::json out = nlohmann::json::array();
  for (const DeviceFit& f : e.devices) {
    nlohmann::json uses = nlohmann::json::array(), over = nlohmann::json::array();
    for (const Use& u : f.uses)
      uses.push_back({{"resource", u.resource}, {"need", u.need}, {"have", u.have}});
    for (const Use& u : f.over()) over.push_back(u.resource);
    out.push_back({{"name", f.device.name},
                   {"part", f.device.part},
                   {"family", f.device.family},
                   {"fits", f.fits()},
                   {"uses", uses},
                   {"over", over}});
  }
  return out;
}

template <class T>
nlohmann::json or_null(const std::optional<T>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json proposed_json(const ProposedStructure& p) {
  return {{"layers", p.layers},
          {"runnable", false},
          {"schedule",
           "proposed: hidden layers by output neuron, the output layer by input, "
           "one weight a lane a cycle (not carmen_hls/latency.h)"},
          {"macs_per_frame", p.macs},
          {"weight_words_per_lane", p.words_per_lane},
          {"spram_words", kSpramWords},
          {"cycles", p.cycles},
          {"frames_per_second", p.frames_per_second},
          {"fits_spram_a_lane", p.fits_spram_a_lane},
          {"hardware_work", p.hardware_work}};
}

nlohmann::json to_json(const HwEstimate& e) {
  const SystemSize& s = e.size;
  const Widths& w = e.widths;
  nlohmann::json offchip = nlohmann::json::array();
  for (const OffchipMemory& m : e.offchip)
    offchip.push_back({{"name", m.name}, {"gbit_per_s", m.gbit_per_s}});
  return {{"system",
           {{"wfs", s.nwfs},
            {"subaps", s.nsub},
            {"obscuration", s.obscuration},
            {"valid_subaps_per_wfs", e.nvalid},
            {"slopes", e.shape.n_in},
            {"hidden", e.shape.n_hidden},
            {"modes", e.shape.n_out},
            {"lanes", e.shape.lanes},
            {"clock_mhz", *s.clock_mhz},
            {"loop_rate_hz", s.loop_rate_hz},
            {"precision", e.precision_file}}},
          {"widths_bits",
           {{"input", w.input},
            {"w1", w.w1},
            {"b1", w.b1},
            {"act_out", w.act_out},
            {"w2", w.w2},
            {"b2", w.b2},
            {"output", w.output},
            {"acc1_is_bound", w.acc1_bound},
            {"acc2_is_bound", w.acc2_bound},
            {"sigmoid_entries", w.sigmoid_entries}}},
          {"macs_per_frame", e.macs},
          {"cycles",
           {{"model", "carmen_hls/latency.h, rtl/ pipeline depths"},
            {"groups", e.groups},
            {"interval_cycles", e.interval_cycles},
            {"latency_cycles", e.latency_cycles},
            {"mac_bound_cycles", or_null(e.mac_bound_cycles)}}},
          {"latency_us", e.latency_us},
          {"frames_per_second", e.frames_per_second},
          {"meets_loop_rate", e.frames_per_second >= s.loop_rate_hz},
          {"lanes_needed", or_null(e.lanes_needed)},
          {"dsp_per_lane", {{"xc7", e.dsp_per_lane_xc7}, {"ice40", e.dsp_per_lane_ice40}}},
          {"weight_memory", memories_json(e)},
          {"bandwidth",
           {{"weight_read_bits_per_cycle", e.weight_read_bits_per_cycle},
            {"weight_read_gbit_per_s", e.weight_read_gbit_per_s},
            {"offchip_weight_stream_gbit_per_s", e.offchip_gbit_per_s},
            {"offchip_memories", offchip}}},
          {"devices", devices_json(e)},
          {"proposed", e.proposed ? proposed_json(*e.proposed) : nlohmann::json(nullptr)},
          {"logic_margin", kLogicMargin},
          {"source_revision", CARMEN_SOURCE_REVISION}};
}

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string system_line(const HwEstimate& e) {
  const SystemSize& s = e.size;
  std::ostringstream o;
  if (e.nvalid > 0)
    o << s.nwfs << " WFS x " << s.nsub << "x" << s.nsub << " subapertures (" << e.nvalid
      << " valid each, obscuration " << s.obscuration << ") = ";
  o << e.shape.n_in << " slopes, " << e.shape.n_hidden << " hidden, " << e.shape.n_out << " modes; "
    << e.shape.lanes << " lanes at " << fmt("%.2f", *s.clock_mhz) << " MHz";
  return o.str();
}

std::string devices_text(const HwEstimate& e) {
  std::ostringstream o;
  for (const DeviceFit& f : e.devices) {
    char head[64];
    std::snprintf(head, sizeof head, "    %-10s %-4s", f.device.name.c_str(),
                  f.fits() ? "fits" : "no");
    o << head;
    for (const Use& u : f.uses)
      o << "  " << u.resource << " " << fmt("%.0f", u.need) << "/" << u.have;
    o << "\n";
    const std::vector<Use> over = f.over();
    if (over.empty()) continue;
    o << "                    over:";
    for (const Use& u : over) o << " " << u.resource << " x" << fmt("%.3g", u.ratio());
    o << "\n";
  }
  return o.str();
}

}  // namespace

std::string to_text(const HwEstimate& e) {
  const Widths& w = e.widths;
  std::ostringstream o;
  o << "carmen hwmodel: " << system_line(e) << "\n";
  o << "  formats           " << e.precision_file << ": input " << w.input << ", w1 " << w.w1
    << ", b1 " << w.b1 << (w.acc1_bound ? " (bound)" : "") << ", act_out " << w.act_out << ", w2 "
    << w.w2 << ", b2 " << w.b2 << (w.acc2_bound ? " (bound)" : "") << " bits\n";
  o << "  MACs per frame    " << e.macs << "\n";
  o << "  cycles per frame  " << e.interval_cycles << " (interval, " << e.groups << " groups; MAC "
    << "bound " << (e.mac_bound_cycles ? std::to_string(*e.mac_bound_cycles) : "n/a")
    << "); latency " << e.latency_cycles << " cycles = " << fmt("%.2f", e.latency_us) << " us\n";
  o << "  frames/s          " << fmt("%.0f", e.frames_per_second) << " against a "
    << fmt("%g", e.size.loop_rate_hz)
    << " Hz loop: " << (e.frames_per_second >= e.size.loop_rate_hz ? "met" : "NOT met")
    << "; lanes needed "
    << (e.lanes_needed ? std::to_string(*e.lanes_needed) : "none (not even one a hidden unit)")
    << "\n";
  o << "  weight memory     " << e.weight_bits << " bits ("
    << fmt("%.3f", static_cast<double>(e.weight_bits) / 1e6) << " Mbit); " << e.stored_bits
    << " bits in RAMs as built\n";
  o << "  xc7 RAM           " << e.xc7.ramb36 << " RAMB36 + " << e.xc7.ramb18
    << " RAMB18 (= " << e.xc7.ramb36_equivalent() << " RAMB36), " << e.xc7.ram64m << " RAM64M + "
    << e.xc7.ram32m << " RAM32M\n";
  o << "  iCE40 RAM         " << e.ice40.spram << " SPRAM (" << e.ice40.spram_words_per_lane
    << " of " << kSpramWords << " words " << (e.ice40.spram_pairs ? "a lane pair" : "a lane")
    << ", --weight-ram " << e.size.weight_ram << "), " << e.ice40.ebr << " EBR\n";
  o << "  weight reads      " << e.weight_read_bits_per_cycle
    << " bits a cycle = " << fmt("%.3g", e.weight_read_gbit_per_s)
    << " Gbit/s; off chip, every weight once a frame: " << fmt("%.3g", e.offchip_gbit_per_s)
    << " Gbit/s\n";
  o << "  devices (need/have; logic within " << fmt("%.0f", 100 * kLogicMargin)
    << "% of the synthesised points)\n";
  o << devices_text(e);
  if (const auto& p = e.proposed) {
    o << "  proposed          " << p->layers
      << ": NOT runnable on the data path yet; costed with a proposed schedule (hidden layers "
         "by output neuron, the output layer by input), not the cycle model\n";
    o << "                    MACs per frame " << p->macs << ", cycles per frame about "
      << p->cycles << ", frames/s about " << fmt("%.0f", p->frames_per_second) << "; "
      << p->words_per_lane << " weight words a lane against an SPRAM's " << kSpramWords << ": "
      << (p->fits_spram_a_lane ? "fits" : "over") << "\n";
    for (const std::string& w : p->hardware_work) o << "    hardware work:  " << w << "\n";
  }
  return o.str();
}

}  // namespace carmen::host
