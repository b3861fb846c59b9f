#include "carmen/host/evaluate.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "carmen/host/dataset.h"
#include "carmen/host/fits.h"
#include "carmen/host/montecarlo.h"
#include "carmen/host/outputs.h"
#include "carmen/host/progress.h"
#include "carmen/host/simulate.h"
#include "carmen/quant/manifest.h"
#include "carmen/recon/atomic_file.h"
#include "carmen/recon/weights_file.h"
#include "carmen/sim/psf.h"
#include "parallel.h"
#include "text_format.h"

namespace carmen::host {

namespace fs = std::filesystem;

namespace {

// Calibration runs use seeds derived from the test seed, so that they never repeat its frames.
constexpr std::uint64_t kLearnSeedOffset = 0x4c4541524eULL;     // "LEARN"
constexpr std::uint64_t kTrainingSeedOffset = 0x545241494eULL;  // "TRAIN"
constexpr std::uint64_t kLsSeedOffset = 0x4c534341ULL;          // "LSCA"

using Log = std::function<void(const std::string&)>;
using Recon = std::shared_ptr<const recon::Reconstructor>;

/// What a finished case keeps for the reports and the pooled (combined) cases.
struct CaseResult {
  std::string name;
  McCase mc;
  nlohmann::json extra = nlohmann::json::object();  ///< ls_search, la, scenario, atmosphere
  /// Per hardware entry: frames whose Zernikes differ from carmen_fixed's.
  std::map<std::string, long> differing;
};

using detail::fmt;

std::vector<double> to_vector(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

/// The entries every case runs, in the order run_case gives them to the Monte-Carlo.
std::vector<std::string> entry_names(const EvaluationConfig& cfg) {
  std::vector<std::string> n = {"uncorrected", "ideal"};
  if (cfg.ls) n.push_back("ls");
  if (cfg.la) {
    n.push_back("la");
    for (long k : cfg.la->convergence_frames) n.push_back("la_" + std::to_string(k));
    if (cfg.la->learn == LearnApplyConfig::Learn::kBoth) n.push_back("la_noisy");
  }
  for (const LinearPriorConfig& p : cfg.linear_priors) n.push_back(p.entry);
  if (!cfg.carmen_weights.empty()) n.push_back("carmen");
  for (const auto& net : cfg.networks) n.push_back(net.entry);
  for (const HardwareEntry& h : cfg.hardware) n.push_back(h.name());
  return n;
}

/// A linear MMSE entry learned on its prior's frames: the training scenario simulated, or the
/// dataset's frames as they are.
McEntry linear_prior_entry(const EvaluationConfig& cfg, const LinearPriorConfig& p,
                           const sim::MoaoSimulator& probe, int threads, const Log& log) {
  const std::string where = cfg.source + ": " + p.key + ": " + p.source();
  auto check = [&](long slopes, long modes) {
    if (slopes != probe.nslopes() || modes != probe.nmodes())
      throw ConfigError(where + " gives " + std::to_string(slopes) + " slopes and " +
                        std::to_string(modes) + " modes a frame; the cases " +
                        std::to_string(probe.nslopes()) + " and " + std::to_string(probe.nmodes()));
  };
  auto learned = [&](const Eigen::Ref<const Eigen::MatrixXf>& x,
                     const Eigen::Ref<const Eigen::MatrixXf>& y) {
    if (x.cols() < 2)
      throw ConfigError(where + ": " + std::to_string(x.cols()) +
                        " frames; a linear estimator needs 2 or more");
    return McEntry{p.entry, std::make_shared<recon::LinearReconstructor>(
                                recon::LinearEstimator::learn(x, y, p.regularisation))};
  };
  if (!p.training) {
    const Dataset d = read_dataset(p.dataset);
    check(d.header.nslopes, d.header.nmodes);
    log(p.entry + ": learning on the " + std::to_string(d.header.frames) + " frames of " +
        p.dataset);
    return learned(d.slopes.transpose(), d.zernikes.transpose());
  }
  check(scenario_slopes(*p.training), probe.nmodes());
  log(p.entry + ": simulating " + std::to_string(p.frames_per_case) + " frames x " +
      std::to_string(p.training->cases.size()) + " training cases of " + p.training->source);
  const SampleMatrix m = simulate_samples(*p.training, p.frames_per_case,
                                          p.seed.value_or(cfg.seed + kTrainingSeedOffset), threads);
  check(m.slopes.rows(), m.zernikes.rows());
  return learned(m.slopes, m.zernikes);
}

/// The reconstructors every case shares: the linear priors, CARMEN, the hardware entries.
struct SharedEntries {
  std::vector<McEntry> entries;
  bool hardware = false;
};

SharedEntries shared_entries(const EvaluationConfig& cfg, const EvaluateOptions& opt,
                             const sim::MoaoSimulator& probe, int threads, const Log& log) {
  SharedEntries s;
  // The networks are read first (a wrong file fails at once), the linear priors learned after.
  std::vector<McEntry> nets;
  if (!cfg.carmen_weights.empty())
    nets.push_back({"carmen", std::make_shared<recon::MlpReconstructor>(recon::load_mlp(
                                  cfg.carmen_weights, probe.nslopes(), probe.nmodes()))});
  for (const auto& net : cfg.networks)
    nets.push_back({net.entry, std::make_shared<recon::MlpReconstructor>(
                                   recon::load_mlp(net.weights, probe.nslopes(), probe.nmodes()))});
  for (const LinearPriorConfig& p : cfg.linear_priors)
    s.entries.push_back(linear_prior_entry(cfg, p, probe, threads, log));
  s.entries.insert(s.entries.end(), nets.begin(), nets.end());
  for (const HardwareEntry& h : cfg.hardware) {
    BackendOptions b;
    b.model_cache = opt.model_cache;
    b.threads = h.threads;
    b.weight_ram = h.weight_ram;
    b.progress = opt.progress;
    log(h.name() + ": " + h.net);
    std::shared_ptr<FixedPointBackend> backend = open_backend(h.kind, h.net, b);
    if (backend->network().q.n_in() != probe.nslopes() ||
        backend->network().q.n_out() != probe.nmodes())
      throw ConfigError(h.net + ": the network takes " +
                        std::to_string(backend->network().q.n_in()) + " slopes and gives " +
                        std::to_string(backend->network().q.n_out()) + " modes; the cases have " +
                        std::to_string(probe.nslopes()) + " and " +
                        std::to_string(probe.nmodes()));
    s.entries.push_back({h.name(), backend});
    s.hardware = true;
  }
  return s;
}

/// LS with virtual DMs on the case's optical system, searched on a calibration run of `cal`.
McEntry ls_entry(const EvaluationConfig& cfg, std::size_t ic, const Scenario& cal,
                 const sim::MoaoSimulator& simulator, int threads, nlohmann::json& extra,
                 const Log& log) {
  const std::string& name = cfg.cases[ic].name;
  log(name + ": LS search on " + std::to_string(cfg.ls->calibration_frames) +
      " calibration frames of " + cal.name);
  const SampleMatrix s =
      simulate_samples(cal, cfg.ls->calibration_frames, cfg.seed + kLsSeedOffset + ic, threads);
  const recon::LsSearchResult r =
      recon::search_ls(simulator.pupil(), simulator.zernike(), cal.sim.asterism.guide_stars,
                       cal.sim.asterism.target, cfg.ls->search, s.slopes, s.zernikes);
  nlohmann::json rec = {{"chosen", recon::describe(r.best)},
                        {"calibrated_on", cal.name},
                        {"calibration_frames", cfg.ls->calibration_frames},
                        {"trials", nlohmann::json::array()}};
  for (const auto& t : r.trials)
    rec["trials"].push_back({{"config", recon::describe(t.config)}, {"rms_error_nm", t.rms_error_nm}});
  log(name + ": LS chose " + rec["chosen"].get<std::string>());
  extra["ls_search"] = rec;
  return {"ls", std::make_shared<recon::LinearReconstructor>(recon::ls_estimator(r.model))};
}

/// L+A learned on a calibration run of `cal` (la, its convergence entries la_<n>, la_noisy).
std::vector<McEntry> la_entries(const EvaluationConfig& cfg, std::size_t ic, const Scenario& cal,
                                int threads, nlohmann::json& extra, const Log& log) {
  using Learn = LearnApplyConfig::Learn;
  std::vector<McEntry> out;
  auto learn = [&](const std::string& entry, bool noiseless) {
    Scenario s = cal;
    if (noiseless) s.sim.wfs.noise = false;
    long frames = cfg.la->learn_frames;
    for (long n : cfg.la->convergence_frames) frames = std::max(frames, n);
    log(cfg.cases[ic].name + ": learning " + entry + " on " +
        std::to_string(cfg.la->learn_frames) + (noiseless ? " noiseless" : "") + " frames of " +
        cal.name);
    const SampleMatrix m = simulate_samples(s, frames, cfg.seed + kLearnSeedOffset + ic, threads);
    auto learned = [&](long n) {
      return std::make_shared<recon::LinearReconstructor>(recon::LinearEstimator::learn(
          m.slopes.leftCols(n), m.zernikes.leftCols(n), cfg.la->regularisation));
    };
    out.push_back({entry, learned(cfg.la->learn_frames)});
    if (entry == "la")  // the convergence study: nested subsets of the same run
      for (long n : cfg.la->convergence_frames) out.push_back({"la_" + std::to_string(n), learned(n)});
  };
  learn("la", cfg.la->learn != Learn::kCase);
  if (cfg.la->learn == Learn::kBoth) learn("la_noisy", false);
  extra["la"] = {{"learn_frames", cfg.la->learn_frames},
                 {"regularisation", cfg.la->regularisation},
                 {"calibrated_on", cal.name}};
  return out;
}

/// The case's progress (carmen/host/progress.h): frames done of the test frames.
std::function<void(long, long)> progress_line(const std::string& name, bool on) {
  if (!on) return {};
  auto bar = std::make_shared<std::unique_ptr<ProgressBar>>();
  return [name, bar](long done, long total) {
    if (!*bar)
      *bar =
          std::make_unique<ProgressBar>("evaluate " + name, "frames", total, progress_style(false));
    (*bar)->update(done);
    if (done == total) (*bar)->finish();
  };
}

/// One case: its calibrated reconstructors, then every entry on the same test frames.
/// `system`: the optical system every case must share (slopes, modes of the first case).
CaseResult run_case(const EvaluationConfig& cfg, std::size_t ic, const SharedEntries& shared,
                    const std::pair<int, int>& system, const FrameRange& range, int threads,
                    bool progress, const Log& log) {
  const EvaluationConfig::Case& c = cfg.cases[ic];
  CaseResult r;
  r.name = c.name;
  McOptions o;
  o.frames = cfg.frames;
  o.first = range.first;
  o.count = range.count;
  o.seed = cfg.seed;
  o.threads = threads;
  o.keep_frame_errors = shared.hardware || !cfg.paired.empty() || !cfg.paired_across.empty();
  o.progress = progress_line(c.name, progress);
  const MonteCarlo mc(c.scenario, o);
  if (mc.nslopes() != system.first || mc.nmodes() != system.second)
    throw ConfigError(c.scenario.source + ": all cases must share the optical system");
  const Scenario& cal = c.calibrate_on ? *c.calibrate_on : c.scenario;
  std::vector<McEntry> entries = {{"uncorrected", nullptr}, {"ideal", nullptr}};
  if (cfg.ls) entries.push_back(ls_entry(cfg, ic, cal, mc.simulator(), threads, r.extra, log));
  if (cfg.la)
    for (McEntry& e : la_entries(cfg, ic, cal, threads, r.extra, log)) entries.push_back(e);
  entries.insert(entries.end(), shared.entries.begin(), shared.entries.end());
  std::vector<std::string> names;
  for (const McEntry& e : entries) names.push_back(e.name);
  if (names != entry_names(cfg))
    throw std::logic_error("evaluate: the entries built differ from entry_names()");
  // The hardware's Zernikes against the integer reference's, frame by frame.
  std::size_t fixed = entries.size();
  std::vector<std::size_t> others;
  for (std::size_t e = 0; e < entries.size(); ++e)
    for (const HardwareEntry& h : cfg.hardware) {
      if (entries[e].name != h.name()) continue;
      if (h.kind == BackendKind::kFixed)
        fixed = e;
      else
        others.push_back(e);
    }
  r.mc = mc.run(entries, [&](long, const std::vector<Eigen::MatrixXf>& est) {
    if (fixed == entries.size()) return;
    for (std::size_t e : others) {
      long& n = r.differing[entries[e].name];
      for (Eigen::Index k = 0; k < est[e].cols(); ++k) n += est[e].col(k) != est[fixed].col(k);
    }
  });
  r.extra["scenario"] = c.scenario.source;
  r.extra["atmosphere"] = to_json(c.scenario)["atmosphere"];  // what the case ran, resolved
  log(c.name + ": " + std::to_string(range.count) + " test frames done");
  return r;
}

/// Pools the named cases' frames (an observation through changing profiles, the
/// reconstructors reconfigured per case as each case was).
CaseResult pooled(const EvaluationConfig& cfg, const EvaluationConfig::Combined& comb,
                  const std::vector<CaseResult>& done) {
  CaseResult p;
  p.name = comb.name;
  p.extra = {{"pooled", comb.cases}};
  for (const std::string& nm : comb.cases) {
    const CaseResult& part =
        *std::find_if(done.begin(), done.end(), [&](const CaseResult& d) { return d.name == nm; });
    if (p.mc.order.empty()) {
      p.mc = part.mc;
      p.differing = part.differing;
      continue;
    }
    if (part.mc.pixel_scale_arcsec != p.mc.pixel_scale_arcsec || part.mc.order != p.mc.order)
      throw ConfigError(cfg.source + ": combined '" + comb.name +
                        "': its cases image the PSF differently or run other reconstructors");
    for (std::size_t e = 0; e < p.mc.sums.size(); ++e) p.mc.sums[e].merge(part.mc.sums[e]);
    for (const auto& [name, n] : part.differing) p.differing[name] += n;
  }
  return p;
}

/// One reconstructor's metrics on one case; writes its long-exposure PSF as FITS into `dir`.
nlohmann::json metrics(const CaseResult& r, std::size_t e, const EvaluationConfig& cfg,
                       const fs::path& dir) {
  const McSums& s = r.mc.sums[e];
  const std::string& recon = r.mc.order[e];
  const Wfe w = wfe(s);
  const sim::Map2D psf = s.psf_sum / static_cast<double>(s.psf_frames);
  const sim::PsfMetrics pm = sim::measure_psf(psf, r.mc.pixel_scale_arcsec);
  const std::string fits = "psf_" + r.name + "_" + recon + ".fits";
  write_fits((dir / fits).string(), psf,
             {{"CASE", std::string(r.name), "atmosphere case"},
              {"RECON", std::string(recon), "reconstructor"},
              {"FRAMES", static_cast<long long>(s.psf_frames),
               "frames averaged (long exposure)"},
              {"SEED", static_cast<long long>(cfg.seed), "seed of the test frames"},
              {"WAVELEN", r.mc.wavelength_nm, "wavelength [nm]"},
              {"PIXSCALE", r.mc.pixel_scale_arcsec, "pixel scale [arcsec]"},
              {"STREHL", pm.strehl, "peak / diffraction-limited peak"},
              {"WFE_NM", w.nm, "residual WFE [nm rms]"}});
  return {{"wfe_nm", w.nm},
          {"wfe_err_nm", w.err_nm},
          {"strehl", pm.strehl},
          {"fwhm_arcsec", pm.fwhm_arcsec},
          {"e50d_arcsec", pm.e50d_arcsec},
          {"mode_var_nm2", to_vector(s.mode_sum / static_cast<double>(s.frames))},
          {"radial_profile",
           {{"radius_arcsec", to_vector(pm.radius_arcsec)}, {"value", to_vector(pm.profile)}}},
          {"psf_fits", fits}};
}

/// The hardware entries against the float CARMEN on the same frames, and against the integer
/// reference bit for bit.
nlohmann::json paired(const CaseResult& r, const EvaluationConfig& cfg) {
  nlohmann::json j = nlohmann::json::object();
  for (const HardwareEntry& h : cfg.hardware) {
    const std::string name = h.name();
    nlohmann::json p;
    if (!cfg.carmen_weights.empty()) {
      const Wfe d = paired_difference(r.mc.at(name), r.mc.at("carmen"));
      p["against"] = "carmen";
      p["wfe_delta_nm"] = d.nm;
      p["wfe_delta_err_nm"] = d.err_nm;
    }
    if (const auto it = r.differing.find(name); it != r.differing.end())
      p["frames_differing_from_carmen_fixed"] = it->second;
    j[name] = p;
  }
  return j;
}

/// Per reference entry R of `paired`: every other entry's WFE minus R's on the same frames,
/// with the paired error.
nlohmann::json paired_references(const CaseResult& r, const EvaluationConfig& cfg) {
  nlohmann::json j = nlohmann::json::object();
  for (const std::string& ref : cfg.paired) {
    nlohmann::json& to = j[ref];
    to = nlohmann::json::object();
    for (const std::string& name : r.mc.order) {
      if (name == ref) continue;
      const Wfe d = paired_difference(r.mc.at(name), r.mc.at(ref));
      to[name] = {{"wfe_delta_nm", d.nm}, {"wfe_delta_err_nm", d.err_nm}};
    }
  }
  return j;
}

/// paired_across: one case's entry against another's, on the test frames both cases share.
nlohmann::json paired_across(const EvaluationConfig& cfg, const std::vector<CaseResult>& done) {
  auto find = [&](const std::string& name) -> const CaseResult& {
    return *std::find_if(done.begin(), done.end(),
                         [&](const CaseResult& d) { return d.name == name; });
  };
  nlohmann::json out = nlohmann::json::array();
  for (const EvaluationConfig::CrossPair& p : cfg.paired_across) {
    const CaseResult& a = find(p.case_a);
    const CaseResult& b = find(p.case_b);
    // The same truth, frame by frame: what the pairing rests on.
    if (a.mc.at("uncorrected").frame_e2 != b.mc.at("uncorrected").frame_e2)
      throw ConfigError(cfg.source + ": paired_across '" + p.name + "': cases '" + p.case_a +
                        "' and '" + p.case_b + "' do not share their test frames");
    const McSums& sa = a.mc.at(p.entry_a);
    const McSums& sb = b.mc.at(p.entry_b);
    const Wfe d = paired_difference(sa, sb);
    out.push_back(
        {{"name", p.name},
         {"a", {{"case", p.case_a}, {"reconstructor", p.entry_a}, {"wfe_nm", wfe(sa).nm}}},
         {"b", {{"case", p.case_b}, {"reconstructor", p.entry_b}, {"wfe_nm", wfe(sb).nm}}},
         {"wfe_delta_nm", d.nm},
         {"wfe_delta_err_nm", d.err_nm}});
  }
  return out;
}

nlohmann::json results_json(const EvaluationConfig& cfg, const std::vector<CaseResult>& done,
                            const std::string& revision, const fs::path& dir) {
  nlohmann::json results;
  results["name"] = cfg.name;
  results["config"] = cfg.source;
  results["seed"] = cfg.seed;
  results["source_revision"] = revision;
  results["units"] = {{"wfe", "nm rms over the pupil, piston removed, incl. fitting error"},
                      {"psf", "long exposure at the scenario's psf.wavelength_nm"}};
  results["cases"] = nlohmann::json::array();
  for (const CaseResult& r : done) {
    nlohmann::json c = {{"name", r.name}, {"frames", r.mc.sums.front().frames}};
    for (const auto& [k, v] : r.extra.items()) c[k] = v;
    c["order"] = r.mc.order;
    c["reconstructors"] = nlohmann::json::object();
    for (std::size_t e = 0; e < r.mc.order.size(); ++e)
      c["reconstructors"][r.mc.order[e]] = metrics(r, e, cfg, dir);
    const nlohmann::json p = paired(r, cfg);
    if (!p.empty()) c["hardware"] = p;
    if (!cfg.paired.empty()) c["paired"] = paired_references(r, cfg);
    results["cases"].push_back(c);
  }
  if (!cfg.paired_across.empty()) results["paired_across"] = paired_across(cfg, done);
  return results;
}

std::string results_csv(const nlohmann::json& results) {
  std::string csv = "case,reconstructor,frames,wfe_nm,wfe_err_nm,strehl,fwhm_arcsec,e50d_arcsec\n";
  for (const auto& c : results["cases"])
    for (const auto& name : c["order"]) {
      const auto& m = c["reconstructors"][name.get<std::string>()];
      csv += c["name"].get<std::string>() + "," + name.get<std::string>() + "," +
             std::to_string(c["frames"].get<long>()) + "," + fmt(m["wfe_nm"].get<double>(), 2) + "," +
             fmt(m["wfe_err_nm"].get<double>(), 2) + "," + fmt(m["strehl"].get<double>(), 4) + "," +
             fmt(m["fwhm_arcsec"].get<double>(), 4) + "," + fmt(m["e50d_arcsec"].get<double>(), 4) + "\n";
    }
  return csv;
}

/// A case's paired differences (results.json's `paired`), a table per reference entry.
std::string paired_markdown(const nlohmann::json& c) {
  std::string md;
  for (const auto& [ref, entries] : c["paired"].items()) {
    md += "\n| reconstructor | WFE - " + ref + " (nm), paired |\n| --- | --- |\n";
    for (const auto& name : c["order"]) {
      if (!entries.contains(name.get<std::string>())) continue;
      const auto& d = entries[name.get<std::string>()];
      md += "| " + name.get<std::string>() + " | " + fmt(d["wfe_delta_nm"].get<double>(), 2) +
            " +- " + fmt(d["wfe_delta_err_nm"].get<double>(), 2) + " |\n";
    }
  }
  return md;
}

std::string paired_across_markdown(const nlohmann::json& results) {
  std::string md =
      "\n## Paired across cases\n\n| pair | a | b | WFE a - WFE b (nm), paired |\n"
      "| --- | --- | --- | --- |\n";
  for (const auto& p : results["paired_across"]) {
    auto side = [](const nlohmann::json& s) {
      return s["case"].get<std::string>() + " " + s["reconstructor"].get<std::string>() + " (" +
             fmt(s["wfe_nm"].get<double>(), 1) + ")";
    };
    md += "| " + p["name"].get<std::string>() + " | " + side(p["a"]) + " | " + side(p["b"]) +
          " | " + fmt(p["wfe_delta_nm"].get<double>(), 2) + " +- " +
          fmt(p["wfe_delta_err_nm"].get<double>(), 2) + " |\n";
  }
  return md;
}

std::string results_markdown(const nlohmann::json& results, const EvaluationConfig& cfg) {
  std::string md = "# " + cfg.name + "\n\nGenerated by `carmen evaluate --config " + cfg.source +
                   "` (" + std::to_string(cfg.frames) + " test frames per case, seed " +
                   std::to_string(cfg.seed) + ").\n";
  for (const auto& c : results["cases"]) {
    md += "\n## " + c["name"].get<std::string>() + " (" + std::to_string(c["frames"].get<long>()) +
          " frames)\n\n| reconstructor | WFE (nm) | Strehl | FWHM (\") | E50d (\") |\n"
          "| --- | --- | --- | --- | --- |\n";
    for (const auto& name : c["order"]) {
      const auto& m = c["reconstructors"][name.get<std::string>()];
      md += "| " + name.get<std::string>() + " | " + fmt(m["wfe_nm"].get<double>(), 1) + " +- " +
            fmt(m["wfe_err_nm"].get<double>(), 1) + " | " + fmt(m["strehl"].get<double>(), 3) + " | " +
            fmt(m["fwhm_arcsec"].get<double>(), 3) + " | " + fmt(m["e50d_arcsec"].get<double>(), 3) + " |\n";
    }
    if (c.contains("paired")) md += paired_markdown(c);
    if (!c.contains("hardware")) continue;
    md += "\n| hardware | WFE - carmen (nm) | frames differing from carmen_fixed |\n"
          "| --- | --- | --- |\n";
    for (const auto& [name, p] : c["hardware"].items())
      md += "| " + name + " | " +
            (p.contains("wfe_delta_nm")
                 ? fmt(p["wfe_delta_nm"].get<double>(), 3) + " +- " + fmt(p["wfe_delta_err_nm"].get<double>(), 3)
                 : std::string("-")) +
            " | " +
            (p.contains("frames_differing_from_carmen_fixed")
                 ? std::to_string(p["frames_differing_from_carmen_fixed"].get<long>())
                 : std::string("-")) +
            " |\n";
  }
  if (results.contains("paired_across")) md += paired_across_markdown(results);
  return md;
}

/// The options applied to the configuration: --frames, --seed, --weights, --net, --hardware.
/// Every file the evaluation reads, with the flag or key that named it.
std::vector<InputPath> evaluation_inputs(const EvaluateOptions& opt, const EvaluationConfig& cfg) {
  std::vector<InputPath> in = {
      {"--config", opt.config},
      {"--weights", opt.weights},
      {"--net", opt.net},
      {cfg.source + ": reconstructors.carmen.weights", cfg.carmen_weights}};
  for (const auto& net : cfg.networks)
    in.push_back(
        {cfg.source + ": reconstructors.networks (" + net.entry + ").weights", net.weights});
  for (const HardwareEntry& h : cfg.hardware)
    in.push_back({cfg.source + ": reconstructors.carmen_" + to_string(h.kind) + ".net", h.net});
  for (const LinearPriorConfig& p : cfg.linear_priors)
    in.push_back({cfg.source + ": " + p.key + (p.training ? ".training" : ".dataset"), p.source()});
  for (const auto& c : cfg.cases) {
    in.push_back({cfg.source + ": cases (" + c.name + ")", c.scenario.source});
    if (c.calibrate_on)
      in.push_back({cfg.source + ": cases (" + c.name + ").calibrate_on", c.calibrate_on->source});
  }
  return in;
}

/// --network and --linear-prior: NAME=FILE entries added to the file's; --paired references.
void add_entries(const EvaluateOptions& opt, EvaluationConfig& cfg) {
  auto split = [](const std::string& spec, const char* flag) {
    const std::size_t eq = spec.find('=');
    const std::string name = spec.substr(0, eq);
    if (eq == std::string::npos || eq + 1 == spec.size() || !is_entry_name(name))
      throw ConfigError(std::string(flag) + " '" + spec +
                        "': expected NAME=FILE, NAME of letters, digits and _ + - only");
    return std::make_pair(name, spec.substr(eq + 1));
  };
  for (const std::string& spec : opt.networks) {
    const auto [name, file] = split(spec, "--network");
    cfg.networks.push_back({"net_" + name, file, "--network " + name});
  }
  for (const std::string& spec : opt.linear_priors) {
    const auto [name, file] = split(spec, "--linear-prior");
    LinearPriorConfig p;
    p.entry = "linear_prior_" + name;
    p.key = "--linear-prior " + name;
    p.dataset = file;
    cfg.linear_priors.push_back(p);
  }
  for (const std::string& ref : opt.paired)
    if (std::find(cfg.paired.begin(), cfg.paired.end(), ref) == cfg.paired.end())
      cfg.paired.push_back(ref);
}

/// Every paired reference names an entry, no two entries share a name and no two PSF files
/// would.
void check_entry_names(const EvaluationConfig& cfg) {
  const std::vector<std::string> names = entry_names(cfg);
  for (std::size_t i = 0; i < names.size(); ++i)
    if (std::find(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(i), names[i]) !=
        names.begin() + static_cast<std::ptrdiff_t>(i))
      throw ConfigError(cfg.source + ": two reconstructors are named '" + names[i] +
                        "' (the file's and a --network or --linear-prior?)");
  // Every case's PSF of every entry is a file psf_<case>_<entry>.fits: no two may collide.
  std::map<std::string, std::string> files;
  std::vector<std::string> cases;
  for (const auto& c : cfg.cases) cases.push_back(c.name);
  for (const auto& c : cfg.combined) cases.push_back(c.name);
  for (const std::string& c : cases)
    for (const std::string& e : names) {
      const auto [it, fresh] = files.emplace(c + "_" + e, c + " " + e);
      if (!fresh)
        throw ConfigError(cfg.source + ": case " + c + "'s " + e + " and case " + it->second +
                          " would both write psf_" + it->first + ".fits: rename a case or entry");
    }
  auto check = [&](const std::string& key, const std::string& ref) {
    if (std::find(names.begin(), names.end(), ref) != names.end()) return;
    std::string known;
    for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
    throw ConfigError(cfg.source + ": " + key + ": '" + ref +
                      "' is none of this evaluation's reconstructors (" + known + ")");
  };
  for (const std::string& ref : cfg.paired) check("paired", ref);
  for (const auto& p : cfg.paired_across) {
    check("paired_across (" + p.name + ").a", p.entry_a);
    check("paired_across (" + p.name + ").b", p.entry_b);
  }
}

EvaluationConfig configure(const EvaluateOptions& opt) {
  EvaluationConfig cfg = load_evaluation(opt.config);
  add_entries(opt, cfg);
  if (opt.frames) cfg.frames = *opt.frames;
  if (opt.seed) cfg.seed = *opt.seed;
  if (!opt.weights.empty()) cfg.carmen_weights = opt.weights;
  if (cfg.frames < 10 || cfg.frames > kMaxFrames)
    throw ConfigError("--frames must be in [10, " + std::to_string(kMaxFrames) + "]");
  if (!opt.hardware.empty() && opt.net.empty())
    throw ConfigError("--hardware needs --net DIR: the network to run");
  for (BackendKind k : opt.hardware) {
    if (k == BackendKind::kFloat)
      throw ConfigError("--hardware: float is the carmen entry (--weights), not hardware");
    // An entry the file has keeps its settings (threads, weight RAM); --net replaces its DIR.
    if (std::none_of(cfg.hardware.begin(), cfg.hardware.end(),
                     [&](const HardwareEntry& h) { return h.kind == k; })) {
      HardwareEntry h;
      h.kind = k;
      cfg.hardware.push_back(h);
    }
  }
  if (!opt.net.empty() && cfg.hardware.empty())
    throw ConfigError("--net: " + cfg.source +
                      " has no hardware entry to run it: give --hardware fixed,rtl");
  if (!opt.net.empty())
    for (HardwareEntry& h : cfg.hardware) h.net = opt.net;
  std::sort(cfg.hardware.begin(), cfg.hardware.end(),
            [](const HardwareEntry& a, const HardwareEntry& b) { return a.kind < b.kind; });
  std::error_code ec;
  if (!cfg.carmen_weights.empty() && !fs::exists(cfg.carmen_weights, ec))
    throw ConfigError(cfg.source + ": reconstructors.carmen.weights: " + cfg.carmen_weights +
                      " does not exist: train it first (carmen train --data TRAINING.ds --out " +
                      cfg.carmen_weights + ", or scripts/reproduce_paper.sh), or give --weights");
  for (const auto& net : cfg.networks)
    if (!fs::exists(net.weights, ec))
      throw ConfigError(cfg.source + ": " + net.key + ": " + net.weights +
                        " does not exist: train it first (carmen train)");
  for (const LinearPriorConfig& p : cfg.linear_priors)
    if (!p.training && !fs::exists(p.dataset, ec))
      throw ConfigError(cfg.source + ": " + p.key + ": dataset " + p.dataset +
                        " does not exist (carmen simulate writes one)");
  check_entry_names(cfg);
  check_paths(evaluation_inputs(opt, cfg), {{"--out", opt.out_dir, OutputPath::Kind::kDirectory,
                                             opt.shard ? kShardMarker : kResultsFile}});
  return cfg;
}

/// Everything a shard's numbers depend on, hashed: the evaluation file, the resolved
/// scenarios, the frames and seed, the training scenario and the bytes of the weights and
/// networks read.
std::string evaluation_hash(const EvaluationConfig& cfg) {
  nlohmann::json id;
  id["file"] = file_hash(cfg.source);
  id["frames"] = cfg.frames;
  id["seed"] = cfg.seed;
  id["cases"] = nlohmann::json::array();
  for (const auto& c : cfg.cases)
    id["cases"].push_back({c.name, to_json(c.scenario),
                           c.calibrate_on ? to_json(*c.calibrate_on) : nlohmann::json()});
  for (const LinearPriorConfig& p : cfg.linear_priors)
    id["linear"].push_back(
        {p.entry, p.training ? to_json(*p.training) : nlohmann::json(file_hash(p.dataset)),
         p.frames_per_case, p.seed.value_or(cfg.seed + kTrainingSeedOffset), p.regularisation});
  if (!cfg.carmen_weights.empty()) id["carmen"] = file_hash(cfg.carmen_weights);
  for (const auto& net : cfg.networks)
    id["networks"].push_back({net.entry, file_hash(net.weights)});
  for (const HardwareEntry& h : cfg.hardware)
    id["hardware"].push_back(
        {h.name(), file_hash((fs::path(h.net) / quant::kManifestFile).string())});
  return fnv1a_hex(id.dump());
}

/// What the reports need of the configuration, recorded by every shard for the merge.
nlohmann::json report_record(const EvaluationConfig& cfg) {
  nlohmann::json r = {{"name", cfg.name},
                      {"config", cfg.source},
                      {"seed", cfg.seed},
                      {"frames", cfg.frames},
                      {"carmen", !cfg.carmen_weights.empty()},
                      {"paired", cfg.paired},
                      {"paired_across", nlohmann::json::array()},
                      {"hardware", nlohmann::json::array()},
                      {"combined", nlohmann::json::array()}};
  for (const HardwareEntry& h : cfg.hardware) r["hardware"].push_back(to_string(h.kind));
  for (const auto& c : cfg.combined)
    r["combined"].push_back({{"name", c.name}, {"cases", c.cases}});
  for (const auto& p : cfg.paired_across)
    r["paired_across"].push_back({p.name, p.case_a, p.entry_a, p.case_b, p.entry_b});
  return r;
}

EvaluationConfig report_config(const nlohmann::json& r) {
  EvaluationConfig cfg;
  cfg.name = r.at("name").get<std::string>();
  cfg.source = r.at("config").get<std::string>();
  cfg.seed = r.at("seed").get<std::uint64_t>();
  cfg.frames = r.at("frames").get<long>();
  if (r.at("carmen").get<bool>()) cfg.carmen_weights = "(the shards' carmen)";
  cfg.paired = r.at("paired").get<std::vector<std::string>>();
  for (const auto& p : r.at("paired_across"))
    cfg.paired_across.push_back({p.at(0), p.at(1), p.at(2), p.at(3), p.at(4)});
  for (const auto& k : r.at("hardware")) {
    HardwareEntry h;
    h.kind = parse_backends(k.get<std::string>(), "report.hardware").front();
    cfg.hardware.push_back(h);
  }
  for (const auto& c : r.at("combined"))
    cfg.combined.push_back(
        {c.at("name").get<std::string>(), c.at("cases").get<std::vector<std::string>>()});
  return cfg;
}

std::string sums_key(std::size_t ic, const std::string& entry) {
  return "case" + std::to_string(ic) + "." + entry;
}

/// A shard's cases: per entry the exact sums (and frame errors) in shard.bin, the rest in
/// shard.json.
nlohmann::json write_shard(const EvaluationConfig& cfg, const std::vector<CaseResult>& done,
                           const ShardInfo& info, const std::string& out_dir) {
  nlohmann::json rec = {{"report", report_record(cfg)}, {"cases", nlohmann::json::array()}};
  ShardArrays arrays;
  for (std::size_t ic = 0; ic < done.size(); ++ic) {
    const CaseResult& r = done[ic];
    nlohmann::json c = {{"name", r.name},
                        {"extra", r.extra},
                        {"order", r.mc.order},
                        {"pixel_scale_arcsec", r.mc.pixel_scale_arcsec},
                        {"wavelength_nm", r.mc.wavelength_nm},
                        {"differing", r.differing},
                        {"entries", nlohmann::json::array()}};
    for (std::size_t e = 0; e < r.mc.sums.size(); ++e) {
      const McSums& s = r.mc.sums[e];
      c["entries"].push_back({{"frames", s.frames},
                              {"psf_frames", s.psf_frames},
                              {"psf_size", s.exact.psf_size},
                              {"modes", s.exact.mode.size()},
                              {"frame_errors", s.frame_e2.size()}});
      ExactSums scalars = {s.exact.var, s.exact.var2};
      scalars.insert(scalars.end(), s.exact.mode.begin(), s.exact.mode.end());
      const std::string key = sums_key(ic, r.mc.order[e]);
      arrays.add(key + ".sums", to_limbs(scalars));
      arrays.add(key + ".psf", to_limbs(s.exact.psf));
      arrays.add(key + ".frame_e2", s.frame_e2);
    }
    rec["cases"].push_back(c);
  }
  return write_shard_dir(out_dir, rec, info, arrays);
}

/// Case ic of a shard as its run left it.
CaseResult read_case(const ShardDir& d, std::size_t ic) {
  try {
    const nlohmann::json& c = d.record.at("cases").at(ic);
    CaseResult r;
    r.name = c.at("name").get<std::string>();
    r.extra = c.at("extra");
    r.mc.order = c.at("order").get<std::vector<std::string>>();
    r.mc.pixel_scale_arcsec = c.at("pixel_scale_arcsec").get<double>();
    r.mc.wavelength_nm = c.at("wavelength_nm").get<double>();
    r.differing = c.at("differing").get<std::map<std::string, long>>();
    for (std::size_t e = 0; e < r.mc.order.size(); ++e) {
      const nlohmann::json& en = c.at("entries").at(e);
      McSums s;
      s.frames = en.at("frames").get<long>();
      s.psf_frames = en.at("psf_frames").get<long>();
      s.exact.psf_size = en.at("psf_size").get<int>();
      const auto nm = en.at("modes").get<std::size_t>();
      const auto npsf = static_cast<std::size_t>(s.exact.psf_size) * s.exact.psf_size;
      const std::string key = sums_key(ic, r.mc.order[e]);
      const ExactSums scalars = from_limbs(d.u64(key + ".sums", (2 + nm) * ExactSum::kLimbs));
      s.exact.var = scalars[0];
      s.exact.var2 = scalars[1];
      s.exact.mode.assign(scalars.begin() + 2, scalars.end());
      s.exact.psf = from_limbs(d.u64(key + ".psf", npsf * ExactSum::kLimbs));
      s.frame_e2 = d.f64(key + ".frame_e2", en.at("frame_errors").get<std::size_t>());
      s.round();
      r.mc.sums.push_back(std::move(s));
    }
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(d.dir + "/shard.json: cases[" + std::to_string(ic) + "]: " + e.what());
  }
}

/// The pooled cases, then every output: the same for one run and for merged shards.
nlohmann::json write_results(const EvaluationConfig& cfg, std::vector<CaseResult> done,
                             const std::string& revision, const std::string& out_dir,
                             const Plots& plots) {
  for (const auto& comb : cfg.combined) done.push_back(pooled(cfg, comb, done));
  recon::StagedDirectory staged(out_dir);
  const fs::path& dir = staged.path();
  const nlohmann::json results = results_json(cfg, done, revision, dir);
  recon::write_file_atomically(dir / kResultsFile, results.dump(1) + "\n");
  recon::write_file_atomically(dir / "results.csv", results_csv(results));
  recon::write_file_atomically(dir / "results.md", results_markdown(results, cfg));
  if (plots.make) make_plots("scripts/plot_results.py", dir.string(), plots.quiet);
  staged.commit();
  return results;
}

}  // namespace

nlohmann::json run_evaluate(const EvaluateOptions& opt) {
  const EvaluationConfig cfg = configure(opt);
  FrameRange range{0, cfg.frames};
  if (opt.shard) range = shard_range(*opt.shard, cfg.frames, "test frames per case");
  const int threads = detail::resolve_threads(opt.threads);
  const Log log = [&](const std::string& msg) {
    if (opt.progress) std::fprintf(stderr, "evaluate: %s\n", msg.c_str());
  };
  const sim::MoaoSimulator probe = make_simulator(cfg.cases.front().scenario);
  const SharedEntries shared = shared_entries(cfg, opt, probe, threads, log);
  std::vector<CaseResult> done;
  for (std::size_t ic = 0; ic < cfg.cases.size(); ++ic)
    done.push_back(run_case(cfg, ic, shared, {probe.nslopes(), probe.nmodes()}, range, threads,
                            opt.progress, log));
  // Everything is computed before anything is written: bad input leaves no output behind.
  if (opt.shard) {
    const ShardInfo info{"evaluate", *opt.shard, evaluation_hash(cfg), cfg.seed, source_revision(),
                         cfg.frames, range,      opt.command};
    return write_shard(cfg, done, info, opt.out_dir);
  }
  return write_results(cfg, std::move(done), source_revision(), opt.out_dir, opt.plots);
}

nlohmann::json merge_evaluate(const std::vector<ShardDir>& shards, const std::string& out_dir,
                              const Plots& plots) {
  const nlohmann::json& first = shards.front().record;
  EvaluationConfig cfg;
  try {
    cfg = report_config(first.at("report"));
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(shards.front().dir + "/shard.json: report: " + e.what());
  }
  std::vector<CaseResult> done;
  for (std::size_t ic = 0; ic < first.at("cases").size(); ++ic) {
    CaseResult r = read_case(shards.front(), ic);
    for (std::size_t k = 1; k < shards.size(); ++k) {
      const CaseResult part = read_case(shards[k], ic);
      if (part.extra != r.extra || part.mc.order != r.mc.order)
        throw std::runtime_error(shards[k].dir + ": case " + r.name +
                                 ": its calibration differs from shard 1's (not deterministic)");
      for (std::size_t e = 0; e < r.mc.sums.size(); ++e) r.mc.sums[e].merge(part.mc.sums[e]);
      for (const auto& [name, n] : part.differing) r.differing[name] += n;
    }
    done.push_back(std::move(r));
  }
  return write_results(cfg, std::move(done), shards.front().info.source_revision, out_dir, plots);
}

}  // namespace carmen::host
