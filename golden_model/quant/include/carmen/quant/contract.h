// The data path's contract as one table (docs/datapath.md): every tensor with its field in the
// quantised network, its RTL parameter stem, its carmen_net.h type and the signedness the data
// path accepts; the mode codes, each with its explicit value and every spelling (vendor, RTL
// package); the frame shape, read from the network; the weight-load image order. Everything
// the other implementations read (the manifest, hls/'s carmen_net.h, the RTL parameter file) is
// generated from here (carmen/quant/artefacts.h), so a fact of the data path has one home.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "carmen/quant/network.h"

namespace carmen::quant {

// -------------------------------------------------------------------------------------------
// Mode codes: the enum's value is the code. rtl/carmen_pkg.sv declares the same codes as
// localparams named `rtl` (checked against this table by test_contract, and behaviourally by
// test_rtl_narrow); carmen_net.h and the RTL parameter file carry the codes.
// -------------------------------------------------------------------------------------------
template <class Mode>
struct ModeSpelling {
  Mode mode;
  const char* name;  ///< the vendor's (AP_RND_CONV) or the precision file's (table) spelling
  const char* rtl;   ///< the localparam of rtl/carmen_pkg.sv
};

inline constexpr std::array<ModeSpelling<Quant>, 7> kQuantModes = {{
    {Quant::kTrn, "AP_TRN", "QuantTrn"},
    {Quant::kTrnZero, "AP_TRN_ZERO", "QuantTrnZero"},
    {Quant::kRnd, "AP_RND", "QuantRnd"},
    {Quant::kRndZero, "AP_RND_ZERO", "QuantRndZero"},
    {Quant::kRndInf, "AP_RND_INF", "QuantRndInf"},
    {Quant::kRndMinInf, "AP_RND_MIN_INF", "QuantRndMinInf"},
    {Quant::kRndConv, "AP_RND_CONV", "QuantRndConv"},
}};

inline constexpr std::array<ModeSpelling<Overflow>, 4> kOverflowModes = {{
    {Overflow::kWrap, "AP_WRAP", "OvfWrap"},
    {Overflow::kSat, "AP_SAT", "OvfSat"},
    {Overflow::kSatZero, "AP_SAT_ZERO", "OvfSatZero"},
    {Overflow::kSatSym, "AP_SAT_SYM", "OvfSatSym"},
}};

inline constexpr std::array<ModeSpelling<SigmoidMethod>, 3> kSigmoidMethods = {{
    {SigmoidMethod::kTable, "table", "SigmoidTable"},
    {SigmoidMethod::kInterp, "interp", "SigmoidInterp"},
    {SigmoidMethod::kPlan, "plan", "SigmoidPlan"},
}};

/// Where the RTL's lanes keep their weights (carmen_core's WeightRam): a choice of the build,
/// not of the network.
enum class WeightRam {
  kBanks = 0,       ///< two block-RAM banks per lane, initialised from the images
  kIce40Spram = 1,  ///< one iCE40 UltraPlus SPRAM per lane, filled by the weight-load port only
  /// one SPRAM per lane pair (both lanes' W1 side by side, at most 8 bits, then the even lane's
  /// W2), the odd lane's W2 in block RAM: 8 lanes on the UP5K's 4 SPRAMs
  kIce40SpramPairs = 2,
};

inline constexpr std::array<ModeSpelling<WeightRam>, 3> kWeightRams = {{
    {WeightRam::kBanks, "banks", "WeightRamBanks"},
    {WeightRam::kIce40Spram, "spram", "WeightRamIce40Spram"},
    {WeightRam::kIce40SpramPairs, "spram_pairs", "WeightRamIce40SpramPairs"},
}};

/// The code of a mode (what the RTL parameters and carmen_net.h carry).
template <class Mode>
constexpr int code(Mode m) {
  return static_cast<int>(m);
}

/// A table's spellings for messages: "table, interp, plan".
template <class Mode, std::size_t N>
std::string spellings(const std::array<ModeSpelling<Mode>, N>& table) {
  std::string out;
  for (const auto& e : table) out += (out.empty() ? "" : ", ") + std::string(e.name);
  return out;
}

// -------------------------------------------------------------------------------------------
// Tensors
// -------------------------------------------------------------------------------------------
enum class Tensor { kInput, kW1, kB1, kAcc1, kActIn, kActOut, kW2, kB2, kAcc2, kOutput };

/// The signedness a tensor's format may have in the data path.
enum class Sign { kSigned, kUnsigned, kEither };

struct TensorSpec {
  Tensor id;
  const char* name;      ///< manifest key, and the precision file's key when in_precision
  const char* rtl_stem;  ///< RTL parameters <Stem>Width, <Stem>Frac (and Signed, Quant, Overflow)
  const char* hls_type;  ///< its typedef in carmen_net.h
  Sign sign;
  bool in_precision;  ///< chosen by the precision file (else derived by the quantiser)
  bool narrowed_to;   ///< the RTL narrows into it with its own modes: <Stem>Quant, <Stem>Overflow
  bool stored;        ///< its raw words are in images (carmen_net.h gives a raw C type)
};

inline constexpr std::array<TensorSpec, 10> kTensors = {{
    {Tensor::kInput, "input", "In", "input_t", Sign::kSigned, true, false, false},
    {Tensor::kW1, "w1", "W1", "w1_t", Sign::kSigned, true, false, true},
    {Tensor::kB1, "b1", "B1", "b1_t", Sign::kSigned, false, false, true},
    {Tensor::kAcc1, "acc1", "Acc1", "acc1_t", Sign::kSigned, false, false, false},
    {Tensor::kActIn, "act_in", "ActIn", "act_in_t", Sign::kEither, true, true, false},
    {Tensor::kActOut, "act_out", "ActOut", "act_out_t", Sign::kUnsigned, true, true, true},
    {Tensor::kW2, "w2", "W2", "w2_t", Sign::kSigned, true, false, true},
    {Tensor::kB2, "b2", "B2", "b2_t", Sign::kSigned, false, false, true},
    {Tensor::kAcc2, "acc2", "Acc2", "acc2_t", Sign::kSigned, false, false, false},
    {Tensor::kOutput, "output", "Out", "output_t", Sign::kEither, true, true, false},
}};

const TensorSpec& spec(Tensor t);
/// The spec of a tensor by its name; throws std::invalid_argument listing the names.
const TensorSpec& spec(const std::string& name);

/// A tensor's format in a quantised network (derived ones included).
const Format& format(const QuantizedNetwork& q, Tensor t);
Format& format(QuantizedNetwork& q, Tensor t);
/// A precision tensor's format (in_precision only; throws std::invalid_argument otherwise).
const Format& format(const Precision& p, Tensor t);
Format& format(Precision& p, Tensor t);

// -------------------------------------------------------------------------------------------
// The frame and the memories
// -------------------------------------------------------------------------------------------
/// The network's shape: slopes per frame, hidden units, Zernikes per frame. Read from the
/// network, never typed in.
struct FrameShape {
  int n_in = 0, n_hidden = 0, n_out = 0;
};
FrameShape frame_shape(const QuantizedNetwork& q);

/// Lane l's bank images are named <prefix><l> (the RTL derives the file names the same way:
/// carmen_core's W1ImagePrefix / W2ImagePrefix, carmen_pkg::image_name).
/// The RTL holds a bank prefix (its directory included) in carmen_pkg::PrefixChars characters.
inline constexpr std::size_t kRtlPrefixChars = 249;
inline constexpr char kW1BankPrefix[] = "w1_lane";
inline constexpr char kW2BankPrefix[] = "w2_lane";
/// The single-bank images.
inline constexpr char kB1Image[] = "b1";
inline constexpr char kB2Image[] = "b2";
inline constexpr char kSigmoidImage[] = "sigmoid";

/// One ROM image: its name (the file stem), the tensor whose format its words have, the words
/// (raws) and a line saying what it is.
struct Image {
  std::string name;
  Tensor tensor;
  RawVector words;
  std::string what;
};

/// Every image of a network on `lanes` MAC lanes, in the weight-load port's order (which is
/// also the manifest's): each lane's W1 bank (w1_lane<l>), b1, the sigmoid table unless PLAN,
/// each lane's W2 bank (w2_lane<l>), b2. The banks are weight_banks / input_banks.
std::vector<Image> images(const QuantizedNetwork& q, int lanes);

/// The names and tensors of images(q, lanes), in the same order, without computing the words
/// (they depend on the lane count and the sigmoid method only).
struct ImageSlot {
  std::string name;
  Tensor tensor;
};
std::vector<ImageSlot> image_slots(const QuantizedNetwork& q, int lanes);

/// The words of every image in load order: what the weight-load port takes, one a transfer,
/// each in the low bits of a load word.
std::vector<std::uint64_t> load_words(const QuantizedNetwork& q, int lanes);

/// Bits of a load word: the widest stored tensor's (carmen_pkg::load_width in the RTL).
int load_width(const QuantizedNetwork& q);

/// The inverse of images(): the weights, biases and sigmoid table of `q` (whose precision says
/// the sigmoid method and size) from named image words, every name of image_slots present with
/// its depth for `shape` on `lanes` lanes. Throws std::invalid_argument naming the image that is
/// missing or of the wrong depth.
void from_images(const std::vector<Image>& images, const FrameShape& shape, int lanes,
                 QuantizedNetwork& q);

}  // namespace carmen::quant
