// carmen hwmodel: CANARY's cycles are the cycle model's; the estimates reproduce every
// synthesised point of docs/results/hardware.json (RAM blocks and DSPs exactly, logic within
// kLogicMargin); bad sizes exit 2 naming the flag; --json has the fields.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "carmen/host/config.h"
#include "carmen/host/hwmodel.h"
#include "carmen_hls/latency.h"
#include "run_carmen.h"

namespace {

namespace fs = std::filesystem;
using carmen::host::estimate;
using carmen::host::HwEstimate;
using carmen::host::SystemSize;
using carmen::testing_cli::run;

SystemSize canary(int lanes) {
  SystemSize s;
  s.lanes = lanes;
  return s;
}

class CanaryCycles : public ::testing::TestWithParam<int> {};

TEST_P(CanaryCycles, AreTheCycleModels) {
  const int lanes = GetParam();
  const HwEstimate e = estimate(canary(lanes));
  const carmen_hls::Shape s = carmen_hls::kCarmenShape(lanes);
  EXPECT_EQ(e.nvalid, 36);
  EXPECT_EQ(e.shape.n_in, 216);
  EXPECT_EQ(e.shape.n_hidden, 216);
  EXPECT_EQ(e.shape.n_out, 27);
  EXPECT_EQ(e.groups, carmen_hls::groups(s));
  EXPECT_EQ(e.interval_cycles, carmen_hls::interval_cycles(s, carmen_hls::kRtlDepths));
  EXPECT_EQ(e.latency_cycles, carmen_hls::latency_cycles(s, carmen_hls::kRtlDepths));
  ASSERT_TRUE(e.mac_bound_cycles.has_value());
  EXPECT_EQ(*e.mac_bound_cycles, carmen_hls::mac_bound_cycles(s));
  EXPECT_EQ(e.macs, 216 * 216 + 216 * 27);
}

INSTANTIATE_TEST_SUITE_P(Lanes, CanaryCycles, ::testing::Values(1, 2, 4, 8, 27, 216));

/// |estimate - synthesised| within the stated margin of the synthesised figure.
::testing::AssertionResult within_margin(double estimate, long synthesised) {
  const double s = static_cast<double>(synthesised);
  if (std::abs(estimate - s) <= carmen::host::kLogicMargin * s)
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "estimate " << estimate << ", synthesised " << s
                                       << ": off by more than " << carmen::host::kLogicMargin;
}

long cell(const nlohmann::json& cells, const char* kind) {
  return cells.contains(kind) ? cells.at(kind).get<long>() : 0;
}

/// Each synthesised point, estimated at its lane count, precision and weight arrangement: the
/// cycles of its manifest, its RAM blocks and DSPs exactly (the memories and their mapping rules
/// are the RTL's and Yosys's), its logic within the stated margin at the default precision (a
/// line fitted through those points; up5k_l8, 8-bit W1, takes fewer logic cells than it gives).
TEST(Hwmodel, ReproducesEverySynthesisedPoint) {
  const auto& model = carmen::host::default_resource_model();
  ASSERT_EQ(model.precision, "configs/precision/default.yaml");
  ASSERT_GE(model.points.size(), 5u);
  int pairs = 0;
  for (const auto& p : model.points) {
    SCOPED_TRACE(p.name);
    SystemSize size = canary(p.lanes);
    size.precision = std::string(CARMEN_CONFIG_DIR) + "/../" + p.precision;
    size.weight_ram = p.target == "ice40" ? p.weight_ram : "spram";
    pairs += size.weight_ram == "spram_pairs";
    const HwEstimate e = estimate(size);
    EXPECT_EQ(e.interval_cycles, p.schedule.at("interval_cycles").get<int>());
    EXPECT_EQ(e.latency_cycles, p.schedule.at("latency_cycles").get<int>());
    if (p.target == "xc7") {
      EXPECT_EQ(e.xc7.ramb36, cell(p.cells, "RAMB36E1"));
      EXPECT_EQ(e.xc7.ramb18, cell(p.cells, "RAMB18E1"));
      EXPECT_EQ(e.xc7.ram64m, cell(p.cells, "RAM64M"));
      EXPECT_EQ(e.xc7.ram32m, cell(p.cells, "RAM32M"));
      EXPECT_EQ(p.lanes * e.dsp_per_lane_xc7, cell(p.cells, "DSP48E1"));
      EXPECT_TRUE(within_margin(model.luts(p.lanes), p.luts));
      EXPECT_TRUE(within_margin(model.ffs(p.lanes), p.ffs));
    } else {
      EXPECT_EQ(e.ice40.spram, cell(p.cells, "SB_SPRAM256KA"));
      EXPECT_EQ(e.ice40.ebr, cell(p.cells, "SB_RAM40_4K"));
      EXPECT_EQ(p.lanes * e.dsp_per_lane_ice40, cell(p.cells, "SB_MAC16"));
      if (p.fitted) {
        EXPECT_TRUE(within_margin(model.logic_cells(p.lanes), p.logic_cells));
      }
    }
  }
  EXPECT_GE(pairs, 1) << "no synthesised point keeps its weights in SPRAM pairs";
}

TEST(Hwmodel, CanaryFitsTheUp5kWithItsSynthesisedFmax) {
  const HwEstimate e = estimate(canary(4), "up5k");
  ASSERT_EQ(e.devices.size(), 1u);
  EXPECT_TRUE(e.devices[0].fits());
  EXPECT_DOUBLE_EQ(*e.size.clock_mhz, carmen::host::default_resource_model().up5k_fmax_mhz);
  EXPECT_NEAR(e.frames_per_second, *e.size.clock_mhz * 1e6 / 13122, 1e-9);
  // 8 lanes need 8 SPRAMs, the UP5K has 4.
  const HwEstimate e8 = estimate(canary(8), "up5k");
  EXPECT_FALSE(e8.devices[0].fits());
  EXPECT_EQ(e8.devices[0].over().at(0).resource, "SPRAM");
  // An SPRAM a lane pair: 8 lanes fit at an 8-bit W1, not at the default 12 bits.
  SystemSize pairs = canary(8);
  pairs.weight_ram = "spram_pairs";
  pairs.precision = CARMEN_CONFIG_DIR "/precision/up5k.yaml";
  const HwEstimate p8 = estimate(pairs, "up5k");
  EXPECT_TRUE(p8.devices[0].fits());
  EXPECT_EQ(p8.ice40.spram, 4);
  pairs.precision.clear();
  try {
    estimate(pairs, "up5k");
    ADD_FAILURE() << "a 12-bit W1 in SPRAM pairs was estimated";
  } catch (const carmen::host::ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("--weight-ram spram_pairs: W1 has 12 bits"),
              std::string::npos)
        << err.what();
  }
  pairs = canary(7);
  pairs.weight_ram = "spram_pairs";
  pairs.precision = CARMEN_CONFIG_DIR "/precision/up5k.yaml";
  EXPECT_THROW(estimate(pairs, "up5k"), carmen::host::ConfigError);
}

/// The fewest lanes for a rate: they meet it, one fewer does not.
TEST(Hwmodel, LanesNeededAreTheFewestThatMeetTheRate) {
  for (double rate : {150.0, 3000.0, 20000.0}) {
    SystemSize s = canary(1);
    s.loop_rate_hz = rate;
    s.clock_mhz = 19.92;
    const HwEstimate e = estimate(s);
    ASSERT_TRUE(e.lanes_needed.has_value()) << rate;
    const int l = *e.lanes_needed;
    s.lanes = l;
    EXPECT_GE(estimate(s).frames_per_second, rate);
    if (l > 1) {
      s.lanes = l - 1;
      EXPECT_LT(estimate(s).frames_per_second, rate);
    }
  }
  SystemSize s = canary(1);
  s.loop_rate_hz = 1e9;  // beyond one lane a hidden unit
  EXPECT_FALSE(estimate(s).lanes_needed.has_value());
}

TEST(Hwmodel, WeightBitsCountTheNetworkOnce) {
  const HwEstimate e = estimate(canary(4));
  const auto& w = e.widths;
  EXPECT_EQ(e.weight_bits, 216LL * 216 * w.w1 + 216LL * 27 * w.w2 + 216LL * w.b1 + 27LL * w.b2 +
                               256LL * w.act_out);
  EXPECT_EQ(w.w1, 12);
  EXPECT_EQ(w.b2, 22);  // acc2: 22 in the default precision
}

/// A size beyond the cycle model's int is refused, naming the flag; an ELT-size network with
/// enough lanes is estimated (its MACs in 64 bits, no MAC bound).
TEST(Hwmodel, EltSizesWithinTheCycleModel) {
  SystemSize s;
  s.slopes = 48000;
  s.modes = 4000;
  s.lanes = 1;
  EXPECT_THROW(estimate(s), carmen::host::ConfigError);
  s.lanes = 4000;
  const HwEstimate e = estimate(s);
  EXPECT_EQ(e.macs, 48000LL * 48000 + 48000LL * 4000);
  EXPECT_FALSE(e.mac_bound_cycles.has_value());
  EXPECT_EQ(e.interval_cycles, 12 * (48000 + 4000));
}

/// The proposed schedule of a structure the data path cannot run, worked out by hand for the
/// paper's 216-216-27 on 4 lanes: 54 groups a hidden layer of 216, each reading every input,
/// the output layer 54 cycles an output for 216 inputs (and 54 more for the slopes with the
/// skip path). The network the data path runs is estimated as before.
TEST(Hwmodel, ProposedStructuresAreCostedAndNotRunnable) {
  SystemSize s = canary(4);
  s.hidden2 = 216;
  HwEstimate e = estimate(s);
  EXPECT_EQ(e.interval_cycles, 13122);
  ASSERT_TRUE(e.proposed.has_value());
  EXPECT_EQ(e.proposed->layers, "216-216-216-27");
  EXPECT_EQ(e.proposed->macs, 216LL * 216 + 216LL * 216 + 216LL * 27);
  EXPECT_EQ(e.proposed->cycles, 54 * 216 + 54 * 216 + 54 * 27);
  EXPECT_FALSE(e.proposed->fits_spram_a_lane);  // 24,786 words against 16,384
  s.hidden2.reset();
  s.skip = true;
  e = estimate(s);
  EXPECT_EQ(e.proposed->layers, "216-216-27 + skip");
  EXPECT_EQ(e.proposed->macs, 216LL * 216 + 216LL * 27 + 216LL * 27);
  EXPECT_EQ(e.proposed->cycles, 54 * 216 + 54 * 27 + 54 * 27);
  EXPECT_TRUE(e.proposed->fits_spram_a_lane);
  EXPECT_NEAR(e.proposed->frames_per_second, *e.size.clock_mhz * 1e6 / 14580, 1e-6);
  EXPECT_EQ(e.proposed->hardware_work.size(), 1u);
  EXPECT_FALSE(estimate(canary(4)).proposed.has_value());
}

class HwmodelCli : public carmen::testing_cli::DirTest {
 protected:
  HwmodelCli() : DirTest("hwmodel") {}
};

TEST_F(HwmodelCli, BadSizesExit2NamingTheFlag) {
  const std::pair<const char*, const char*> cases[] = {
      {"--lanes 0", "--lanes"},
      {"--lanes -4", "--lanes"},
      {"--lanes 217", "--lanes"},
      {"--hidden 0", "--hidden"},
      {"--hidden -1", "--hidden"},
      {"--wfs 0", "--wfs"},
      {"--subaps -7", "--subaps"},
      {"--modes 0", "--modes"},
      {"--slopes 0", "--slopes"},
      {"--clock-mhz 0", "--clock-mhz"},
      {"--loop-rate-hz -1", "--loop-rate-hz"},
      {"--device up6k", "--device"},
      {"--hidden 100 --lanes 101", "--lanes"},
      {"--obscuration 1", "--obscuration"},
      {"--weight-ram spam", "--weight-ram"},
      {"--weight-ram spram_pairs --lanes 8", "--weight-ram spram_pairs: W1 has 12 bits"},
      {"--hidden2 0", "--hidden2"},
  };
  for (const auto& [args, flag] : cases) {
    const auto r = run(std::string("hwmodel ") + args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find(flag), std::string::npos) << args << ": " << r.output;
  }
}

TEST_F(HwmodelCli, BadPrecisionFileExit2NamingIt) {
  const fs::path bad = dir_ / "bad.yaml";
  std::ofstream(bad) << "input: ap_fixed<10,3>\nw7: ap_fixed<12,1>\n";
  const auto r = run("hwmodel --precision " + bad.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(bad.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("w7"), std::string::npos) << r.output;
  EXPECT_EQ(run("hwmodel --precision " + (dir_ / "none.yaml").string()).code, 2);
}

TEST_F(HwmodelCli, JsonHasTheFields) {
  const auto r = run("hwmodel --json --lanes 8 --clock-mhz 200 --loop-rate-hz 500");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j.at("system").at("slopes"), 216);
  EXPECT_EQ(j.at("system").at("lanes"), 8);
  EXPECT_EQ(j.at("macs_per_frame"), 52488);
  EXPECT_EQ(j.at("cycles").at("interval_cycles"), 6561);
  EXPECT_EQ(j.at("cycles").at("latency_cycles"), 6569);
  EXPECT_TRUE(j.at("lanes_needed").is_number());
  EXPECT_TRUE(j.at("weight_memory").at("network_weight_bits").is_number());
  EXPECT_EQ(j.at("weight_memory").at("xc7").at("RAMB36E1"), 24);
  EXPECT_TRUE(j.at("bandwidth").at("offchip_weight_stream_gbit_per_s").is_number());
  ASSERT_TRUE(j.at("devices").is_array());
  EXPECT_GE(j.at("devices").size(), 6u);
  for (const auto& d : j.at("devices")) {
    EXPECT_TRUE(d.at("fits").is_boolean());
    EXPECT_TRUE(d.at("uses").is_array());
  }
  EXPECT_TRUE(j.at("proposed").is_null());
  const auto p = run("hwmodel --json --hidden2 100 --skip");
  ASSERT_EQ(p.code, 0) << p.output;
  const nlohmann::json q = nlohmann::json::parse(p.output).at("proposed");
  EXPECT_EQ(q.at("runnable"), false);
  EXPECT_EQ(q.at("layers"), "216-216-100-27 + skip");
  EXPECT_EQ(q.at("hardware_work").size(), 2u);
}

TEST_F(HwmodelCli, TextNamesTheCyclesAndTheDevices) {
  const auto r = run("hwmodel");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("13122"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("up5k"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("xc7vx690t"), std::string::npos) << r.output;
}

}  // namespace
