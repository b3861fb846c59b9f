#include "carmen/host/profile_prior.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "carmen/sim/rng.h"

namespace carmen::host {

namespace {

double uniform_in(sim::Rng& rng, const Interval& i) {
  return i.min + (i.max - i.min) * rng.uniform();
}

sim::AtmosphereConfig draw_profile(const ProfilePrior& p, sim::Rng& rng) {
  sim::AtmosphereConfig a;
  const long span = p.layers_max - p.layers_min + 1;
  const long n = p.layers_min +
                 std::min(span - 1, static_cast<long>(rng.uniform() * static_cast<double>(span)));
  const double ground = n == 1 ? 1.0 : uniform_in(rng, p.ground_fraction);
  a.layers = {sim::LayerConfig{0.0, ground, 0.0, 0.0}};
  std::vector<double> heights(static_cast<std::size_t>(n - 1)), shares(heights.size());
  for (double& h : heights) h = uniform_in(rng, p.altitude_m);
  std::sort(heights.begin(), heights.end());
  double total = 0.0;
  for (double& s : shares) total += s = -std::log(rng.uniform());  // Exp(1): a flat Dirichlet
  for (std::size_t i = 0; i < heights.size(); ++i)
    a.layers.push_back({heights[i], (1.0 - ground) * shares[i] / total, 0.0, 0.0});
  a.r0_m = std::exp(uniform_in(rng, {std::log(p.r0_m.min), std::log(p.r0_m.max)}));
  const auto pick = static_cast<std::size_t>(rng.uniform() * static_cast<double>(p.L0_m.size()));
  a.L0_m = p.L0_m[std::min(pick, p.L0_m.size() - 1)];
  return a;
}

}  // namespace

std::vector<sim::AtmosphereConfig> draw_profiles(const ProfilePrior& prior) {
  // The scenario reader gives only valid priors; a caller building one by hand may not.
  if (prior.L0_m.empty() || !(prior.r0_m.min > 0.0) || prior.r0_m.max < prior.r0_m.min ||
      prior.layers_min < 1 || prior.layers_max < prior.layers_min)
    throw std::invalid_argument(
        "draw_profiles: a prior needs L0 values, 0 < r0 min <= max and 1 <= layers min <= max");
  std::vector<sim::AtmosphereConfig> profiles;
  for (long k = 0; k < prior.profiles; ++k) {
    sim::Rng rng(prior.seed, static_cast<std::uint64_t>(k));
    profiles.push_back(draw_profile(prior, rng));
  }
  return profiles;
}

}  // namespace carmen::host
