// A short paired evaluation on atm2: the ordering of the reconstructors and the results.json
// contract.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "carmen/host/evaluate.h"
#include "carmen/host/simulate.h"
#include "carmen/recon/weights_file.h"

namespace carmen::host {
namespace {

namespace fs = std::filesystem;

class ShortEvaluation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One directory per process: ctest runs each test of the suite in its own process, in
    // parallel.
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("carmen_test_evaluate_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    const std::string configs = CARMEN_CONFIG_DIR;
    // A small CARMEN: 32 training altitudes x 150 frames, 40 epochs (seconds, not minutes).
    std::ofstream(*dir_ / "train.yaml")
        << "name: small_training\nseed: 5\ntelescope: " << configs << "/telescope/wht.yaml\n"
        << "atmosphere: {r0_m: 0.12, L0_m: 30, single_layer_sweep: {altitude_start_m: 0, "
           "altitude_stop_m: 15500, count: 32}}\n";
    const Scenario tr = load_scenario((*dir_ / "train.yaml").string());
    const SampleMatrix s = simulate_samples(tr, 150, 5, 0);
    recon::Mlp net(216, 216, 27, 1);
    recon::TrainConfig tc;
    tc.max_epochs = 40;
    recon::train(net, s.slopes, s.zernikes, tc);
    recon::save_mlp((*dir_ / "carmen.json").string(), net, {});
    SimulateOptions so;  // the same training set as a dataset of seed 6
    so.out = (*dir_ / "train.ds").string();
    so.frames = 150;
    so.seed = 6;
    run_simulate(tr, so);
    std::ofstream(*dir_ / "eval.yaml")
        << "name: short\nframes: 300\nseed: 77\ncases: [" << configs << "/sim/atm2.yaml]\n"
        << "reconstructors:\n  la: {learn_frames: 3000}\n"
        << "  ls: {calibration_frames: 500, altitude_sets: [[0], [0, 6000]], pitches_m: [0.6], "
           "conditionings: [1e-2, 1e-1]}\n"
        << "  carmen_linear: {training: train.yaml, frames_per_altitude: 150}\n"
        << "  linear_prior:\n"
        << "    - {name: same, training: train.yaml, frames_per_case: 150}\n"
        << "    - {name: seeded, training: train.yaml, frames_per_case: 150, seed: 6}\n"
        << "    - {name: ds, dataset: train.ds}\n"
        << "  carmen: {weights: carmen.json}\n"
        << "  networks: [{name: again, weights: carmen.json}]\n"
        << "paired: [la, carmen_linear]\n";
    EvaluateOptions opt;
    opt.config = (*dir_ / "eval.yaml").string();
    opt.out_dir = (*dir_ / "out").string();
    try {
      results_ = new nlohmann::json(run_evaluate(opt));
    } catch (const std::exception& e) {
      setup_error_ = new std::string(e.what());  // reported by every test, never skipped
    }
  }
  void SetUp() override {
    ASSERT_NE(results_, nullptr) << "evaluation failed: " << (setup_error_ ? *setup_error_ : "");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete results_;
    delete setup_error_;
  }
  static fs::path* dir_;
  static nlohmann::json* results_;
  static std::string* setup_error_;
};

fs::path* ShortEvaluation::dir_ = nullptr;
nlohmann::json* ShortEvaluation::results_ = nullptr;
std::string* ShortEvaluation::setup_error_ = nullptr;

TEST_F(ShortEvaluation, ResultsJsonHasTheContractShape) {
  const auto& cases = (*results_)["cases"];
  ASSERT_EQ(cases.size(), 1u);
  EXPECT_EQ(cases[0]["name"], "atm2");
  EXPECT_EQ(cases[0]["frames"], 300);
  for (const char* r : {"uncorrected", "ideal", "ls", "la", "carmen_linear", "carmen"}) {
    ASSERT_TRUE(cases[0]["reconstructors"].contains(r)) << r;
    const auto& m = cases[0]["reconstructors"][r];
    for (const char* k : {"wfe_nm", "wfe_err_nm", "strehl", "fwhm_arcsec", "e50d_arcsec"})
      EXPECT_TRUE(m[k].is_number()) << r << "." << k;
    EXPECT_EQ(m["mode_var_nm2"].size(), 27u) << r;
    EXPECT_TRUE(fs::exists(*dir_ / "out" / m["psf_fits"].get<std::string>()));
  }
  EXPECT_EQ(cases[0]["ls_search"]["trials"].size(), 4u);
  for (const char* f : {"results.json", "results.csv", "results.md"})
    EXPECT_TRUE(fs::exists(*dir_ / "out" / f)) << f;
}

TEST_F(ShortEvaluation, LinearPriorsLearnOnTheirTrainingSetOrOnADatasetsFrames) {
  const auto& c = (*results_)["cases"][0];
  const auto& r = c["reconstructors"];
  // On CARMEN's training set with the same frames and seed it is carmen_linear, bit for bit.
  EXPECT_EQ(r["linear_prior_same"]["wfe_nm"], r["carmen_linear"]["wfe_nm"]);
  EXPECT_EQ(c["paired"]["carmen_linear"]["linear_prior_same"]["wfe_delta_nm"], 0.0);
  EXPECT_EQ(c["paired"]["carmen_linear"]["linear_prior_same"]["wfe_delta_err_nm"], 0.0);
  // A dataset's frames are those `carmen simulate` made: learned on them, the entry is the one
  // simulated with the dataset's seed, and other draws than carmen_linear's.
  EXPECT_EQ(r["linear_prior_ds"]["wfe_nm"], r["linear_prior_seeded"]["wfe_nm"]);
  EXPECT_NE(r["linear_prior_ds"]["wfe_nm"], r["carmen_linear"]["wfe_nm"]);
  EXPECT_NEAR(r["linear_prior_ds"]["wfe_nm"].get<double>(),
              r["carmen_linear"]["wfe_nm"].get<double>(),
              0.05 * r["carmen_linear"]["wfe_nm"].get<double>());
}

TEST_F(ShortEvaluation, ANetworkEntryIsTheSameNetworkAsCarmen) {
  const auto& c = (*results_)["cases"][0];
  EXPECT_EQ(c["reconstructors"]["net_again"]["wfe_nm"], c["reconstructors"]["carmen"]["wfe_nm"]);
  EXPECT_EQ(c["order"].back(), "net_again");
}

TEST_F(ShortEvaluation, PairedDifferencesCoverEveryOtherEntryWithSmallerErrors) {
  const auto& c = (*results_)["cases"][0];
  const auto& r = c["reconstructors"];
  for (const char* ref : {"la", "carmen_linear"}) {
    const auto& p = c["paired"][ref];
    EXPECT_FALSE(p.contains(ref)) << ref;
    EXPECT_EQ(p.size(), c["order"].size() - 1) << ref;
    for (const char* name : {"ls", "carmen", "linear_prior_ds"}) {
      if (name == std::string(ref)) continue;
      const double delta = p[name]["wfe_delta_nm"], err = p[name]["wfe_delta_err_nm"];
      const double wa = r[name]["wfe_nm"], wb = r[ref]["wfe_nm"];
      EXPECT_NEAR(delta, wa - wb, 1e-9 * wb) << name << " - " << ref;
      EXPECT_GT(err, 0.0) << name << " - " << ref;
      // Both see the same frames: the difference is known far better than either WFE.
      EXPECT_LT(err,
                std::hypot(r[name]["wfe_err_nm"].get<double>(), r[ref]["wfe_err_nm"].get<double>()))
          << name << " - " << ref;
    }
  }
  std::ifstream md(*dir_ / "out" / "results.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("| reconstructor | WFE - la (nm), paired |"), std::string::npos);
}

TEST_F(ShortEvaluation, IdealBeatsEveryReconstructorWhichBeatsUncorrected) {
  const auto& r = (*results_)["cases"][0]["reconstructors"];
  const double ideal = r["ideal"]["wfe_nm"], unc = r["uncorrected"]["wfe_nm"];
  for (const char* name : {"ls", "la", "carmen_linear", "carmen"}) {
    const double w = r[name]["wfe_nm"];
    EXPECT_LT(ideal, w) << name;
    EXPECT_LT(w, unc) << name;
    EXPECT_GT(r[name]["strehl"].get<double>(), r["uncorrected"]["strehl"].get<double>()) << name;
  }
  // The ideal residual has no error in modes 2..28 by construction; uncorrected has all of it.
  for (const auto& v : r["ideal"]["mode_var_nm2"]) EXPECT_LT(v.get<double>(), 1e-6);
}

TEST_F(ShortEvaluation, UncorrectedWfeFollowsVonKarmanTheory) {
  // 300 frames: the MC error is reported; theory for atm2 on this pupil is 979 nm.
  const auto& u = (*results_)["cases"][0]["reconstructors"]["uncorrected"];
  const double wfe = u["wfe_nm"], err = u["wfe_err_nm"];
  EXPECT_NEAR(wfe, 979.2, 4.0 * err) << "+- " << err;
}

}  // namespace
}  // namespace carmen::host

namespace carmen::host {
namespace {

class EvaluationConfigFile : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = fs::temp_directory_path() / ("carmen_eval_cfg_" + std::to_string(getpid()) + ".yaml");
  }
  void TearDown() override { fs::remove(path_); }
  std::string error(const std::string& yaml) {
    std::ofstream(path_) << yaml;
    try {
      load_evaluation(path_.string());
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path path_;
  const std::string atm2_ = std::string(CARMEN_CONFIG_DIR) + "/sim/atm2.yaml";
};

TEST_F(EvaluationConfigFile, OverridesCalibrationProfilesAndPooledCases) {
  std::ofstream(path_) << "cases:\n  - " << atm2_ << "\n  - {scenario: " << atm2_
                       << ", name: low_r0, set: {atmosphere.r0_m: 0.07, wfs.noise: true, "
                          "wfs.diffractive.photons_per_subap: 30}, calibrate_on: "
                       << atm2_ << "}\ncombined: [{name: both, cases: [atm2, low_r0]}]\n"
                       << "reconstructors: {la: {learn: both}}\n";
  const EvaluationConfig c = load_evaluation(path_.string());
  ASSERT_EQ(c.cases.size(), 2u);
  EXPECT_EQ(c.cases[1].name, "low_r0");
  EXPECT_DOUBLE_EQ(c.cases[1].scenario.cases[0].atmosphere.r0_m, 0.07);
  EXPECT_TRUE(c.cases[1].scenario.sim.wfs.noise);
  EXPECT_EQ(c.cases[1].scenario.sim.wfs.model, sim::WfsModel::kDiffractive);
  EXPECT_DOUBLE_EQ(c.cases[1].scenario.sim.wfs.diffractive.photons_per_subap, 30.0);
  EXPECT_TRUE(c.cases[1].calibrate_on.has_value());
  ASSERT_EQ(c.combined.size(), 1u);
  EXPECT_EQ(c.la->learn, LearnApplyConfig::Learn::kBoth);
}

TEST(EvaluationConfigs, EveryShippedEvaluationLoads) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(std::string(CARMEN_CONFIG_DIR) + "/eval")) {
    if (e.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(load_evaluation(e.path().string())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 10);
}

TEST_F(EvaluationConfigFile, MistakesNameTheFileAndKey) {
  std::string e = error("cases: [{scenario: " + atm2_ + ", set: {atmosphere.r00_m: 1}}]\n");
  EXPECT_NE(e.find("atmosphere.r00_m"), std::string::npos) << e;
  EXPECT_NE(e.find(path_.string()), std::string::npos) << e;
  e = error("cases: [" + atm2_ + "]\ncombined: [{name: x, cases: [atm2, nope]}]\n");
  EXPECT_NE(e.find("nope"), std::string::npos) << e;
  e = error("cases: [" + atm2_ + "]\nreconstructors: {lsq: {}}\n");
  EXPECT_NE(e.find("lsq"), std::string::npos) << e;
  e = error("cases: [" + atm2_ + ", " + atm2_ + "]\n");
  EXPECT_NE(e.find("duplicate"), std::string::npos) << e;
  e = error("cases: [" + std::string(CARMEN_CONFIG_DIR) + "/training/carmen_paper.yaml]\n");
  EXPECT_NE(e.find("exactly one"), std::string::npos) << e;
}

TEST_F(EvaluationConfigFile, LinearPriorMistakesNameTheItemAndKey) {
  const std::string head = "cases: [" + atm2_ + "]\nreconstructors:\n  linear_prior:\n";
  const std::string train = std::string(CARMEN_CONFIG_DIR) + "/training/reduced.yaml";
  std::string e = error(head + "    - {name: a, training: " + train + ", dataset: x.ds}\n");
  EXPECT_NE(e.find("reconstructors.linear_prior[0].training"), std::string::npos) << e;
  EXPECT_NE(e.find("exactly one"), std::string::npos) << e;
  e = error(head + "    - {name: a, dataset: x.ds, seed: 3}\n");
  EXPECT_NE(e.find("linear_prior[0].seed"), std::string::npos) << e;
  e = error(head + "    - {name: a/b, training: " + train + "}\n");
  EXPECT_NE(e.find("linear_prior[0].name"), std::string::npos) << e;
  e = error(head + "    - {name: a, training: " + train + "}\n    - {name: a, dataset: x.ds}\n");
  EXPECT_NE(e.find("duplicate name: linear_prior_a"), std::string::npos) << e;
  e = error(head + "    - {name: a, training: " + train + ", frames_per_case: 1000000}\n");
  EXPECT_NE(e.find("linear_prior[0].frames_per_case"), std::string::npos) << e;
  e = error("cases: [" + atm2_ + "]\npaired: [la, la]\n");
  EXPECT_NE(e.find("paired"), std::string::npos) << e;
}

TEST_F(EvaluationConfigFile, APairedReferenceMustBeAnEntryOfTheEvaluation) {
  std::ofstream(path_) << "cases: [" << atm2_ << "]\nreconstructors: {la: {learn_frames: 100}}\n"
                       << "paired: [carmen]\n";
  EvaluateOptions opt;
  opt.config = path_.string();
  opt.out_dir =
      (fs::temp_directory_path() / ("carmen_paired_" + std::to_string(getpid()))).string();
  try {
    run_evaluate(opt);
    ADD_FAILURE() << "a paired reference that is no entry was taken";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("paired: 'carmen'"), std::string::npos) << m;
    EXPECT_NE(m.find("uncorrected, ideal, la"), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(opt.out_dir));
}

TEST_F(EvaluationConfigFile, EachCaseGivesOneCaseAPriorProfileAndSetMovesALayer) {
  const std::string configs = CARMEN_CONFIG_DIR;
  std::ofstream(path_) << "cases:\n  - {scenario: " << configs
                       << "/sim/study_outside.yaml, each_case: true, set: {atmosphere.r0_m: 0.1}}\n"
                       << "  - {scenario: " << configs << "/sim/study_two_layer.yaml, name: up, "
                       << "set: {atmosphere.layers.1.altitude_m: 9000}}\n";
  const EvaluationConfig c = load_evaluation(path_.string());
  const Scenario prior = load_scenario(configs + "/sim/study_outside.yaml");
  ASSERT_EQ(c.cases.size(), prior.cases.size() + 1);
  for (std::size_t k = 0; k < prior.cases.size(); ++k) {
    const EvaluationConfig::Case& e = c.cases[k];
    EXPECT_EQ(e.name, "outside." + prior.cases[k].name);
    ASSERT_EQ(e.scenario.cases.size(), 1u);
    EXPECT_FALSE(e.scenario.prior.has_value());  // its layers describe it now
    EXPECT_DOUBLE_EQ(e.scenario.cases[0].atmosphere.r0_m, 0.1);
    ASSERT_EQ(e.scenario.cases[0].atmosphere.layers.size(),
              prior.cases[k].atmosphere.layers.size());
    for (std::size_t i = 0; i < e.scenario.cases[0].atmosphere.layers.size(); ++i)
      EXPECT_EQ(e.scenario.cases[0].atmosphere.layers[i].altitude_m,
                prior.cases[k].atmosphere.layers[i].altitude_m);
  }
  const auto& up = c.cases.back().scenario.cases[0].atmosphere;
  EXPECT_EQ(up.layers[0].altitude_m, 0.0);
  EXPECT_EQ(up.layers[1].altitude_m, 9000.0);
  std::string e = error("cases: [{scenario: " + configs +
                        "/sim/study_two_layer.yaml, set: {atmosphere.layers.2.altitude_m: 1}}]\n");
  EXPECT_NE(e.find("atmosphere.layers.2.altitude_m: the profile has 2 layers"), std::string::npos)
      << e;
  e = error("cases: [" + configs + "/sim/study_outside.yaml]\n");
  EXPECT_NE(e.find("each_case: true"), std::string::npos) << e;
}

TEST_F(EvaluationConfigFile, PairedAcrossRefusesCasesThatDoNotShareTheirFrames) {
  const std::string head = "cases:\n  - " + atm2_ + "\n  - {scenario: " + atm2_ +
                           ", name: noisy, set: {wfs.noise: true}}\n  - {scenario: " + atm2_ +
                           ", name: low_r0, set: {atmosphere.r0_m: 0.08}}\npaired_across:\n";
  EXPECT_EQ(error(head + "  - {name: ok, a: [noisy, la], b: [atm2, la]}\n"), "");
  std::string e = error(head + "  - {name: bad, a: [low_r0, la], b: [atm2, la]}\n");
  EXPECT_NE(e.find("paired_across[0].b"), std::string::npos) << e;
  EXPECT_NE(e.find("do not share their test frames"), std::string::npos) << e;
  e = error(head + "  - {name: bad, a: [nope, la], b: [atm2, la]}\n");
  EXPECT_NE(e.find("no case named 'nope'"), std::string::npos) << e;
  e = error(head + "  - {name: bad, a: noisy, b: [atm2, la]}\n");
  EXPECT_NE(e.find("expected [case, reconstructor]"), std::string::npos) << e;
  // A combined case's frames are its parts': only another sequence of the same parts pairs.
  const std::string both =
      "combined:\n  - {name: both, cases: [atm2, low_r0]}\n"
      "  - {name: both_noisy, cases: [noisy, low_r0]}\n";
  const std::string head2 = head.substr(0, head.find("paired_across")) + both + "paired_across:\n";
  EXPECT_EQ(error(head2 + "  - {name: ok, a: [both_noisy, la], b: [both, la]}\n"), "");
  e = error(head2 + "  - {name: bad, a: [both, la], b: [atm2, la]}\n");
  EXPECT_NE(e.find("do not share their test frames"), std::string::npos) << e;
}

TEST_F(EvaluationConfigFile, TwoEntriesThatWouldWriteOnePsfFileAreRefused) {
  std::ofstream(path_) << "cases:\n  - {scenario: " << atm2_
                       << ", name: x}\n  - {scenario: " << atm2_
                       << ", name: x_net}\nreconstructors:\n  la: {learn_frames: 100}\n"
                       << "  networks: [{name: la, weights: " << path_.string() << "}]\n";
  EvaluateOptions opt;
  opt.config = path_.string();
  opt.out_dir = (fs::temp_directory_path() / ("carmen_psf_" + std::to_string(getpid()))).string();
  try {
    run_evaluate(opt);
    ADD_FAILURE() << "two entries writing psf_x_net_la.fits were taken";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("would both write psf_x_net_la.fits"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(opt.out_dir));
}

TEST_F(EvaluationConfigFile, CommandLineEntriesAreCheckedBeforeAnyWork) {
  std::ofstream(path_) << "cases: [" << atm2_ << "]\nreconstructors:\n  la: {learn_frames: 100}\n"
                       << "  networks: [{name: a, weights: " << path_.string() << "}]\n";
  auto refusal = [&](const std::vector<std::string>& nets, const std::vector<std::string>& priors,
                     const std::vector<std::string>& paired) {
    EvaluateOptions opt;
    opt.config = path_.string();
    opt.out_dir = (fs::temp_directory_path() / ("carmen_cli_" + std::to_string(getpid()))).string();
    opt.networks = nets;
    opt.linear_priors = priors;
    opt.paired = paired;
    try {
      run_evaluate(opt);
    } catch (const ConfigError& e) {
      EXPECT_FALSE(fs::exists(opt.out_dir));
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(refusal({"noequals"}, {}, {}).find("--network 'noequals': expected NAME=FILE"),
            std::string::npos);
  EXPECT_NE(refusal({"b/c=x.json"}, {}, {}).find("expected NAME=FILE"), std::string::npos);
  EXPECT_NE(refusal({"a=" + path_.string()}, {}, {}).find("two reconstructors are named 'net_a'"),
            std::string::npos);
  EXPECT_NE(
      refusal({}, {"p=/nonexistent.ds"}, {}).find("--linear-prior p: dataset /nonexistent.ds"),
      std::string::npos);
  EXPECT_NE(refusal({}, {}, {"linear_prior_q"}).find("paired: 'linear_prior_q' is none"),
            std::string::npos);
}

TEST(PairedAcross, NoisyAndGeometricSlopesShareTheirTruthFrameByFrame) {
  const fs::path dir = fs::temp_directory_path() / ("carmen_across_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string atm2 = std::string(CARMEN_CONFIG_DIR) + "/sim/atm2.yaml";
  std::ofstream(dir / "eval.yaml")
      << "frames: 24\nseed: 3\ncases:\n  - " << atm2 << "\n  - {scenario: " << atm2
      << ", name: noisy, set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 30}}\n"
      << "reconstructors: {la: {learn_frames: 300}}\n"
      << "paired_across:\n  - {name: noise, a: [noisy, la], b: [atm2, la]}\n"
      << "  - {name: truth, a: [noisy, ideal], b: [atm2, ideal]}\n";
  EvaluateOptions opt;
  opt.config = (dir / "eval.yaml").string();
  opt.out_dir = (dir / "out").string();
  const nlohmann::json r = run_evaluate(opt);
  const auto& geo = r["cases"][0]["reconstructors"];
  const auto& noisy = r["cases"][1]["reconstructors"];
  // The truth is the same: the bounds, which depend on nothing else, agree to the bit.
  EXPECT_EQ(geo["uncorrected"]["wfe_nm"], noisy["uncorrected"]["wfe_nm"]);
  EXPECT_EQ(r["paired_across"][1]["wfe_delta_nm"], 0.0);
  EXPECT_EQ(r["paired_across"][1]["wfe_delta_err_nm"], 0.0);
  const auto& p = r["paired_across"][0];
  EXPECT_EQ(p["name"], "noise");
  EXPECT_NEAR(p["wfe_delta_nm"].get<double>(),
              noisy["la"]["wfe_nm"].get<double>() - geo["la"]["wfe_nm"].get<double>(), 1e-9);
  EXPECT_GT(p["wfe_delta_nm"].get<double>(), 0.0);  // 30 photons cost L+A
  EXPECT_GT(p["wfe_delta_err_nm"].get<double>(), 0.0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace carmen::host
