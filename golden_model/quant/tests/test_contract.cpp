// The contract table against the RTL's source (mode codes, parameter names) and the memory
// layout against its inverse.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "carmen/quant/artefacts.h"
#include "carmen/quant/contract.h"
#include "test_nets.h"

namespace carmen::quant {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// localparam name -> value of rtl/carmen_pkg.sv (`localparam <type> Name = [W'd]V;`).
std::map<std::string, long> package_localparams() {
  const std::string text = read_text(std::string(CARMEN_RTL_DIR) + "/carmen_pkg.sv");
  const std::regex re(R"(localparam\s+[^=;]*?\b(\w+)\s*=\s*(?:\d+'d)?(\d+)\s*;)");
  std::map<std::string, long> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator();
       ++it)
    out[(*it)[1].str()] = std::stol((*it)[2].str());
  return out;
}

template <class Table>
void expect_codes_in_package(const Table& table, const std::map<std::string, long>& pkg) {
  std::set<int> codes;
  for (const auto& e : table) {
    const auto it = pkg.find(e.rtl);
    ASSERT_NE(it, pkg.end()) << "rtl/carmen_pkg.sv declares no " << e.rtl << " (" << e.name << ")";
    EXPECT_EQ(it->second, code(e.mode)) << e.rtl << " (" << e.name << ")";
    EXPECT_TRUE(codes.insert(code(e.mode)).second) << "code " << code(e.mode) << " twice";
  }
  // Dense from 0: the RTL's case statements cover exactly these codes.
  EXPECT_EQ(*codes.rbegin(), static_cast<int>(table.size()) - 1);
}

TEST(Contract, ModeCodesAreThoseOfTheRtlPackage) {
  const auto pkg = package_localparams();
  ASSERT_FALSE(pkg.empty());
  expect_codes_in_package(kQuantModes, pkg);
  expect_codes_in_package(kOverflowModes, pkg);
  expect_codes_in_package(kSigmoidMethods, pkg);
  expect_codes_in_package(kWeightRams, pkg);
}

TEST(Contract, TheBankPrefixLimitIsThePackages) {
  const std::string text = read_text(std::string(CARMEN_RTL_DIR) + "/carmen_pkg.sv");
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(text, m, std::regex(R"(PrefixChars\s*=\s*NameChars\s*-\s*(\d+)\s*;)")))
      << "rtl/carmen_pkg.sv: PrefixChars is no longer NameChars - N";
  EXPECT_EQ(static_cast<long>(kRtlPrefixChars),
            package_localparams().at("NameChars") - std::stol(m[1].str()));
}

TEST(Contract, ModeSpellingsRoundTripThroughTheFormatParser) {
  for (const auto& q : kQuantModes)
    for (const auto& o : kOverflowModes) {
      const std::string name = std::string("ap_fixed<12,3,") + q.name + "," + o.name + ">";
      const Format f = parse_format(name);
      EXPECT_EQ(f.quant, q.mode);
      EXPECT_EQ(f.overflow, o.mode);
      EXPECT_EQ(f.name(), name);
    }
  for (const auto& m : kSigmoidMethods) EXPECT_EQ(parse_sigmoid_method(m.name), m.mode);
}

/// carmen_core's overridable parameters (`parameter ... Name = ...`, not the localparams).
std::set<std::string> core_parameters() {
  const std::string text = read_text(std::string(CARMEN_RTL_DIR) + "/carmen_core.sv");
  const std::regex re(R"(\n\s*parameter\s+(?:[\w ]+\s)?(\w+)\s*=)");
  std::set<std::string> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator();
       ++it)
    out.insert((*it)[1].str());
  return out;
}

TEST(Contract, TheGeneratedParametersAreExactlyCarmenCoresNetworkParameters) {
  const std::set<std::string> core = core_parameters();
  ASSERT_GT(core.size(), 30u);
  for (SigmoidMethod m : {SigmoidMethod::kTable, SigmoidMethod::kPlan}) {
    Precision p;
    p.sigmoid.method = m;
    const QuantizedNetwork q = quantize(test_network(3), p);
    std::set<std::string> generated;
    for (const RtlParameter& r : rtl_parameters(q, 8, "/nets/a")) {
      EXPECT_TRUE(core.count(r.name)) << r.name << " is no parameter of carmen_core";
      EXPECT_TRUE(generated.insert(r.name).second) << r.name << " twice";
      EXPECT_FALSE(r.field.empty()) << r.name;
    }
    // Everything but the build's choice of weight RAM (and PLAN's unused table) comes from the
    // network.
    for (const std::string& name : core) {
      if (name == "WeightRam" || (m == SigmoidMethod::kPlan && name == "SigmoidImage")) continue;
      EXPECT_TRUE(generated.count(name)) << "carmen_core's " << name << " is not generated";
    }
  }
}

TEST(Contract, ParametersCarryTheFormatsAndRefuseWhatTheDataPathCannotTake) {
  const QuantizedNetwork q = quantize(test_network(3), Precision{});
  std::map<std::string, RtlParameter> by_name;
  for (const RtlParameter& r : rtl_parameters(q, 4, "/nets/a")) by_name[r.name] = r;
  EXPECT_EQ(by_name.at("W1Frac").value, std::to_string(q.precision.w1.frac_bits()));
  EXPECT_EQ(by_name.at("W1Frac").field, "formats.w1");
  EXPECT_EQ(by_name.at("OutQuant").value, std::to_string(code(q.precision.output.quant)));
  EXPECT_EQ(by_name.at("B1Image").value, "/nets/a/b1.mem");
  EXPECT_EQ(by_name.at("B1Image").kind, RtlParameter::Kind::kString);
  EXPECT_EQ(by_name.at("OutSigned").kind, RtlParameter::Kind::kBit);
  EXPECT_EQ(by_name.at("NumOutputs").value, std::to_string(q.n_out()));

  QuantizedNetwork bad = q;
  bad.precision.input.is_signed = false;
  try {
    rtl_parameters(bad, 4, "");
    FAIL() << "an unsigned input was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("formats.input"), std::string::npos) << e.what();
  }
  EXPECT_THROW(rtl_parameters(q, 4, "/a \"quoted\" dir"), std::invalid_argument);
  // The longest directory whose bank prefix the RTL holds, and one character more.
  const std::string longest(kRtlPrefixChars - 1 - std::string(kW1BankPrefix).size(), 'd');
  EXPECT_NO_THROW(rtl_parameters(q, 4, longest));
  EXPECT_THROW(rtl_parameters(q, 4, longest + "d"), std::invalid_argument);
  const std::string vc = verilator_parameter_file(rtl_parameters(q, 4, "/nets/a"), {"test"});
  EXPECT_NE(vc.find("// test\n"), std::string::npos);
  EXPECT_NE(vc.find("\n-GB1Image=\"\\\"/nets/a/b1.mem\\\"\"\n"), std::string::npos) << vc;
  EXPECT_NE(vc.find("\n-GNumLanes=4\n"), std::string::npos) << vc;
  EXPECT_NE(vc.find("\n-GOutSigned=1'b1\n"), std::string::npos) << vc;
}

class Layout : public ::testing::TestWithParam<int> {};

TEST_P(Layout, ImagesAreInLoadOrderAndInvertToTheNetwork) {
  const int lanes = GetParam();
  const QuantizedNetwork q = quantize(test_network(5), Precision{});
  const std::vector<Image> imgs = images(q, lanes);
  const std::vector<ImageSlot> slots = image_slots(q, lanes);
  ASSERT_EQ(imgs.size(), slots.size());
  ASSERT_EQ(imgs.size(), static_cast<std::size_t>(2 * lanes + 3));
  std::size_t words = 0;
  for (std::size_t k = 0; k < imgs.size(); ++k) {
    EXPECT_EQ(imgs[k].name, slots[k].name);
    EXPECT_EQ(imgs[k].tensor, slots[k].tensor);
    words += static_cast<std::size_t>(imgs[k].words.size());
  }
  EXPECT_EQ(imgs.front().name, std::string(kW1BankPrefix) + "0");
  EXPECT_EQ(imgs[static_cast<std::size_t>(lanes)].name, kB1Image);
  EXPECT_EQ(imgs[static_cast<std::size_t>(lanes) + 1].name, kSigmoidImage);
  EXPECT_EQ(imgs.back().name, kB2Image);
  const std::vector<std::uint64_t> load = load_words(q, lanes);
  ASSERT_EQ(load.size(), words);
  // The load words are the images' low bits, in order: the first W1 word and the last b2 word.
  const std::uint64_t m1 = (std::uint64_t{1} << q.precision.w1.width) - 1;
  EXPECT_EQ(load.front(), static_cast<std::uint64_t>(q.w1(0, 0)) & m1);
  const std::uint64_t mb2 = (std::uint64_t{1} << q.b2.width) - 1;
  EXPECT_EQ(load.back(), static_cast<std::uint64_t>(q.b2_raw(q.n_out() - 1)) & mb2);

  QuantizedNetwork back;
  back.precision = q.precision;
  from_images(imgs, frame_shape(q), lanes, back);
  EXPECT_TRUE(back.w1 == q.w1 && back.w2 == q.w2 && back.b1_raw == q.b1_raw &&
              back.b2_raw == q.b2_raw && back.sigmoid == q.sigmoid);
  std::vector<Image> short_b1 = imgs;
  short_b1[static_cast<std::size_t>(lanes)].words.conservativeResize(5);
  EXPECT_THROW(from_images(short_b1, frame_shape(q), lanes, back), std::invalid_argument);
}

// 1 lane, lane counts dividing 216, and 20 (padding neurons: 220 = 216 + 4).
INSTANTIATE_TEST_SUITE_P(Lanes, Layout, ::testing::Values(1, 4, 8, 20, 216));

TEST(Contract, TensorTableCoversEveryFormatOnce) {
  QuantizedNetwork q = quantize(test_network(2), Precision{});
  std::set<const Format*> seen;
  for (const TensorSpec& s : kTensors) {
    EXPECT_TRUE(seen.insert(&format(q, s.id)).second) << s.name;
    EXPECT_EQ(&spec(s.name), &spec(s.id));
    if (s.in_precision) {
      EXPECT_EQ(format(q.precision, s.id).name(), format(q, s.id).name()) << s.name;
    } else {
      EXPECT_THROW(format(q.precision, s.id), std::invalid_argument) << s.name;
    }
  }
  EXPECT_EQ(&format(q, Tensor::kAcc2), &q.acc2);
  EXPECT_EQ(&format(q, Tensor::kActOut), &q.precision.act_out);
  EXPECT_THROW(spec("weights"), std::invalid_argument);
}

}  // namespace
}  // namespace carmen::quant
