#include "carmen/host/config.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "embedded_files.h"
#include "yaml_section.h"

namespace carmen::host {

namespace fs = std::filesystem;

namespace {

using detail::Section;

sim::TelescopeConfig read_telescope(Section s) {
  sim::TelescopeConfig t;
  t.diameter_m = s.positive("diameter_m", t.diameter_m);
  t.obscuration = s.number("obscuration", t.obscuration);
  if (!(t.obscuration >= 0.0 && t.obscuration < 1.0)) s.fail("obscuration", "must be in [0, 1)");
  t.nsub = static_cast<int>(s.integer_at_least("nsub", t.nsub, 1));
  t.pixels_per_subap =
      static_cast<int>(s.integer_at_least("pixels_per_subap", t.pixels_per_subap, 2));
  t.valid_fraction = s.positive("valid_fraction", t.valid_fraction);
  if (t.valid_fraction > 1.0) s.fail("valid_fraction", "must be <= 1");
  s.finish();
  return t;
}

sim::Source read_source(Section s) {
  sim::Source src;
  src.x_arcsec = s.number("x_arcsec", 0.0);
  src.y_arcsec = s.number("y_arcsec", 0.0);
  const std::string type = s.string("type", "ngs");
  if (type == "lgs") s.fail("type", "laser guide stars (cone effect) are not implemented yet");
  if (type != "ngs") s.fail("type", "expected 'ngs', got '" + type + "'");
  s.finish();
  return src;
}

sim::Asterism read_asterism(Section s) {
  sim::Asterism a;
  if (s.has("ring") && s.has("guide_stars"))
    s.fail("ring", "give either 'ring' or 'guide_stars', not both");
  if (s.has("guide_stars")) {
    for (auto& gs : s.list("guide_stars")) a.guide_stars.push_back(read_source(gs));
    if (a.guide_stars.empty()) s.fail("guide_stars", "must not be empty");
  } else {
    Section r = s.child("ring");
    const int count = static_cast<int>(r.integer_at_least("count", 3, 1));
    const double radius = r.number("radius_arcsec", 30.0);
    const double angle0 = r.number("angle0_deg", 90.0);
    r.finish();
    a = sim::ring_asterism(count, radius, angle0);
  }
  a.target = read_source(s.child("target"));
  s.finish();
  return a;
}

sim::WfsConfig read_wfs(Section s) {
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
  auto& c = w.diffractive;
  c.wavelength_nm = d.positive("wavelength_nm", c.wavelength_nm);
  c.npix = static_cast<int>(d.integer_at_least("npix", c.npix, 2));
  c.pixel_scale_arcsec = d.positive("pixel_scale_arcsec", c.pixel_scale_arcsec);
  c.upsample = static_cast<int>(d.integer_at_least("upsample", c.upsample, 1));
  c.binning = static_cast<int>(d.integer_at_least("binning", c.binning, 1));
  c.photons_per_subap = d.positive("photons_per_subap", c.photons_per_subap);
  c.read_noise_e = d.number("read_noise_e", c.read_noise_e);
  if (c.read_noise_e < 0.0) d.fail("read_noise_e", "must be >= 0");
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
  sim::LayerConfig l;
  l.altitude_m = s.number("altitude_m");
  if (l.altitude_m < 0.0) s.fail("altitude_m", "must be >= 0");
  l.fraction = s.number("fraction");
  if (!(l.fraction >= 0.0 && l.fraction <= 1.0)) s.fail("fraction", "must be in [0, 1]");
  l.wind_speed_mps = s.number("wind_speed_mps", 0.0);
  if (l.wind_speed_mps < 0.0) s.fail("wind_speed_mps", "must be >= 0");
  l.wind_direction_deg = s.number("wind_direction_deg", 0.0);
  s.finish();
  return l;
}

std::vector<AtmosphereCase> read_atmosphere(Section s, const std::string& scenario_name,
                                            std::optional<AltitudeSweep>& sweep) {
  sim::AtmosphereConfig base;
  base.r0_m = s.positive("r0_m", base.r0_m);
  base.L0_m = s.positive("L0_m", base.L0_m);
  std::vector<AtmosphereCase> cases;
  if (s.has("layers") == s.has("single_layer_sweep"))
    s.fail("layers", "give exactly one of 'layers' or 'single_layer_sweep'");
  if (s.has("layers")) {
    base.layers.clear();
    for (auto& l : s.list("layers")) base.layers.push_back(read_layer(l));
    if (base.layers.empty()) s.fail("layers", "must not be empty");
    double sum = 0.0;
    for (const auto& l : base.layers) sum += l.fraction;
    if (std::fabs(sum - 1.0) > 1e-6) {
      std::ostringstream os;
      os << "the layer fractions must sum to 1, they sum to " << sum;
      s.fail("layers", os.str());
    }
    cases.push_back({scenario_name, base});
  } else {
    Section w = s.child("single_layer_sweep");
    const double h0 = w.number("altitude_start_m");
    const double h1 = w.number("altitude_stop_m");
    const long count = w.integer_at_least("count", 2, 2);
    if (h0 < 0.0 || h1 < h0)
      w.fail("altitude_stop_m", "need 0 <= altitude_start_m <= altitude_stop_m");
    w.finish();
    sweep = AltitudeSweep{h0, h1, count};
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
  }
  s.finish();
  return cases;
}

Scenario read_scenario(Section top, const std::string& origin, const std::string& default_name) {
  Scenario sc;
  sc.source = origin;
  sc.name = top.string("name", default_name);
  const long seed = top.integer("seed", 1);
  if (seed < 0) top.fail("seed", "must be >= 0");
  sc.seed = static_cast<std::uint64_t>(seed);
  sc.frames = top.integer_at_least("frames", 1000, 1);
  sc.sim.telescope = read_telescope(top.child("telescope"));
  sc.sim.asterism = read_asterism(top.child("asterism"));
  sc.sim.wfs = read_wfs(top.child("wfs"));
  {
    Section s = top.child("screens");
    sc.sim.subharmonic_levels = static_cast<int>(s.integer_at_least("subharmonic_levels", 3, 0));
    if (sc.sim.subharmonic_levels > 8) s.fail("subharmonic_levels", "must be <= 8");
    sc.sim.screen_min_size_d = s.number("min_size_d", 2.0);
    if (sc.sim.screen_min_size_d < 1.0) s.fail("min_size_d", "must be >= 1");
    s.finish();
  }
  {
    Section s = top.child("psf");
    sc.psf.wavelength_nm = s.positive("wavelength_nm", sc.psf.wavelength_nm);
    sc.psf.padding = static_cast<int>(s.integer_at_least("padding", sc.psf.padding, 2));
    s.finish();
  }
  sc.cases = read_atmosphere(top.child("atmosphere"), sc.name, sc.sweep);
  top.finish();
  // Physics-level checks of the assembled system (geometry, WFS sampling) by construction.
  try {
    sim::PupilGrid pupil(sc.sim.telescope);
    if (sc.sim.wfs.model == sim::WfsModel::kDiffractive)
      sim::DiffractiveShwfs check(pupil, sc.sim.wfs.diffractive);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(origin + ": " + e.what());
  }
  return sc;
}

}  // namespace

Scenario load_scenario_text(const std::string& yaml, const std::string& origin,
                            const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": YAML syntax error: " + e.what());
  }
  if (!root.IsMap()) throw ConfigError(origin + ": expected a mapping of keys at the top level");
  return read_scenario(Section(root, origin, "", base_dir), origin,
                       fs::path(origin).stem().string());
}

Scenario load_scenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the configuration file");
  std::stringstream ss;
  ss << in.rdbuf();
  return load_scenario_text(ss.str(), path, fs::path(path).parent_path().string());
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
  if (s.sweep) {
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
