#include "carmen/host/config.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>

#include "carmen/recon/input_file.h"
#include "embedded_files.h"
#include "resources.h"
#include "text_format.h"
#include "yaml_section.h"

namespace carmen::host {

namespace fs = std::filesystem;

namespace {

using detail::Section;

/// Bounds of what the simulation models (docs/configuration.md): sources within a degree of
/// the axis, turbulence below 100 km (kAltitudeBounds), a few tens of guide stars.
constexpr double kMaxFieldArcsec = 3600.0;
constexpr double kMaxAltitudeM = kAltitudeBounds.hi;
constexpr std::size_t kMaxGuideStars = 64;

sim::TelescopeConfig read_telescope(Section s) {
  s.keys({"diameter_m", "obscuration", "nsub", "pixels_per_subap", "valid_fraction"});
  sim::TelescopeConfig t;
  t.diameter_m = s.number_in("diameter_m", t.diameter_m, 0.1, 100.0);
  t.obscuration = s.number("obscuration", t.obscuration);
  if (!(t.obscuration >= 0.0 && t.obscuration < 1.0)) s.fail("obscuration", "must be in [0, 1)");
  t.nsub = static_cast<int>(s.integer_in("nsub", t.nsub, 1, 256));
  t.pixels_per_subap =
      static_cast<int>(s.integer_in("pixels_per_subap", t.pixels_per_subap, 2, 64));
  if (t.nsub * t.pixels_per_subap > 4096)
    s.fail("pixels_per_subap", "nsub x pixels_per_subap must be <= 4096 samples across the pupil");
  t.valid_fraction = s.positive("valid_fraction", t.valid_fraction);
  if (t.valid_fraction > 1.0) s.fail("valid_fraction", "must be <= 1");
  s.finish();
  return t;
}

sim::Source read_source(Section s) {
  s.keys({"x_arcsec", "y_arcsec", "type"});
  sim::Source src;
  src.x_arcsec = s.number_in("x_arcsec", 0.0, -kMaxFieldArcsec, kMaxFieldArcsec);
  src.y_arcsec = s.number_in("y_arcsec", 0.0, -kMaxFieldArcsec, kMaxFieldArcsec);
  const std::string type = s.string("type", "ngs");
  if (type == "lgs") s.fail("type", "laser guide stars (cone effect) are not implemented yet");
  if (type != "ngs") s.fail("type", "expected 'ngs', got '" + type + "'");
  s.finish();
  return src;
}

sim::Asterism read_asterism(Section s) {
  s.keys({"ring", "guide_stars", "target"});
  sim::Asterism a;
  if (s.has("ring") && s.has("guide_stars"))
    s.fail("ring", "give either 'ring' or 'guide_stars', not both");
  if (s.has("guide_stars")) {
    for (auto& gs : s.list("guide_stars")) a.guide_stars.push_back(read_source(gs));
    if (a.guide_stars.empty()) s.fail("guide_stars", "must not be empty");
    if (a.guide_stars.size() > kMaxGuideStars)
      s.fail("guide_stars", "at most " + std::to_string(kMaxGuideStars) + " guide stars");
  } else {
    Section r = s.child("ring");
    r.keys({"count", "radius_arcsec", "angle0_deg"});
    const int count = static_cast<int>(r.integer_in("count", 3, 1, kMaxGuideStars));
    const double radius = r.number_in("radius_arcsec", 30.0, 0.0, kMaxFieldArcsec);
    const double angle0 = r.number_in("angle0_deg", 90.0, -360.0, 360.0);
    r.finish();
    a = sim::ring_asterism(count, radius, angle0);
  }
  a.target = read_source(s.child("target"));
  s.finish();
  return a;
}

sim::WfsConfig read_wfs(Section s) {
  s.keys({"model", "noise", "diffractive"});
  sim::WfsConfig w;
  const std::string model = s.string("model", "geometric");
  if (model == "geometric")
    w.model = sim::WfsModel::kGeometric;
  else if (model == "diffractive")
    w.model = sim::WfsModel::kDiffractive;
  else
    s.fail("model", "expected 'geometric' or 'diffractive', got '" + model + "'");
  w.noise = s.boolean("noise", false);
  Section d = s.child("diffractive");
  d.keys({"wavelength_nm", "npix", "pixel_scale_arcsec", "upsample", "binning", "photons_per_subap",
          "read_noise_e", "threshold_fraction"});
  auto& c = w.diffractive;
  c.wavelength_nm = d.number_in("wavelength_nm", c.wavelength_nm, 100.0, 30000.0);
  c.npix = static_cast<int>(d.integer_in("npix", c.npix, 2, 256));
  c.pixel_scale_arcsec = d.number_in("pixel_scale_arcsec", c.pixel_scale_arcsec, 1e-3, 60.0);
  c.upsample = static_cast<int>(d.integer_in("upsample", c.upsample, 1, 16));
  c.binning = static_cast<int>(d.integer_in("binning", c.binning, 1, 16));
  c.photons_per_subap =
      d.number_in("photons_per_subap", c.photons_per_subap, kPhotonsBounds.lo, kPhotonsBounds.hi);
  c.read_noise_e =
      d.number_in("read_noise_e", c.read_noise_e, kReadNoiseBounds.lo, kReadNoiseBounds.hi);
  c.threshold_fraction = d.number("threshold_fraction", c.threshold_fraction);
  if (!(c.threshold_fraction >= 0.0 && c.threshold_fraction < 1.0))
    d.fail("threshold_fraction", "must be in [0, 1)");
  d.finish();
  if (w.noise && w.model != sim::WfsModel::kDiffractive)
    s.fail("noise", "photon and read noise need model: diffractive");
  s.finish();
  return w;
}

sim::LayerConfig read_layer(Section s) {
  s.keys({"altitude_m", "fraction", "wind_speed_mps", "wind_direction_deg"});
  sim::LayerConfig l;
  l.altitude_m = s.number_in("altitude_m", 0.0, kMaxAltitudeM);
  l.fraction = s.number("fraction");
  if (!(l.fraction >= 0.0 && l.fraction <= 1.0)) s.fail("fraction", "must be in [0, 1]");
  l.wind_speed_mps = s.number_in("wind_speed_mps", 0.0, 0.0, 300.0);
  l.wind_direction_deg = s.number("wind_direction_deg", 0.0);
  s.finish();
  return l;
}

sim::AtmosphereConfig read_layers(Section& s, sim::AtmosphereConfig base) {
  base.layers.clear();
  for (auto& l : s.list("layers")) base.layers.push_back(read_layer(l));
  if (base.layers.empty()) s.fail("layers", "must not be empty");
  if (base.layers.size() > 64) s.fail("layers", "at most 64 layers");
  double sum = 0.0;
  for (const auto& l : base.layers) sum += l.fraction;
  if (std::fabs(sum - 1.0) > 1e-6) {
    std::ostringstream os;
    os << "the layer fractions must sum to 1, they sum to " << sum;
    s.fail("layers", os.str());
  }
  return base;
}

std::vector<AtmosphereCase> read_sweep(Section w, const sim::AtmosphereConfig& base,
                                       std::optional<AltitudeSweep>& sweep) {
  w.keys({"altitude_start_m", "altitude_stop_m", "count"});
  const double h0 = w.number_in("altitude_start_m", 0.0, kMaxAltitudeM);
  const double h1 = w.number_in("altitude_stop_m", 0.0, kMaxAltitudeM);
  const long count = w.integer_in("count", 2, 2, 10000);
  if (h0 < 0.0 || h1 < h0)
    w.fail("altitude_stop_m", "need 0 <= altitude_start_m <= altitude_stop_m");
  w.finish();
  sweep = AltitudeSweep{h0, h1, count};
  std::vector<AtmosphereCase> cases;
  for (long i = 0; i < count; ++i) {
    AtmosphereCase c;
    const double h = h0 + (h1 - h0) * static_cast<double>(i) / static_cast<double>(count - 1);
    char name[64];
    std::snprintf(name, sizeof name, "h=%.0fm", h);
    c.name = name;
    c.atmosphere = base;
    c.atmosphere.layers = {sim::LayerConfig{h, 1.0, 0.0, 0.0}};
    cases.push_back(c);
  }
  return cases;
}

/// `key: {min, max}` within [lo, hi] (both given, min <= max); `def` when the key is absent.
Interval read_interval(Section& s, const std::string& key, Interval def, Bounds b) {
  if (!s.has(key)) return def;
  Section r = s.child(key);
  r.keys({"min", "max"});
  const Interval i{r.number_in("min", b.lo, b.hi), r.number_in("max", b.lo, b.hi)};
  if (!(i.min <= i.max)) r.fail("max", "must not be below min");
  r.finish();
  return i;
}

ProfilePrior read_prior(Section p, const sim::AtmosphereConfig& base) {
  p.keys({"profiles", "seed", "layers", "ground_fraction", "altitude_m", "r0_m", "L0_m"});
  ProfilePrior prior;
  prior.profiles = p.integer_in("profiles", 1, 1, 1'000'000);
  prior.seed = static_cast<std::uint64_t>(p.integer_at_least("seed", 1, 0));
  const Interval layers = read_interval(p, "layers", {1.0, 1.0}, {1.0, 64.0});
  if (layers.min != std::floor(layers.min) || layers.max != std::floor(layers.max))
    p.fail("layers", "min and max must be whole numbers of layers");
  prior.layers_min = static_cast<long>(layers.min);
  prior.layers_max = static_cast<long>(layers.max);
  prior.ground_fraction = read_interval(p, "ground_fraction", {1.0, 1.0}, {0.0, 1.0});
  prior.altitude_m = read_interval(p, "altitude_m", {0.0, 0.0}, {0.0, kMaxAltitudeM});
  prior.r0_m = read_interval(p, "r0_m", {base.r0_m, base.r0_m}, kR0Bounds);
  prior.L0_m = {base.L0_m};
  if (p.has("L0_m")) {
    const YAML::Node list = p.raw("L0_m");
    if (!list.IsSequence() || list.size() == 0 || list.size() > 8)
      p.fail("L0_m", "expected a list of 1 to 8 outer scales in m (one screen generator each)");
    prior.L0_m.clear();
    for (const auto& n : list) {
      double v = 0.0;
      if (!detail::yaml_number(n, v) || !(v >= kL0Bounds.lo && v <= kL0Bounds.hi)) {
        std::ostringstream os;
        os << "each outer scale must be a number in [" << kL0Bounds.lo << ", " << kL0Bounds.hi
           << "] m, got " << YAML::Dump(n);
        p.fail("L0_m", os.str());
      }
      prior.L0_m.push_back(v);
    }
  }
  p.finish();
  return prior;
}

void read_atmosphere(Section s, Scenario& sc) {
  s.keys({"r0_m", "L0_m", "layers", "single_layer_sweep", "profile_prior"});
  sim::AtmosphereConfig base;
  base.r0_m = s.number_in("r0_m", base.r0_m, kR0Bounds.lo, kR0Bounds.hi);
  base.L0_m = s.number_in("L0_m", base.L0_m, kL0Bounds.lo, kL0Bounds.hi);
  if (s.has("layers") + s.has("single_layer_sweep") + s.has("profile_prior") != 1)
    s.fail("layers", "give exactly one of 'layers', 'single_layer_sweep' or 'profile_prior'");
  sc.cases.clear();
  if (s.has("layers")) {
    sc.cases.push_back({sc.name, read_layers(s, base)});
  } else if (s.has("single_layer_sweep")) {
    sc.cases = read_sweep(s.child("single_layer_sweep"), base, sc.sweep);
  } else {
    sc.prior = read_prior(s.child("profile_prior"), base);
    const std::vector<sim::AtmosphereConfig> profiles = draw_profiles(*sc.prior);
    const int digits = static_cast<int>(std::to_string(profiles.size() - 1).size());
    for (std::size_t k = 0; k < profiles.size(); ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "profile_%0*zu", digits, k);
      sc.cases.push_back({name, profiles[k]});
    }
  }
  s.finish();
}

/// The phase screens' memory (one generator a distinct L0 with its FFT work arrays, one
/// screen a layer for each of a few frames in flight) against this machine's.
void check_screen_memory(const Scenario& sc, const sim::PupilGrid& pupil,
                         const std::string& origin) {
  std::vector<sim::Source> all = sc.sim.asterism.guide_stars;
  all.push_back(sc.sim.asterism.target);
  double hmax = 0.0;
  std::size_t layers = 0;
  for (const auto& c : sc.cases) {
    for (const auto& l : c.atmosphere.layers) hmax = std::max(hmax, l.altitude_m);
    layers = std::max(layers, c.atmosphere.layers.size());
  }
  const double m = sim::derive_screen_size(pupil, all, hmax, sc.sim.screen_min_size_d);
  const double padded = pupil.n() * static_cast<double>(sc.psf.padding);
  const double bytes =
      m * m * 8.0 * (6.0 + 4.0 * static_cast<double>(layers)) + padded * padded * 32.0;
  detail::check_memory(
      bytes, origin + ": phase screens of " + std::to_string(static_cast<long>(m)) + " x " +
                 std::to_string(static_cast<long>(m)) + " samples (the highest layer at " +
                 detail::fmt(hmax, 0) + " m" + ", the asterism and the pupil sampling)");
}

Scenario read_scenario(Section top, const std::string& origin, const std::string& default_name) {
  top.keys(
      {"name", "seed", "frames", "telescope", "asterism", "wfs", "screens", "psf", "atmosphere"});
  Scenario sc;
  sc.source = origin;
  sc.name = top.string("name", default_name);
  const long seed = top.integer("seed", 1);
  if (seed < 0) top.fail("seed", "must be >= 0");
  sc.seed = static_cast<std::uint64_t>(seed);
  sc.frames = top.integer_in("frames", 1000, 1, kMaxFrames);
  sc.sim.telescope = read_telescope(top.child("telescope"));
  sc.sim.asterism = read_asterism(top.child("asterism"));
  sc.sim.wfs = read_wfs(top.child("wfs"));
  {
    Section s = top.child("screens");
    s.keys({"subharmonic_levels", "min_size_d"});
    sc.sim.subharmonic_levels = static_cast<int>(s.integer_at_least("subharmonic_levels", 3, 0));
    if (sc.sim.subharmonic_levels > 8) s.fail("subharmonic_levels", "must be <= 8");
    sc.sim.screen_min_size_d = s.number_in("min_size_d", 2.0, 1.0, 16.0);
    s.finish();
  }
  {
    Section s = top.child("psf");
    s.keys({"wavelength_nm", "padding"});
    sc.psf.wavelength_nm = s.number_in("wavelength_nm", sc.psf.wavelength_nm, 100.0, 30000.0);
    sc.psf.padding = static_cast<int>(s.integer_in("padding", sc.psf.padding, 2, 16));
    s.finish();
  }
  read_atmosphere(top.child("atmosphere"), sc);
  top.finish();
  // Physics-level checks of the assembled system (geometry, WFS sampling) by construction.
  try {
    sim::PupilGrid pupil(sc.sim.telescope);
    if (sc.sim.wfs.model == sim::WfsModel::kDiffractive)
      sim::DiffractiveShwfs check(pupil, sc.sim.wfs.diffractive);
    check_screen_memory(sc, pupil, origin);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(origin + ": " + e.what());
  }
  return sc;
}

}  // namespace

Scenario load_scenario_text(const std::string& yaml, const std::string& origin,
                            const std::string& base_dir) {
  const YAML::Node root = detail::parse_yaml(yaml, origin);
  if (!root.IsMap()) throw ConfigError(origin + ": expected a mapping of keys at the top level");
  return read_scenario(Section(root, origin, "", base_dir), origin,
                       fs::path(origin).stem().string());
}

Scenario load_scenario(const std::string& path) {
  std::string text;
  try {
    text = recon::read_input_file(path);
  } catch (const recon::InputFileError& e) {
    throw ConfigError(e.what());
  }
  return load_scenario_text(text, path, fs::path(path).parent_path().string());
}

const std::string& default_scenario_text() {
  static const std::string text(detail::embedded_file("configs/default.yaml"));
  return text;
}

Scenario default_scenario() {
  return load_scenario_text(default_scenario_text(), "<embedded default>", ".");
}

nlohmann::json to_json(const Scenario& s) {
  using nlohmann::json;
  const auto& t = s.sim.telescope;
  const auto& w = s.sim.wfs;
  const auto& d = w.diffractive;
  json j;
  j["name"] = s.name;
  j["seed"] = s.seed;
  j["frames"] = s.frames;
  j["telescope"] = {{"diameter_m", t.diameter_m},
                    {"obscuration", t.obscuration},
                    {"nsub", t.nsub},
                    {"pixels_per_subap", t.pixels_per_subap},
                    {"valid_fraction", t.valid_fraction}};
  json gs = json::array();
  for (const auto& g : s.sim.asterism.guide_stars)
    gs.push_back({{"x_arcsec", g.x_arcsec}, {"y_arcsec", g.y_arcsec}});
  j["asterism"] = {{"guide_stars", gs},
                   {"target",
                    {{"x_arcsec", s.sim.asterism.target.x_arcsec},
                     {"y_arcsec", s.sim.asterism.target.y_arcsec}}}};
  j["wfs"] = {{"model", w.model == sim::WfsModel::kGeometric ? "geometric" : "diffractive"},
              {"noise", w.noise},
              {"diffractive",
               {{"wavelength_nm", d.wavelength_nm},
                {"npix", d.npix},
                {"pixel_scale_arcsec", d.pixel_scale_arcsec},
                {"upsample", d.upsample},
                {"binning", d.binning},
                {"photons_per_subap", d.photons_per_subap},
                {"read_noise_e", d.read_noise_e},
                {"threshold_fraction", d.threshold_fraction}}}};
  j["screens"] = {{"subharmonic_levels", s.sim.subharmonic_levels},
                  {"min_size_d", s.sim.screen_min_size_d}};
  j["psf"] = {{"wavelength_nm", s.psf.wavelength_nm}, {"padding", s.psf.padding}};
  const auto& atm = s.cases.at(0).atmosphere;
  json a = {{"r0_m", atm.r0_m}, {"L0_m", atm.L0_m}};
  if (s.prior) {
    const ProfilePrior& p = *s.prior;
    auto interval = [](const Interval& i) { return json{{"min", i.min}, {"max", i.max}}; };
    a = {{"profile_prior",
          {{"profiles", p.profiles},
           {"seed", p.seed},
           {"layers", {{"min", p.layers_min}, {"max", p.layers_max}}},
           {"ground_fraction", interval(p.ground_fraction)},
           {"altitude_m", interval(p.altitude_m)},
           {"r0_m", interval(p.r0_m)},
           {"L0_m", p.L0_m}}}};
  } else if (s.sweep) {
    a["single_layer_sweep"] = {{"altitude_start_m", s.sweep->start_m},
                               {"altitude_stop_m", s.sweep->stop_m},
                               {"count", s.sweep->count}};
  } else {
    json layers = json::array();
    for (const auto& l : atm.layers)
      layers.push_back({{"altitude_m", l.altitude_m},
                        {"fraction", l.fraction},
                        {"wind_speed_mps", l.wind_speed_mps},
                        {"wind_direction_deg", l.wind_direction_deg}});
    a["layers"] = layers;
  }
  j["atmosphere"] = a;
  return j;
}

int scenario_slopes(const Scenario& s) {
  const sim::PupilGrid pupil(s.sim.telescope);
  return 2 * pupil.nvalid() * static_cast<int>(s.sim.asterism.guide_stars.size());
}

std::string config_hash(const Scenario& s) { return fnv1a_hex(to_json(s).dump()); }

std::string fnv1a_hex(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace carmen::host
