// Shards and merge: N shards merged give what one run gives (datasets byte for byte, the
// evaluation's results and PSFs, the quantisation study), for N = 1, 2, 3, 7; the exact sums
// that make it so; the Slurm array script and GNU parallel run as documented; and the sets
// merge refuses. Every comparison is of a real one-run output against real merged shards.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>

#include "carmen/host/exact_sum.h"
#include "carmen/host/montecarlo.h"
#include "carmen/host/quantize.h"
#include "carmen/host/shard.h"
#include "carmen/host/simulate.h"
#include "carmen/recon/linear.h"
#include "carmen/recon/mlp.h"
#include "carmen/recon/weights_file.h"
#include "run_carmen.h"

namespace carmen::host {
namespace {

namespace fs = std::filesystem;
using testing_cli::run;
using testing_cli::slurp;

const std::string kConfigs = CARMEN_CONFIG_DIR;

fs::path scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("carmen_test_shard_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Every file under a (relative name -> bytes).
std::map<std::string, std::string> files_of(const fs::path& a) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(a))
    if (e.is_regular_file()) m[fs::relative(e.path(), a).string()] = slurp(e.path());
  return m;
}

/// Two output directories hold the same files with the same bytes (lines containing `skip`
/// left out: the command line that made them).
void expect_same_outputs(const fs::path& one, const fs::path& merged,
                         const std::string& skip = "") {
  const auto a = files_of(one), b = files_of(merged);
  std::vector<std::string> na, nb;
  for (const auto& [k, v] : a) na.push_back(k);
  for (const auto& [k, v] : b) nb.push_back(k);
  ASSERT_EQ(na, nb) << one << " and " << merged << " hold other files";
  auto strip = [&](const std::string& text) {
    if (skip.empty()) return text;
    std::string out, line;
    std::istringstream in(text);
    while (std::getline(in, line))
      if (line.find(skip) == std::string::npos) out += line + "\n";
    return out;
  };
  for (const auto& [k, v] : a) EXPECT_TRUE(strip(v) == strip(b.at(k))) << k << " differs";
}

std::string shard_list(const fs::path& d, const std::string& stem, int n, const std::string& ext) {
  std::string s;
  for (int i = n; i >= 1; --i) s += " " + (d / (stem + std::to_string(i) + ext)).string();
  return s;  // in reverse order: merge sorts them
}

// ---- the exact sums ----

TEST(ExactSum, TheSumDoesNotDependOnTheOrderAndRoundsTheExactValue) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> terms;
  for (int i = 0; i < 5000; ++i) terms.push_back(std::ldexp(u(rng), static_cast<int>(i % 80) - 40));
  ExactSum a;
  for (double t : terms) a.add(t);
  long double ref = 0.0L;
  for (double t : terms) ref += t;  // 64-bit mantissa: close, not exact
  std::shuffle(terms.begin(), terms.end(), rng);
  ExactSum b, c1, c2;
  for (double t : terms) b.add(t);
  for (std::size_t i = 0; i < terms.size(); ++i) (i < 1234 ? c1 : c2).add(terms[i]);
  c1.add(c2);
  EXPECT_TRUE(a == b);
  EXPECT_TRUE(a == c1);
  EXPECT_NEAR(a.value(), static_cast<double>(ref), 1e-12 * std::fabs(static_cast<double>(ref)));
  // Cancellation is exact: adding the negated terms gives zero.
  for (double t : terms) b.add(-t);
  EXPECT_EQ(b.value(), 0.0);
  EXPECT_TRUE(from_limbs(to_limbs({a}))[0] == a);
  for (double x : {0.1, -1e-30, 3.5e40, std::ldexp(1.0, -200), -std::ldexp(1.0, 149)}) {
    ExactSum one;
    one.add(x);
    EXPECT_EQ(one.value(), x) << "a single term is held exactly";
  }
  ExactSum tiny;
  tiny.add(std::ldexp(1.0, -201));  // below the unit: dropped
  EXPECT_EQ(tiny.value(), 0.0);
  EXPECT_THROW(a.add(std::ldexp(1.0, 150)), std::overflow_error);
  EXPECT_THROW(a.add(NAN), std::domain_error);
}

// ---- the partition ----

TEST(ShardSpec, PartitionIsContiguousAndCoversEveryFrameOnce) {
  for (long total : {7L, 10L, 1000L, 1001L})
    for (long n : {1L, 2L, 3L, 7L}) {
      long next = 0;
      for (long i = 1; i <= n; ++i) {
        const FrameRange r = shard_range({i, n}, total, "frames");
        EXPECT_EQ(r.first, next);
        EXPECT_GE(r.count, total / n);
        EXPECT_LE(r.count, total / n + 1);
        next = r.end();
      }
      EXPECT_EQ(next, total);
    }
  EXPECT_THROW(shard_range({1, 8}, 7, "frames"), ConfigError);
  EXPECT_EQ(parse_shard("3/7").index, 3);
  for (const char* bad : {"0/3", "4/3", "1/0", "1", "a/b", "1/3x", "-1/3", "/3"})
    EXPECT_THROW(parse_shard(bad), ConfigError) << bad;
}

// ---- the engine: slices across its blocks ----

TEST(MonteCarloShards, SlicesMergedAreTheWholeRunBitForBit) {
  const Scenario sc = load_scenario(kConfigs + "/sim/atm2.yaml");
  const SampleMatrix s = simulate_samples(sc, 300, 77, 0);
  const auto la = std::make_shared<recon::LinearReconstructor>(
      recon::LinearEstimator::learn(s.slopes, s.zernikes, 1e-3));
  const auto mlp = std::make_shared<recon::MlpReconstructor>(recon::Mlp(216, 24, 27, 1));
  const std::vector<McEntry> entries = {{"ideal", nullptr}, {"la", la}, {"mlp", mlp}};
  McOptions o;
  o.frames = 600;  // three blocks, the last partial
  o.seed = 8;
  o.psf_frames = 12;
  o.keep_frame_errors = true;
  o.threads = 2;
  const McCase one = MonteCarlo(sc, o).run(entries);
  // Slices whose edges fall inside blocks, merged, on another thread count.
  McCase merged;
  for (const auto& [first, count] : {std::pair{0L, 5L}, {5L, 300L}, {305L, 295L}}) {
    o.first = first;
    o.count = count;
    o.threads = 1;
    const McCase part = MonteCarlo(sc, o).run(entries);
    if (merged.sums.empty())
      merged = part;
    else
      for (std::size_t e = 0; e < entries.size(); ++e) merged.sums[e].merge(part.sums[e]);
  }
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const McSums &a = one.sums[e], &b = merged.sums[e];
    EXPECT_EQ(a.frames, b.frames);
    EXPECT_EQ(a.psf_frames, b.psf_frames);
    EXPECT_EQ(a.frame_e2, b.frame_e2) << one.order[e];
    EXPECT_EQ(a.var_sum, b.var_sum) << one.order[e];
    EXPECT_EQ(a.var_sum2, b.var_sum2) << one.order[e];
    EXPECT_TRUE(a.mode_sum == b.mode_sum) << one.order[e];
    EXPECT_TRUE(a.psf_sum.size() == b.psf_sum.size() && (a.psf_sum == b.psf_sum).all())
        << one.order[e];
  }
}

// ---- carmen simulate ----

class SimulateShards : public ::testing::TestWithParam<int> {};

TEST_P(SimulateShards, MergedDatasetIsTheOneRunsByteForByte) {
  const int n = GetParam();
  const fs::path d = scratch("simulate" + std::to_string(n));
  const std::string common =
      "simulate --quiet --config " + kConfigs + "/sim/atm2.yaml --frames 50 --seed 4";
  ASSERT_EQ(run(common + " --out " + (d / "one.ds").string()).code, 0);
  for (int i = 1; i <= n; ++i) {
    const auto r = run(common + " --shard " + std::to_string(i) + "/" + std::to_string(n) +
                       " --out " + (d / ("s" + std::to_string(i) + ".ds")).string());
    ASSERT_EQ(r.code, 0) << r.output;
  }
  const auto m = run("merge --out " + (d / "merged.ds").string() + shard_list(d, "s", n, ".ds"));
  ASSERT_EQ(m.code, 0) << m.output;
  const std::string one = slurp(d / "one.ds"), merged = slurp(d / "merged.ds");
  EXPECT_EQ(one.size(), merged.size());
  EXPECT_TRUE(one == merged) << "the merged dataset differs from the one run's";
  if (!HasFailure()) fs::remove_all(d);
}

INSTANTIATE_TEST_SUITE_P(N, SimulateShards, ::testing::Values(1, 2, 3, 7));

// ---- carmen evaluate ----

/// A tiny CARMEN and its quantised network, shared by the evaluation and study tests.
void tiny_network(const fs::path& d) {
  std::ofstream(d / "train.yaml")
      << "name: tiny_training\nseed: 5\ntelescope: " << kConfigs << "/telescope/wht.yaml\n"
      << "atmosphere: {r0_m: 0.12, L0_m: 30, single_layer_sweep: {altitude_start_m: 0, "
         "altitude_stop_m: 15500, count: 4}}\n";
  const SampleMatrix s = simulate_samples(load_scenario((d / "train.yaml").string()), 60, 5, 0);
  recon::Mlp net(216, 16, 27, 1);
  recon::TrainConfig tc;
  tc.max_epochs = 3;
  recon::train(net, s.slopes, s.zernikes, tc);
  recon::save_mlp((d / "carmen.json").string(), net, {});
  QuantizeOptions q;
  q.weights = (d / "carmen.json").string();
  q.precision = kConfigs + "/precision/default.yaml";
  q.out_dir = (d / "net").string();
  run_quantize(q);
}

/// Two cases pooled; LS, L+A, CARMEN and carmen_fixed (whose paired errors need every
/// frame's residual).
void tiny_evaluation(const fs::path& d, long frames) {
  std::ofstream(d / "eval.yaml")
      << "name: tiny\nframes: " << frames << "\nseed: 77\ncases: [" << kConfigs
      << "/sim/atm2.yaml, " << kConfigs << "/sim/atm1.yaml]\n"
      << "combined: [{name: pooled, cases: [atm2, atm1]}]\n"
      << "reconstructors:\n  la: {learn_frames: 300}\n"
      << "  ls: {calibration_frames: 60, altitude_sets: [[0]], pitches_m: [0.6], "
         "conditionings: [1e-2]}\n"
      << "  carmen: {weights: carmen.json}\n  carmen_fixed: {net: net}\n";
}

class EvaluateShards : public ::testing::TestWithParam<int> {};

TEST_P(EvaluateShards, MergedResultsArePsfsAndPlotsOfTheOneRun) {
  const int n = GetParam();
  const fs::path d = scratch("evaluate" + std::to_string(n));
  tiny_network(d);
  tiny_evaluation(d, 28);
  const std::string common = "evaluate --quiet --config " + (d / "eval.yaml").string();
  const auto one = run(common + " --threads 2 --out " + (d / "one").string());
  ASSERT_EQ(one.code, 0) << one.output;
  for (int i = 1; i <= n; ++i) {
    const auto r = run(common + " --shard " + std::to_string(i) + "/" + std::to_string(n) +
                       " --threads 1 --out " + (d / ("s" + std::to_string(i))).string());
    ASSERT_EQ(r.code, 0) << r.output;
  }
  const auto m = run("merge --quiet --out " + (d / "merged").string() + shard_list(d, "s", n, ""));
  ASSERT_EQ(m.code, 0) << m.output;
  expect_same_outputs(d / "one", d / "merged");
  const nlohmann::json r = nlohmann::json::parse(slurp(d / "merged" / "results.json"));
  EXPECT_EQ(r["cases"].size(), 3u);
  EXPECT_EQ(r["cases"][2]["frames"], 56);
  EXPECT_TRUE(r["cases"][0]["hardware"]["carmen_fixed"].contains("wfe_delta_err_nm"));
  if (!HasFailure()) fs::remove_all(d);
}

INSTANTIATE_TEST_SUITE_P(N, EvaluateShards, ::testing::Values(1, 2, 3, 7));

// ---- carmen qstudy ----

class QstudyShards : public ::testing::TestWithParam<int> {};

TEST_P(QstudyShards, MergedStudyIsTheOneRuns) {
  const int n = GetParam();
  const fs::path d = scratch("qstudy" + std::to_string(n));
  tiny_network(d);
  std::ofstream(d / "study.yaml")
      << "name: tiny\ncases: [" << kConfigs << "/sim/atm1.yaml, " << kConfigs << "/sim/atm3.yaml]\n"
      << "frames: 140\ncalibration_frames: 21\npsf_frames: 10\nseed: 9\n"
      << "base: " << kConfigs << "/precision/study_base.yaml\n"
      << "widths: {input: [6, 10], w2: [6, 12]}\nsigmoid: {table: [64], plan: true}\n"
      << "accumulators: [16, 24]\nthresholds: {relative: 0.01, absolute_nm: 0.5}\n";
  const std::string common = "qstudy --quiet --config " + (d / "study.yaml").string() +
                             " --weights " + (d / "carmen.json").string();
  const auto one = run(common + " --out " + (d / "one").string());
  ASSERT_EQ(one.code, 0) << one.output;
  for (int i = 1; i <= n; ++i) {
    const auto r = run(common + " --shard " + std::to_string(i) + "/" + std::to_string(n) +
                       " --out " + (d / ("s" + std::to_string(i))).string());
    ASSERT_EQ(r.code, 0) << r.output;
  }
  const auto m = run("merge --quiet --out " + (d / "merged").string() + shard_list(d, "s", n, ""));
  ASSERT_EQ(m.code, 0) << m.output;
  // The same numbers; only the command line recorded differs.
  expect_same_outputs(d / "one", d / "merged", CARMEN_EXE);
  nlohmann::json a = nlohmann::json::parse(slurp(d / "one" / "quantisation.json"));
  nlohmann::json b = nlohmann::json::parse(slurp(d / "merged" / "quantisation.json"));
  a.erase("command");
  b.erase("command");
  EXPECT_EQ(a, b);
  if (!HasFailure()) fs::remove_all(d);
}

INSTANTIATE_TEST_SUITE_P(N, QstudyShards, ::testing::Values(1, 2, 3, 7));

/// --no-plots: qstudy and merge write their tables and no PNG (the plots drawn by default).
TEST(NoPlots, QstudyAndMergeWriteNoPng) {
  const fs::path d = scratch("noplots");
  tiny_network(d);
  std::ofstream(d / "study.yaml")
      << "name: tiny\ncases: [" << kConfigs << "/sim/atm1.yaml]\n"
      << "frames: 100\ncalibration_frames: 21\npsf_frames: 10\nseed: 9\n"
      << "base: " << kConfigs << "/precision/study_base.yaml\n"
      << "widths: {input: [10]}\nsigmoid: {table: [64]}\naccumulators: [24]\n"
      << "thresholds: {relative: 0.01, absolute_nm: 0.5}\n";
  const std::string common = "qstudy --quiet --config " + (d / "study.yaml").string() +
                             " --weights " + (d / "carmen.json").string();
  const auto pngs = [](const fs::path& dir) {
    int n = 0;
    for (const auto& f : fs::directory_iterator(dir)) n += f.path().extension() == ".png";
    return n;
  };
  ASSERT_EQ(run(common + " --no-plots --out " + (d / "one").string()).code, 0);
  EXPECT_TRUE(fs::exists(d / "one" / "quantisation.json"));
  EXPECT_EQ(pngs(d / "one"), 0);
  ASSERT_EQ(run(common + " --shard 1/1 --out " + (d / "s1").string()).code, 0);
  const auto m =
      run("merge --quiet --no-plots --out " + (d / "merged").string() + " " + (d / "s1").string());
  ASSERT_EQ(m.code, 0) << m.output;
  EXPECT_TRUE(fs::exists(d / "merged" / "quantisation.json"));
  EXPECT_EQ(pngs(d / "merged"), 0);
  ASSERT_EQ(run(common + " --out " + (d / "plotted").string()).code, 0);
  EXPECT_GT(pngs(d / "plotted"), 0);
  if (!HasFailure()) fs::remove_all(d);
}

// ---- the scheduler examples ----

/// A bare evaluation (the bounds only): seconds per shard.
void bare_evaluation(const fs::path& d, long frames, std::uint64_t seed = 77) {
  std::ofstream(d / "eval.yaml") << "name: bare\nframes: " << frames << "\nseed: " << seed
                                 << "\ncases: [" << kConfigs << "/sim/atm2.yaml]\n";
}

TEST(SlurmArray, TheArrayScriptsTasksAndItsDependentMergeGiveTheOneRun) {
  const fs::path d = scratch("slurm");
  bare_evaluation(d, 40);
  const std::string script = std::string(CARMEN_SCRIPTS_DIR) + "/slurm/evaluate_array.sbatch";
  const std::string text = slurp(script);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, std::regex(R"(#SBATCH --array=1-(\d+))")))
      << script << " has no #SBATCH --array=1-N";
  const int n = std::stoi(m[1]);
  ASSERT_GE(n, 2);
  ASSERT_NE(text.find("sbatch --dependency=afterok:$jobid"), std::string::npos);
  const std::string env = "CARMEN=" + std::string(CARMEN_EXE) +
                          " CONFIG=" + (d / "eval.yaml").string() + " OUT=" + (d / "run").string();
  for (int i = 1; i <= n; ++i) {
    const std::string cmd = "cd " + d.string() + " && env " + env +
                            " SLURM_ARRAY_TASK_ID=" + std::to_string(i) +
                            " SLURM_ARRAY_TASK_COUNT=" + std::to_string(n) +
                            " SLURM_CPUS_PER_TASK=1 bash " + script + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  const std::string merge = "cd " + d.string() + " && env " + env + " bash " +
                            std::string(CARMEN_SCRIPTS_DIR) + "/slurm/merge.sbatch 2>&1";
  ASSERT_EQ(std::system(merge.c_str()), 0) << merge;
  ASSERT_EQ(run("evaluate --quiet --config " + (d / "eval.yaml").string() + " --out " +
                (d / "one").string())
                .code,
            0);
  expect_same_outputs(d / "one", d / "run" / "results");
  if (!HasFailure()) fs::remove_all(d);
}

TEST(GnuParallel, TheDocumentedCommandsGiveTheOneRun) {
  if (std::system("command -v parallel >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "GNU parallel is not installed (scripts/setup.sh installs it)";
  const fs::path d = scratch("parallel");
  bare_evaluation(d, 40);
  const std::string c =
      std::string(CARMEN_EXE) + " evaluate --quiet --config " + (d / "eval.yaml").string();
  const std::string cmd = "cd " + d.string() + " && parallel --will-cite " + c +
                          " --threads 1 --shard {}/8 --out out/shard{} ::: 1 2 3 4 5 6 7 8 && " +
                          CARMEN_EXE + " merge --quiet --out out/merged out/shard* 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  ASSERT_EQ(run(c.substr(c.find(" evaluate") + 1) + " --out " + (d / "one").string()).code, 0);
  expect_same_outputs(d / "one", d / "out" / "merged");
  if (!HasFailure()) fs::remove_all(d);
}

// ---- what merge refuses ----

class MergeRefuses : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(scratch("refuse"));
    setup_error_ = new std::string;
    const fs::path& d = *dir_;
    bare_evaluation(d, 30);
    // Another evaluation file, the same seed and frames: only the config hash tells.
    std::ofstream(d / "other.yaml")
        << "name: other\nframes: 30\nseed: 77\ncases: [" << kConfigs << "/sim/atm2.yaml]\n";
    const std::string ds = "simulate --quiet --config " + kConfigs + "/sim/atm2.yaml";
    const std::string ev = "evaluate --quiet --config ";
    std::vector<std::string> commands;
    for (int i = 1; i <= 3; ++i) {
      const std::string sh = " --shard " + std::to_string(i) + "/3";
      commands.push_back(ds + " --frames 30" + sh + " --out " + p("d" + std::to_string(i) + ".ds"));
      commands.push_back(ev + p("eval.yaml") + sh + " --out " + p("e" + std::to_string(i)));
    }
    commands.push_back(ds + " --frames 30 --seed 2 --shard 2/3 --out " + p("seed2.ds"));
    commands.push_back(ds + " --frames 31 --shard 2/3 --out " + p("frames31.ds"));
    commands.push_back(ds + " --frames 30 --shard 2/4 --out " + p("of4.ds"));
    commands.push_back(ds + " --frames 30 --out " + p("whole.ds"));
    commands.push_back(ev + p("eval.yaml") + " --seed 5 --shard 2/3 --out " + p("eseed5"));
    commands.push_back(ev + p("other.yaml") + " --shard 2/3 --out " + p("eother"));
    for (const std::string& c : commands) {
      const auto r = run(c);
      if (r.code != 0) *setup_error_ += c + ": " + r.output + "\n";
    }
  }
  void SetUp() override { ASSERT_TRUE(setup_error_->empty()) << *setup_error_; }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete setup_error_;
  }
  /// merge exits 2 with a message holding every `needles`, and writes nothing.
  static void refused(const std::string& shards, const std::vector<std::string>& needles) {
    const fs::path out = *dir_ / "out";
    const auto r = run("merge --out " + out.string() + " " + shards);
    EXPECT_EQ(r.code, 2) << r.output;
    for (const auto& n : needles) EXPECT_NE(r.output.find(n), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << "a refused merge wrote " << out;
  }
  static std::string p(const std::string& name) { return (*dir_ / name).string(); }
  static fs::path* dir_;
  static std::string* setup_error_;
};
fs::path* MergeRefuses::dir_ = nullptr;
std::string* MergeRefuses::setup_error_ = nullptr;

TEST_F(MergeRefuses, AMissingShard) {
  refused(p("d1.ds") + " " + p("d3.ds"), {"shard(s) 2 of 3 missing"});
  refused(p("e1") + " " + p("e2"), {"shard(s) 3 of 3 missing"});
}

TEST_F(MergeRefuses, ADuplicatedShard) {
  refused(p("d1.ds") + " " + p("d2.ds") + " " + p("d2.ds") + " " + p("d3.ds"),
          {p("d2.ds"), "given twice"});
}

TEST_F(MergeRefuses, AnotherSeedConfigOrCount) {
  refused(p("d1.ds") + " " + p("seed2.ds") + " " + p("d3.ds"), {p("seed2.ds"), "shard.seed"});
  refused(p("d1.ds") + " " + p("frames31.ds") + " " + p("d3.ds"),
          {p("frames31.ds"), "shard.frames.total"});
  refused(p("d1.ds") + " " + p("of4.ds") + " " + p("d3.ds"), {p("of4.ds"), "shard.count"});
  refused(p("e1") + " " + p("eseed5") + " " + p("e3"), {"eseed5/shard.json", "shard.seed"});
  refused(p("e1") + " " + p("eother") + " " + p("e3"), {"eother/shard.json", "shard.config_hash"});
}

TEST_F(MergeRefuses, AnotherSourceRevision) {
  // A shard made by another revision of carmen: its record edited, as another build writes it.
  const fs::path e = *dir_ / "erev";
  fs::copy(*dir_ / "e2", e, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  nlohmann::json j = nlohmann::json::parse(slurp(e / "shard.json"));
  j["shard"]["source_revision"] = "0123456789ab";
  std::ofstream(e / "shard.json") << j.dump(1);
  refused(p("e1") + " " + e.string() + " " + p("e3"), {"erev/shard.json", "shard.source_revision"});
}

TEST_F(MergeRefuses, ShardsOfAnotherKindOrNoShardAtAll) {
  refused(p("d1.ds") + " " + p("e2") + " " + p("d3.ds"), {p("e2"), "of one kind"});
  refused(p("whole.ds"), {p("whole.ds"), "shard: missing"});
  fs::create_directories(*dir_ / "notashard");
  refused(p("e1") + " " + p("e2") + " " + p("notashard"), {"notashard", "not a shard"});
}

TEST_F(MergeRefuses, AnOutputThatIsAnInputAndBadShardOptions) {
  const auto r =
      run("merge --out " + p("d1.ds") + " " + p("d1.ds") + " " + p("d2.ds") + " " + p("d3.ds"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("is also an input"), std::string::npos) << r.output;
  for (const char* bad : {"0/3", "4/3", "1/0", "2", "31/31x"}) {
    const auto s =
        run("simulate --frames 30 --shard " + std::string(bad) + " --out " + p("bad.ds"));
    EXPECT_EQ(s.code, 2) << bad << ": " << s.output;
    EXPECT_NE(s.output.find("--shard"), std::string::npos) << s.output;
  }
  const auto many = run("simulate --frames 3 --shard 1/7 --out " + p("bad.ds"));
  EXPECT_EQ(many.code, 2);
  EXPECT_NE(many.output.find("more shards than the 3 frames"), std::string::npos) << many.output;
  EXPECT_FALSE(fs::exists(p("bad.ds")));
}

TEST_F(MergeRefuses, ATruncatedShardArrayFile) {
  const fs::path e = *dir_ / "ecut";
  fs::copy(*dir_ / "e3", e, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  fs::resize_file(e / "shard.bin", fs::file_size(e / "shard.bin") / 2);
  refused(p("e1") + " " + p("e2") + " " + e.string(), {"ecut/shard.bin"});
}

}  // namespace
}  // namespace carmen::host
