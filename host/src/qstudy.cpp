#include "carmen/host/qstudy.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <sstream>

#include "carmen/recon/atomic_file.h"
#include "carmen/host/quantize.h"
#include "carmen/host/simulate.h"
#include "carmen/recon/weights_file.h"
#include "carmen/sim/psf.h"
#include "parallel.h"
#include "yaml_section.h"

namespace carmen::host {

namespace fs = std::filesystem;

namespace {

// Calibration frames use seeds derived from the test seed, so that they never repeat its frames.
constexpr std::uint64_t kCalibrationSeedOffset = 0x43414c4942ULL;  // "CALIB"
constexpr double kPi = 3.14159265358979323846;

const char* const kTensors[] = {"input", "w1", "act_in", "act_out", "w2", "output"};

/// A tensor's format by name (const or not).
template <class P>
auto& tensor(P& p, const std::string& name) {
  if (name == "input") return p.input;
  if (name == "w1") return p.w1;
  if (name == "act_in") return p.act_in;
  if (name == "act_out") return p.act_out;
  if (name == "w2") return p.w2;
  return p.output;
}

std::vector<int> int_list(detail::Section& s, const std::string& key, int lo, int hi) {
  std::vector<int> v;
  if (!s.has(key)) return v;
  const YAML::Node n = s.raw(key);
  if (!n.IsSequence()) s.fail(key, "expected a list of integers");
  for (const auto& e : n) {
    long x = 0;
    if (!e.IsScalar() || !YAML::convert<long>::decode(e, x) || x < lo || x > hi)
      s.fail(key, "expected integers in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    v.push_back(static_cast<int>(x));
  }
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

}  // namespace

QstudyConfig load_qstudy(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open the study file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": YAML syntax error: " + e.what());
  }
  const std::string base_dir = fs::path(path).parent_path().string();
  detail::Section top(root, path, "", base_dir);
  QstudyConfig c;
  c.source = path;
  c.name = top.string("name", fs::path(path).stem().string());
  const YAML::Node cases = top.raw("cases");
  if (!cases || !cases.IsSequence() || cases.size() == 0)
    top.fail("cases", "expected a non-empty list of scenario files");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    if (!cases[i].IsScalar()) top.fail("cases", "expected scenario file names");
    Scenario sc = load_scenario((fs::path(base_dir) / cases[i].Scalar()).string());
    if (sc.cases.size() != 1)
      top.fail("cases[" + std::to_string(i) + "]",
               sc.source + " holds " + std::to_string(sc.cases.size()) +
                   " atmosphere cases; the study needs exactly one per file");
    c.cases.push_back(std::move(sc));
  }
  c.frames = top.integer_at_least("frames", c.frames, 100);
  c.calibration_frames = top.integer_at_least("calibration_frames", c.calibration_frames, 10);
  c.psf_frames = top.integer_at_least("psf_frames", c.psf_frames, 0);
  if (c.psf_frames > c.frames) top.fail("psf_frames", "must be <= frames");
  const long seed = top.integer("seed", static_cast<long>(c.seed));
  if (seed < 0) top.fail("seed", "must be >= 0");
  c.seed = static_cast<std::uint64_t>(seed);
  if (!top.has("base")) top.fail("base", "missing: the precision file of the wide reference");
  c.base = load_precision((fs::path(base_dir) / top.string("base", "")).string());
  detail::Section w = top.child("widths");
  for (const char* t : kTensors) {
    std::vector<int> v = int_list(w, t, 2, 32);
    if (!v.empty()) c.widths.emplace_back(t, std::move(v));
  }
  w.finish();
  detail::Section sg = top.child("sigmoid");
  c.table_sizes = int_list(sg, "table", 2, 1 << 16);
  c.interp_sizes = int_list(sg, "interp", 2, 1 << 16);
  for (int n : c.table_sizes)
    if (n & (n - 1)) sg.fail("table", "sizes must be powers of two");
  for (int n : c.interp_sizes)
    if (n & (n - 1)) sg.fail("interp", "sizes must be powers of two");
  c.plan = sg.boolean("plan", c.plan);
  sg.finish();
  c.accumulator_widths = int_list(top, "accumulators", 4, 62);
  detail::Section th = top.child("thresholds");
  c.relative = th.positive("relative", c.relative);
  c.absolute_nm = th.positive("absolute_nm", c.absolute_nm);
  th.finish();
  top.finish();
  return c;
}

namespace {

/// One case's paired test frames and the float network's result on them.
struct CaseData {
  std::string name;
  Eigen::MatrixXf slopes;
  Eigen::MatrixXd truth;    ///< nm, modes 2..28
  Eigen::VectorXd fit_nm2;  ///< per frame: what no modal estimate can correct (fitting error)
  Eigen::MatrixXd zf;       ///< the float network's estimates, nm
  Eigen::VectorXd e2f;      ///< per frame: the float network's residual variance, nm^2
  double wfe_float_nm = 0.0;
  double strehl_float = 0.0;  ///< Marechal, per frame, averaged
  double wavelength_nm = 1650.0;
};

struct CaseMetrics {
  double wfe_nm = 0.0, delta_nm = 0.0, delta_err_nm = 0.0, strehl = 0.0;
  Eigen::VectorXd mode_rms_nm;  ///< rms of (quantised - float) estimates per mode
  double sat_input = 0.0, sat_act_in = 0.0, sat_output = 0.0;  ///< fraction of values clipped
};

struct Point {
  std::string sweep, label;
  double value = 0.0;
  quant::Precision precision;  ///< resolved
  int acc1 = 0, acc2 = 0;      ///< accumulator widths used
  double sigmoid_error = 0.0;
  std::string infeasible;  ///< non-empty: why this setting cannot be built
  std::vector<CaseMetrics> cases;
  double worst_upper_nm = 0.0;   ///< max over cases of delta + 2 sigma
  double worst_upper_rel = 0.0;  ///< the same relative to the float WFE
};

double pupil_e2(const Eigen::MatrixXd& g, const Eigen::VectorXd& fit, const Eigen::MatrixXd& d,
                Eigen::VectorXd& e2) {
  e2 = fit + (g * d).cwiseProduct(d).colwise().sum().transpose();
  return std::sqrt(e2.mean());
}

double marechal(const Eigen::VectorXd& e2, double wavelength_nm) {
  const double k = 2.0 * kPi / wavelength_nm;
  double sum = 0.0;  // a scalar loop: GCC 12 warns inside Eigen's AVX-512 vectorised exp
  for (Eigen::Index i = 0; i < e2.size(); ++i) sum += std::exp(-k * k * e2(i));
  return sum / static_cast<double>(e2.size());
}

class Study {
 public:
  Study(const QstudyConfig& cfg, const recon::Mlp& net, int threads, bool progress)
      : cfg_(cfg), net_(net), threads_(detail::resolve_threads(threads)), progress_(progress) {}

  void simulate(long frames) {
    std::vector<Eigen::MatrixXf> cal;
    long ncal = 0;
    for (std::size_t ic = 0; ic < cfg_.cases.size(); ++ic) {
      const Scenario& sc = cfg_.cases[ic];
      log("simulating " + std::to_string(frames) + " test and " +
          std::to_string(cfg_.calibration_frames) + " calibration frames of " + sc.name);
      const SampleMatrix m = simulate_samples(sc, frames, cfg_.seed, threads_);
      if (m.slopes.rows() != net_.n_in())
        throw ConfigError(sc.source + ": " + std::to_string(m.slopes.rows()) +
                          " slopes per frame, the network takes " + std::to_string(net_.n_in()));
      if (gram_.size() == 0) gram_ = make_simulator(sc).zernike().gram();
      CaseData c;
      c.name = sc.name;
      c.slopes = m.slopes;
      c.truth = m.zernikes.cast<double>();
      c.fit_nm2 = m.wfe_nm2 - (gram_ * c.truth).cwiseProduct(c.truth).colwise().sum().transpose();
      c.zf = net_.predict(m.slopes).cast<double>();
      c.wfe_float_nm = pupil_e2(gram_, c.fit_nm2, c.truth - c.zf, c.e2f);
      c.wavelength_nm = sc.psf.wavelength_nm;
      c.strehl_float = marechal(c.e2f, c.wavelength_nm);
      cases_.push_back(std::move(c));
      cal.push_back(simulate_samples(sc, cfg_.calibration_frames,
                                     cfg_.seed + kCalibrationSeedOffset + ic, threads_)
                        .slopes);
      ncal += cal.back().cols();
    }
    calibration_.resize(net_.n_in(), ncal);
    long col = 0;
    for (const auto& m : cal) {
      calibration_.middleCols(col, m.cols()) = m;
      col += m.cols();
    }
  }

  /// Quantises with `p` and measures every case against the float network.
  Point evaluate(const std::string& sweep, const std::string& label, double value,
                 quant::Precision p) {
    Point pt;
    pt.sweep = sweep;
    pt.label = label;
    pt.value = value;
    quant::QuantizedNetwork q;
    try {
      p = quant::resolve(net_, p, &calibration_);
      // A table finer than act_in's LSB cannot be indexed: cap it (the study's rule).
      if (p.sigmoid.method != quant::SigmoidMethod::kPlan)
        while (p.sigmoid.size > 2 &&
               std::ldexp(1.0, p.act_in.frac_bits() + p.sigmoid.range_log2) < p.sigmoid.size)
          p.sigmoid.size /= 2;
      q = quant::quantize(net_, p, &calibration_);
    } catch (const std::invalid_argument& e) {
      pt.precision = p;
      pt.infeasible = e.what();
      log(sweep + " " + label + ": infeasible (" + pt.infeasible + ")");
      pt.worst_upper_nm = pt.worst_upper_rel = INFINITY;
      return pt;
    }
    pt.precision = q.precision;
    pt.acc1 = q.acc1.width;
    pt.acc2 = q.acc2.width;
    pt.sigmoid_error = quant::sigmoid_max_error(q);
    pt.cases.resize(cases_.size());
    detail::parallel_for(static_cast<long>(cases_.size()), threads_, [&](int, long ic) {
      const CaseData& c = cases_[static_cast<std::size_t>(ic)];
      CaseMetrics& m = pt.cases[static_cast<std::size_t>(ic)];
      quant::Counters cnt;
      const Eigen::MatrixXd zq = quant::output_nm(
          q, quant::reference_batch(q, quant::quantize_inputs(q, c.slopes, &cnt), &cnt));
      Eigen::VectorXd e2q;
      m.wfe_nm = pupil_e2(gram_, c.fit_nm2, c.truth - zq, e2q);
      m.delta_nm = m.wfe_nm - c.wfe_float_nm;
      const Eigen::VectorXd diff = e2q - c.e2f;  // paired: the frames' own variance cancels
      const double n = static_cast<double>(diff.size());
      const double sd = std::sqrt((diff.array() - diff.mean()).square().sum() / (n - 1.0));
      m.delta_err_nm = sd / std::sqrt(n) / (m.wfe_nm + c.wfe_float_nm);
      m.strehl = marechal(e2q, c.wavelength_nm);
      m.mode_rms_nm = ((zq - c.zf).array().square().rowwise().mean()).sqrt();
      const double frames = static_cast<double>(cnt.frames);
      m.sat_input = static_cast<double>(cnt.input) / (frames * q.n_in());
      m.sat_act_in = static_cast<double>(cnt.act_in) / (frames * q.n_hidden());
      m.sat_output = static_cast<double>(cnt.output) / (frames * q.n_out());
    });
    for (std::size_t ic = 0; ic < cases_.size(); ++ic) {
      const double up = pt.cases[ic].delta_nm + 2.0 * pt.cases[ic].delta_err_nm;
      pt.worst_upper_nm = std::max(pt.worst_upper_nm, up);
      pt.worst_upper_rel = std::max(pt.worst_upper_rel, up / cases_[ic].wfe_float_nm);
    }
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s %s: WFE +%.3f nm (+%.3f%%) at worst, +2 sigma",
                  sweep.c_str(), label.c_str(), pt.worst_upper_nm, 100.0 * pt.worst_upper_rel);
    log(buf);
    return pt;
  }

  /// Long-exposure PSF Strehl of the float network and of each quantised precision on the
  /// first psf_frames frames of every case (re-simulated: a frame is a pure function of its
  /// seed and index). Returns [case][0: float, 1..: precisions].
  std::vector<std::vector<double>> psf_strehl(const std::vector<quant::Precision>& ps) {
    std::vector<std::vector<double>> out(cases_.size());
    if (cfg_.psf_frames == 0) return out;
    std::vector<quant::QuantizedNetwork> qs;
    for (const auto& p : ps) qs.push_back(quant::quantize(net_, p, &calibration_));
    for (std::size_t ic = 0; ic < cases_.size(); ++ic) {
      const Scenario& sc = cfg_.cases[ic];
      log("long-exposure PSFs of " + sc.name + " (" + std::to_string(cfg_.psf_frames) + " frames)");
      const CaseData& c = cases_[ic];
      const long n = cfg_.psf_frames;
      std::vector<Eigen::MatrixXd> est{c.zf.leftCols(n)};
      for (const auto& q : qs)
        est.push_back(quant::output_nm(
            q, quant::reference_batch(q, quant::quantize_inputs(q, c.slopes.leftCols(n)))));
      const sim::MoaoSimulator simulator = make_simulator(sc);
      const sim::PsfImager imager(simulator.pupil(), sc.psf);
      std::vector<std::vector<sim::Map2D>> sums(threads_, std::vector<sim::Map2D>(est.size()));
      std::vector<sim::Frame> frames(threads_);
      detail::parallel_for(n, threads_, [&](int t, long k) {
        simulator.simulate(0, cfg_.seed, static_cast<std::uint64_t>(k), frames[t]);
        const sim::Map2D opd = frames[t].target_opd_nm * simulator.pupil().mask();
        for (std::size_t e = 0; e < est.size(); ++e)
          imager.accumulate(opd - simulator.zernike().synthesize(est[e].col(k)), sums[t][e]);
      });
      for (std::size_t e = 0; e < est.size(); ++e) {
        sim::Map2D total = sim::Map2D::Zero(imager.size(), imager.size());
        for (int t = 0; t < threads_; ++t)
          if (sums[t][e].size() > 0) total += sums[t][e];
        out[ic].push_back(
            sim::measure_psf(total / static_cast<double>(n), imager.pixel_scale_arcsec()).strehl);
      }
    }
    return out;
  }

  const std::vector<CaseData>& cases() const { return cases_; }
  long calibration_frames() const { return calibration_.cols(); }

  void log(const std::string& s) const {
    if (progress_) std::fprintf(stderr, "qstudy: %s\n", s.c_str());
  }

 private:
  const QstudyConfig& cfg_;
  const recon::Mlp& net_;
  int threads_;
  bool progress_;
  Eigen::MatrixXd gram_;
  std::vector<CaseData> cases_;
  Eigen::MatrixXf calibration_;
};

bool passes(const Point& p, double rel, double abs_nm) {
  return p.infeasible.empty() && (rel > 0 ? p.worst_upper_rel <= rel : p.worst_upper_nm <= abs_nm);
}

std::string fmt(double v, int prec) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

std::string sigmoid_label(const quant::Sigmoid& s) {
  return s.method == quant::SigmoidMethod::kPlan
             ? "plan"
             : quant::to_string(s.method) + " " + std::to_string(s.size);
}

/// A precision in the YAML of configs/precision/, weights' integer bits 'auto'.
std::string precision_yaml(const quant::Precision& p, const std::vector<std::string>& comments) {
  std::ostringstream o;
  for (const auto& c : comments) o << "# " << c << "\n";
  auto auto_weight = [](const quant::Format& f) {
    std::string n = f.name();
    const std::size_t a = n.find(',') + 1, b = n.find(',', a);
    return n.replace(a, b - a, "auto");
  };
  o << "input:   " << p.input.name() << "\n"
    << "w1:      " << auto_weight(p.w1) << "\n"
    << "act_in:  " << p.act_in.name() << "\n"
    << "act_out: " << p.act_out.name() << "\n"
    << "w2:      " << auto_weight(p.w2) << "\n"
    << "output:  " << p.output.name() << "\n"
    << "bias_width: " << (p.bias_width ? std::to_string(p.bias_width) : "acc") << "\n"
    << "acc1: " << (p.acc1_width ? std::to_string(p.acc1_width) : "exact") << "\n"
    << "acc2: " << (p.acc2_width ? std::to_string(p.acc2_width) : "exact") << "\n"
    << "sigmoid: {method: " << quant::to_string(p.sigmoid.method) << ", size: " << p.sigmoid.size
    << ", range_log2: " << p.sigmoid.range_log2 << "}\n";
  return o.str();
}

nlohmann::json point_json(const Point& p, const std::vector<CaseData>& cases) {
  nlohmann::json j = {{"sweep", p.sweep}, {"label", p.label}, {"value", p.value}};
  if (!p.infeasible.empty()) {
    j["infeasible"] = p.infeasible;
    return j;
  }
  j["formats"] = {{"input", p.precision.input.name()},   {"w1", p.precision.w1.name()},
                  {"act_in", p.precision.act_in.name()}, {"act_out", p.precision.act_out.name()},
                  {"w2", p.precision.w2.name()},         {"output", p.precision.output.name()}};
  j["accumulators"] = {p.acc1, p.acc2};
  j["sigmoid"] = {{"method", quant::to_string(p.precision.sigmoid.method)},
                  {"size", p.precision.sigmoid.size},
                  {"max_error", p.sigmoid_error}};
  j["worst_increase_upper_nm"] = p.worst_upper_nm;
  j["worst_increase_upper_relative"] = p.worst_upper_rel;
  for (std::size_t ic = 0; ic < p.cases.size(); ++ic) {
    const CaseMetrics& m = p.cases[ic];
    j["cases"][cases[ic].name] = {
        {"wfe_nm", m.wfe_nm},
        {"increase_nm", m.delta_nm},
        {"increase_err_nm", m.delta_err_nm},
        {"strehl_marechal", m.strehl},
        {"mode_error_rms_nm",
         std::vector<double>(m.mode_rms_nm.data(), m.mode_rms_nm.data() + m.mode_rms_nm.size())},
        {"saturation",
         {{"input", m.sat_input}, {"act_in", m.sat_act_in}, {"output", m.sat_output}}}};
  }
  return j;
}

}  // namespace

nlohmann::json run_qstudy(const QstudyOptions& opt) {
  const QstudyConfig cfg = load_qstudy(opt.config);
  const recon::Mlp net = recon::load_mlp(opt.weights);
  const long frames = opt.frames.value_or(cfg.frames);
  if (frames < 100) throw ConfigError("--frames must be >= 100");
  if (cfg.psf_frames > frames) throw ConfigError(cfg.source + ": psf_frames: must be <= frames");
  Study st(cfg, net, opt.threads, opt.progress);
  st.simulate(frames);
  std::vector<Point> points;
  auto run = [&](const std::string& sweep, const std::string& label, double value,
                 const quant::Precision& p) {
    points.push_back(st.evaluate(sweep, label, value, p));
    return points.back();
  };
  const Point base = run("base", "base", 0.0, cfg.base);
  if (!base.infeasible.empty())
    throw ConfigError(cfg.source + ": base: cannot be quantised: " + base.infeasible);

  // 1. One tensor at a time, the others at the base; then the sigmoid options.
  for (const auto& [name, widths] : cfg.widths)
    for (int w : widths) {
      quant::Precision p = cfg.base;
      tensor(p, name).width = w;
      run(name, std::to_string(w) + " bits", w, p);
    }
  auto sigmoid_point = [&](quant::SigmoidMethod m, int size) {
    quant::Precision p = cfg.base;
    p.sigmoid.method = m;
    p.sigmoid.size = size;
    return run("sigmoid", sigmoid_label(p.sigmoid), size, p);
  };
  for (int n : cfg.table_sizes) sigmoid_point(quant::SigmoidMethod::kTable, n);
  for (int n : cfg.interp_sizes) sigmoid_point(quant::SigmoidMethod::kInterp, n);
  if (cfg.plan) sigmoid_point(quant::SigmoidMethod::kPlan, 0);
  const std::vector<Point> single = points;

  // 2. For each threshold, the formats combined. Every "knob" (a tensor's width, the sigmoid)
  //    starts at its smallest option that passes alone; errors of several tensors add up (and
  //    interact: the sigmoid table cannot be finer than act_in's LSB), so while the combination
  //    fails, every knob is tried one option up and the best combination kept. Sigmoid options in
  //    order of hardware cost: PLAN (no table), tables by size, interpolated tables by size (they
  //    also need a multiplier), keeping only those better than every cheaper one. Then the
  //    narrowest passing accumulators at those formats.
  struct Knob {
    std::string name;
    std::vector<const Point*> options;
    std::size_t at = 0;
  };
  std::vector<Knob> knobs;
  for (const auto& wl : cfg.widths) {
    Knob k{wl.first, {}, 0};
    for (const Point& pt : single)
      if (pt.sweep == wl.first && pt.infeasible.empty()) k.options.push_back(&pt);
    if (!k.options.empty()) knobs.push_back(k);
  }
  {
    Knob k{"sigmoid", {}, 0};
    auto rank = [](const Point& x) {
      const auto m = x.precision.sigmoid.method;
      return std::make_pair(m == quant::SigmoidMethod::kPlan    ? 0
                            : m == quant::SigmoidMethod::kTable ? 1
                                                                : 2,
                            x.precision.sigmoid.size);
    };
    std::vector<const Point*> all;
    for (const Point& pt : single)
      if (pt.sweep == "sigmoid" && pt.infeasible.empty()) all.push_back(&pt);
    std::sort(all.begin(), all.end(),
              [&](const Point* x, const Point* y) { return rank(*x) < rank(*y); });
    for (const Point* pt : all)
      if (k.options.empty() || pt->worst_upper_nm < k.options.back()->worst_upper_nm)
        k.options.push_back(pt);
    if (!k.options.empty()) knobs.push_back(k);
  }
  struct Choice {
    std::string name, criterion;
    double rel = 0.0, abs_nm = 0.0;
    quant::Precision precision;
    Point final_point;
    std::vector<std::string> notes;
  };
  std::vector<Choice> choices = {{"relative",
                                  "at most " + fmt(100 * cfg.relative, 2) + "% WFE increase",
                                  cfg.relative,
                                  0.0,
                                  {},
                                  {},
                                  {}},
                                 {"absolute",
                                  "at most " + fmt(cfg.absolute_nm, 2) + " nm WFE increase",
                                  0.0,
                                  cfg.absolute_nm,
                                  {},
                                  {},
                                  {}}};
  for (Choice& ch : choices) {
    std::vector<Knob> ks = knobs;
    for (Knob& k : ks) {
      k.at = k.options.size() - 1;
      for (std::size_t i = k.options.size(); i-- > 0;)
        if (passes(*k.options[i], ch.rel, ch.abs_nm)) k.at = i;
      if (!passes(*k.options[k.at], ch.rel, ch.abs_nm))
        ch.notes.push_back(k.name + ": no swept option passes alone; took the best");
    }
    auto apply = [&](quant::Precision p) {
      for (const Knob& k : ks) {
        const Point& o = *k.options[k.at];
        if (k.name == "sigmoid")
          p.sigmoid = o.precision.sigmoid;
        else
          tensor(p, k.name).width = static_cast<int>(o.value);
      }
      return p;
    };
    Point combined = run("combined_" + ch.name, "start", 0, apply(cfg.base));
    for (int step = 1; !passes(combined, ch.rel, ch.abs_nm); ++step) {
      // Steepest descent: try every knob one option up, keep the best combination.
      Knob* best = nullptr;
      Point best_point;
      for (Knob& k : ks) {
        if (k.at + 1 >= k.options.size()) continue;
        ++k.at;
        Point pt =
            run("search_" + ch.name, k.name + " " + k.options[k.at]->label, step, apply(cfg.base));
        --k.at;
        if (best == nullptr || pt.worst_upper_nm < best_point.worst_upper_nm) {
          best = &k;
          best_point = pt;
        }
      }
      if (best == nullptr) {
        ch.notes.push_back("the widest swept options combined still fail the threshold");
        break;
      }
      ++best->at;
      combined = best_point;
      ch.notes.push_back("step " + std::to_string(step) + ": " + best->name + " to " +
                         best->options[best->at]->label + " (combined " +
                         fmt(best_point.worst_upper_nm, 3) + " nm)");
    }
    quant::Precision p = combined.precision;  // resolved integer bits
    p.auto_int.w1 = p.auto_int.w2 = cfg.base.auto_int.w1;
    const int exact1 = combined.acc1, exact2 = combined.acc2;
    int acc1 = 0, acc2 = 0;
    for (int layer = 1; layer <= 2; ++layer) {
      const int exact = layer == 1 ? exact1 : exact2;
      for (int w : cfg.accumulator_widths) {
        if (w >= exact) break;
        quant::Precision pa = p;
        pa.acc1_width = layer == 1 ? w : acc1;
        pa.acc2_width = layer == 2 ? w : 0;
        const Point pt =
            run("acc" + std::to_string(layer) + "_" + ch.name, std::to_string(w) + " bits", w, pa);
        if (passes(pt, ch.rel, ch.abs_nm)) {
          (layer == 1 ? acc1 : acc2) = w;
          break;
        }
      }
    }
    p.acc1_width = acc1;
    p.acc2_width = acc2;
    for (int widen = 0;; ++widen) {
      ch.final_point = run("final_" + ch.name, "final", widen, p);
      if (passes(ch.final_point, ch.rel, ch.abs_nm) || widen == 8 || (acc1 == 0 && acc2 == 0))
        break;
      if (p.acc1_width) ++p.acc1_width;
      if (p.acc2_width) ++p.acc2_width;
      ch.notes.push_back("narrowed accumulators together failed: both widened by one bit");
    }
    ch.precision = p;
  }

  // 3. Long-exposure PSFs of the float network and the chosen formats.
  std::vector<quant::Precision> finals;
  for (const Choice& ch : choices) finals.push_back(ch.precision);
  const auto strehl = st.psf_strehl(finals);

  // Outputs.
  const auto& cases = st.cases();
  nlohmann::json j;
  j["format"] = "carmen-qstudy";
  j["version"] = 1;
  j["command"] = opt.command;
  j["config"] = opt.config;
  j["weights"] = opt.weights;
  j["source_revision"] = CARMEN_SOURCE_REVISION;
  j["frames_per_case"] = frames;
  j["calibration_frames"] = st.calibration_frames();
  j["psf_frames_per_case"] = cfg.psf_frames;
  j["headroom_bits"] = cfg.base.auto_int.headroom_bits;
  j["thresholds"] = {{"relative", cfg.relative}, {"absolute_nm", cfg.absolute_nm}};
  for (const CaseData& c : cases)
    j["float"][c.name] = {{"wfe_nm", c.wfe_float_nm}, {"strehl_marechal", c.strehl_float}};
  j["points"] = nlohmann::json::array();
  for (const Point& p : points) j["points"].push_back(point_json(p, cases));
  const std::string fname[] = {"precision_relative.yaml", "precision_absolute.yaml"};
  for (std::size_t k = 0; k < choices.size(); ++k) {
    const Choice& ch = choices[k];
    nlohmann::json c = point_json(ch.final_point, cases);
    c["criterion"] = ch.criterion;
    c["notes"] = ch.notes;
    c["precision_file"] = fname[k];
    c["passes"] = passes(ch.final_point, ch.rel, ch.abs_nm);
    for (std::size_t ic = 0; ic < cases.size() && !strehl[ic].empty(); ++ic)
      c["cases"][cases[ic].name]["strehl_psf"] = strehl[ic][k + 1];
    j["choices"][ch.name] = c;
  }
  for (std::size_t ic = 0; ic < cases.size() && !strehl[ic].empty(); ++ic)
    j["float"][cases[ic].name]["strehl_psf"] = strehl[ic][0];

  // Markdown for people.
  std::ostringstream md;
  md << "# Quantisation study\n\nGenerated by `" << opt.command << "` (source revision "
     << CARMEN_SOURCE_REVISION << "); do not edit. " << frames
     << " paired test frames per case; the float network and every quantised version see the "
        "same frames, so the WFE increase is measured far more precisely than the WFE. An "
        "increase is quoted as its value + 2 Monte-Carlo sigma, worst case over "
     << cases.size() << " atmospheres. 'auto' integer bits come from " << st.calibration_frames()
     << " calibration frames (other seeds) with " << cfg.base.auto_int.headroom_bits
     << " bit(s) of headroom; weights from their own "
        "maximum.\n\n";
  md << "## Float network\n\n| case | WFE (nm) | Strehl (Maréchal) | Strehl (PSF) "
        "|\n|---|---|---|---|\n";
  for (std::size_t ic = 0; ic < cases.size(); ++ic)
    md << "| " << cases[ic].name << " | " << fmt(cases[ic].wfe_float_nm, 2) << " | "
       << fmt(cases[ic].strehl_float, 4) << " | "
       << (strehl[ic].empty() ? "-" : fmt(strehl[ic][0], 4)) << " |\n";
  md << "\n## One tensor at a time\n\nThe others at the base: ";
  for (const char* t : kTensors) md << t << " `" << tensor(base.precision, t).name() << "`, ";
  md << "sigmoid " << sigmoid_label(base.precision.sigmoid)
     << ", exact accumulators. A saturated "
        "act_in (beyond the sigmoid's range) changes no output.\n\n"
     << "| tensor | width | format | worst WFE increase (nm) | relative (%) | saturated |\n"
     << "|---|---|---|---|---|---|\n";
  for (const Point& p : single) {
    if (p.sweep == "sigmoid" || p.sweep == "base") continue;
    if (!p.infeasible.empty()) {
      md << "| " << p.sweep << " | " << p.value << " | infeasible: " << p.infeasible
         << " | | | |\n";
      continue;
    }
    double sat = 0.0;
    for (const CaseMetrics& m : p.cases)
      sat = std::max(sat, p.sweep == "input"    ? m.sat_input
                          : p.sweep == "act_in" ? m.sat_act_in
                          : p.sweep == "output" ? m.sat_output
                                                : 0.0);
    md << "| " << p.sweep << " | " << p.value << " | `" << tensor(p.precision, p.sweep).name()
       << "` | " << fmt(p.worst_upper_nm, 3) << " | " << fmt(100 * p.worst_upper_rel, 3) << " | "
       << fmt(100 * sat, 4) << "% |\n";
  }
  md << "\n## Sigmoid\n\n| method | entries | max error | worst WFE increase (nm) | relative (%) "
        "|\n"
     << "|---|---|---|---|---|\n";
  for (const Point& p : single)
    if (p.sweep == "sigmoid" && p.infeasible.empty())
      md << "| " << quant::to_string(p.precision.sigmoid.method) << " | "
         << (p.precision.sigmoid.method == quant::SigmoidMethod::kPlan
                 ? 0
                 : p.precision.sigmoid.size +
                       (p.precision.sigmoid.method == quant::SigmoidMethod::kInterp ? 1 : 0))
         << " | " << fmt(p.sigmoid_error, 6) << " | " << fmt(p.worst_upper_nm, 3) << " | "
         << fmt(100 * p.worst_upper_rel, 3) << " |\n";
  for (std::size_t k = 0; k < choices.size(); ++k) {
    const Choice& ch = choices[k];
    const Point& f = ch.final_point;
    md << "\n## Smallest formats with " << ch.criterion << " (`" << fname[k] << "`)\n\n";
    for (const auto& n : ch.notes) md << "- " << n << "\n";
    md << "\n| tensor | format |\n|---|---|\n";
    for (const char* t : kTensors)
      md << "| " << t << " | `" << tensor(f.precision, t).name() << "` |\n";
    md << "| acc1 | " << f.acc1 << " bits" << (ch.precision.acc1_width ? "" : " (exact)")
       << " |\n| acc2 | " << f.acc2 << " bits" << (ch.precision.acc2_width ? "" : " (exact)")
       << " |\n| sigmoid | " << sigmoid_label(f.precision.sigmoid) << " (max error "
       << fmt(f.sigmoid_error, 6) << ") |\n\n"
       << "| case | WFE float (nm) | WFE quantised (nm) | increase (nm) | Strehl float / "
          "quantised (PSF) | saturated input / act_in / output |\n|---|---|---|---|---|---|\n";
    for (std::size_t ic = 0; ic < f.cases.size(); ++ic) {
      const CaseMetrics& m = f.cases[ic];
      md << "| " << cases[ic].name << " | " << fmt(cases[ic].wfe_float_nm, 2) << " | "
         << fmt(m.wfe_nm, 2) << " | " << fmt(m.delta_nm, 3) << " ± " << fmt(m.delta_err_nm, 3)
         << " | "
         << (strehl[ic].empty() ? "-" : fmt(strehl[ic][0], 4) + " / " + fmt(strehl[ic][k + 1], 4))
         << " | " << fmt(100 * m.sat_input, 4) << "% / " << fmt(100 * m.sat_act_in, 4) << "% / "
         << fmt(100 * m.sat_output, 4) << "% |\n";
    }
    md << "\nPer-mode rms error of the quantised estimate against the float one (nm), "
       << (f.cases.empty() ? "" : cases.back().name) << ":\n\n| Noll j |";
    if (!f.cases.empty()) {
      const Eigen::VectorXd& e = f.cases.back().mode_rms_nm;
      for (Eigen::Index i = 0; i < e.size(); ++i) md << " " << i + 2 << " |";
      md << "\n|---|";
      for (Eigen::Index i = 0; i < e.size(); ++i) md << "---|";
      md << "\n| nm |";
      for (Eigen::Index i = 0; i < e.size(); ++i) md << " " << fmt(e(i), 3) << " |";
      md << "\n";
    }
  }

  const fs::path dir(opt.out_dir);
  fs::create_directories(dir);
  for (std::size_t k = 0; k < choices.size(); ++k)
    recon::write_file_atomically(
        dir / fname[k], precision_yaml(choices[k].precision,
                                       {"Chosen by the quantisation study: smallest formats with " +
                                            choices[k].criterion + " on every case (+2 sigma),",
                                        "measured by: " + opt.command,
                                        "source revision " CARMEN_SOURCE_REVISION
                                        " (docs/results/quantisation.md)"}));
  recon::write_file_atomically(dir / "quantisation.json", j.dump(1) + "\n");
  recon::write_file_atomically(dir / "quantisation.md", md.str());
  return j;
}

}  // namespace carmen::host
