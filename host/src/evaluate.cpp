#include "carmen/host/evaluate.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>

#include "carmen/recon/atomic_file.h"
#include "carmen/host/fits.h"
#include "carmen/host/simulate.h"
#include "carmen/recon/weights_file.h"
#include "carmen/recon/reconstructor.h"
#include "carmen/sim/psf.h"
#include "parallel.h"
#include "yaml_section.h"

namespace carmen::host {

namespace fs = std::filesystem;

namespace {

using detail::Section;

// Calibration runs use seeds derived from the test seed, so that they never repeat its frames.
constexpr std::uint64_t kLearnSeedOffset = 0x4c4541524eULL;     // "LEARN"
constexpr std::uint64_t kTrainingSeedOffset = 0x545241494eULL;  // "TRAIN"
constexpr std::uint64_t kLsSeedOffset = 0x4c534341ULL;          // "LSCA"
constexpr long kBlockFrames = 256;

}  // namespace

namespace {

/// Applies one `set` override to a scenario: the sweeps of the paper (r0, L0, photons).
void apply_override(Scenario& sc, const std::string& key, const YAML::Node& value, Section& where) {
  auto number = [&](double lo) {
    double v = 0.0;
    if (!value.IsScalar() || !YAML::convert<double>::decode(value, v) || !(v > lo))
      where.fail(key, "expected a number > " + std::to_string(lo));
    return v;
  };
  auto& atm = sc.cases.at(0).atmosphere;
  auto& wfs = sc.sim.wfs;
  if (key == "atmosphere.r0_m") {
    atm.r0_m = number(0.0);
  } else if (key == "atmosphere.L0_m") {
    atm.L0_m = number(0.0);
  } else if (key == "wfs.diffractive.photons_per_subap") {
    wfs.diffractive.photons_per_subap = number(0.0);
  } else if (key == "wfs.diffractive.read_noise_e") {
    wfs.diffractive.read_noise_e = number(-1e-300);
  } else if (key == "wfs.noise") {
    bool b = false;
    if (!value.IsScalar() || !YAML::convert<bool>::decode(value, b))
      where.fail(key, "expected true or false");
    wfs.noise = b;
    if (b) wfs.model = sim::WfsModel::kDiffractive;
  } else if (key == "wfs.model") {
    const std::string m = value.IsScalar() ? value.Scalar() : "";
    if (m == "geometric")
      wfs.model = sim::WfsModel::kGeometric;
    else if (m == "diffractive")
      wfs.model = sim::WfsModel::kDiffractive;
    else
      where.fail(key, "expected 'geometric' or 'diffractive'");
  } else {
    where.fail(key, "cannot be set here (see carmen/host/evaluate.h for the keys that can)");
  }
}

Scenario load_single_case(const std::string& path, Section& where, const std::string& key) {
  Scenario sc = load_scenario(path);
  if (sc.cases.size() != 1)
    where.fail(key, path + " holds " + std::to_string(sc.cases.size()) +
                        " atmosphere cases; an evaluation case needs exactly one");
  return sc;
}

}  // namespace

EvaluationConfig load_evaluation(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the evaluation file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": YAML syntax error: " + e.what());
  }
  const std::string base = fs::path(path).parent_path().string();
  auto resolve = [&](const std::string& p) { return (fs::path(base) / p).string(); };
  Section top(root, path, "", base);
  EvaluationConfig cfg;
  cfg.source = path;
  cfg.name = top.string("name", fs::path(path).stem().string());
  cfg.frames = top.integer_at_least("frames", 1000, 10);
  const long seed = top.integer("seed", 1000);
  if (seed < 0) top.fail("seed", "must be >= 0");
  cfg.seed = static_cast<std::uint64_t>(seed);
  {
    const YAML::Node cases = top.raw("cases");
    if (!cases.IsSequence() || cases.size() == 0)
      top.fail("cases", "expected a non-empty list of scenario files");
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const std::string key = "cases[" + std::to_string(i) + "]";
      EvaluationConfig::Case c;
      if (cases[i].IsScalar()) {
        c.scenario = load_single_case(resolve(cases[i].Scalar()), top, key);
        c.name = c.scenario.name;
      } else {
        Section cs(cases[i], path, key, base);
        c.scenario = load_single_case(resolve(cs.string("scenario", "")), cs, "scenario");
        c.name = cs.string("name", c.scenario.name);
        if (cs.has("set")) {
          const YAML::Node set = cs.raw("set");
          if (!set.IsMap()) cs.fail("set", "expected a mapping of key: value");
          Section ss(set, path, key + ".set", base);
          for (const auto& kv : set) {
            const std::string k = kv.first.as<std::string>();
            apply_override(c.scenario, k, ss.raw(k), ss);
          }
        }
        if (cs.has("calibrate_on"))
          c.calibrate_on =
              load_single_case(resolve(cs.string("calibrate_on", "")), cs, "calibrate_on");
        cs.finish();
      }
      c.scenario.name = c.name;
      for (const auto& other : cfg.cases)
        if (other.name == c.name) top.fail(key, "duplicate case name '" + c.name + "'");
      cfg.cases.push_back(std::move(c));
    }
  }
  if (top.has("combined")) {
    const YAML::Node list = top.raw("combined");
    if (!list.IsSequence()) top.fail("combined", "expected a list");
    for (std::size_t i = 0; i < list.size(); ++i) {
      Section cs(list[i], path, "combined[" + std::to_string(i) + "]", base);
      EvaluationConfig::Combined comb;
      comb.name = cs.string("name", "");
      if (comb.name.empty()) cs.fail("name", "missing required key");
      const YAML::Node names = cs.raw("cases");
      if (!names.IsSequence() || names.size() < 2) cs.fail("cases", "expected 2 or more names");
      for (const auto& n : names) {
        const std::string nm = n.as<std::string>();
        bool found = false;
        for (const auto& c : cfg.cases) found = found || c.name == nm;
        if (!found) cs.fail("cases", "no case named '" + nm + "'");
        comb.cases.push_back(nm);
      }
      cs.finish();
      cfg.combined.push_back(comb);
    }
  }
  Section r = top.child("reconstructors");
  if (r.has("la")) {
    Section s = r.child("la");
    LearnApplyConfig la;
    la.learn_frames = s.integer_at_least("learn_frames", la.learn_frames, 10);
    la.regularisation = s.number("regularisation", la.regularisation);
    if (la.regularisation < 0.0) s.fail("regularisation", "must be >= 0");
    const std::string learn = s.string("learn", "case");
    if (learn == "case")
      la.learn = LearnApplyConfig::Learn::kCase;
    else if (learn == "noiseless")
      la.learn = LearnApplyConfig::Learn::kNoiseless;
    else if (learn == "both")
      la.learn = LearnApplyConfig::Learn::kBoth;
    else
      s.fail("learn", "expected 'case', 'noiseless' or 'both', got '" + learn + "'");
    if (s.has("convergence_frames")) {
      const YAML::Node list = s.raw("convergence_frames");
      if (!list.IsSequence()) s.fail("convergence_frames", "expected a list of frame counts");
      for (const auto& v : list) {
        long n = 0;
        if (!v.IsScalar() || !YAML::convert<long>::decode(v, n) || n < 10)
          s.fail("convergence_frames", "frame counts must be integers >= 10");
        la.convergence_frames.push_back(n);
      }
    }
    s.finish();
    cfg.la = la;
  }
  if (r.has("ls")) {
    Section s = r.child("ls");
    LsEvalConfig ls;
    ls.calibration_frames = s.integer_at_least("calibration_frames", ls.calibration_frames, 10);
    if (s.has("altitude_sets")) {
      const YAML::Node sets = s.raw("altitude_sets");
      ls.search.altitude_sets.clear();
      if (!sets.IsSequence() || sets.size() == 0)
        s.fail("altitude_sets", "expected a list of altitude lists (m)");
      for (const auto& set : sets) {
        if (!set.IsSequence() || set.size() == 0)
          s.fail("altitude_sets", "each entry must be a non-empty list of altitudes (m)");
        std::vector<double> v;
        for (const auto& h : set) {
          double x = -1.0;
          if (!h.IsScalar() || !YAML::convert<double>::decode(h, x) || x < 0.0)
            s.fail("altitude_sets", "altitudes must be numbers >= 0 (m)");
          v.push_back(x);
        }
        ls.search.altitude_sets.push_back(v);
      }
    }
    auto numbers = [&](const char* key, std::vector<double>& out) {
      if (!s.has(key)) return;
      const YAML::Node list = s.raw(key);
      out.clear();
      if (!list.IsSequence() || list.size() == 0) s.fail(key, "expected a non-empty list");
      for (const auto& v : list) {
        double x = 0.0;
        if (!v.IsScalar() || !YAML::convert<double>::decode(v, x) || !(x > 0.0))
          s.fail(key, "values must be positive numbers");
        out.push_back(x);
      }
    };
    numbers("pitches_m", ls.search.pitches_m);
    numbers("conditionings", ls.search.conditionings);
    const std::string inv = s.string("inversion", "tikhonov");
    if (inv == "tikhonov")
      ls.search.inversion = recon::Inversion::kTikhonov;
    else if (inv == "tsvd")
      ls.search.inversion = recon::Inversion::kTsvd;
    else
      s.fail("inversion", "expected 'tikhonov' or 'tsvd', got '" + inv + "'");
    s.finish();
    cfg.ls = ls;
  }
  if (r.has("carmen_linear")) {
    Section s = r.child("carmen_linear");
    CarmenLinearConfig cl;
    cl.training = (fs::path(base) / s.string("training", "")).string();
    if (s.string("training", "").empty()) s.fail("training", "missing required key");
    cl.frames_per_altitude = s.integer_at_least("frames_per_altitude", cl.frames_per_altitude, 1);
    cl.regularisation = s.number("regularisation", cl.regularisation);
    if (cl.regularisation < 0.0) s.fail("regularisation", "must be >= 0");
    s.finish();
    cfg.carmen_linear = cl;
  }
  if (r.has("carmen")) {
    Section s = r.child("carmen");
    const std::string w = s.string("weights", "");
    if (w.empty()) s.fail("weights", "missing required key");
    cfg.carmen_weights = (fs::path(base) / w).string();
    s.finish();
  }
  r.finish();
  top.finish();
  return cfg;
}

namespace {

/// Running sums of one reconstructor on one case.
struct Accumulator {
  double var_sum = 0.0, var_sum2 = 0.0;
  Eigen::VectorXd mode_sum;
  sim::Map2D psf_sum;
  long frames = 0;
  void merge(const Accumulator& o) {
    var_sum += o.var_sum;
    var_sum2 += o.var_sum2;
    mode_sum += o.mode_sum;
    psf_sum += o.psf_sum;
    frames += o.frames;
  }
};

struct Entry {
  std::string name;
  std::shared_ptr<const recon::Reconstructor> recon;  ///< null for the two bounds
};

/// What a finished case keeps for reports and the pooled (combined) cases.
struct CaseResult {
  std::string name;
  std::vector<std::string> order;  ///< reconstructor names, in the order they ran
  std::map<std::string, Accumulator> acc;
  double pixel_scale_arcsec = 0.0, wavelength_nm = 0.0;
  nlohmann::json extra;  ///< ls_search etc.
};

double pupil_variance(const Eigen::VectorXd& v) { return (v.array() - v.mean()).square().mean(); }

std::string fmt(double v, int prec) {
  std::ostringstream os;
  os.precision(prec);
  os << std::fixed << v;
  return os.str();
}

std::vector<double> to_vector(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

/// The reconstructors of one case: L+A and LS calibrated on `cal` (the case's own profile
/// unless calibrate_on says otherwise), then the case-independent ones.
std::vector<Entry> case_entries(const EvaluationConfig& cfg, std::size_t ic, const Scenario& cal,
                                const sim::MoaoSimulator& simulator,
                                const std::shared_ptr<const recon::Reconstructor>& carmen,
                                const std::shared_ptr<const recon::Reconstructor>& carmen_linear,
                                int threads, nlohmann::json& extra,
                                const std::function<void(const std::string&)>& log) {
  const std::string& name = cfg.cases[ic].name;
  std::vector<Entry> entries = {{"uncorrected", nullptr}, {"ideal", nullptr}};
  if (cfg.ls) {
    log(name + ": LS search on " + std::to_string(cfg.ls->calibration_frames) +
        " calibration frames of " + cal.name);
    const SampleMatrix s =
        simulate_samples(cal, cfg.ls->calibration_frames, cfg.seed + kLsSeedOffset + ic, threads);
    const recon::LsSearchResult r =
        recon::search_ls(simulator.pupil(), simulator.zernike(), cal.sim.asterism.guide_stars,
                         cal.sim.asterism.target, cfg.ls->search, s.slopes, s.zernikes);
    entries.push_back(
        {"ls", std::make_shared<recon::LinearReconstructor>(recon::ls_estimator(r.model))});
    nlohmann::json rec = {{"chosen", recon::describe(r.best)},
                          {"calibrated_on", cal.name},
                          {"calibration_frames", cfg.ls->calibration_frames},
                          {"trials", nlohmann::json::array()}};
    for (const auto& t : r.trials)
      rec["trials"].push_back(
          {{"config", recon::describe(t.config)}, {"rms_error_nm", t.rms_error_nm}});
    log(name + ": LS chose " + rec["chosen"].get<std::string>());
    extra["ls_search"] = rec;
  }
  if (cfg.la) {
    using Learn = LearnApplyConfig::Learn;
    auto learn = [&](const std::string& entry, bool noiseless) {
      Scenario s = cal;
      if (noiseless) s.sim.wfs.noise = false;
      long frames = cfg.la->learn_frames;
      for (long n : cfg.la->convergence_frames) frames = std::max(frames, n);
      log(name + ": learning " + entry + " on " + std::to_string(cfg.la->learn_frames) +
          (noiseless ? " noiseless" : "") + " frames of " + cal.name);
      const SampleMatrix m = simulate_samples(s, frames, cfg.seed + kLearnSeedOffset + ic, threads);
      auto learned = [&](long n) {
        return std::make_shared<recon::LinearReconstructor>(recon::LinearEstimator::learn(
            m.slopes.leftCols(n), m.zernikes.leftCols(n), cfg.la->regularisation));
      };
      entries.push_back({entry, learned(cfg.la->learn_frames)});
      if (entry == "la")  // the convergence study: nested subsets of the same run
        for (long n : cfg.la->convergence_frames)
          entries.push_back({"la_" + std::to_string(n), learned(n)});
    };
    learn("la", cfg.la->learn != Learn::kCase);
    if (cfg.la->learn == Learn::kBoth) learn("la_noisy", false);
    extra["la"] = {{"learn_frames", cfg.la->learn_frames},
                   {"regularisation", cfg.la->regularisation},
                   {"calibrated_on", cal.name}};
  }
  if (carmen_linear) entries.push_back({"carmen_linear", carmen_linear});
  if (carmen) entries.push_back({"carmen", carmen});
  return entries;
}

/// Simulates the test frames of one case and accumulates every reconstructor's residuals.
CaseResult run_case(const EvaluationConfig& cfg, std::size_t ic, const std::vector<Entry>& entries,
                    const sim::MoaoSimulator& simulator, int threads, bool progress) {
  const Scenario& sc = cfg.cases[ic].scenario;
  const sim::PupilGrid& pupil = simulator.pupil();
  const sim::ZernikeBasis& zb = simulator.zernike();
  const sim::PsfImager imager(pupil, sc.psf);
  const int ne = static_cast<int>(entries.size());
  const int nm = simulator.nmodes();
  std::vector<std::vector<Accumulator>> acc(threads, std::vector<Accumulator>(ne));
  for (auto& per_thread : acc)
    for (auto& a : per_thread) {
      a.mode_sum = Eigen::VectorXd::Zero(nm);
      a.psf_sum = sim::Map2D::Zero(imager.size(), imager.size());
    }
  std::vector<sim::Frame> frames(threads);
  std::vector<sim::Map2D> target(kBlockFrames);
  Eigen::MatrixXf slopes(simulator.nslopes(), kBlockFrames), truth(nm, kBlockFrames);
  const auto t0 = std::chrono::steady_clock::now();
  const bool tty = progress && isatty(STDERR_FILENO);
  for (long first = 0; first < cfg.frames; first += kBlockFrames) {
    const long count = std::min(kBlockFrames, cfg.frames - first);
    detail::parallel_for(count, threads, [&](int t, long k) {
      simulator.simulate(0, cfg.seed, static_cast<std::uint64_t>(first + k), frames[t]);
      slopes.col(k) = frames[t].slopes_arcsec.cast<float>();
      truth.col(k) = frames[t].zernikes_nm.cast<float>();
      target[static_cast<std::size_t>(k)] = frames[t].target_opd_nm;
    });
    std::vector<Eigen::MatrixXf> est(ne);
    for (int e = 0; e < ne; ++e) {
      if (entries[e].name == "uncorrected")
        est[e] = Eigen::MatrixXf::Zero(nm, count);
      else if (entries[e].name == "ideal")
        est[e] = truth.leftCols(count);
      else
        est[e] = entries[e].recon->reconstruct(slopes.leftCols(count));
    }
    detail::parallel_for(count, threads, [&](int t, long k) {
      const sim::Map2D& opd = target[static_cast<std::size_t>(k)];
      for (int e = 0; e < ne; ++e) {
        Accumulator& a = acc[t][e];
        const Eigen::VectorXd c = est[e].col(k).cast<double>();
        const sim::Map2D residual = opd * pupil.mask() - zb.synthesize(c);
        const double v = pupil_variance(zb.gather(residual));
        a.var_sum += v;
        a.var_sum2 += v * v;
        a.mode_sum += (truth.col(k).cast<double>() - c).array().square().matrix();
        imager.accumulate(residual, a.psf_sum);
        ++a.frames;
      }
    });
    if (tty) {
      const double dt =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::fprintf(stderr, "\revaluate: %s %ld/%ld frames (%.0f frames/s)   ",
                   cfg.cases[ic].name.c_str(), first + count, cfg.frames,
                   static_cast<double>(first + count) / dt);
      if (first + count == cfg.frames) std::fprintf(stderr, "\n");
    }
  }
  CaseResult r;
  r.name = cfg.cases[ic].name;
  r.pixel_scale_arcsec = imager.pixel_scale_arcsec();
  r.wavelength_nm = sc.psf.wavelength_nm;
  for (int e = 0; e < ne; ++e) {
    Accumulator total = acc[0][e];
    for (int t = 1; t < threads; ++t) total.merge(acc[t][e]);
    r.order.push_back(entries[e].name);
    r.acc.emplace(entries[e].name, std::move(total));
  }
  return r;
}

/// Metrics of an accumulator; writes its long-exposure PSF as FITS into `dir`.
nlohmann::json report(const Accumulator& a, const std::string& case_name,
                      const std::string& recon_name, double pixel_scale, double wavelength_nm,
                      const fs::path& dir, Metrics& m) {
  const double n = static_cast<double>(a.frames);
  const double mean_var = a.var_sum / n;
  const double var_err = std::sqrt(std::max(0.0, a.var_sum2 / n - mean_var * mean_var) / (n - 1.0));
  m.wfe_nm = std::sqrt(mean_var);
  m.wfe_err_nm = var_err / (2.0 * m.wfe_nm);  // delta method: d sqrt(v) = dv / (2 sqrt(v))
  m.mode_var_nm2 = a.mode_sum / n;
  const sim::Map2D psf = a.psf_sum / n;
  const sim::PsfMetrics pm = sim::measure_psf(psf, pixel_scale);
  m.strehl = pm.strehl;
  m.fwhm_arcsec = pm.fwhm_arcsec;
  m.e50d_arcsec = pm.e50d_arcsec;
  m.radius_arcsec = pm.radius_arcsec;
  m.profile = pm.profile;
  const std::string fits = "psf_" + case_name + "_" + recon_name + ".fits";
  write_fits((dir / fits).string(), psf,
             {{"WAVELEN", wavelength_nm, "wavelength [nm]"},
              {"PIXSCALE", pixel_scale, "pixel scale [arcsec]"},
              {"FRAMES", n, "frames averaged (long exposure)"},
              {"STREHL", m.strehl, "peak / diffraction-limited peak"},
              {"WFE_NM", m.wfe_nm, "residual WFE [nm rms]"}});
  return {{"wfe_nm", m.wfe_nm},
          {"wfe_err_nm", m.wfe_err_nm},
          {"strehl", m.strehl},
          {"fwhm_arcsec", m.fwhm_arcsec},
          {"e50d_arcsec", m.e50d_arcsec},
          {"mode_var_nm2", to_vector(m.mode_var_nm2)},
          {"radial_profile",
           {{"radius_arcsec", to_vector(m.radius_arcsec)}, {"value", to_vector(m.profile)}}},
          {"psf_fits", fits}};
}

}  // namespace

nlohmann::json run_evaluate(const EvaluateOptions& opt) {
  EvaluationConfig cfg = load_evaluation(opt.config);
  if (opt.frames) cfg.frames = *opt.frames;
  if (opt.seed) cfg.seed = *opt.seed;
  if (!opt.weights.empty()) cfg.carmen_weights = opt.weights;
  if (cfg.frames < 10) throw ConfigError("--frames must be >= 10");
  const int threads = detail::resolve_threads(opt.threads);
  const fs::path dir(opt.out_dir);
  const std::function<void(const std::string&)> log = [&](const std::string& msg) {
    if (opt.progress) std::fprintf(stderr, "evaluate: %s\n", msg.c_str());
  };

  // Reconstructors that do not depend on the case: CARMEN and carmen_linear.
  const sim::MoaoSimulator probe = make_simulator(cfg.cases.front().scenario);
  std::shared_ptr<const recon::Reconstructor> carmen, carmen_linear;
  if (!cfg.carmen_weights.empty() && !fs::exists(cfg.carmen_weights))
    throw ConfigError(cfg.source + ": reconstructors.carmen.weights: " + cfg.carmen_weights +
                      " does not exist: train it first (carmen train --data TRAINING.ds --out " +
                      cfg.carmen_weights + ", or scripts/reproduce_paper.sh), or give --weights");
  if (!cfg.carmen_weights.empty())
    carmen = std::make_shared<recon::MlpReconstructor>(
        recon::load_mlp(cfg.carmen_weights, probe.nslopes(), probe.nmodes()));
  if (cfg.carmen_linear) {
    const Scenario tr = load_scenario(cfg.carmen_linear->training);
    log("carmen_linear: simulating " + std::to_string(cfg.carmen_linear->frames_per_altitude) +
        " frames x " + std::to_string(tr.cases.size()) + " training cases");
    const SampleMatrix s = simulate_samples(tr, cfg.carmen_linear->frames_per_altitude,
                                            cfg.seed + kTrainingSeedOffset, threads);
    if (s.slopes.rows() != probe.nslopes())
      throw ConfigError(cfg.carmen_linear->training + ": its system gives " +
                        std::to_string(s.slopes.rows()) + " slopes, the cases " +
                        std::to_string(probe.nslopes()));
    carmen_linear = std::make_shared<recon::LinearReconstructor>(
        recon::LinearEstimator::learn(s.slopes, s.zernikes, cfg.carmen_linear->regularisation));
  }

  std::vector<CaseResult> done;
  for (std::size_t ic = 0; ic < cfg.cases.size(); ++ic) {
    const EvaluationConfig::Case& c = cfg.cases[ic];
    const sim::MoaoSimulator simulator = make_simulator(c.scenario);
    if (simulator.nslopes() != probe.nslopes() || simulator.nmodes() != probe.nmodes())
      throw ConfigError(c.scenario.source + ": all cases must share the optical system");
    nlohmann::json extra = nlohmann::json::object();
    const Scenario& cal = c.calibrate_on ? *c.calibrate_on : c.scenario;
    const std::vector<Entry> entries =
        case_entries(cfg, ic, cal, simulator, carmen, carmen_linear, threads, extra, log);
    CaseResult r = run_case(cfg, ic, entries, simulator, threads, opt.progress);
    r.extra = extra;
    r.extra["scenario"] = c.scenario.source;
    log(c.name + ": " + std::to_string(cfg.frames) + " test frames done");
    done.push_back(std::move(r));
  }
  // Pooled cases: the frames of the named cases together (an observation through changing
  // profiles, the reconstructors reconfigured per case as each case was).
  for (const auto& comb : cfg.combined) {
    CaseResult pooled;
    pooled.name = comb.name;
    pooled.extra = {{"pooled", comb.cases}};
    for (const auto& nm : comb.cases) {
      const CaseResult& part = *std::find_if(done.begin(), done.end(),
                                             [&](const CaseResult& d) { return d.name == nm; });
      if (pooled.order.empty()) {
        pooled.order = part.order;
        pooled.acc = part.acc;
        pooled.pixel_scale_arcsec = part.pixel_scale_arcsec;
        pooled.wavelength_nm = part.wavelength_nm;
        continue;
      }
      if (part.pixel_scale_arcsec != pooled.pixel_scale_arcsec)
        throw ConfigError(cfg.source + ": combined '" + comb.name +
                          "': its cases image the PSF differently");
      for (auto& [name, a] : pooled.acc) a.merge(part.acc.at(name));
    }
    done.push_back(std::move(pooled));
  }

  // Everything is computed before anything is written: bad input leaves no output behind.
  fs::create_directories(dir);
  nlohmann::json results;
  results["name"] = cfg.name;
  results["config"] = cfg.source;
  results["units"] = {{"wfe", "nm rms over the pupil, piston removed, incl. fitting error"},
                      {"psf", "long exposure at the scenario's psf.wavelength_nm"}};
  results["cases"] = nlohmann::json::array();
  std::string csv = "case,reconstructor,frames,wfe_nm,wfe_err_nm,strehl,fwhm_arcsec,e50d_arcsec\n";
  std::string md = "# " + cfg.name + "\n\nGenerated by `carmen evaluate --config " + cfg.source +
                   "` (" + std::to_string(cfg.frames) + " test frames per case, seed " +
                   std::to_string(cfg.seed) + ").\n";
  for (const CaseResult& r : done) {
    const long frames = r.acc.begin()->second.frames;
    nlohmann::json jcase = {{"name", r.name}, {"frames", frames}};
    for (const auto& [k, v] : r.extra.items()) jcase[k] = v;
    nlohmann::json jrec = nlohmann::json::object();
    md += "\n## " + r.name + " (" + std::to_string(frames) +
          " frames)\n\n| reconstructor | WFE (nm) | Strehl | FWHM (\") | E50d (\") |\n"
          "| --- | --- | --- | --- | --- |\n";
    for (const std::string& name : r.order) {
      Metrics m;
      jrec[name] =
          report(r.acc.at(name), r.name, name, r.pixel_scale_arcsec, r.wavelength_nm, dir, m);
      csv += r.name + "," + name + "," + std::to_string(frames) + "," + fmt(m.wfe_nm, 2) + "," +
             fmt(m.wfe_err_nm, 2) + "," + fmt(m.strehl, 4) + "," + fmt(m.fwhm_arcsec, 4) + "," +
             fmt(m.e50d_arcsec, 4) + "\n";
      md += "| " + name + " | " + fmt(m.wfe_nm, 1) + " +- " + fmt(m.wfe_err_nm, 1) + " | " +
            fmt(m.strehl, 3) + " | " + fmt(m.fwhm_arcsec, 3) + " | " + fmt(m.e50d_arcsec, 3) +
            " |\n";
    }
    jcase["reconstructors"] = jrec;
    results["cases"].push_back(jcase);
  }
  recon::write_file_atomically(dir / "results.json", results.dump(1) + "\n");
  recon::write_file_atomically(dir / "results.csv", csv);
  recon::write_file_atomically(dir / "results.md", md);
  return results;
}

}  // namespace carmen::host
