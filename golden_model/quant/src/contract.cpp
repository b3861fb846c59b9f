#include "carmen/quant/contract.h"

#include <algorithm>
#include <stdexcept>

namespace carmen::quant {

const TensorSpec& spec(Tensor t) {
  for (const TensorSpec& s : kTensors)
    if (s.id == t) return s;
  throw std::logic_error("contract: a tensor without a spec");
}

const TensorSpec& spec(const std::string& name) {
  std::string names;
  for (const TensorSpec& s : kTensors) {
    if (name == s.name) return s;
    names += names.empty() ? s.name : std::string(", ") + s.name;
  }
  throw std::invalid_argument("no tensor '" + name + "' (the tensors: " + names + ")");
}

namespace {

template <class Q, class F>
F& tensor_format(Q& q, Tensor t) {
  switch (t) {
    case Tensor::kB1:
      return q.b1;
    case Tensor::kAcc1:
      return q.acc1;
    case Tensor::kB2:
      return q.b2;
    case Tensor::kAcc2:
      return q.acc2;
    default:
      return format(q.precision, t);
  }
}

template <class P, class F>
F& precision_format(P& p, Tensor t) {
  switch (t) {
    case Tensor::kInput:
      return p.input;
    case Tensor::kW1:
      return p.w1;
    case Tensor::kActIn:
      return p.act_in;
    case Tensor::kActOut:
      return p.act_out;
    case Tensor::kW2:
      return p.w2;
    case Tensor::kOutput:
      return p.output;
    default:
      throw std::invalid_argument(std::string("tensor ") + spec(t).name +
                                  " is derived by the quantiser, not set by a precision");
  }
}

}  // namespace

const Format& format(const QuantizedNetwork& q, Tensor t) {
  return tensor_format<const QuantizedNetwork, const Format>(q, t);
}
Format& format(QuantizedNetwork& q, Tensor t) { return tensor_format<QuantizedNetwork, Format>(q, t); }
const Format& format(const Precision& p, Tensor t) {
  return precision_format<const Precision, const Format>(p, t);
}
Format& format(Precision& p, Tensor t) { return precision_format<Precision, Format>(p, t); }

FrameShape frame_shape(const QuantizedNetwork& q) { return {q.n_in(), q.n_hidden(), q.n_out()}; }

namespace {

bool has_table(const QuantizedNetwork& q) {
  return q.precision.sigmoid.method != SigmoidMethod::kPlan;
}

std::string lane_name(const char* bank, int l) { return std::string(bank) + std::to_string(l); }

}  // namespace

std::vector<ImageSlot> image_slots(const QuantizedNetwork& q, int lanes) {
  std::vector<ImageSlot> slots;
  for (int l = 0; l < lanes; ++l) slots.push_back({lane_name(kW1BankPrefix, l), Tensor::kW1});
  slots.push_back({kB1Image, Tensor::kB1});
  if (has_table(q)) slots.push_back({kSigmoidImage, Tensor::kActOut});
  for (int l = 0; l < lanes; ++l) slots.push_back({lane_name(kW2BankPrefix, l), Tensor::kW2});
  slots.push_back({kB2Image, Tensor::kB2});
  return slots;
}

std::vector<Image> images(const QuantizedNetwork& q, int lanes) {
  const std::vector<RawVector> banks1 = weight_banks(q.w1, lanes);
  const std::vector<RawVector> banks2 = input_banks(q.w2, lanes);
  const std::string of = " of " + std::to_string(lanes);
  std::vector<Image> out;
  int lane1 = 0, lane2 = 0;
  for (const ImageSlot& s : image_slots(q, lanes)) {
    Image img{s.name, s.tensor, {}, {}};
    switch (s.tensor) {
      case Tensor::kW1:
        img.what = "layer-1 weights, lane " + std::to_string(lane1) + of + ", by output neuron";
        img.words = banks1[static_cast<std::size_t>(lane1++)];
        break;
      case Tensor::kW2:
        img.what = "layer-2 weights, lane " + std::to_string(lane2) + of + ", by input";
        img.words = banks2[static_cast<std::size_t>(lane2++)];
        break;
      case Tensor::kB1:
        img.what = "layer-1 biases at the accumulator fraction";
        img.words = q.b1_raw;
        break;
      case Tensor::kB2:
        img.what = "layer-2 biases at the accumulator fraction";
        img.words = q.b2_raw;
        break;
      default:  // the sigmoid table
        img.what = q.precision.sigmoid.method == SigmoidMethod::kTable
                       ? "sigmoid table, bin centres over |u| in [0, 2^range_log2)"
                       : "sigmoid table, bin edges over |u| in [0, 2^range_log2]";
        img.words = q.sigmoid;
        break;
    }
    out.push_back(std::move(img));
  }
  return out;
}

std::vector<std::uint64_t> load_words(const QuantizedNetwork& q, int lanes) {
  std::vector<std::uint64_t> words;
  for (const Image& img : images(q, lanes)) {
    const int width = format(q, img.tensor).width;
    const std::uint64_t mask = (std::uint64_t{1} << width) - 1;  // width <= 62
    for (Eigen::Index k = 0; k < img.words.size(); ++k)
      words.push_back(static_cast<std::uint64_t>(img.words(k)) & mask);
  }
  return words;
}

int load_width(const QuantizedNetwork& q) {
  int w = 0;
  for (const TensorSpec& s : kTensors)
    if (s.stored) w = std::max(w, format(q, s.id).width);
  return w;
}

void from_images(const std::vector<Image>& imgs, const FrameShape& shape, int lanes,
                 QuantizedNetwork& q) {
  if (shape.n_in < 1 || shape.n_hidden < 1 || shape.n_out < 1 || lanes < 1 ||
      lanes > shape.n_hidden)
    throw std::invalid_argument("architecture or lanes out of range");
  auto image = [&](const std::string& name, Eigen::Index depth) -> const RawVector& {
    for (const Image& img : imgs)
      if (img.name == name) {
        if (img.words.size() != depth)
          throw std::invalid_argument("images: " + name + " has " +
                                      std::to_string(img.words.size()) +
                                      " words, the architecture needs " + std::to_string(depth));
        return img.words;
      }
    throw std::invalid_argument("images: no " + name);
  };
  // The inverses of weight_banks (layer 1: hidden neurons over the lanes) and input_banks
  // (layer 2: hidden inputs over the lanes): G groups either way. Every bank's depth is checked
  // before the matrices are allocated, so that a shape the images do not hold is refused
  // without allocating what it says.
  const Eigen::Index groups =
      (Eigen::Index{shape.n_hidden} + lanes - 1) / lanes;  // no int overflow
  std::vector<const RawVector*> banks1, banks2;
  for (int l = 0; l < lanes; ++l) {
    banks1.push_back(&image(lane_name(kW1BankPrefix, l), groups * shape.n_in));
    banks2.push_back(&image(lane_name(kW2BankPrefix, l), groups * shape.n_out));
  }
  q.b1_raw = image(kB1Image, shape.n_hidden);
  q.b2_raw = image(kB2Image, shape.n_out);
  q.w1.resize(shape.n_hidden, shape.n_in);
  for (int j = 0; j < shape.n_hidden; ++j) {
    const RawVector& bank = *banks1[static_cast<std::size_t>(j % lanes)];
    for (int i = 0; i < shape.n_in; ++i) q.w1(j, i) = bank((j / lanes) * shape.n_in + i);
  }
  q.w2.resize(shape.n_out, shape.n_hidden);
  for (int j = 0; j < shape.n_hidden; ++j) {
    const RawVector& bank = *banks2[static_cast<std::size_t>(j % lanes)];
    for (int m = 0; m < shape.n_out; ++m) q.w2(m, j) = bank(m * groups + j / lanes);
  }
  q.sigmoid.resize(0);
  if (has_table(q)) {
    const SigmoidMethod m = q.precision.sigmoid.method;
    q.sigmoid = image(kSigmoidImage, q.precision.sigmoid.size + (m == SigmoidMethod::kInterp ? 1 : 0));
  }
}

}  // namespace carmen::quant
