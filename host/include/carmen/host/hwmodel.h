// `carmen hwmodel`: what the CARMEN data path costs for a system of any size, from the cycle
// model (carmen_hls/latency.h), the memory organisation of docs/datapath.md and the synthesised
// points of docs/results/hardware.json (compiled in, with configs/devices.yaml).
//
//   cycles     carmen_hls::interval_cycles / latency_cycles at the RTL's depths, never re-derived;
//   memories   every RAM of rtl/ (each lane's W1 and W2 banks, sigmoid table and h; the slope
//              buffer, b1, b2, the output FIFO), mapped to the device's blocks by the rules
//              Yosys followed at the synthesised points (ram_blocks(): exact there), the iCE40
//              weights by carmen_weights' arrangement (an SPRAM a lane, a lane pair, or EBR);
//   DSPs       one multiplier per lane, split when its operands exceed the DSP's;
//   logic      LUTs and flip-flops a + b L, least squares over the xc7 points (8, 27, 216
//              lanes); iCE40 logic cells the up5k_l4 point scaled by that line. Within
//              kLogicMargin of every synthesised point at the default precision (test_hwmodel
//              checks it; up5k_l8, at its own precision, is estimated but not fitted).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "carmen/quant/network.h"
#include "carmen_hls/latency.h"

namespace carmen::host {

/// A system: its wavefront sensors, the network and the data path. Defaults: CANARY on the
/// UP5K build. What is left unset derives: slopes from the grid, hidden = slopes (the paper's
/// CARMEN), the clock the UP5K's Fmax.
struct SystemSize {
  int nwfs = 3;                     ///< wavefront sensors (their slopes all go to one network)
  int nsub = 7;                     ///< subapertures across each WFS's pupil
  double obscuration = 0.25;        ///< central obscuration / diameter (the valid-subaperture map)
  std::optional<int> slopes;        ///< slopes a frame; unset: 2 nwfs (valid subapertures a WFS)
  std::optional<int> hidden;        ///< hidden units; unset: = slopes
  int modes = 27;                   ///< network outputs (modes)
  int lanes = 4;                    ///< MAC lanes
  std::optional<double> clock_mhz;  ///< data-path clock; unset: the UP5K's Fmax (hardware.json)
  double loop_rate_hz = 150;        ///< the AO loop's frame rate (CANARY: 150 Hz)
  std::string precision;            ///< precision YAML; empty: configs/precision/default.yaml
  /// where an iCE40 build keeps the weights (quant::kWeightRams): spram (an SPRAM a lane),
  /// spram_pairs (an SPRAM a lane pair: W1 of at most 8 bits, an even lane count, the odd
  /// lanes' W2 banks in EBR) or banks (block RAM, EBR)
  std::string weight_ram = "spram";
  /// Structures the data path cannot run yet, costed beside the network it runs
  /// (HwEstimate::proposed): a second hidden layer of this many units, and a linear path from
  /// the slopes straight to the outputs (the linear MMSE part, the network a residual).
  std::optional<int> hidden2;
  bool skip = false;
};

/// A structure of SystemSize::hidden2 / skip, costed with a proposed schedule that extends the
/// RTL's: each hidden layer by output neuron as layer 1 is (a lane per neuron, ceil(units / L)
/// groups, each reading every input once), the output layer by input as layer 2 is (ceil(inputs
/// / L) cycles an output), reading the last hidden layer and, with the skip path, the slopes.
/// One weight a lane a cycle, so the cycles are a lane's weight words. An estimate for
/// planning the hardware work, not carmen_hls's cycle model, which the RTL is held to.
struct ProposedStructure {
  std::string layers;  ///< "216-216-216-27", "216-216-27 + skip"
  long long macs = 0;  ///< multiply-accumulates (= weights) a frame
  long long words_per_lane = 0, cycles = 0;
  double frames_per_second = 0;            ///< at the clock
  bool fits_spram_a_lane = false;          ///< a lane's weights within one iCE40 SPRAM
  std::vector<std::string> hardware_work;  ///< what rtl/, hls/ and the quantiser lack for it
};

/// Every logic figure is within this fraction of each synthesised point's (test_hwmodel).
inline constexpr double kLogicMargin = 0.10;

/// The bit widths of the stored and multiplied tensors, from a precision file. An exact
/// accumulator's width depends on the weights (the quantiser's overflow proof); for a size
/// alone it is the bound for any weights in the formats (acc1_bound, acc2_bound true).
struct Widths {
  int input = 0, w1 = 0, b1 = 0, act_out = 0, w2 = 0, b2 = 0, output = 0;
  bool act_out_signed = false;
  bool acc1_bound = false, acc2_bound = false;
  int sigmoid_entries = 0;  ///< table words (0 for PLAN)
  int sigmoid_ports = 0;    ///< table copies a lane reads at once (2 for interp)
};
Widths widths(const quant::Precision& p, int n_in, int n_hidden);

/// One RAM of the data path: `copies` memories of depth x width.
struct Memory {
  std::string name;
  long depth = 0;
  int width = 0;
  int copies = 1;
  int weight_layer = 0;     ///< 1 or 2: a W1 or W2 bank (SPRAM on the UP5K); 0: neither
  bool async_read = false;  ///< read combinationally (distributed RAM or logic, never a block)
};
std::vector<Memory> memories(const carmen_hls::Shape& s, const Widths& w);

/// Blocks of one family for the memories.
struct RamBlocks {
  // xc7
  long ramb36 = 0, ramb18 = 0, ram64m = 0, ram32m = 0;
  // iCE40
  long spram = 0, ebr = 0;
  long spram_words_per_lane = 0;  ///< a lane's W1 + W2 words
  int spram_per_lane = 0;         ///< SPRAMs a lane (spram) or a lane pair (spram_pairs)
  bool spram_pairs = false;       ///< one SPRAM position a lane pair (spram_pairs)
  /// SPRAM bits read a cycle (the busier layer: spram_pairs reads both lanes' W1 in one word,
  /// the even lane's W2)
  long spram_read_bits = 0;
  long ramb36_equivalent() const { return ramb36 + (ramb18 + 1) / 2; }
  long lutram_luts() const { return 4 * (ram64m + ram32m); }  ///< RAM64M, RAM32M: 4 LUTs each
};
RamBlocks ram_blocks_xc7(const std::vector<Memory>& m);
/// `weight_ram`: a quant::WeightRam code (what SystemSize::weight_ram names).
RamBlocks ram_blocks_ice40(const std::vector<Memory>& m, int lanes, int weight_ram);

/// DSP blocks one lane's multiplier takes: an xc7 DSP48E1 multiplies 25 x 18 bits, an iCE40
/// SB_MAC16 16 x 16.
int dsp_per_lane_xc7(const Widths& w);
int dsp_per_lane_ice40(const Widths& w);

/// The synthesised points (docs/results/hardware.json) and the fits made from them.
struct ResourceModel {
  struct Point {
    std::string name, target;
    int lanes = 0;
    long luts = 0, ffs = 0, logic_cells = 0;
    nlohmann::json cells;     ///< Yosys's cell counts
    nlohmann::json schedule;  ///< the manifest's cycle model figures
    std::string precision;    ///< its precision file (relative to the source tree)
    std::string weight_ram;   ///< its weight arrangement (SystemSize::weight_ram's names)
    bool fitted = false;      ///< at the model's precision: in the logic fits (else not)
  };
  std::vector<Point> points;
  double lut_a = 0, lut_b = 0, ff_a = 0, ff_b = 0;  ///< a + b lanes
  double ice40_logic_cells = 0;                     ///< at ice40_lanes
  int ice40_lanes = 0;
  double up5k_fmax_mhz = 0, xc7_clock_mhz = 0;
  std::string precision;  ///< the fitted points' precision file
  double luts(int lanes) const { return lut_a + lut_b * lanes; }
  double ffs(int lanes) const { return ff_a + ff_b * lanes; }
  double logic_cells(int lanes) const {
    return ice40_logic_cells * luts(lanes) / luts(ice40_lanes);
  }
};
/// Parses hardware.json's text; throws ConfigError naming `name` and the field.
ResourceModel resource_model(const std::string& json_text, const std::string& name);
/// The compiled-in docs/results/hardware.json.
const ResourceModel& default_resource_model();

/// A device of configs/devices.yaml.
struct Device {
  std::string name, part, family;  ///< family: "ice40" or "xc7"
  long luts = 0, flip_flops = 0, logic_cells = 0, dsp = 0, ramb36 = 0, spram = 0, ebr = 0;
};
struct OffchipMemory {
  std::string name;
  double gbit_per_s = 0;
};
struct DeviceTable {
  std::vector<Device> devices;
  std::vector<OffchipMemory> offchip;
};
/// Parses a devices YAML; throws ConfigError naming `name` and the key.
DeviceTable device_table(const std::string& yaml_text, const std::string& name);
/// The compiled-in configs/devices.yaml.
const DeviceTable& default_device_table();

/// One resource of one device: what the system needs against what it has.
struct Use {
  std::string resource;
  double need = 0;
  long have = 0;
  bool fits() const { return need <= static_cast<double>(have); }
  double ratio() const;  ///< need / have (infinite for none)
};
struct DeviceFit {
  Device device;
  std::vector<Use> uses;
  bool fits() const;
  /// The resources that do not fit, the most overused first ("DSP48E1 x2.3").
  std::vector<Use> over() const;
};

/// What the data path costs.
struct HwEstimate {
  SystemSize size;  ///< resolved (slopes, hidden, clock filled in)
  std::string precision_file;
  int nvalid = 0;  ///< valid subapertures per WFS (0 with --slopes)
  carmen_hls::Shape shape{};
  Widths widths;
  long long macs = 0;  ///< multiply-accumulates per frame
  // the cycle model
  int groups = 0, interval_cycles = 0, latency_cycles = 0;
  std::optional<int> mac_bound_cycles;  ///< none when n_in n_hidden exceeds the model's int
  double latency_us = 0, frames_per_second = 0;
  std::optional<int> lanes_needed;  ///< fewest lanes meeting the loop rate at the clock
  // memory
  long long weight_bits = 0;  ///< the network's words: W1, W2, b1, b2, the sigmoid table
  long long stored_bits = 0;  ///< every RAM's bits as built (padding, a table per lane)
  std::vector<Memory> memories;
  RamBlocks xc7, ice40;
  int dsp_per_lane_xc7 = 0, dsp_per_lane_ice40 = 0;
  // bandwidth
  int weight_read_bits_per_cycle = 0;  ///< lanes x the wider weight
  double weight_read_gbit_per_s = 0;   ///< at the clock
  double offchip_gbit_per_s = 0;       ///< every weight once a frame at the loop rate
  std::vector<OffchipMemory> offchip;
  std::vector<DeviceFit> devices;
  std::optional<ProposedStructure> proposed;  ///< with SystemSize::hidden2 or skip
};

/// Sizes checked (ConfigError naming the option: a count < 1, lanes above the hidden size, a
/// cycle count the model cannot hold), then estimated. `device`: only that device of the table
/// (ConfigError if unknown); empty: all.
HwEstimate estimate(const SystemSize& size, const std::string& device = "",
                    const ResourceModel& model = default_resource_model(),
                    const DeviceTable& table = default_device_table());

/// Valid subapertures of an nsub x nsub Shack-Hartmann on a pupil with this obscuration, by the
/// simulator's rule (carmen::sim::PupilGrid: at least half a subaperture illuminated).
int valid_subapertures(int nsub, double obscuration);

/// The fit of each device to the estimate (the device table of the text and JSON outputs).
std::vector<DeviceFit> fit_devices(const HwEstimate& e, const ResourceModel& model,
                                   const std::vector<Device>& devices);

nlohmann::json to_json(const HwEstimate& e);
std::string to_text(const HwEstimate& e);

}  // namespace carmen::host
