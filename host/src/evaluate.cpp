#include "carmen/host/evaluate.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "carmen/host/fits.h"
#include "carmen/host/simulate.h"
#include "carmen/host/weights.h"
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
      if (!cases[i].IsScalar()) top.fail("cases[" + std::to_string(i) + "]", "expected a path");
      const std::string p = (fs::path(base) / cases[i].Scalar()).string();
      Scenario sc = load_scenario(p);
      if (sc.cases.size() != 1)
        top.fail("cases[" + std::to_string(i) + "]",
                 p + " holds " + std::to_string(sc.cases.size()) +
                     " atmosphere cases; an evaluation case needs exactly one");
      cfg.cases.push_back(std::move(sc));
    }
  }
  Section r = top.child("reconstructors");
  if (r.has("la")) {
    Section s = r.child("la");
    LearnApplyConfig la;
    la.learn_frames = s.integer_at_least("learn_frames", la.learn_frames, 10);
    la.regularisation = s.number("regularisation", la.regularisation);
    if (la.regularisation < 0.0) s.fail("regularisation", "must be >= 0");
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

/// Running sums of one reconstructor on one case, per thread.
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

double pupil_variance(const Eigen::VectorXd& v) {
  return (v.array() - v.mean()).square().mean();
}

std::string fmt(double v, int prec) {
  std::ostringstream os;
  os.precision(prec);
  os << std::fixed << v;
  return os.str();
}

nlohmann::json metrics_json(const Metrics& m) {
  return {{"wfe_nm", m.wfe_nm},
          {"wfe_err_nm", m.wfe_err_nm},
          {"strehl", m.strehl},
          {"fwhm_arcsec", m.fwhm_arcsec},
          {"e50d_arcsec", m.e50d_arcsec},
          {"mode_var_nm2", std::vector<double>(m.mode_var_nm2.data(),
                                               m.mode_var_nm2.data() + m.mode_var_nm2.size())},
          {"radial_profile",
           {{"radius_arcsec", std::vector<double>(m.radius_arcsec.data(),
                                                  m.radius_arcsec.data() + m.radius_arcsec.size())},
            {"value", std::vector<double>(m.profile.data(), m.profile.data() + m.profile.size())}}}};
}

void write_text(const fs::path& p, const std::string& text) {
  const fs::path tmp = p.string() + ".partial";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw std::runtime_error(p.string() + ": write failed");
  }
  fs::rename(tmp, p);
}

}  // namespace

nlohmann::json run_evaluate(const EvaluateOptions& opt) {
  EvaluationConfig cfg = load_evaluation(opt.config);
  if (opt.frames) cfg.frames = *opt.frames;
  if (opt.seed) cfg.seed = *opt.seed;
  if (!opt.weights.empty()) cfg.carmen_weights = opt.weights;
  if (cfg.frames < 10) throw ConfigError("--frames must be >= 10");
  const int threads = detail::resolve_threads(opt.threads);
  fs::create_directories(opt.out_dir);
  auto log = [&](const std::string& msg) {
    if (opt.progress) std::fprintf(stderr, "evaluate: %s\n", msg.c_str());
  };

  // Reconstructors that do not depend on the case: CARMEN and carmen_linear.
  const sim::MoaoSimulator probe = make_simulator(cfg.cases.front());
  std::shared_ptr<const recon::Reconstructor> carmen, carmen_linear;
  if (!cfg.carmen_weights.empty())
    carmen = std::make_shared<recon::MlpReconstructor>(
        load_mlp(cfg.carmen_weights, probe.nslopes(), probe.nmodes()));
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
    carmen_linear = std::make_shared<recon::LinearReconstructor>(recon::LinearEstimator::learn(
        s.slopes, s.zernikes, cfg.carmen_linear->regularisation));
  }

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

  for (std::size_t ic = 0; ic < cfg.cases.size(); ++ic) {
    const Scenario& sc = cfg.cases[ic];
    const sim::MoaoSimulator simulator = make_simulator(sc);
    if (simulator.nslopes() != probe.nslopes() || simulator.nmodes() != probe.nmodes())
      throw ConfigError(sc.source + ": all cases must share the optical system");
    std::vector<Entry> entries = {{"uncorrected", nullptr}, {"ideal", nullptr}};
    if (cfg.la) {
      log(sc.name + ": learning L+A on " + std::to_string(cfg.la->learn_frames) + " frames");
      const SampleMatrix s = simulate_samples(sc, cfg.la->learn_frames,
                                              cfg.seed + kLearnSeedOffset + ic, threads);
      entries.push_back({"la", std::make_shared<recon::LinearReconstructor>(
                                   recon::LinearEstimator::learn(s.slopes, s.zernikes,
                                                                 cfg.la->regularisation))});
    }
    nlohmann::json ls_record;
    if (cfg.ls) {
      log(sc.name + ": LS search on " + std::to_string(cfg.ls->calibration_frames) +
          " calibration frames");
      const SampleMatrix s = simulate_samples(sc, cfg.ls->calibration_frames,
                                              cfg.seed + kLsSeedOffset + ic, threads);
      const recon::LsSearchResult r =
          recon::search_ls(simulator.pupil(), simulator.zernike(), sc.sim.asterism.guide_stars,
                           sc.sim.asterism.target, cfg.ls->search, s.slopes, s.zernikes);
      entries.push_back({"ls", std::make_shared<recon::LinearReconstructor>(
                                   recon::ls_estimator(r.model))});
      ls_record = {{"chosen", recon::describe(r.best)},
                   {"calibration_frames", cfg.ls->calibration_frames},
                   {"trials", nlohmann::json::array()}};
      for (const auto& t : r.trials)
        ls_record["trials"].push_back(
            {{"config", recon::describe(t.config)}, {"rms_error_nm", t.rms_error_nm}});
      log(sc.name + ": LS chose " + ls_record["chosen"].get<std::string>());
    }
    if (carmen_linear) entries.push_back({"carmen_linear", carmen_linear});
    if (carmen) entries.push_back({"carmen", carmen});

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
      if (opt.progress && isatty(STDERR_FILENO)) {
        const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
                              .count();
        std::fprintf(stderr, "\revaluate: %s %ld/%ld frames (%.0f frames/s)   ", sc.name.c_str(),
                     first + count, cfg.frames, static_cast<double>(first + count) / dt);
        if (first + count == cfg.frames) std::fprintf(stderr, "\n");
      }
    }

    log(sc.name + ": " + std::to_string(cfg.frames) + " test frames done");
    nlohmann::json jcase = {{"name", sc.name}, {"frames", cfg.frames}, {"scenario", sc.source}};
    if (!ls_record.is_null()) jcase["ls_search"] = ls_record;
    nlohmann::json jrec = nlohmann::json::object();
    md += "\n## " + sc.name + "\n\n| reconstructor | WFE (nm) | Strehl | FWHM (\") | E50d (\") |\n"
          "| --- | --- | --- | --- | --- |\n";
    for (int e = 0; e < ne; ++e) {
      Accumulator total = acc[0][e];
      for (int t = 1; t < threads; ++t) total.merge(acc[t][e]);
      const double n = static_cast<double>(total.frames);
      const double mean_var = total.var_sum / n;
      const double var_err = std::sqrt(std::max(0.0, total.var_sum2 / n - mean_var * mean_var) /
                                       (n - 1.0));
      Metrics m;
      m.wfe_nm = std::sqrt(mean_var);
      m.wfe_err_nm = var_err / (2.0 * m.wfe_nm);  // delta method: d sqrt(v) = dv / (2 sqrt(v))
      m.mode_var_nm2 = total.mode_sum / n;
      const sim::Map2D psf = total.psf_sum / n;
      const sim::PsfMetrics pm = sim::measure_psf(psf, imager.pixel_scale_arcsec());
      m.strehl = pm.strehl;
      m.fwhm_arcsec = pm.fwhm_arcsec;
      m.e50d_arcsec = pm.e50d_arcsec;
      m.radius_arcsec = pm.radius_arcsec;
      m.profile = pm.profile;
      jrec[entries[e].name] = metrics_json(m);
      const std::string fits = "psf_" + sc.name + "_" + entries[e].name + ".fits";
      write_fits((fs::path(opt.out_dir) / fits).string(), psf,
                 {{"WAVELEN", sc.psf.wavelength_nm, "wavelength [nm]"},
                  {"PIXSCALE", imager.pixel_scale_arcsec(), "pixel scale [arcsec]"},
                  {"FRAMES", n, "frames averaged (long exposure)"},
                  {"STREHL", m.strehl, "peak / diffraction-limited peak"},
                  {"WFE_NM", m.wfe_nm, "residual WFE [nm rms]"}});
      jrec[entries[e].name]["psf_fits"] = fits;
      csv += sc.name + "," + entries[e].name + "," + std::to_string(cfg.frames) + "," +
             fmt(m.wfe_nm, 2) + "," + fmt(m.wfe_err_nm, 2) + "," + fmt(m.strehl, 4) + "," +
             fmt(m.fwhm_arcsec, 4) + "," + fmt(m.e50d_arcsec, 4) + "\n";
      md += "| " + entries[e].name + " | " + fmt(m.wfe_nm, 1) + " +- " + fmt(m.wfe_err_nm, 1) +
            " | " + fmt(m.strehl, 3) + " | " + fmt(m.fwhm_arcsec, 3) + " | " +
            fmt(m.e50d_arcsec, 3) + " |\n";
    }
    jcase["reconstructors"] = jrec;
    results["cases"].push_back(jcase);
  }
  write_text(fs::path(opt.out_dir) / "results.json", results.dump(1) + "\n");
  write_text(fs::path(opt.out_dir) / "results.csv", csv);
  write_text(fs::path(opt.out_dir) / "results.md", md);
  return results;
}

}  // namespace carmen::host
