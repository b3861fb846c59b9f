// Scenario configuration: YAML files under configs/ -> simulator structs, strictly validated.
//
// A scenario file has the top-level keys below; every section except `name`, `seed` and
// `frames` may be given inline or as a path (relative to the file that names it) to a YAML file
// holding that section. Unknown keys, wrong types and unphysical values are errors that name
// the file and the key (ConfigError). See docs/configuration.md for every key and its unit.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "carmen/host/profile_prior.h"
#include "carmen/sim/psf.h"
#include "carmen/sim/simulator.h"

namespace carmen::host {

/// A user error in a configuration: names the file and the key path.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The largest sizes carmen takes, far beyond any telescope's (an ELT's MOAO: ~10^5 slopes);
/// docs/configuration.md lists them with the memory and disk checks made before any work.
inline constexpr long kMaxFrames = 1L << 32;         ///< frames per case
inline constexpr long kMaxDatasetFrames = 1L << 40;  ///< frames in one dataset
inline constexpr long kMaxSlopes = 1L << 20;         ///< slopes a frame
inline constexpr long kMaxModes = 1L << 16;          ///< modes (outputs) a frame
/// Frames a reconstructor's calibration, a study or a co-simulation holds in memory at once.
inline constexpr long kMaxCalibrationFrames = 10'000'000;

/// Bounds of the physical quantities a scenario or an evaluation's `set` may give.
struct Bounds {
  double lo, hi;
};
inline constexpr Bounds kR0Bounds{1e-3, 10.0};       ///< r0 at 500 nm, m
inline constexpr Bounds kL0Bounds{0.1, 1e5};         ///< outer scale, m
inline constexpr Bounds kPhotonsBounds{1e-3, 1e12};  ///< photons per subaperture and frame
inline constexpr Bounds kReadNoiseBounds{0.0, 1e4};  ///< e- rms per pixel
inline constexpr Bounds kAltitudeBounds{0.0, 1e5};   ///< a layer's altitude, m

struct AtmosphereCase {
  std::string name;  ///< e.g. "atm2" or "h=2500m"
  sim::AtmosphereConfig atmosphere;
};

/// One layer placed at `count` altitudes evenly spaced over [start_m, stop_m]: one case each.
struct AltitudeSweep {
  double start_m = 0.0;
  double stop_m = 0.0;
  long count = 0;
};

struct Scenario {
  std::string name;
  std::string source;  ///< file it was read from ("<embedded default>" otherwise)
  std::uint64_t seed = 1;
  long frames = 1000;  ///< frames per case
  sim::SimConfig sim;
  sim::PsfConfig psf;
  std::vector<AtmosphereCase> cases;
  std::optional<AltitudeSweep> sweep;  ///< set when the cases come from single_layer_sweep
  std::optional<ProfilePrior> prior;   ///< set when the cases come from profile_prior
};

/// Reads and validates a scenario file. Throws ConfigError.
Scenario load_scenario(const std::string& path);
/// Same, from YAML text; `origin` names it in messages and `base_dir` resolves section paths.
Scenario load_scenario_text(const std::string& yaml, const std::string& origin,
                            const std::string& base_dir);
/// The embedded default scenario (configs/default.yaml, compiled in).
Scenario default_scenario();
const std::string& default_scenario_text();

/// Slopes a frame of the scenario makes: 2 x valid subapertures x guide stars.
int scenario_slopes(const Scenario& s);

/// The fully resolved scenario as canonical JSON in the scenario schema itself (JSON is YAML):
/// what a dataset stores, and what `carmen info --scenario` prints to re-create it.
nlohmann::json to_json(const Scenario& s);
/// FNV-1a 64-bit hash of the canonical JSON dump, as 16 hex digits.
std::string config_hash(const Scenario& s);
/// FNV-1a 64-bit hash of any bytes, as 16 hex digits.
std::string fnv1a_hex(const std::string& bytes);

}  // namespace carmen::host
