// `carmen evaluate`'s configuration file (carmen/host/evaluate.h), read strictly: unknown keys,
// wrong types and unphysical values name the file and the key.
#include <algorithm>
#include <filesystem>
#include <regex>
#include <tuple>

#include "carmen/host/evaluate.h"
#include "carmen/quant/contract.h"
#include "text_format.h"
#include "yaml_section.h"

namespace carmen::host {

namespace fs = std::filesystem;

namespace {

using detail::Section;

/// Applies one `set` override to a scenario: the sweeps of the paper (r0, L0, photons).
void apply_override(Scenario& sc, const std::string& key, const YAML::Node& value, Section& where) {
  auto number = [&](const Bounds& b) {
    double v = 0.0;
    if (!detail::yaml_number(value, v) || !(v >= b.lo && v <= b.hi))
      where.fail(key,
                 "expected a number in [" + detail::fmt_g(b.lo) + ", " + detail::fmt_g(b.hi) + "]");
    return v;
  };
  auto& atm = sc.cases.at(0).atmosphere;
  auto& wfs = sc.sim.wfs;
  static const std::regex layer_altitude(R"(atmosphere\.layers\.([0-9]{1,4})\.altitude_m)");
  std::smatch layer;
  if (std::regex_match(key, layer, layer_altitude)) {
    const std::size_t i = std::stoul(layer[1].str());
    if (i >= atm.layers.size())
      where.fail(
          key, "the profile has " + std::to_string(atm.layers.size()) + " layers, numbered from 0");
    atm.layers[i].altitude_m = number(kAltitudeBounds);
  } else if (key == "atmosphere.r0_m") {
    atm.r0_m = number(kR0Bounds);
  } else if (key == "atmosphere.L0_m") {
    atm.L0_m = number(kL0Bounds);
  } else if (key == "wfs.diffractive.photons_per_subap") {
    wfs.diffractive.photons_per_subap = number(kPhotonsBounds);
  } else if (key == "wfs.diffractive.read_noise_e") {
    wfs.diffractive.read_noise_e = number(kReadNoiseBounds);
  } else if (key == "wfs.noise") {
    bool b = false;
    if (!detail::yaml_bool(value, b)) where.fail(key, "expected true or false");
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

/// The scenario's atmosphere case k as a one-case scenario (a profile of a prior, say).
Scenario one_case(const Scenario& sc, std::size_t k) {
  Scenario one = sc;
  one.cases = {sc.cases[k]};
  one.sweep.reset();  // the case's layers describe it now, not the sweep or prior it came from
  one.prior.reset();
  return one;
}

Scenario load_single_case(const std::string& path, Section& where, const std::string& key) {
  Scenario sc = load_scenario(path);
  if (sc.cases.size() != 1)
    where.fail(key, path + " holds " + std::to_string(sc.cases.size()) +
                        " atmosphere cases; an evaluation case needs exactly one (or each_case: "
                        "true, one evaluation case per atmosphere case)");
  return sc;
}

/// The case's name becomes part of file names (psf_<case>_<reconstructor>.fits): no path in it.
void check_case_name(const std::string& name, Section& top, const std::string& key) {
  static const std::regex safe("[A-Za-z0-9_+=-][A-Za-z0-9._+=-]*");
  if (!std::regex_match(name, safe))
    top.fail(key,
             "case name '" + name +
                 "': letters, digits and . _ + = - only, not starting with '.' (it names files)");
}

/// One `cases` item: a scenario file, or a mapping {scenario, name, set, calibrate_on,
/// each_case}; each_case: true gives one case per atmosphere case, named <name>.<case>.
std::vector<EvaluationConfig::Case> read_case(const YAML::Node& node, const std::string& path,
                                              const std::string& key, const std::string& base,
                                              Section& top) {
  auto resolve = [&](const std::string& p) { return (fs::path(base) / p).string(); };
  std::vector<EvaluationConfig::Case> out;
  if (node.IsScalar()) {
    EvaluationConfig::Case c;
    c.scenario = one_case(load_single_case(resolve(node.Scalar()), top, key), 0);
    c.name = c.scenario.name;
    out.push_back(std::move(c));
  } else {
    Section cs(node, path, key, base);
    cs.keys({"scenario", "name", "set", "calibrate_on", "each_case"});
    const std::string file = resolve(cs.string("scenario", ""));
    const bool each = cs.boolean("each_case", false);
    const Scenario sc = each ? load_scenario(file) : load_single_case(file, cs, "scenario");
    const std::string name = cs.string("name", sc.name);
    std::optional<Scenario> cal;
    if (cs.has("calibrate_on"))
      cal = load_single_case(resolve(cs.string("calibrate_on", "")), cs, "calibrate_on");
    for (std::size_t k = 0; k < sc.cases.size(); ++k) {
      EvaluationConfig::Case c;
      c.scenario = one_case(sc, k);
      c.name = each ? name + "." + sc.cases[k].name : name;
      c.calibrate_on = cal;
      if (cs.has("set")) {
        const YAML::Node set = cs.raw("set");
        if (!set.IsMap()) cs.fail("set", "expected a mapping of key: value");
        Section ss(set, path, key + ".set", base);
        for (const auto& kv : set) {
          const std::string k2 = kv.first.Scalar();
          apply_override(c.scenario, k2, ss.raw(k2), ss);
        }
      }
      out.push_back(std::move(c));
    }
    cs.finish();
  }
  for (EvaluationConfig::Case& c : out) {
    check_case_name(c.name, top, key);
    c.scenario.name = c.name;
  }
  return out;
}

void read_cases(Section& top, const std::string& path, const std::string& base,
                EvaluationConfig& cfg) {
  const YAML::Node cases = top.raw("cases");
  if (!cases.IsSequence() || cases.size() == 0)
    top.fail("cases", "expected a non-empty list of scenario files");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string key = "cases[" + std::to_string(i) + "]";
    for (EvaluationConfig::Case& c : read_case(cases[i], path, key, base, top)) {
      for (const auto& other : cfg.cases)
        if (other.name == c.name) top.fail(key, "duplicate case name '" + c.name + "'");
      cfg.cases.push_back(std::move(c));
    }
  }
}

void read_combined(Section& top, const std::string& path, const std::string& base,
                   EvaluationConfig& cfg) {
  if (!top.has("combined")) return;
  const YAML::Node list = top.raw("combined");
  if (!list.IsSequence()) top.fail("combined", "expected a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    Section cs(list[i], path, "combined[" + std::to_string(i) + "]", base);
    cs.keys({"name", "cases"});
    EvaluationConfig::Combined comb;
    comb.name = cs.string("name", "");
    if (comb.name.empty()) cs.fail("name", "missing required key");
    const YAML::Node names = cs.raw("cases");
    if (!names.IsSequence() || names.size() < 2) cs.fail("cases", "expected 2 or more names");
    for (const auto& n : names) {
      if (!n.IsScalar()) cs.fail("cases", "expected case names");
      const std::string nm = n.Scalar();
      bool found = false;
      for (const auto& c : cfg.cases) found = found || c.name == nm;
      if (!found) cs.fail("cases", "no case named '" + nm + "'");
      comb.cases.push_back(nm);
    }
    cs.finish();
    cfg.combined.push_back(comb);
  }
}

LearnApplyConfig read_la(Section& r) {
  Section s = r.child("la");
  s.keys({"learn_frames", "regularisation", "learn", "convergence_frames"});
  LearnApplyConfig la;
  la.learn_frames = s.integer_in("learn_frames", la.learn_frames, 10, kMaxCalibrationFrames);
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
      if (!detail::yaml_integer(v, n) || n < 10)
        s.fail("convergence_frames", "frame counts must be integers >= 10");
      la.convergence_frames.push_back(n);
    }
  }
  s.finish();
  return la;
}

LsEvalConfig read_ls(Section& r) {
  Section s = r.child("ls");
  s.keys({"calibration_frames", "altitude_sets", "pitches_m", "conditionings", "inversion"});
  LsEvalConfig ls;
  ls.calibration_frames =
      s.integer_in("calibration_frames", ls.calibration_frames, 10, kMaxCalibrationFrames);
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
        if (!detail::yaml_number(h, x) || x < 0.0)
          s.fail("altitude_sets", "altitudes must be numbers >= 0 (m)");
        v.push_back(x);
      }
      ls.search.altitude_sets.push_back(v);
    }
  }
  auto numbers = [&](const char* key, std::vector<double>& out, const Bounds& b) {
    if (!s.has(key)) return;
    const YAML::Node list = s.raw(key);
    out.clear();
    if (!list.IsSequence() || list.size() == 0 || list.size() > 64)
      s.fail(key, "expected a list of 1 to 64 values");
    for (const auto& v : list) {
      double x = 0.0;
      if (!detail::yaml_number(v, x) || !(x >= b.lo && x <= b.hi))
        s.fail(key, "values must be numbers in [" + detail::fmt_g(b.lo) + ", " +
                        detail::fmt_g(b.hi) + "]");
      out.push_back(x);
    }
  };
  // A virtual DM's pitch: a centimetre (some 400 actuators across CANARY) to 10 m.
  numbers("pitches_m", ls.search.pitches_m, {0.01, 10.0});
  numbers("conditionings", ls.search.conditionings, {1e-300, 1e300});
  const std::string inv = s.string("inversion", "tikhonov");
  if (inv == "tikhonov")
    ls.search.inversion = recon::Inversion::kTikhonov;
  else if (inv == "tsvd")
    ls.search.inversion = recon::Inversion::kTsvd;
  else
    s.fail("inversion", "expected 'tikhonov' or 'tsvd', got '" + inv + "'");
  s.finish();
  return ls;
}

/// The training scenario `file` of a linear entry, its frames capped as a calibration's.
Scenario read_training(Section& s, const std::string& file, long frames_per_case,
                       const std::string& key) {
  Scenario tr = load_scenario(file);
  if (static_cast<double>(frames_per_case) * static_cast<double>(tr.cases.size()) >
      static_cast<double>(kMaxCalibrationFrames))
    s.fail(key, std::to_string(frames_per_case) + " frames x " + std::to_string(tr.cases.size()) +
                    " cases of " + file + " is over the " + std::to_string(kMaxCalibrationFrames) +
                    " frames a calibration may hold");
  return tr;
}

LinearPriorConfig read_carmen_linear(Section& r, const std::string& base) {
  Section s = r.child("carmen_linear");
  s.keys({"training", "frames_per_altitude", "regularisation"});
  LinearPriorConfig cl;
  cl.entry = "carmen_linear";
  cl.key = r.qualified("carmen_linear");
  if (s.string("training", "").empty()) s.fail("training", "missing required key");
  cl.frames_per_case = s.integer_in("frames_per_altitude", 300, 1, kMaxCalibrationFrames);
  cl.training = read_training(s, (fs::path(base) / s.string("training", "")).string(),
                              cl.frames_per_case, "frames_per_altitude");
  cl.regularisation = s.number("regularisation", cl.regularisation);
  if (cl.regularisation < 0.0) s.fail("regularisation", "must be >= 0");
  s.finish();
  return cl;
}

/// One linear_prior item: {name, training, frames_per_case, seed, regularisation} or
/// {name, dataset, regularisation}.
LinearPriorConfig read_linear_prior(const YAML::Node& node, const std::string& path,
                                    const std::string& key, const std::string& base) {
  Section s(node, path, key, base);
  s.keys({"name", "training", "dataset", "frames_per_case", "seed", "regularisation"});
  LinearPriorConfig p;
  p.key = key;
  const std::string name = s.string("name", "");
  if (!is_entry_name(name))
    s.fail("name", "'" + name + "': expected letters, digits and _ + - only");
  p.entry = "linear_prior_" + name;
  if (s.has("training") == s.has("dataset"))
    s.fail("training", "give exactly one of 'training' (a scenario) and 'dataset' (a .ds file)");
  if (s.has("dataset")) {
    for (const char* k : {"frames_per_case", "seed"})
      if (s.has(k)) s.fail(k, "applies to a 'training' scenario; a dataset's frames are fixed");
    p.dataset = (fs::path(base) / s.string("dataset", "")).string();
  } else {
    const std::string file = (fs::path(base) / s.string("training", "")).string();
    const long declared = load_scenario(file).frames;
    p.frames_per_case = s.integer_in("frames_per_case", declared, 1, kMaxCalibrationFrames);
    p.training = read_training(s, file, p.frames_per_case, "frames_per_case");
    if (s.has("seed")) {
      const long seed = s.integer("seed", 0);
      if (seed < 0) s.fail("seed", "must be >= 0");
      p.seed = static_cast<std::uint64_t>(seed);
    }
  }
  p.regularisation = s.number("regularisation", p.regularisation);
  if (p.regularisation < 0.0) s.fail("regularisation", "must be >= 0");
  s.finish();
  return p;
}

void read_linear_priors(Section& r, const std::string& path, const std::string& base,
                        EvaluationConfig& cfg) {
  if (!r.has("linear_prior")) return;
  const YAML::Node list = r.raw("linear_prior");
  if (!list.IsSequence() || list.size() == 0)
    r.fail("linear_prior", "expected a non-empty list of {name, training | dataset}");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string key = r.qualified("linear_prior") + "[" + std::to_string(i) + "]";
    LinearPriorConfig p = read_linear_prior(list[i], path, key, base);
    for (const auto& other : cfg.linear_priors)
      if (other.entry == p.entry) r.fail("linear_prior", "duplicate name: " + p.entry);
    cfg.linear_priors.push_back(std::move(p));
  }
}

constexpr BackendKind kHardwareKinds[] = {BackendKind::kFixed, BackendKind::kHls,
                                          BackendKind::kRtl};

/// carmen_fixed, carmen_hls, carmen_rtl: {net: DIR} (and for rtl: threads, weight_ram).
void read_hardware(Section& r, const std::string& base, EvaluationConfig& cfg) {
  for (BackendKind k : kHardwareKinds) {
    const std::string key = "carmen_" + to_string(k);
    if (!r.has(key)) continue;
    Section s = r.child(key);
    if (k == BackendKind::kRtl)
      s.keys({"net", "threads", "weight_ram"});
    else
      s.keys({"net"});
    HardwareEntry h;
    h.kind = k;
    const std::string net = s.string("net", "");
    if (net.empty()) s.fail("net", "missing required key: a `carmen quantize` directory");
    h.net = (fs::path(base) / net).string();
    if (k == BackendKind::kRtl) {
      h.threads = static_cast<int>(s.integer_in("threads", h.threads, 1, 1024));
      h.weight_ram = s.string("weight_ram", h.weight_ram);
      try {
        parse_weight_ram(h.weight_ram, "weight_ram");
      } catch (const ConfigError&) {
        s.fail("weight_ram", "'" + h.weight_ram + "' is no weight RAM (" +
                                 quant::spellings(quant::kWeightRams) + ")");
      }
    }
    s.finish();
    cfg.hardware.push_back(h);
  }
}

/// networks: [{name, weights}, ...], the float networks net_<name>.
void read_networks(Section& r, const std::string& path, const std::string& base,
                   EvaluationConfig& cfg) {
  if (!r.has("networks")) return;
  const YAML::Node list = r.raw("networks");
  if (!list.IsSequence() || list.size() == 0)
    r.fail("networks", "expected a non-empty list of {name, weights}");
  for (std::size_t i = 0; i < list.size(); ++i) {
    Section s(list[i], path, r.qualified("networks") + "[" + std::to_string(i) + "]", base);
    s.keys({"name", "weights"});
    const std::string name = s.string("name", "");
    if (!is_entry_name(name))
      s.fail("name", "'" + name + "': expected letters, digits and _ + - only");
    const std::string w = s.string("weights", "");
    if (w.empty()) s.fail("weights", "missing required key");
    for (const auto& o : cfg.networks)
      if (o.entry == "net_" + name) s.fail("name", "duplicate name '" + name + "'");
    cfg.networks.push_back({"net_" + name, (fs::path(base) / w).string(),
                            r.qualified("networks") + "[" + std::to_string(i) + "]"});
    s.finish();
  }
}

void read_reconstructors(Section& top, const std::string& path, const std::string& base,
                         EvaluationConfig& cfg) {
  Section r = top.child("reconstructors");
  std::vector<std::string> known = {"la",           "ls",     "carmen_linear",
                                    "linear_prior", "carmen", "networks"};
  for (BackendKind k : kHardwareKinds) known.push_back("carmen_" + to_string(k));
  r.keys(known);
  if (r.has("la")) cfg.la = read_la(r);
  if (r.has("ls")) cfg.ls = read_ls(r);
  if (r.has("carmen_linear")) cfg.linear_priors.push_back(read_carmen_linear(r, base));
  read_linear_priors(r, path, base, cfg);
  if (r.has("carmen")) {
    Section s = r.child("carmen");
    s.keys({"weights"});
    const std::string w = s.string("weights", "");
    if (w.empty()) s.fail("weights", "missing required key");
    cfg.carmen_weights = (fs::path(base) / w).string();
    s.finish();
  }
  read_networks(r, path, base, cfg);
  read_hardware(r, base, cfg);
  r.finish();
}

/// paired: [entry, ...]. Whether each names an entry of the evaluation is checked once the
/// command line's options are applied (--weights and --hardware add entries).
void read_paired(Section& top, EvaluationConfig& cfg) {
  if (!top.has("paired")) return;
  const YAML::Node list = top.raw("paired");
  if (!list.IsSequence() || list.size() == 0)
    top.fail("paired", "expected a non-empty list of reconstructor names, e.g. [la]");
  for (const auto& n : list) {
    if (!n.IsScalar() || n.Scalar().empty()) top.fail("paired", "expected reconstructor names");
    if (std::find(cfg.paired.begin(), cfg.paired.end(), n.Scalar()) != cfg.paired.end())
      top.fail("paired", "'" + n.Scalar() + "' is given twice");
    cfg.paired.push_back(n.Scalar());
  }
}

/// One side of a paired_across item: [case, entry]; the case must be one of the evaluation's.
std::pair<std::string, std::string> read_side(Section& s, const char* key,
                                              const EvaluationConfig& cfg) {
  const YAML::Node n = s.raw(key);
  if (!n.IsSequence() || n.size() != 2 || !n[0].IsScalar() || !n[1].IsScalar())
    s.fail(key, "expected [case, reconstructor]");
  const std::string c = n[0].Scalar();
  bool found = false;
  for (const auto& x : cfg.cases) found = found || x.name == c;
  for (const auto& x : cfg.combined) found = found || x.name == c;
  if (!found) s.fail(key, "no case named '" + c + "'");
  return {c, n[1].Scalar()};
}

/// The scenario without what may differ between two cases that share their test frames.
nlohmann::json frames_identity(const Scenario& sc) {
  nlohmann::json j = to_json(sc);
  for (const char* k : {"name", "seed", "frames", "wfs"}) j.erase(k);
  return j;
}

/// What the test frames of a case depend on: its scenario's, or each part's of a combined case
/// (its frames are its parts', in order).
std::vector<nlohmann::json> frames_of(const EvaluationConfig& cfg, const std::string& name) {
  for (const auto& c : cfg.cases)
    if (c.name == name) return {frames_identity(c.scenario)};
  std::vector<nlohmann::json> parts;
  for (const auto& comb : cfg.combined)
    if (comb.name == name)
      for (const std::string& part : comb.cases) parts.push_back(frames_of(cfg, part).front());
  return parts;
}

/// paired_across: [{name, a: [case, entry], b: [case, entry]}, ...].
void read_paired_across(Section& top, const std::string& path, const std::string& base,
                        EvaluationConfig& cfg) {
  if (!top.has("paired_across")) return;
  const YAML::Node list = top.raw("paired_across");
  if (!list.IsSequence() || list.size() == 0) top.fail("paired_across", "expected a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    Section s(list[i], path, "paired_across[" + std::to_string(i) + "]", base);
    s.keys({"name", "a", "b"});
    EvaluationConfig::CrossPair p;
    p.name = s.string("name", "");
    if (p.name.empty()) s.fail("name", "missing required key");
    for (const auto& o : cfg.paired_across)
      if (o.name == p.name) s.fail("name", "duplicate name '" + p.name + "'");
    std::tie(p.case_a, p.entry_a) = read_side(s, "a", cfg);
    std::tie(p.case_b, p.entry_b) = read_side(s, "b", cfg);
    if (frames_of(cfg, p.case_a) != frames_of(cfg, p.case_b))
      s.fail("b", "cases '" + p.case_a + "' and '" + p.case_b +
                      "' do not share their test frames: their atmosphere or optical system "
                      "differ, or their parts (only the WFS model and its noise may)");
    s.finish();
    cfg.paired_across.push_back(p);
  }
}

}  // namespace

bool is_entry_name(const std::string& name) {
  static const std::regex safe("[A-Za-z0-9_+-]+");  // it names files (psf_<case>_<entry>.fits)
  return std::regex_match(name, safe);
}

EvaluationConfig load_evaluation(const std::string& path) {
  const std::string base = fs::path(path).parent_path().string();
  Section top(detail::load_yaml_file(path), path, "", base);
  top.keys(
      {"name", "frames", "seed", "cases", "combined", "reconstructors", "paired", "paired_across"});
  EvaluationConfig cfg;
  cfg.source = path;
  cfg.name = top.string("name", fs::path(path).stem().string());
  cfg.frames = top.integer_in("frames", 1000, 10, kMaxFrames);
  const long seed = top.integer("seed", 1000);
  if (seed < 0) top.fail("seed", "must be >= 0");
  cfg.seed = static_cast<std::uint64_t>(seed);
  read_cases(top, path, base, cfg);
  read_combined(top, path, base, cfg);
  read_reconstructors(top, path, base, cfg);
  read_paired(top, cfg);
  read_paired_across(top, path, base, cfg);
  top.finish();
  return cfg;
}

}  // namespace carmen::host
