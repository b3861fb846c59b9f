#include "carmen/host/qstudy.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "carmen/host/backend.h"
#include "carmen/host/montecarlo.h"
#include "carmen/host/outputs.h"
#include "carmen/host/quantize.h"
#include "carmen/host/simulate.h"
#include "carmen/quant/contract.h"
#include "carmen/recon/atomic_file.h"
#include "carmen/recon/weights_file.h"
#include "carmen/sim/psf.h"
#include "parallel.h"
#include "resources.h"
#include "text_format.h"
#include "yaml_section.h"

namespace carmen::host {

namespace fs = std::filesystem;

namespace {

// Calibration frames use seeds derived from the test seed, so that they never repeat its frames.
constexpr std::uint64_t kCalibrationSeedOffset = 0x43414c4942ULL;  // "CALIB"
constexpr double kPi = 3.14159265358979323846;

/// A precision tensor's format by its name (input, w1, act_in, act_out, w2, output).
template <class P>
auto& tensor(P& p, const std::string& name) {
  return quant::format(p, quant::spec(name).id);
}

std::vector<int> int_list(detail::Section& s, const std::string& key, int lo, int hi) {
  std::vector<int> v;
  if (!s.has(key)) return v;
  const YAML::Node n = s.raw(key);
  if (!n.IsSequence()) s.fail(key, "expected a list of integers");
  for (const auto& e : n) {
    long x = 0;
    if (!detail::yaml_integer(e, x) || x < lo || x > hi)
      s.fail(key, "expected integers in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    v.push_back(static_cast<int>(x));
  }
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

}  // namespace

QstudyConfig load_qstudy(const std::string& path) {
  const YAML::Node root = detail::load_yaml_file(path);
  const std::string base_dir = fs::path(path).parent_path().string();
  detail::Section top(root, path, "", base_dir);
  top.keys({"name", "cases", "frames", "calibration_frames", "psf_frames", "seed", "base", "widths",
            "sigmoid", "accumulators", "thresholds", "candidates"});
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
  c.frames = top.integer_in("frames", c.frames, 100, kMaxCalibrationFrames);
  c.calibration_frames =
      top.integer_in("calibration_frames", c.calibration_frames, 10, kMaxCalibrationFrames);
  c.psf_frames = top.integer_at_least("psf_frames", c.psf_frames, 0);
  if (c.psf_frames > c.frames) top.fail("psf_frames", "must be <= frames");
  if (c.psf_frames == 1) top.fail("psf_frames", "0 (no PSFs) or at least 2 frames");
  const long seed = top.integer("seed", static_cast<long>(c.seed));
  if (seed < 0) top.fail("seed", "must be >= 0");
  c.seed = static_cast<std::uint64_t>(seed);
  if (!top.has("base")) top.fail("base", "missing: the precision file of the wide reference");
  c.base = load_precision((fs::path(base_dir) / top.string("base", "")).string());
  detail::Section w = top.child("widths");
  std::vector<std::string> tensors;
  for (const quant::TensorSpec& t : quant::kTensors)
    if (t.in_precision) tensors.emplace_back(t.name);
  w.keys(tensors);
  for (const quant::TensorSpec& t : quant::kTensors) {
    if (!t.in_precision) continue;
    std::vector<int> v = int_list(w, t.name, 2, 32);
    if (!v.empty()) c.widths.emplace_back(t.name, std::move(v));
  }
  w.finish();
  detail::Section sg = top.child("sigmoid");
  sg.keys({"table", "interp", "plan"});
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
  th.keys({"relative", "absolute_nm"});
  c.relative = th.positive("relative", c.relative);
  c.absolute_nm = th.positive("absolute_nm", c.absolute_nm);
  th.finish();
  if (top.has("candidates")) {
    const YAML::Node cand = top.raw("candidates");
    if (!cand.IsSequence()) top.fail("candidates", "expected a list of precision files");
    for (std::size_t i = 0; i < cand.size(); ++i) {
      if (!cand[i].IsScalar()) top.fail("candidates", "expected precision file names");
      c.candidates.emplace_back(cand[i].Scalar(),
                                load_precision((fs::path(base_dir) / cand[i].Scalar()).string()));
    }
  }
  top.finish();
  return c;
}

namespace {

/// One case: its Monte-Carlo frames (paired: every quantised version sees them) and the float
/// network's result on them.
struct CaseData {
  std::string name;
  Scenario scenario;
  std::unique_ptr<MonteCarlo> mc;
  McFrames frames;
  Eigen::MatrixXd zf;    ///< the float network's estimates, nm
  Eigen::VectorXd e2f;   ///< per frame: the float network's residual variance, nm^2
  double wfe_float_nm = 0.0;
  double strehl_float = 0.0;  ///< Marechal, per frame, averaged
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

double marechal(const Eigen::VectorXd& e2, double wavelength_nm) {
  const double k = 2.0 * kPi / wavelength_nm;
  double sum = 0.0;  // a scalar loop: GCC 12 warns inside Eigen's AVX-512 vectorised exp
  for (Eigen::Index i = 0; i < e2.size(); ++i) sum += std::exp(-k * k * e2(i));
  return sum / static_cast<double>(e2.size());
}

/// The study's frames and measurements: every point is the fixed backend on the Monte-Carlo
/// engine's frames, scored against the float network's result on the same frames.
class Study {
 public:
  Study(const QstudyConfig& cfg, const recon::Mlp& net, int threads, bool progress)
      : cfg_(cfg),
        net_(net),
        float_(std::make_shared<recon::MlpReconstructor>(net)),
        threads_(detail::resolve_threads(threads)),
        progress_(progress) {}

  /// A case's frames of one slice: the test frames and the calibration frames' slopes.
  struct Slice {
    McFrames test;
    Eigen::MatrixXf calibration;
  };
  /// Every case's test frames `test` of `frames` and calibration frames `cal`.
  std::vector<Slice> simulate(long frames, const FrameRange& test, const FrameRange& cal) const;
  /// The study's cases from all their frames (one run's, or the shards' put together).
  void prepare(long frames, std::vector<Slice> all);
  Point evaluate(const std::string& sweep, const std::string& label, double value,
                 quant::Precision p);
  std::vector<std::vector<double>> psf_strehl(const std::vector<quant::Precision>& ps) const;

  const std::vector<CaseData>& cases() const { return cases_; }
  long calibration_frames() const { return calibration_.cols(); }
  void log(const std::string& s) const {
    if (progress_) std::fprintf(stderr, "qstudy: %s\n", s.c_str());
  }

 private:
  CaseMetrics measure(const CaseData& c, const quant::QuantizedNetwork& q) const;

  const QstudyConfig& cfg_;
  const recon::Mlp& net_;
  std::shared_ptr<const recon::MlpReconstructor> float_;
  int threads_;
  bool progress_;
  std::vector<CaseData> cases_;
  Eigen::MatrixXf calibration_;
};

std::vector<Study::Slice> Study::simulate(long frames, const FrameRange& test,
                                          const FrameRange& cal) const {
  std::vector<Slice> out;
  for (std::size_t ic = 0; ic < cfg_.cases.size(); ++ic) {
    const Scenario& sc = cfg_.cases[ic];
    log("simulating " + std::to_string(test.count) + " test and " + std::to_string(cal.count) +
        " calibration frames of " + sc.name);
    McOptions o;
    o.frames = frames;
    o.first = test.first;
    o.count = test.count;
    o.seed = cfg_.seed;
    o.threads = threads_;
    const MonteCarlo mc(sc, o);
    if (mc.nslopes() != net_.n_in())
      throw ConfigError(sc.source + ": " + std::to_string(mc.nslopes()) +
                        " slopes per frame, the network takes " + std::to_string(net_.n_in()));
    out.push_back(
        {mc.frames(), simulate_samples(sc, cfg_.calibration_frames,
                                       cfg_.seed + kCalibrationSeedOffset + ic, threads_, cal)
                          .slopes});
  }
  return out;
}

void Study::prepare(long frames, std::vector<Slice> all) {
  long ncal = 0;
  for (std::size_t ic = 0; ic < cfg_.cases.size(); ++ic) {
    const Scenario& sc = cfg_.cases[ic];
    CaseData c;
    c.name = sc.name;
    c.scenario = sc;
    McOptions o;
    o.frames = frames;
    o.seed = cfg_.seed;
    o.threads = threads_;
    c.mc = std::make_unique<MonteCarlo>(sc, o);
    c.frames = std::move(all[ic].test);
    c.zf = float_->reconstruct(c.frames.slopes).cast<double>();
    c.e2f = c.mc->residual_variance(c.frames, c.zf);
    c.wfe_float_nm = std::sqrt(c.e2f.mean());
    c.strehl_float = marechal(c.e2f, sc.psf.wavelength_nm);
    cases_.push_back(std::move(c));
    ncal += all[ic].calibration.cols();
  }
  calibration_.resize(net_.n_in(), ncal);
  long col = 0;
  for (const Slice& sl : all) {
    calibration_.middleCols(col, sl.calibration.cols()) = sl.calibration;
    col += sl.calibration.cols();
  }
}

/// One case through the fixed backend of q, against the float network on the same frames.
CaseMetrics Study::measure(const CaseData& c, const quant::QuantizedNetwork& q) const {
  CaseMetrics m;
  const std::unique_ptr<FixedPointBackend> fixed = fixed_backend({q, 1});
  const Eigen::MatrixXd zq = fixed->reconstruct(c.frames.slopes).cast<double>();
  const Eigen::VectorXd e2q = c.mc->residual_variance(c.frames, zq);
  const Wfe d = paired_difference(e2q, c.e2f);
  m.wfe_nm = std::sqrt(e2q.mean());
  m.delta_nm = d.nm;
  m.delta_err_nm = d.err_nm;
  m.strehl = marechal(e2q, c.scenario.psf.wavelength_nm);
  m.mode_rms_nm = ((zq - c.zf).array().square().rowwise().mean()).sqrt();
  const quant::Counters& cnt = fixed->saturation();
  const double frames = static_cast<double>(cnt.frames);
  m.sat_input = static_cast<double>(cnt.input) / (frames * q.n_in());
  m.sat_act_in = static_cast<double>(cnt.act_in) / (frames * q.n_hidden());
  m.sat_output = static_cast<double>(cnt.output) / (frames * q.n_out());
  return m;
}

Point Study::evaluate(const std::string& sweep, const std::string& label, double value,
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
    pt.cases[static_cast<std::size_t>(ic)] = measure(cases_[static_cast<std::size_t>(ic)], q);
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

/// Long-exposure PSF Strehl of the float network and of each quantised precision on the first
/// psf_frames frames of every case: the engine's run on those frames (the same frames: a frame
/// is a pure function of its seed and index). Returns [case][0: float, 1..: precisions].
std::vector<std::vector<double>> Study::psf_strehl(const std::vector<quant::Precision>& ps) const {
  std::vector<std::vector<double>> out(cases_.size());
  if (cfg_.psf_frames == 0) return out;
  std::vector<McEntry> entries = {{"float", float_}};
  for (std::size_t k = 0; k < ps.size(); ++k)
    entries.push_back({"quantised_" + std::to_string(k),
                       fixed_backend({quant::quantize(net_, ps[k], &calibration_), 1})});
  for (std::size_t ic = 0; ic < cases_.size(); ++ic) {
    log("long-exposure PSFs of " + cases_[ic].name + " (" + std::to_string(cfg_.psf_frames) +
        " frames)");
    McOptions o;
    o.frames = cfg_.psf_frames;
    o.seed = cfg_.seed;
    o.threads = threads_;
    const McCase r = MonteCarlo(cases_[ic].scenario, o).run(entries);
    for (const McSums& s : r.sums)
      out[ic].push_back(
          sim::measure_psf(s.psf_sum / static_cast<double>(s.psf_frames), r.pixel_scale_arcsec)
              .strehl);
  }
  return out;
}

bool passes(const Point& p, double rel, double abs_nm) {
  return p.infeasible.empty() && (rel > 0 ? p.worst_upper_rel <= rel : p.worst_upper_nm <= abs_nm);
}

using detail::fmt;

std::string sigmoid_label(const quant::Sigmoid& s) {
  return s.method == quant::SigmoidMethod::kPlan
             ? "plan"
             : quant::to_string(s.method) + " " + std::to_string(s.size);
}

/// A precision in the YAML of configs/precision/, weights' integer bits 'auto'.
std::string precision_yaml(const quant::Precision& p, const std::vector<std::string>& comments) {
  std::ostringstream o;
  for (const auto& c : comments) o << "# " << c << "\n";
  for (const quant::TensorSpec& t : quant::kTensors) {
    if (!t.in_precision) continue;
    std::string n = quant::format(p, t.id).name();
    if (t.id == quant::Tensor::kW1 || t.id == quant::Tensor::kW2) {
      const std::size_t a = n.find(',') + 1, b = n.find(',', a);
      n.replace(a, b - a, "auto");
    }
    const std::size_t len = std::string(t.name).size();
    o << t.name << ":" << std::string(len < 8 ? 8 - len : 1, ' ') << n << "\n";
  }
  o << "bias_width: " << (p.bias_width ? std::to_string(p.bias_width) : "acc") << "\n"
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
  for (const quant::TensorSpec& t : quant::kTensors)
    if (t.in_precision) j["formats"][t.name] = quant::format(p.precision, t.id).name();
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

/// Every point the search measures, in order (what quantisation.json lists).
struct Search {
  Study& st;
  const QstudyConfig& cfg;
  std::vector<Point> points;
  Point run(const std::string& sweep, const std::string& label, double value,
            const quant::Precision& p) {
    points.push_back(st.evaluate(sweep, label, value, p));
    return points.back();
  }
};

/// 1. One tensor at a time, the others at the base; then the sigmoid options.
std::vector<Point> single_sweeps(Search& s) {
  const QstudyConfig& cfg = s.cfg;
  for (const auto& [name, widths] : cfg.widths)
    for (int w : widths) {
      quant::Precision p = cfg.base;
      tensor(p, name).width = w;
      s.run(name, std::to_string(w) + " bits", w, p);
    }
  auto sigmoid_point = [&](quant::SigmoidMethod m, int size) {
    quant::Precision p = cfg.base;
    p.sigmoid.method = m;
    p.sigmoid.size = size;
    s.run("sigmoid", sigmoid_label(p.sigmoid), size, p);
  };
  for (int n : cfg.table_sizes) sigmoid_point(quant::SigmoidMethod::kTable, n);
  for (int n : cfg.interp_sizes) sigmoid_point(quant::SigmoidMethod::kInterp, n);
  if (cfg.plan) sigmoid_point(quant::SigmoidMethod::kPlan, 0);
  return s.points;
}

/// A "knob" of the combined search: a tensor's width or the sigmoid, its options in order of
/// hardware cost.
struct Knob {
  std::string name;
  std::vector<const Point*> options;
  std::size_t at = 0;
};

/// Sigmoid options in order of hardware cost: PLAN (no table), tables by size, interpolated
/// tables by size (they also need a multiplier), keeping only those better than every cheaper
/// one.
std::vector<Knob> knobs_of(const QstudyConfig& cfg, const std::vector<Point>& single) {
  std::vector<Knob> knobs;
  for (const auto& wl : cfg.widths) {
    Knob k{wl.first, {}, 0};
    for (const Point& pt : single)
      if (pt.sweep == wl.first && pt.infeasible.empty()) k.options.push_back(&pt);
    if (!k.options.empty()) knobs.push_back(k);
  }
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
  return knobs;
}

struct Choice {
  std::string name, criterion;
  double rel = 0.0, abs_nm = 0.0;
  quant::Precision precision;
  Point final_point;
  std::vector<std::string> notes;
};

quant::Precision apply_knobs(const std::vector<Knob>& ks, quant::Precision p) {
  for (const Knob& k : ks) {
    const Point& o = *k.options[k.at];
    if (k.name == "sigmoid")
      p.sigmoid = o.precision.sigmoid;
    else
      tensor(p, k.name).width = static_cast<int>(o.value);
  }
  return p;
}

/// 2. The formats combined for one threshold. Every knob starts at its smallest option that
/// passes alone; errors of several tensors add up (and interact: the sigmoid table cannot be
/// finer than act_in's LSB), so while the combination fails, every knob is tried one option up
/// and the best combination kept (steepest descent).
Point combine(Search& s, std::vector<Knob> ks, Choice& ch) {
  for (Knob& k : ks) {
    k.at = k.options.size() - 1;
    for (std::size_t i = k.options.size(); i-- > 0;)
      if (passes(*k.options[i], ch.rel, ch.abs_nm)) k.at = i;
    if (!passes(*k.options[k.at], ch.rel, ch.abs_nm))
      ch.notes.push_back(k.name + ": no swept option passes alone; took the best");
  }
  Point combined = s.run("combined_" + ch.name, "start", 0, apply_knobs(ks, s.cfg.base));
  for (int step = 1; !passes(combined, ch.rel, ch.abs_nm); ++step) {
    Knob* best = nullptr;
    Point best_point;
    for (Knob& k : ks) {
      if (k.at + 1 >= k.options.size()) continue;
      ++k.at;
      Point pt = s.run("search_" + ch.name, k.name + " " + k.options[k.at]->label, step,
                       apply_knobs(ks, s.cfg.base));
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
  return combined;
}

/// 3. The narrowest passing accumulators at the combined formats, widened together while the
/// pair fails.
void narrow_accumulators(Search& s, const Point& combined, Choice& ch) {
  quant::Precision p = combined.precision;  // resolved integer bits
  p.auto_int.w1 = p.auto_int.w2 = s.cfg.base.auto_int.w1;
  int acc1 = 0, acc2 = 0;
  for (int layer = 1; layer <= 2; ++layer) {
    const int exact = layer == 1 ? combined.acc1 : combined.acc2;
    for (int w : s.cfg.accumulator_widths) {
      if (w >= exact) break;
      quant::Precision pa = p;
      pa.acc1_width = layer == 1 ? w : acc1;
      pa.acc2_width = layer == 2 ? w : 0;
      const Point pt =
          s.run("acc" + std::to_string(layer) + "_" + ch.name, std::to_string(w) + " bits", w, pa);
      if (passes(pt, ch.rel, ch.abs_nm)) {
        (layer == 1 ? acc1 : acc2) = w;
        break;
      }
    }
  }
  p.acc1_width = acc1;
  p.acc2_width = acc2;
  for (int widen = 0;; ++widen) {
    ch.final_point = s.run("final_" + ch.name, "final", widen, p);
    if (passes(ch.final_point, ch.rel, ch.abs_nm) || widen == 8 || (acc1 == 0 && acc2 == 0))
      break;
    if (p.acc1_width) ++p.acc1_width;
    if (p.acc2_width) ++p.acc2_width;
    ch.notes.push_back("narrowed accumulators together failed: both widened by one bit");
  }
  ch.precision = p;
}

std::vector<Choice> choose(Search& s, const std::vector<Knob>& knobs) {
  const QstudyConfig& cfg = s.cfg;
  std::vector<Choice> choices(2);
  choices[0].name = "relative";
  choices[0].criterion = "at most " + fmt(100 * cfg.relative, 2) + "% WFE increase";
  choices[0].rel = cfg.relative;
  choices[1].name = "absolute";
  choices[1].criterion = "at most " + fmt(cfg.absolute_nm, 2) + " nm WFE increase";
  choices[1].abs_nm = cfg.absolute_nm;
  for (Choice& ch : choices) narrow_accumulators(s, combine(s, knobs, ch), ch);
  return choices;
}

const char* const kChoiceFiles[] = {"precision_relative.yaml", "precision_absolute.yaml"};

nlohmann::json study_json(const QstudyOptions& opt, const QstudyConfig& cfg, const Study& st,
                          long frames, const std::vector<Point>& points,
                          const std::vector<Choice>& choices,
                          const std::vector<std::vector<double>>& strehl,
                          const std::vector<Point>& candidates) {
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
  for (std::size_t k = 0; k < choices.size(); ++k) {
    const Choice& ch = choices[k];
    nlohmann::json c = point_json(ch.final_point, cases);
    c["criterion"] = ch.criterion;
    c["notes"] = ch.notes;
    c["precision_file"] = kChoiceFiles[k];
    c["passes"] = passes(ch.final_point, ch.rel, ch.abs_nm);
    for (std::size_t ic = 0; ic < cases.size() && !strehl[ic].empty(); ++ic)
      c["cases"][cases[ic].name]["strehl_psf"] = strehl[ic][k + 1];
    j["choices"][ch.name] = c;
  }
  for (std::size_t ic = 0; ic < cases.size() && !strehl[ic].empty(); ++ic)
    j["float"][cases[ic].name]["strehl_psf"] = strehl[ic][0];
  j["candidates"] = nlohmann::json::array();
  for (const Point& p : candidates) {
    nlohmann::json c = point_json(p, cases);
    c["passes"] = {{"relative", passes(p, cfg.relative, 0.0)},
                   {"absolute", passes(p, 0.0, cfg.absolute_nm)}};
    j["candidates"].push_back(c);
  }
  return j;
}

/// The study's report for people: a context (what `run` says of every point) and four parts.
struct Report {
  const QstudyOptions& opt;
  const QstudyConfig& cfg;
  const Study& st;
  long frames;
  const std::vector<std::vector<double>>& strehl;
};

void md_float(std::ostringstream& md, const Report& r) {
  const auto& cases = r.st.cases();
  md << "# Quantisation study\n\nGenerated by `" << r.opt.command << "` (source revision "
     << CARMEN_SOURCE_REVISION << "); do not edit. " << r.frames
     << " paired test frames per case; the float network and every quantised version see the "
        "same frames, so the WFE increase is measured far more precisely than the WFE. An "
        "increase is quoted as its value + 2 Monte-Carlo sigma, worst case over "
     << cases.size() << " atmospheres. 'auto' integer bits come from "
     << r.st.calibration_frames() << " calibration frames (other seeds) with "
     << r.cfg.base.auto_int.headroom_bits
     << " bit(s) of headroom; weights from their own maximum.\n\n";
  md << "## Float network\n\n| case | WFE (nm) | Strehl (Maréchal) | Strehl (PSF) "
        "|\n|---|---|---|---|\n";
  for (std::size_t ic = 0; ic < cases.size(); ++ic)
    md << "| " << cases[ic].name << " | " << fmt(cases[ic].wfe_float_nm, 2) << " | "
       << fmt(cases[ic].strehl_float, 4) << " | "
       << (r.strehl[ic].empty() ? "-" : fmt(r.strehl[ic][0], 4)) << " |\n";
}

void md_single(std::ostringstream& md, const std::vector<Point>& single, const Point& base) {
  md << "\n## One tensor at a time\n\nThe others at the base: ";
  for (const quant::TensorSpec& t : quant::kTensors)
    if (t.in_precision) md << t.name << " `" << quant::format(base.precision, t.id).name() << "`, ";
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
}

void md_choice(std::ostringstream& md, const Report& r, const Choice& ch, std::size_t k) {
  const auto& cases = r.st.cases();
  const Point& f = ch.final_point;
  md << "\n## Smallest formats with " << ch.criterion << " (`" << kChoiceFiles[k] << "`)\n\n";
  for (const auto& n : ch.notes) md << "- " << n << "\n";
  md << "\n| tensor | format |\n|---|---|\n";
  for (const quant::TensorSpec& t : quant::kTensors)
    if (t.in_precision)
      md << "| " << t.name << " | `" << quant::format(f.precision, t.id).name() << "` |\n";
  md << "| acc1 | " << f.acc1 << " bits" << (ch.precision.acc1_width ? "" : " (exact)")
     << " |\n| acc2 | " << f.acc2 << " bits" << (ch.precision.acc2_width ? "" : " (exact)")
     << " |\n| sigmoid | " << sigmoid_label(f.precision.sigmoid) << " (max error "
     << fmt(f.sigmoid_error, 6) << ") |\n\n"
     << "| case | WFE float (nm) | WFE quantised (nm) | increase (nm) | Strehl float / "
        "quantised (PSF) | saturated input / act_in / output |\n|---|---|---|---|---|---|\n";
  for (std::size_t ic = 0; ic < f.cases.size(); ++ic) {
    const CaseMetrics& m = f.cases[ic];
    const auto& s = r.strehl[ic];
    md << "| " << cases[ic].name << " | " << fmt(cases[ic].wfe_float_nm, 2) << " | "
       << fmt(m.wfe_nm, 2) << " | " << fmt(m.delta_nm, 3) << " ± " << fmt(m.delta_err_nm, 3)
       << " | " << (s.empty() ? "-" : fmt(s[0], 4) + " / " + fmt(s[k + 1], 4)) << " | "
       << fmt(100 * m.sat_input, 4) << "% / " << fmt(100 * m.sat_act_in, 4) << "% / "
       << fmt(100 * m.sat_output, 4) << "% |\n";
  }
  if (f.cases.empty()) return;
  md << "\nPer-mode rms error of the quantised estimate against the float one (nm), "
     << cases.back().name << ":\n\n| Noll j |";
  const Eigen::VectorXd& e = f.cases.back().mode_rms_nm;
  for (Eigen::Index i = 0; i < e.size(); ++i) md << " " << i + 2 << " |";
  md << "\n|---|";
  for (Eigen::Index i = 0; i < e.size(); ++i) md << "---|";
  md << "\n| nm |";
  for (Eigen::Index i = 0; i < e.size(); ++i) md << " " << fmt(e(i), 3) << " |";
  md << "\n";
}

/// The precision files the study file names, as they are (a hardware build's formats).
void md_candidates(std::ostringstream& md, const Report& r, const std::vector<Point>& named) {
  if (named.empty()) return;
  const auto& cases = r.st.cases();
  md << "\n## Named precision files\n\nThe study file's `candidates`, measured as they are on "
        "the same paired frames (increase ± 1 sigma per case; worst: + 2 sigma).\n\n| file | "
        "formats (bits: input, w1, act_in, act_out, w2, output) | acc1 / acc2 |";
  for (const CaseData& c : cases) md << " " << c.name << " (nm) |";
  md << " worst (nm) | relative (%) |\n|---|---|---|";
  for (std::size_t ic = 0; ic < cases.size(); ++ic) md << "---|";
  md << "---|---|\n";
  for (const Point& p : named) {
    md << "| `" << p.label << "` | ";
    if (!p.infeasible.empty()) {
      md << "infeasible: " << p.infeasible << " |\n";
      continue;
    }
    std::string widths;
    for (const quant::TensorSpec& t : quant::kTensors)
      if (t.in_precision)
        widths +=
            (widths.empty() ? "" : ", ") + std::to_string(quant::format(p.precision, t.id).width);
    md << widths << " | " << p.acc1 << " / " << p.acc2 << " |";
    for (const CaseMetrics& m : p.cases)
      md << " " << fmt(m.delta_nm, 3) << " ± " << fmt(m.delta_err_nm, 3) << " |";
    md << " " << fmt(p.worst_upper_nm, 3) << " | " << fmt(100 * p.worst_upper_rel, 3) << " |\n";
  }
}

std::string study_markdown(const Report& r, const std::vector<Point>& single, const Point& base,
                           const std::vector<Choice>& choices,
                           const std::vector<Point>& candidates) {
  std::ostringstream md;
  md_float(md, r);
  md_single(md, single, base);
  for (std::size_t k = 0; k < choices.size(); ++k) md_choice(md, r, choices[k], k);
  md_candidates(md, r, candidates);
  return md.str();
}

void write_outputs(const QstudyOptions& opt, const std::vector<Choice>& choices,
                   const nlohmann::json& j, const std::string& md) {
  recon::StagedDirectory staged(opt.out_dir);
  const fs::path& dir = staged.path();
  for (std::size_t k = 0; k < choices.size(); ++k)
    recon::write_file_atomically(
        dir / kChoiceFiles[k],
        precision_yaml(choices[k].precision,
                       {"Chosen by the quantisation study: smallest formats with " +
                            choices[k].criterion + " on every case (+2 sigma),",
                        "measured by: " + opt.command,
                        "source revision " CARMEN_SOURCE_REVISION
                        " (docs/results/quantisation.md)"}));
  recon::write_file_atomically(dir / kStudyFile, j.dump(1) + "\n");
  recon::write_file_atomically(dir / "quantisation.md", md);
  if (opt.plots.make) make_plots("scripts/plot_quantisation.py", dir.string(), opt.plots.quiet);
  staged.commit();
}

}  // namespace

namespace {

/// The search, the PSFs of its choices and every output, on the study's prepared frames.
nlohmann::json search_and_write(const QstudyOptions& opt, const QstudyConfig& cfg, Study& st,
                                long frames) {
  Search search{st, cfg, {}};
  const Point base = search.run("base", "base", 0.0, cfg.base);
  if (!base.infeasible.empty())
    throw ConfigError(cfg.source + ": base: cannot be quantised: " + base.infeasible);
  const std::vector<Point> single = single_sweeps(search);
  const std::vector<Choice> choices = choose(search, knobs_of(cfg, single));
  std::vector<Point> candidates;
  for (const auto& [file, p] : cfg.candidates)
    candidates.push_back(search.run("candidate", file, 0, p));
  std::vector<quant::Precision> finals;
  for (const Choice& ch : choices) finals.push_back(ch.precision);
  const std::vector<std::vector<double>> strehl = st.psf_strehl(finals);
  const nlohmann::json j =
      study_json(opt, cfg, st, frames, search.points, choices, strehl, candidates);
  const Report report{opt, cfg, st, frames, strehl};
  write_outputs(opt, choices, j, study_markdown(report, single, base, choices, candidates));
  return j;
}

/// Everything a shard's frames depend on, hashed: the study file, its resolved cases and
/// base, the frames and the weights' bytes.
std::string study_hash(const QstudyConfig& cfg, const std::string& weights, long frames) {
  nlohmann::json id;
  id["file"] = file_hash(cfg.source);
  id["weights"] = file_hash(weights);
  id["frames"] = frames;
  id["calibration_frames"] = cfg.calibration_frames;
  id["base"] = precision_yaml(cfg.base, {});
  for (const Scenario& sc : cfg.cases) id["cases"].push_back(to_json(sc));
  return fnv1a_hex(id.dump());
}

std::string slice_key(std::size_t ic, const char* what) {
  return "case" + std::to_string(ic) + "." + what;
}

template <class M>
std::vector<typename M::Scalar> flat(const M& m) {
  return std::vector<typename M::Scalar>(m.data(), m.data() + m.size());
}

/// A shard: its slice of every case's frames; the study itself runs in `carmen merge`.
nlohmann::json write_study_shard(const QstudyOptions& opt, const std::vector<Study::Slice>& sl,
                                 const ShardInfo& info, const FrameRange& cal, long cal_total) {
  nlohmann::json rec;
  rec["study"] = {
      {"config", opt.config},
      {"config_path", fs::absolute(opt.config).string()},
      {"weights", opt.weights},
      {"weights_path", fs::absolute(opt.weights).string()},
      {"calibration", {{"first", cal.first}, {"count", cal.count}, {"total", cal_total}}},
      {"nslopes", sl.front().test.slopes.rows()},
      {"nmodes", sl.front().test.truth.rows()}};
  ShardArrays arrays;
  for (std::size_t ic = 0; ic < sl.size(); ++ic) {
    arrays.add(slice_key(ic, "slopes"), flat(sl[ic].test.slopes));
    arrays.add(slice_key(ic, "truth"), flat(sl[ic].test.truth));
    arrays.add(slice_key(ic, "fit"), flat(sl[ic].test.fit_nm2));
    arrays.add(slice_key(ic, "calibration"), flat(sl[ic].calibration));
  }
  return write_shard_dir(opt.out_dir, rec, info, arrays);
}

/// Every case's frames from the shards, in frame order.
std::vector<Study::Slice> read_study_shards(const std::vector<ShardDir>& shards,
                                            std::size_t ncases) {
  std::vector<Study::Slice> all(ncases);
  const nlohmann::json& st0 = shards.front().record.at("study");
  const auto ns = st0.at("nslopes").get<Eigen::Index>(), nm = st0.at("nmodes").get<Eigen::Index>();
  const long cal_total = st0.at("calibration").at("total").get<long>();
  const long test_total = shards.front().info.total_frames;
  for (std::size_t ic = 0; ic < ncases; ++ic) {
    all[ic].test.slopes.resize(ns, test_total);
    all[ic].test.truth.resize(nm, test_total);
    all[ic].test.fit_nm2.resize(test_total);
    all[ic].calibration.resize(ns, cal_total);
  }
  for (const ShardDir& d : shards) {
    const nlohmann::json& cal = d.record.at("study").at("calibration");
    const FrameRange want = shard_range(d.info.spec, cal_total, "calibration frames");
    if (cal.at("first").get<long>() != want.first || cal.at("count").get<long>() != want.count)
      throw ConfigError(d.dir + "/shard.json: study.calibration is not shard " +
                        std::to_string(d.info.spec.index) + "'s partition");
    const FrameRange t = d.info.frames;
    const auto n = static_cast<std::size_t>(t.count);
    const auto nc = static_cast<std::size_t>(want.count);
    for (std::size_t ic = 0; ic < ncases; ++ic) {
      Study::Slice& a = all[ic];
      using Mf = Eigen::Map<const Eigen::MatrixXf>;
      using Md = Eigen::Map<const Eigen::MatrixXd>;
      const auto slopes = d.f32(slice_key(ic, "slopes"), n * ns);
      const auto truth = d.f64(slice_key(ic, "truth"), n * nm);
      const auto fit = d.f64(slice_key(ic, "fit"), n);
      const auto calib = d.f32(slice_key(ic, "calibration"), nc * ns);
      a.test.slopes.middleCols(t.first, t.count) = Mf(slopes.data(), ns, t.count);
      a.test.truth.middleCols(t.first, t.count) = Md(truth.data(), nm, t.count);
      a.test.fit_nm2.segment(t.first, t.count) =
          Eigen::Map<const Eigen::VectorXd>(fit.data(), t.count);
      a.calibration.middleCols(want.first, want.count) = Mf(calib.data(), ns, want.count);
    }
  }
  return all;
}

}  // namespace

nlohmann::json run_qstudy(const QstudyOptions& opt) {
  const QstudyConfig cfg = load_qstudy(opt.config);
  std::vector<InputPath> inputs = {{"--config", opt.config}, {"--weights", opt.weights}};
  for (const Scenario& sc : cfg.cases) inputs.push_back({opt.config + ": cases", sc.source});
  check_paths(inputs, {{"--out", opt.out_dir, OutputPath::Kind::kDirectory,
                        opt.shard ? kShardMarker : kStudyFile}});
  const recon::Mlp net = recon::load_mlp(opt.weights);
  const long frames = opt.frames.value_or(cfg.frames);
  if (frames < 100 || frames > kMaxCalibrationFrames)
    throw ConfigError("--frames must be in [100, " + std::to_string(kMaxCalibrationFrames) + "]");
  detail::check_memory(
      static_cast<double>(frames + cfg.calibration_frames) * static_cast<double>(cfg.cases.size()) *
          (scenario_slopes(cfg.cases.front()) * 4.0 + (cfg.cases.front().sim.jmax - 1) * 8.0 * 3.0),
      "the study's " + std::to_string(frames) + " frames per case");
  if (cfg.psf_frames > frames) throw ConfigError(cfg.source + ": psf_frames: must be <= frames");
  Study st(cfg, net, opt.threads, opt.progress);
  if (opt.shard) {
    const FrameRange test = shard_range(*opt.shard, frames, "test frames per case");
    const FrameRange cal =
        shard_range(*opt.shard, cfg.calibration_frames, "calibration frames per case");
    const ShardInfo info{"qstudy", *opt.shard,        study_hash(cfg, opt.weights, frames),
                         cfg.seed, source_revision(), frames,
                         test,     opt.command};
    return write_study_shard(opt, st.simulate(frames, test, cal), info, cal,
                             cfg.calibration_frames);
  }
  st.prepare(frames, st.simulate(frames, {0, frames}, {0, cfg.calibration_frames}));
  return search_and_write(opt, cfg, st, frames);
}

nlohmann::json merge_qstudy(const std::vector<ShardDir>& shards, QstudyOptions opt) {
  const ShardDir& first = shards.front();
  std::string config_path, weights_path;
  try {
    const nlohmann::json& st = first.record.at("study");
    opt.config = st.at("config").get<std::string>();
    opt.weights = st.at("weights").get<std::string>();
    config_path = st.at("config_path").get<std::string>();
    weights_path = st.at("weights_path").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(first.dir + "/shard.json: study: " + e.what());
  }
  const QstudyConfig cfg = load_qstudy(config_path);
  const recon::Mlp net = recon::load_mlp(weights_path);
  const long frames = first.info.total_frames;
  if (study_hash(cfg, weights_path, frames) != first.info.config_hash)
    throw ConfigError(first.dir + "/shard.json: shard.config_hash: " + config_path + " or " +
                      weights_path + " changed since the shards ran");
  Study st(cfg, net, opt.threads, opt.progress);
  st.prepare(frames, read_study_shards(shards, cfg.cases.size()));
  opt.frames = frames;
  return search_and_write(opt, cfg, st, frames);
}

}  // namespace carmen::host
