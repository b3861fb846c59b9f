#include "carmen/quant/network.h"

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
int auto_int_bits(const Format& f, double max_abs) {
  for (int i = -f.width; i <= 62; ++i) {
    Format g = f;
    g.int_bits = i;
    bool o1 = false, o2 = false;
    from_double(max_abs, g, &o1);
    from_double(-max_abs, g, &o2);
    if (!o1 && !o2) return i;
  }
  throw std::invalid_argument("quantize: no format of width " + std::to_string(f.width) +
                              " holds " + std::to_string(max_abs));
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

/// max_j sum_i |w_ji| * max_in + |b_j|: no input in range can push an accumulator further.
std::int64_t accumulator_bound(const RawMatrix& w, const RawVector& b, std::int64_t max_in,
                               const char* layer) {
  __extension__ typedef __int128 i128;
  i128 worst = 0;
  for (Eigen::Index j = 0; j < w.rows(); ++j) {
    i128 s = b(j) < 0 ? -static_cast<i128>(b(j)) : b(j);
    for (Eigen::Index i = 0; i < w.cols(); ++i) {
      const std::int64_t a = w(j, i) < 0 ? -w(j, i) : w(j, i);
      s += static_cast<i128>(a) * max_in;
    }
    worst = s > worst ? s : worst;
  }
  if (worst >= (i128{1} << 62))
    throw std::invalid_argument(std::string("quantize: the ") + layer +
                                " accumulator could reach 2^62 or more for inputs in range: "
                                "narrow the weight or input formats");
  return static_cast<std::int64_t>(worst);
}

Format accumulator(int frac, std::int64_t bound) {
  const int width = bits_for(bound) + 1;  // + sign
  return Format{true, width, width - frac, Quant::kTrn, Overflow::kWrap};
}

/// The table lookup of the contract, on one act_in raw value.
std::int64_t sigmoid_lookup(const QuantizedNetwork& q, std::int64_t u) {
  const int size_log2 = bits_for(q.precision.sigmoid.size) - 1;
  const int shift = q.precision.act_in.frac_bits() - (size_log2 - q.precision.sigmoid.range_log2);
  const std::int64_t mag = u < 0 ? -u : u;
  const std::int64_t idx = std::min<std::int64_t>(mag >> shift, q.sigmoid.size() - 1);
  const std::int64_t t = q.sigmoid(idx);
  return u < 0 ? (std::int64_t{1} << q.precision.act_out.frac_bits()) - t : t;
}

}  // namespace

QuantizedNetwork quantize(const recon::Mlp& net, const Precision& p) {
  const recon::Mlp f = net.folded();
  QuantizedNetwork q;
  q.precision = p;
  for (const Format* fm : {&p.input, &p.w1, &p.act_in, &p.act_out, &p.w2, &p.output}) fm->check();
  const auto& st = p.sigmoid;
  if (st.size < 2 || (st.size & (st.size - 1)) != 0)
    throw std::invalid_argument("quantize: sigmoid.size must be a power of two >= 2");
  const int size_log2 = bits_for(st.size) - 1;
  if (p.act_in.frac_bits() < size_log2 - st.range_log2)
    throw std::invalid_argument(
        "quantize: act_in has fewer fractional bits than the sigmoid "
        "table's step needs");
  if (p.act_out.is_signed || p.act_out.int_bits > 1)
    throw std::invalid_argument("quantize: act_out must be unsigned with at most 1 integer bit");
  if (p.auto_weight_int_bits) {
    q.precision.w1.int_bits = auto_int_bits(p.w1, f.w1.cwiseAbs().maxCoeff());
    q.precision.w2.int_bits = auto_int_bits(p.w2, f.w2.cwiseAbs().maxCoeff());
  }
  const Precision& pp = q.precision;
  q.w1 = to_raw(f.w1, pp.w1);
  q.w2 = to_raw(f.w2, pp.w2);
  const int frac1 = pp.input.frac_bits() + pp.w1.frac_bits();
  const int frac2 = pp.act_out.frac_bits() + pp.w2.frac_bits();
  q.b1 = Format{true, p.bias_width, p.bias_width - frac1, Quant::kRndConv, Overflow::kSat};
  q.b2 = Format{true, p.bias_width, p.bias_width - frac2, Quant::kRndConv, Overflow::kSat};
  q.b1_raw = bias_raw(f.b1, q.b1, "b1");
  q.b2_raw = bias_raw(f.b2, q.b2, "b2");
  const std::int64_t max_in = std::max(-pp.input.raw_min(), pp.input.raw_max());
  q.acc1_bound = accumulator_bound(q.w1, q.b1_raw, max_in, "layer-1");
  q.acc1 = accumulator(frac1, q.acc1_bound);
  q.sigmoid.resize(st.size);
  const double step = std::ldexp(1.0, st.range_log2) / st.size;
  for (int k = 0; k < st.size; ++k)
    q.sigmoid(k) = from_double(1.0 / (1.0 + std::exp(-(k + 0.5) * step)), pp.act_out);
  const std::int64_t max_h = std::int64_t{1} << pp.act_out.frac_bits();  // h < 1
  q.acc2_bound = accumulator_bound(q.w2, q.b2_raw, max_h, "layer-2");
  q.acc2 = accumulator(frac2, q.acc2_bound);
  return q;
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
                     Counters* c) {
  const Precision& p = q.precision;
  std::vector<std::int64_t> h(static_cast<std::size_t>(q.n_hidden()));
  for (int j = 0; j < q.n_hidden(); ++j) {
    std::int64_t acc = q.b1_raw(j);
    for (int i = 0; i < q.n_in(); ++i) acc += q.w1(j, i) * in[i];
    bool ovf = false;
    const std::int64_t u = convert(acc, q.acc1.frac_bits(), p.act_in, &ovf);
    if (c != nullptr && ovf) ++c->act_in;
    h[static_cast<std::size_t>(j)] = sigmoid_lookup(q, u);
  }
  for (int m = 0; m < q.n_out(); ++m) {
    std::int64_t acc = q.b2_raw(m);
    for (int j = 0; j < q.n_hidden(); ++j) acc += q.w2(m, j) * h[static_cast<std::size_t>(j)];
    bool ovf = false;
    out[m] = convert(acc, q.acc2.frac_bits(), p.output, &ovf);
    if (c != nullptr && ovf) ++c->output;
  }
  if (c != nullptr) ++c->frames;
}

RawMatrix reference_batch(const QuantizedNetwork& q, const RawMatrix& in, Counters* c) {
  const Precision& p = q.precision;
  const Eigen::Index n = in.cols();
  // Exact in double while every partial sum stays below 2^53 (proven by the bounds).
  const bool exact_double =
      q.acc1_bound < (std::int64_t{1} << 53) && q.acc2_bound < (std::int64_t{1} << 53);
  if (!exact_double) {  // accumulators beyond 2^53: the 64-bit oracle, frame by frame
    RawMatrix out(q.n_out(), n);
    for (Eigen::Index k = 0; k < n; ++k) reference_frame(q, in.col(k).data(), out.col(k).data(), c);
    return out;
  }
  const Eigen::MatrixXd a1 = q.w1.cast<double>() * in.cast<double>();
  RawMatrix h(q.n_hidden(), n);
  long sat_act = 0, sat_out = 0;
  for (Eigen::Index k = 0; k < n; ++k)
    for (int j = 0; j < q.n_hidden(); ++j) {
      const std::int64_t acc = static_cast<std::int64_t>(a1(j, k)) + q.b1_raw(j);
      bool ovf = false;
      const std::int64_t u = convert(acc, q.acc1.frac_bits(), p.act_in, &ovf);
      sat_act += ovf ? 1 : 0;
      h(j, k) = sigmoid_lookup(q, u);
    }
  const Eigen::MatrixXd a2 = q.w2.cast<double>() * h.cast<double>();
  RawMatrix out(q.n_out(), n);
  for (Eigen::Index k = 0; k < n; ++k)
    for (int m = 0; m < q.n_out(); ++m) {
      const std::int64_t acc = static_cast<std::int64_t>(a2(m, k)) + q.b2_raw(m);
      bool ovf = false;
      out(m, k) = convert(acc, q.acc2.frac_bits(), p.output, &ovf);
      sat_out += ovf ? 1 : 0;
    }
  if (c != nullptr) {
    c->act_in += sat_act;
    c->output += sat_out;
    c->frames += n;
  }
  return out;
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

Eigen::MatrixXd output_nm(const QuantizedNetwork& q, const RawMatrix& out) {
  return out.cast<double>() * q.precision.output.lsb();
}

}  // namespace carmen::quant
