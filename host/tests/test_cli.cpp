// The carmen executable: exit codes, messages, no partial output, determinism across threads.
#include <gtest/gtest.h>

#include <filesystem>

#include "carmen/recon/mlp.h"
#include "carmen/recon/weights_file.h"
#include "run_carmen.h"

namespace {

namespace fs = std::filesystem;

using carmen::testing_cli::run;
using carmen::testing_cli::RunResult;
using carmen::testing_cli::slurp;

class Cli : public carmen::testing_cli::DirTest {
 protected:
  Cli() : DirTest("cli") {}
};

TEST_F(Cli, SameSeedSameBytesWhateverTheThreadCount) {
  const auto a = dir_ / "a.ds", b = dir_ / "b.ds";
  const std::string cfg = std::string(CARMEN_CONFIG_DIR) + "/sim/atm2.yaml";
  ASSERT_EQ(run("simulate --quiet --config " + cfg + " --frames 300 --seed 9 --threads 1 --out " +
                a.string())
                .code,
            0);
  ASSERT_EQ(run("simulate --quiet --config " + cfg + " --frames 300 --seed 9 --threads 2 --out " +
                b.string())
                .code,
            0);
  const std::string da = slurp(a), db = slurp(b);
  EXPECT_GT(da.size(), 300u * 243u * 4u);
  EXPECT_TRUE(da == db) << "datasets differ between 1 and 2 threads";
  const auto c = dir_ / "c.ds";
  ASSERT_EQ(run("simulate --quiet --config " + cfg + " --frames 300 --seed 10 --threads 2 --out " +
                c.string())
                .code,
            0);
  EXPECT_FALSE(slurp(c) == da) << "a different seed gave the same data";
}

TEST_F(Cli, StoredScenarioRecreatesTheDatasetByteForByte) {
  const auto a = dir_ / "a.ds", b = dir_ / "b.ds", cfg = dir_ / "scenario.yaml";
  ASSERT_EQ(run("simulate --quiet --config " + std::string(CARMEN_CONFIG_DIR) +
                "/sim/atm3.yaml --frames 50 --seed 77 --out " + a.string())
                .code,
            0);
  const RunResult info = run("info --scenario " + a.string());
  ASSERT_EQ(info.code, 0);
  std::ofstream(cfg) << info.output;
  ASSERT_EQ(run("simulate --quiet --config " + cfg.string() + " --out " + b.string()).code, 0)
      << info.output;
  EXPECT_TRUE(slurp(a) == slurp(b));
}

TEST_F(Cli, NoisyDiffractiveRunIsDeterministicToo) {
  const auto a = dir_ / "a.ds", b = dir_ / "b.ds";
  ASSERT_EQ(run("simulate --quiet --noise --frames 40 --threads 1 --out " + a.string()).code, 0);
  ASSERT_EQ(run("simulate --quiet --noise --frames 40 --threads 2 --out " + b.string()).code, 0);
  EXPECT_TRUE(slurp(a) == slurp(b));
}

struct BadInput {
  const char* label;
  std::string yaml;  ///< written to dir/bad.yaml; empty: use `args` alone
  std::string args;
  std::string expect;  ///< must appear in the message
};

void PrintTo(const BadInput& b, std::ostream* os) { *os << b.label; }

class CliBadInput : public Cli, public ::testing::WithParamInterface<BadInput> {};

TEST_P(CliBadInput, ExitsWithTwoNamesTheKeyAndWritesNothing) {
  const auto cfg = dir_ / "bad.yaml";
  const auto out = dir_ / "out.ds";
  std::string args = GetParam().args;
  if (!GetParam().yaml.empty()) {
    std::ofstream(cfg) << GetParam().yaml;
    args += " --config " + cfg.string();
  }
  const RunResult r = run("simulate --out " + out.string() + " " + args);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(GetParam().expect), std::string::npos) << r.output;
  if (!GetParam().yaml.empty()) {
    EXPECT_NE(r.output.find("bad.yaml"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
}

const std::string kAtm = "atmosphere: {r0_m: 0.12, layers: [{altitude_m: 0, fraction: 1}]}\n";

INSTANTIATE_TEST_SUITE_P(
    Cases, CliBadInput,
    ::testing::Values(
        BadInput{"unknown_key", kAtm + "telescop: {}\n", "", "telescop"},
        BadInput{"wrong_type", kAtm + "frames: many\n", "", "frames"},
        BadInput{"negative_r0", "atmosphere: {r0_m: -1, layers: [{altitude_m: 0, fraction: 1}]}\n",
                 "", "atmosphere.r0_m"},
        BadInput{"fractions",
                 "atmosphere: {layers: [{altitude_m: 0, fraction: 0.7}, {altitude_m: 9, "
                 "fraction: 0.7}]}\n",
                 "", "atmosphere.layers"},
        BadInput{"missing_config", "", "--config /nonexistent/x.yaml", "/nonexistent/x.yaml"},
        BadInput{"bad_frames_option", "", "--frames 0", "frames"}),
    [](const auto& tp) { return std::string(tp.param.label); });

TEST_F(Cli, FitsOutputHoldsScreensOpdAndPsf) {
  const auto out = dir_ / "d.ds";
  const auto fits = dir_ / "fits";
  const RunResult r =
      run("simulate --quiet --frames 3 --out " + out.string() + " --fits " + fits.string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f :
       {"screen_layer0.fits", "screen_layer3.fits", "target_opd.fits", "psf_frame0.fits"})
    EXPECT_TRUE(fs::exists(fits / f)) << f;
}

TEST_F(Cli, SummaryAndInfoDescribeTheDataset) {
  const auto out = dir_ / "d.ds";
  const RunResult r = run("simulate --frames 20 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("slope rms"), std::string::npos) << r.output;
  const RunResult i = run("info " + out.string());
  ASSERT_EQ(i.code, 0);
  EXPECT_NE(i.output.find("\"nslopes\": 216"), std::string::npos) << i.output;
  EXPECT_NE(i.output.find("\"nmodes\": 27"), std::string::npos);
}

TEST_F(Cli, EvaluateWritesTablesPsfsAndPlots) {
  const auto cfg = dir_ / "eval.yaml";
  std::ofstream(cfg) << "frames: 20\ncases: [" << CARMEN_CONFIG_DIR << "/sim/atm2.yaml]\n"
                     << "reconstructors: {la: {learn_frames: 400}}\n";
  const auto out = dir_ / "out";
  const RunResult r = run("evaluate --quiet --config " + cfg.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"results.json", "results.csv", "results.md", "psf_atm2_la.fits",
                        "psf_atm2.png", "profile_atm2.png", "modes_atm2.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
}

TEST_F(Cli, EvaluateWithNoPlotsWritesTheTablesAndNoPng) {
  const auto cfg = dir_ / "eval.yaml";
  std::ofstream(cfg) << "frames: 20\ncases: [" << CARMEN_CONFIG_DIR << "/sim/atm2.yaml]\n"
                     << "reconstructors: {la: {learn_frames: 400}}\n";
  const auto out = dir_ / "out";
  const RunResult r =
      run("evaluate --quiet --no-plots --config " + cfg.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "results.json"));
  EXPECT_TRUE(fs::exists(out / "psf_atm2_la.fits"));
  for (const auto& f : fs::directory_iterator(out))
    EXPECT_NE(f.path().extension(), ".png") << f.path();
}

TEST_F(Cli, EvaluateWithoutItsWeightsExitsTwoAndWritesNothing) {
  const auto cfg = dir_ / "eval.yaml";
  std::ofstream(cfg) << "cases: [" << CARMEN_CONFIG_DIR << "/sim/atm2.yaml]\n"
                     << "reconstructors: {carmen: {weights: missing.json}}\n";
  const RunResult r =
      run("evaluate --config " + cfg.string() + " --out " + (dir_ / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("reconstructors.carmen.weights"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

/// A small network with every tensor and scaling non-trivial, saved as a weights file.
fs::path save_network(const fs::path& path, int n_in, int n_hidden, int n_out, std::uint64_t seed) {
  carmen::recon::Mlp net(n_in, n_hidden, n_out, seed);
  net.b1.setConstant(0.1f * static_cast<float>(seed));
  net.b2.setConstant(-0.2f);
  net.scaling.in_scale.setConstant(1.5f);
  net.scaling.out_offset.setConstant(3.0f);
  net.scaling.out_scale = 0.25f;
  carmen::recon::save_mlp(path.string(), net, {{"training", {{"seed", seed}}}});
  return path;
}

TEST_F(Cli, EnsembleWritesOneNetworkGivingTheMembersMean) {
  const auto a = save_network(dir_ / "a.json", 6, 5, 4, 1);
  const auto b = save_network(dir_ / "b.json", 6, 7, 4, 2);
  const auto out = dir_ / "e.json";
  const RunResult r = run("ensemble --quiet --weights " + a.string() + " --weights " + b.string() +
                          " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  nlohmann::json record;
  const carmen::recon::Mlp e = carmen::recon::load_mlp(out.string(), 6, 4, &record);
  EXPECT_EQ(e.n_hidden(), 12);
  const auto& members = record.at("training").at("ensemble").at("members");
  ASSERT_EQ(members.size(), 2u);
  EXPECT_EQ(members[1].at("file"), b.string());
  EXPECT_EQ(members[1].at("training").at("seed"), 2);
  const Eigen::MatrixXf x = Eigen::MatrixXf::Random(6, 10);
  const Eigen::MatrixXf mean = (carmen::recon::load_mlp(a.string()).predict(x) +
                                carmen::recon::load_mlp(b.string()).predict(x)) /
                               2.0f;
  EXPECT_LT((e.predict(x) - mean).cwiseAbs().maxCoeff(), 1e-4f * mean.cwiseAbs().maxCoeff());
}

TEST_F(Cli, EnsembleRefusesAMemberOfAnotherShapeOneMemberAndItsInputAsOutput) {
  const auto a = save_network(dir_ / "a.json", 6, 5, 4, 1);
  const auto c = save_network(dir_ / "c.json", 6, 5, 3, 3);
  const auto out = dir_ / "e.json";
  RunResult r = run("ensemble --weights " + a.string() + " --weights " + c.string() + " --out " +
                    out.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(c.string() + ": architecture"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  r = run("ensemble --weights " + a.string() + " --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("two networks or more"), std::string::npos) << r.output;
  const std::string before = slurp(a);
  r = run("ensemble --weights " + a.string() + " --weights " + c.string() + " --out " + a.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--out " + a.string() + ": "), std::string::npos) << r.output;
  EXPECT_EQ(slurp(a), before);
}

TEST_F(Cli, HelpListsTheSubcommands) {
  const RunResult r = run("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* sub : {"simulate", "train", "evaluate", "info"})
    EXPECT_NE(r.output.find(sub), std::string::npos) << sub;
}

}  // namespace
