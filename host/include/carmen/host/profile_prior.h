// A prior over turbulence profiles: the documented distribution a training or test set draws
// its multi-layer profiles from (the `atmosphere.profile_prior` section of a scenario,
// docs/configuration.md), one case per profile.
#pragma once

#include <cstdint>
#include <vector>

#include "carmen/sim/atmosphere.h"

namespace carmen::host {

/// A closed interval [min, max].
struct Interval {
  double min = 0.0, max = 0.0;
};

/// Each profile k is drawn on its own stream, sim::Rng(seed, k), so profile k does not depend
/// on how many are drawn:
/// - the number of layers n is uniform over the integers [layers_min, layers_max];
/// - the first layer is the ground layer (0 m), with a Cn2 fraction uniform in ground_fraction
///   (1 when n = 1);
/// - the n - 1 others have altitudes uniform in altitude_m (sorted) and share the rest of the
///   Cn2, 1 - ground, in fractions uniform on the simplex (a flat Dirichlet);
/// - r0 (at 500 nm) is log-uniform in r0_m, and L0 one of L0_m's values, each equally likely
///   (a short list: the simulator builds one screen generator per distinct L0).
struct ProfilePrior {
  long profiles = 0;
  std::uint64_t seed = 1;
  long layers_min = 1, layers_max = 1;
  Interval ground_fraction{1.0, 1.0};
  Interval altitude_m{0.0, 0.0};
  Interval r0_m;
  std::vector<double> L0_m;
};

/// The prior's profiles, profile k at [k]. Throws std::invalid_argument for a prior without
/// L0 values or with an empty r0 or layer-count range (the scenario reader refuses those).
std::vector<sim::AtmosphereConfig> draw_profiles(const ProfilePrior& prior);

}  // namespace carmen::host
