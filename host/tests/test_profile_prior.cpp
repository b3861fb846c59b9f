// The profile prior (profile_prior.h) against the distribution it documents, and its section
// in a scenario (config.h): parsed, written back by to_json and read again to the same cases.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "carmen/host/config.h"
#include "carmen/host/profile_prior.h"

namespace carmen::host {
namespace {

ProfilePrior broad_prior(long profiles) {
  ProfilePrior p;
  p.profiles = profiles;
  p.seed = 5;
  p.layers_min = 2;
  p.layers_max = 7;
  p.ground_fraction = {0.35, 0.85};
  p.altitude_m = {500.0, 15500.0};
  p.r0_m = {0.08, 0.17};
  p.L0_m = {20.0, 30.0, 50.0};
  return p;
}

TEST(ProfilePrior, EveryProfileLiesInTheSupport) {
  const ProfilePrior p = broad_prior(2000);
  for (const sim::AtmosphereConfig& a : draw_profiles(p)) {
    const long n = static_cast<long>(a.layers.size());
    ASSERT_GE(n, p.layers_min);
    ASSERT_LE(n, p.layers_max);
    EXPECT_EQ(a.layers[0].altitude_m, 0.0);
    EXPECT_GE(a.layers[0].fraction, p.ground_fraction.min);
    EXPECT_LE(a.layers[0].fraction, p.ground_fraction.max);
    double sum = 0.0;
    for (std::size_t i = 0; i < a.layers.size(); ++i) {
      sum += a.layers[i].fraction;
      EXPECT_GT(a.layers[i].fraction, 0.0);
      if (i == 0) continue;
      EXPECT_GE(a.layers[i].altitude_m, p.altitude_m.min);
      EXPECT_LE(a.layers[i].altitude_m, p.altitude_m.max);
      EXPECT_GE(a.layers[i].altitude_m, a.layers[i - 1].altitude_m);
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
    EXPECT_GE(a.r0_m, p.r0_m.min);
    EXPECT_LE(a.r0_m, p.r0_m.max);
    EXPECT_TRUE(a.L0_m == 20.0 || a.L0_m == 30.0 || a.L0_m == 50.0) << a.L0_m;
  }
}

/// The sample moments of 6000 draws against the documented distribution's, within five
/// standard errors each: the layer count and L0 uniform over their values, the ground fraction
/// uniform, log r0 uniform, and each other layer's share of the rest Beta(1, n - 2) (a flat
/// Dirichlet over n - 1 layers), mean 1 / (n - 1).
TEST(ProfilePrior, MomentsMatchTheDocumentedDistribution) {
  const ProfilePrior p = broad_prior(6000);
  const double n = static_cast<double>(p.profiles);
  std::map<long, double> count;
  std::map<double, double> l0;
  double ground = 0.0, log_r0 = 0.0, share4 = 0.0, layers4 = 0.0;
  for (const sim::AtmosphereConfig& a : draw_profiles(p)) {
    count[static_cast<long>(a.layers.size())] += 1.0;
    l0[a.L0_m] += 1.0;
    ground += a.layers[0].fraction;
    log_r0 += std::log(a.r0_m);
    if (a.layers.size() != 4) continue;
    for (std::size_t i = 1; i < 4; ++i)
      share4 += a.layers[i].fraction / (1.0 - a.layers[0].fraction);
    layers4 += 3.0;
  }
  auto se_of_proportion = [&](double q) { return std::sqrt(q * (1.0 - q) / n); };
  for (long k = p.layers_min; k <= p.layers_max; ++k)
    EXPECT_NEAR(count[k] / n, 1.0 / 6.0, 5 * se_of_proportion(1.0 / 6.0)) << k << " layers";
  for (double v : p.L0_m) EXPECT_NEAR(l0[v] / n, 1.0 / 3.0, 5 * se_of_proportion(1.0 / 3.0)) << v;
  EXPECT_NEAR(ground / n, 0.6, 5 * 0.5 / std::sqrt(12.0 * n));
  const double lo = std::log(0.08), hi = std::log(0.17);
  EXPECT_NEAR(log_r0 / n, (lo + hi) / 2, 5 * (hi - lo) / std::sqrt(12.0 * n));
  const double beta_1_2_sd = std::sqrt(2.0 / 36.0);
  EXPECT_NEAR(share4 / layers4, 1.0 / 3.0, 5 * beta_1_2_sd / std::sqrt(layers4));
}

TEST(ProfilePrior, ProfileKDoesNotDependOnHowManyAreDrawn) {
  const auto few = draw_profiles(broad_prior(10));
  const auto many = draw_profiles(broad_prior(50));
  ASSERT_EQ(many.size(), 50u);
  for (std::size_t k = 0; k < few.size(); ++k) {
    ASSERT_EQ(few[k].layers.size(), many[k].layers.size()) << k;
    EXPECT_EQ(few[k].r0_m, many[k].r0_m);
    for (std::size_t i = 0; i < few[k].layers.size(); ++i) {
      EXPECT_EQ(few[k].layers[i].altitude_m, many[k].layers[i].altitude_m);
      EXPECT_EQ(few[k].layers[i].fraction, many[k].layers[i].fraction);
    }
  }
  EXPECT_NE(draw_profiles(broad_prior(1))[0].r0_m, [] {
    ProfilePrior p = broad_prior(1);
    p.seed = 6;
    return draw_profiles(p)[0].r0_m;
  }());
}

TEST(ProfilePrior, AnIncompletePriorIsRefused) {
  EXPECT_THROW(draw_profiles([] {
                 ProfilePrior p = broad_prior(3);
                 p.L0_m.clear();
                 return p;
               }()),
               std::invalid_argument);
  ProfilePrior p;  // no r0 range given
  p.profiles = 3;
  p.L0_m = {30.0};
  EXPECT_THROW(draw_profiles(p), std::invalid_argument);
}

TEST(ProfilePrior, OneLayerProfilesAreTheGroundLayerAlone) {
  ProfilePrior p = broad_prior(20);
  p.layers_max = p.layers_min = 1;
  for (const sim::AtmosphereConfig& a : draw_profiles(p)) {
    ASSERT_EQ(a.layers.size(), 1u);
    EXPECT_EQ(a.layers[0].fraction, 1.0);
  }
}

/// The shipped prior, through the scenario reader and back: the canonical JSON re-creates the
/// same cases (what `carmen info --scenario` relies on) and the same hash.
TEST(ProfilePrior, ScenarioSectionRoundTripsThroughItsJson) {
  const Scenario s = load_scenario(std::string(CARMEN_CONFIG_DIR) + "/training/prior_multi.yaml");
  ASSERT_TRUE(s.prior.has_value());
  ASSERT_EQ(s.cases.size(), 300u);
  EXPECT_EQ(s.cases.front().name, "profile_000");
  EXPECT_EQ(s.cases.back().name, "profile_299");
  const Scenario t = load_scenario_text(to_json(s).dump(), "roundtrip.json", ".");
  ASSERT_EQ(t.cases.size(), s.cases.size());
  for (std::size_t k = 0; k < s.cases.size(); ++k) {
    const auto &a = s.cases[k].atmosphere, &b = t.cases[k].atmosphere;
    EXPECT_EQ(s.cases[k].name, t.cases[k].name);
    EXPECT_EQ(a.r0_m, b.r0_m);
    EXPECT_EQ(a.L0_m, b.L0_m);
    ASSERT_EQ(a.layers.size(), b.layers.size());
    for (std::size_t i = 0; i < a.layers.size(); ++i) {
      EXPECT_EQ(a.layers[i].altitude_m, b.layers[i].altitude_m);
      EXPECT_EQ(a.layers[i].fraction, b.layers[i].fraction);
    }
  }
  EXPECT_EQ(config_hash(s), config_hash(t));
}

std::string prior_error(const std::string& prior_body, const std::string& profiles = "4") {
  const std::string yaml =
      "name: t\natmosphere:\n  profile_prior:\n    profiles: " + profiles + "\n" + prior_body;
  try {
    load_scenario_text(yaml, "test.yaml", ".");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ProfilePrior, BadSectionsAreRefusedNamingTheKey) {
  const std::pair<std::string, std::string> cases[] = {
      {"    ground_fraction: {min: 0.8, max: 0.3}\n", "profile_prior.ground_fraction.max"},
      {"    ground_fraction: {min: 0.3, max: 1.5}\n", "profile_prior.ground_fraction.max"},
      {"    layers: {min: 2.5, max: 4}\n", "profile_prior.layers"},
      {"    layers: {min: 0, max: 4}\n", "profile_prior.layers.min"},
      {"    L0_m: []\n", "profile_prior.L0_m"},
      {"    L0_m: [30, -1]\n", "profile_prior.L0_m"},
      {"    r0_m: {min: 0.1}\n", "profile_prior.r0_m.max"},
      {"    altitudes: {min: 0, max: 1}\n", "profile_prior.altitudes"},
      {"  layers:\n    - {altitude_m: 0, fraction: 1}\n", "atmosphere.layers"},
  };
  for (const auto& [body, key] : cases) {
    const std::string msg = prior_error(body);
    ASSERT_FALSE(msg.empty()) << "accepted:\n" << body;
    EXPECT_NE(msg.find("test.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find(key), std::string::npos) << msg;
  }
  EXPECT_NE(prior_error("", "0").find("profile_prior.profiles"), std::string::npos);
  EXPECT_EQ(prior_error("    seed: 3\n"), "") << "the defaults make a valid prior";
}

}  // namespace
}  // namespace carmen::host
