#include "carmen/quant/network.h"

#include "carmen/quant/contract.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace carmen::quant {

namespace {

int bits_for(std::int64_t v) {  // bits of a non-negative magnitude
  int b = 0;
  while (b < 63 && (std::int64_t{1} << b) <= v) ++b;
  return b;
}

/// The fewest integer bits with which +-max_abs is representable (after rounding).
int auto_int_bits(const Format& f, double max_abs, const char* tensor) {
  for (int i = -f.width; i <= 62; ++i) {
    Format g = f;
    g.int_bits = i;
    bool o1 = false, o2 = false;
    from_double(max_abs, g, &o1);
    from_double(-max_abs, g, &o2);
    if (!o1 && !o2) return i;
  }
  throw std::invalid_argument(std::string("quantize: no ") + (f.is_signed ? "" : "un") +
                              "signed format of width " + std::to_string(f.width) + " holds " +
                              tensor + " = " + std::to_string(max_abs));
}

RawMatrix to_raw(const Eigen::MatrixXf& m, const Format& f) {
  RawMatrix r(m.rows(), m.cols());
  for (Eigen::Index i = 0; i < m.size(); ++i) r.data()[i] = from_double(m.data()[i], f);
  return r;
}

/// A bias at the accumulator's fraction; throws if it does not fit the bias width.
RawVector bias_raw(const Eigen::VectorXf& b, const Format& f, const char* name) {
  RawVector r(b.size());
  for (Eigen::Index i = 0; i < b.size(); ++i) {
    bool ovf = false;
    r(i) = from_double(b(i), f, &ovf);
    if (ovf)
      throw std::invalid_argument(std::string("quantize: ") + name + "[" + std::to_string(i) +
                                  "] = " + std::to_string(b(i)) + " does not fit " + f.name());
  }
  return r;
}

/// max_j sum_i |w_ji x_i| / 2^drop + |b_j| over inputs |x_i| <= max_in: no input in range can
/// push an accumulator further. A truncated product floor(p / 2^drop) has magnitude at most
/// floor(|p| / 2^drop) + 1 (the + 1 for negative products), so each term counts that much.
std::int64_t accumulator_bound(const RawMatrix& w, std::int64_t max_abs_b, std::int64_t max_in,
                               int drop) {
  __extension__ typedef __int128 i128;
  i128 worst = 0;
  for (Eigen::Index j = 0; j < w.rows(); ++j) {
    i128 s = max_abs_b;
    for (Eigen::Index i = 0; i < w.cols(); ++i) {
      const std::int64_t a = w(j, i) < 0 ? -w(j, i) : w(j, i);
      s += ((static_cast<i128>(a) * max_in) >> drop) + (drop > 0 ? 1 : 0);
    }
    worst = s > worst ? s : worst;
  }
  if (worst >= (i128{1} << 62)) return std::int64_t{-1};
  return static_cast<std::int64_t>(worst);
}

/// One layer's accumulator: the fewest dropped product bits (0 for an exact accumulator)
/// whose proven bound fits `width_budget` (0: exact), the biases at its fraction, the bound.
struct Layer {
  Format acc, bias;
  int drop = 0;
  RawVector b;
  std::int64_t bound = 0;
};

Layer make_layer(const RawMatrix& w, const Eigen::VectorXf& b_float, int full_frac,
                 std::int64_t max_in, int width_budget, int bias_width, const char* name,
                 const std::string& layer) {
  for (int drop = 0; drop <= full_frac + 62; ++drop) {
    Layer l;
    l.drop = drop;
    const int frac = full_frac - drop;
    // bias_width 0: as wide as the accumulator, which holds every bias as its bound counts
    // them (quantised at 62 bits first; the bound then proves they fit).
    const int bw = bias_width == 0 ? 62 : bias_width;
    l.bias = Format{true, bw, bw - frac, Quant::kRndConv, Overflow::kSat};
    l.b = bias_raw(b_float, l.bias, name);
    const std::int64_t max_b = l.b.size() ? l.b.cwiseAbs().maxCoeff() : 0;
    l.bound = accumulator_bound(w, max_b, max_in, drop);
    if (l.bound < 0) {
      if (width_budget == 0 || drop > full_frac)
        throw std::invalid_argument("quantize: the " + layer +
                                    " accumulator could reach 2^62 or more for inputs in "
                                    "range: narrow the weight or input formats");
      continue;
    }
    const int width = bits_for(l.bound) + 1;  // + sign
    if (width_budget == 0 || width <= width_budget) {
      const int w_acc = width_budget == 0 ? width : width_budget;
      l.acc = Format{true, w_acc, w_acc - frac, Quant::kTrn, Overflow::kWrap};
      if (bias_width == 0)
        l.bias = Format{true, w_acc, w_acc - frac, Quant::kRndConv, Overflow::kSat};
      return l;
    }
  }
  throw std::invalid_argument("quantize: no " + layer + " accumulator of " +
                              std::to_string(width_budget) +
                              " bits can be proven free of overflow");
}

/// sigmoid(x) = 1 / (1 + e^-x).
double logistic(double x) { return 1.0 / (1.0 + std::exp(-x)); }

/// The sigmoid of a non-negative act_in raw magnitude, act_out raw.
std::int64_t sigmoid_magnitude(const QuantizedNetwork& q, std::int64_t mag) {
  const Precision& p = q.precision;
  const int fi = p.act_in.frac_bits();
  if (p.sigmoid.method == SigmoidMethod::kPlan) {
    // y = slope |u| + offset with slopes 1/4, 1/8, 1/32 and offsets 16/32, 20/32, 27/32: exact
    // at fraction fi + 5, then rounded and saturated by act_out's own modes.
    std::int64_t v;
    if (mag >= (std::int64_t{5} << fi))
      v = std::int64_t{32} << fi;
    else if (mag >= (std::int64_t{19} << fi) / 8)  // 2.375, exact as fi >= 3
      v = mag + (std::int64_t{27} << fi);
    else if (mag >= (std::int64_t{1} << fi))
      v = 4 * mag + (std::int64_t{20} << fi);
    else
      v = 8 * mag + (std::int64_t{16} << fi);
    return convert(v, fi + 5, p.act_out);
  }
  const int size_log2 = bits_for(p.sigmoid.size) - 1;
  const int shift = fi - (size_log2 - p.sigmoid.range_log2);  // act_in bits below one bin
  const std::int64_t idx = mag >> shift;
  if (p.sigmoid.method == SigmoidMethod::kTable)
    return q.sigmoid(std::min<std::int64_t>(idx, p.sigmoid.size - 1));
  if (idx >= p.sigmoid.size) return q.sigmoid(p.sigmoid.size);
  const std::int64_t t0 = q.sigmoid(idx), t1 = q.sigmoid(idx + 1);
  const std::int64_t frac = mag & ((std::int64_t{1} << shift) - 1);
  const std::int64_t half = shift > 0 ? std::int64_t{1} << (shift - 1) : 0;
  return t0 + (((t1 - t0) * frac + half) >> shift);
}

}  // namespace

std::string to_string(SigmoidMethod m) {
  for (const auto& e : kSigmoidMethods)
    if (e.mode == m) return e.name;
  return "?";
}

SigmoidMethod parse_sigmoid_method(const std::string& s) {
  for (const auto& e : kSigmoidMethods)
    if (e.name == s) return e.mode;
  throw std::invalid_argument("unknown sigmoid method '" + s + "' (expected one of " +
                              spellings(kSigmoidMethods) + ")");
}

Precision resolve(const recon::Mlp& net, const Precision& p, const Eigen::MatrixXf* calibration) {
  const recon::Mlp f = net.folded();
  Precision r = p;
  if (p.auto_int.headroom_bits < 0 || p.auto_int.headroom_bits > 8)
    throw std::invalid_argument("quantize: headroom_bits must be in [0, 8]");
  if (p.auto_int.w1) r.w1.int_bits = auto_int_bits(p.w1, f.w1.cwiseAbs().maxCoeff(), "w1");
  if (p.auto_int.w2) r.w2.int_bits = auto_int_bits(p.w2, f.w2.cwiseAbs().maxCoeff(), "w2");
  if (p.auto_int.needs_calibration()) {
    if (calibration == nullptr || calibration->cols() == 0)
      throw std::invalid_argument(
          "quantize: 'auto' integer bits for input, act_in or output need calibration frames");
    if (calibration->rows() != f.w1.cols())
      throw std::invalid_argument("quantize: calibration frames have " +
                                  std::to_string(calibration->rows()) + " slopes, the network " +
                                  std::to_string(f.w1.cols()));
    if (!calibration->allFinite())
      throw std::invalid_argument("quantize: calibration frames hold NaN or infinite slopes");
    const double headroom = std::ldexp(1.0, p.auto_int.headroom_bits);
    const Eigen::MatrixXf u = (f.w1 * *calibration).colwise() + f.b1;
    const Eigen::MatrixXf h = u.unaryExpr([](float v) { return 1.0f / (1.0f + std::exp(-v)); });
    const Eigen::MatrixXf z = (f.w2 * h).colwise() + f.b2;
    if (p.auto_int.input)
      r.input.int_bits =
          auto_int_bits(p.input, headroom * calibration->cwiseAbs().maxCoeff(), "input");
    if (p.auto_int.act_in) {
      // Saturating act_in beyond what the activation distinguishes changes nothing: the table
      // reads its last entry from 2^range_log2 on (the interpolated one from there, so one more
      // bit keeps its last interval exact), PLAN is 1 from 5 on. More integer bits than that
      // would only cost fraction bits.
      const bool saturating =
          p.act_in.overflow == Overflow::kSat || p.act_in.overflow == Overflow::kSatSym;
      const int needed = p.sigmoid.method == SigmoidMethod::kPlan     ? 4
                         : p.sigmoid.method == SigmoidMethod::kInterp ? p.sigmoid.range_log2 + 2
                                                                      : p.sigmoid.range_log2 + 1;
      r.act_in.int_bits = auto_int_bits(p.act_in, headroom * u.cwiseAbs().maxCoeff(), "act_in");
      if (saturating) r.act_in.int_bits = std::min(r.act_in.int_bits, needed);
    }
    if (p.auto_int.output)
      r.output.int_bits = auto_int_bits(p.output, headroom * z.cwiseAbs().maxCoeff(), "output");
  }
  r.auto_int = AutoIntBits{false, false, false, false, false, p.auto_int.headroom_bits};
  return r;
}

void Sigmoid::check() const {
  if (method == SigmoidMethod::kPlan) return;
  if (size < 2 || (size & (size - 1)) != 0)
    throw std::invalid_argument("quantize: sigmoid.size must be a power of two >= 2");
  if (range_log2 < -8 || range_log2 > 8)
    throw std::invalid_argument("quantize: sigmoid.range_log2 must be in [-8, 8]");
}

void Sigmoid::check_act_in(const Format& act_in) const {
  if (method == SigmoidMethod::kPlan) {
    if (act_in.frac_bits() < 3)
      throw std::invalid_argument(
          "quantize: the PLAN sigmoid needs act_in with at least 3 fractional bits (its "
          "breakpoint 2.375)");
  } else if (act_in.frac_bits() < (bits_for(size) - 1) - range_log2) {
    throw std::invalid_argument("quantize: act_in " + act_in.name() +
                                " has fewer fractional bits than the sigmoid table's step needs");
  }
}

QuantizedNetwork quantize(const recon::Mlp& net, const Precision& p,
                          const Eigen::MatrixXf* calibration) {
  const recon::Mlp f = net.folded();
  QuantizedNetwork q;
  for (const Format* fm : {&p.input, &p.w1, &p.act_in, &p.act_out, &p.w2, &p.output}) fm->check();
  const auto& st = p.sigmoid;
  st.check();
  if (p.act_out.is_signed || p.act_out.int_bits > 1)
    throw std::invalid_argument("quantize: act_out must be unsigned with at most 1 integer bit");
  for (int w : {p.acc1_width, p.acc2_width})
    if (w != 0 && (w < 2 || w > 62))
      throw std::invalid_argument("quantize: accumulator widths must be 0 (exact) or in [2, 62]");
  q.precision = resolve(net, p, calibration);
  const Precision& pp = q.precision;
  st.check_act_in(pp.act_in);
  q.w1 = to_raw(f.w1, pp.w1);
  q.w2 = to_raw(f.w2, pp.w2);
  const std::int64_t max_in = std::max(-pp.input.raw_min(), pp.input.raw_max());
  const Layer l1 = make_layer(q.w1, f.b1, pp.input.frac_bits() + pp.w1.frac_bits(), max_in,
                              p.acc1_width, p.bias_width, "b1", "layer-1");
  const std::int64_t max_h = pp.act_out.raw_max();
  const Layer l2 = make_layer(q.w2, f.b2, pp.act_out.frac_bits() + pp.w2.frac_bits(), max_h,
                              p.acc2_width, p.bias_width, "b2", "layer-2");
  q.acc1 = l1.acc;
  q.b1 = l1.bias;
  q.b1_raw = l1.b;
  q.acc1_bound = l1.bound;
  q.acc1_drop = l1.drop;
  q.acc2 = l2.acc;
  q.b2 = l2.bias;
  q.b2_raw = l2.b;
  q.acc2_bound = l2.bound;
  q.acc2_drop = l2.drop;
  const double step = std::ldexp(1.0, st.range_log2) / st.size;
  if (st.method == SigmoidMethod::kTable) {
    q.sigmoid.resize(st.size);
    for (int k = 0; k < st.size; ++k)
      q.sigmoid(k) = from_double(logistic((k + 0.5) * step), pp.act_out);
  } else if (st.method == SigmoidMethod::kInterp) {
    q.sigmoid.resize(st.size + 1);
    for (int k = 0; k <= st.size; ++k) q.sigmoid(k) = from_double(logistic(k * step), pp.act_out);
  }
  return q;
}

std::int64_t sigmoid_raw(const QuantizedNetwork& q, std::int64_t u) {
  const std::int64_t h = sigmoid_magnitude(q, u < 0 ? -u : u);
  return u < 0 ? (std::int64_t{1} << q.precision.act_out.frac_bits()) - h : h;
}

double sigmoid_max_error(const QuantizedNetwork& q) {
  const Format& a = q.precision.act_in;
  const std::int64_t lo = a.raw_min(), hi = a.raw_max();
  const std::int64_t stride = std::max<std::int64_t>(1, (hi - lo) >> 22);
  double worst = 0.0;
  for (std::int64_t u = lo; u <= hi; u += stride)
    worst = std::max(worst, std::fabs(to_double(sigmoid_raw(q, u), q.precision.act_out) -
                                      logistic(to_double(u, a))));
  return worst;
}

RawMatrix quantize_inputs(const QuantizedNetwork& q, const Eigen::Ref<const Eigen::MatrixXf>& x,
                          Counters* c) {
  if (x.rows() != q.n_in())
    throw std::invalid_argument("quantize_inputs: " + std::to_string(x.rows()) +
                                " slopes, the network takes " + std::to_string(q.n_in()));
  RawMatrix r(x.rows(), x.cols());
  long sat = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    bool ovf = false;
    r.data()[i] = from_double(x.data()[i], q.precision.input, &ovf);
    sat += ovf ? 1 : 0;
  }
  if (c != nullptr) c->input += sat;
  return r;
}

void reference_frame(const QuantizedNetwork& q, const std::int64_t* in, std::int64_t* out,
                     Counters* c, std::int64_t* hidden) {
  const Precision& p = q.precision;
  std::vector<std::int64_t> h(static_cast<std::size_t>(q.n_hidden()));
  for (int j = 0; j < q.n_hidden(); ++j) {
    std::int64_t acc = q.b1_raw(j);
    for (int i = 0; i < q.n_in(); ++i) acc += (q.w1(j, i) * in[i]) >> q.acc1_drop;
    bool ovf = false;
    const std::int64_t u = convert(acc, q.acc1.frac_bits(), p.act_in, &ovf);
    if (c != nullptr && ovf) ++c->act_in;
    h[static_cast<std::size_t>(j)] = sigmoid_raw(q, u);
    if (hidden != nullptr) hidden[j] = h[static_cast<std::size_t>(j)];
  }
  for (int m = 0; m < q.n_out(); ++m) {
    std::int64_t acc = q.b2_raw(m);
    for (int j = 0; j < q.n_hidden(); ++j)
      acc += (q.w2(m, j) * h[static_cast<std::size_t>(j)]) >> q.acc2_drop;
    bool ovf = false;
    out[m] = convert(acc, q.acc2.frac_bits(), p.output, &ovf);
    if (c != nullptr && ovf) ++c->output;
  }
  if (c != nullptr) ++c->frames;
}

std::vector<RawVector> weight_banks(const RawMatrix& w, int lanes) {
  if (lanes < 1 || lanes > w.rows())
    throw std::invalid_argument("weight banks: lanes must be in [1, " + std::to_string(w.rows()) +
                                "], got " + std::to_string(lanes));
  const Eigen::Index per_lane = (w.rows() + lanes - 1) / lanes;
  std::vector<RawVector> banks(static_cast<std::size_t>(lanes),
                               RawVector::Zero(per_lane * w.cols()));
  for (Eigen::Index j = 0; j < w.rows(); ++j)
    for (Eigen::Index i = 0; i < w.cols(); ++i)
      banks[static_cast<std::size_t>(j % lanes)]((j / lanes) * w.cols() + i) = w(j, i);
  return banks;
}

std::vector<RawVector> input_banks(const RawMatrix& w, int lanes) {
  if (lanes < 1 || lanes > w.cols())
    throw std::invalid_argument("input banks: lanes must be in [1, " + std::to_string(w.cols()) +
                                "], got " + std::to_string(lanes));
  const Eigen::Index groups = (w.cols() + lanes - 1) / lanes;
  std::vector<RawVector> banks(static_cast<std::size_t>(lanes), RawVector::Zero(groups * w.rows()));
  for (Eigen::Index m = 0; m < w.rows(); ++m)
    for (Eigen::Index i = 0; i < w.cols(); ++i)
      banks[static_cast<std::size_t>(i % lanes)](m * groups + i / lanes) = w(m, i);
  return banks;
}

Eigen::MatrixXd output_nm(const QuantizedNetwork& q, const RawMatrix& out) {
  return out.cast<double>() * q.precision.output.lsb();
}

}  // namespace carmen::quant
