// `carmen run` end to end on tiny run files written by the tests: every stage's outputs, the
// report naming every stage, carmen_rtl in results.json, 0 mismatches in the co-simulation,
// stages reused when their inputs are unchanged and rerun when they change, bad run files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "run_carmen.h"
#include "trained_net.h"

namespace carmen::host {
namespace {

namespace fs = std::filesystem;
using testing_cli::run;
using testing_cli::slurp;

class Run : public testing_cli::DirTest {
 protected:
  Run() : DirTest("run") {}
  void SetUp() override {
    DirTest::SetUp();
    // A tiny evaluation of atm2: 60 frames, one LS candidate, L+A on 300 frames.
    std::ofstream(dir_ / "eval.yaml")
        << "name: tiny\nframes: 60\nseed: 7\ncases: [" << configs() << "/sim/atm2.yaml]\n"
        << "reconstructors:\n"
           "  ls: {calibration_frames: 200, altitude_sets: [[0]], pitches_m: [0.6], "
           "conditionings: [1e-2]}\n"
           "  la: {learn_frames: 300, regularisation: 1e-6}\n";
  }
  static std::string configs() { return CARMEN_CONFIG_DIR; }
  /// `carmen run --config DIR/NAME --out DIR/out ARGS` on the build tree's model cache.
  testing_cli::RunResult carmen_run(const std::string& name, const std::string& args = "") {
    return run("run --config " + (dir_ / name).string() + " --out " + out().string() +
               " --threads 2 --model-cache " + CARMEN_TEST_MODEL_CACHE + " " + args);
  }
  fs::path out() const { return dir_ / "out"; }
  nlohmann::json json_of(const fs::path& p) const { return nlohmann::json::parse(slurp(p)); }
};

TEST_F(Run, TrainsQuantisesEvaluatesAndCosimulatesThenReusesWhatIsUnchanged) {
  std::ofstream(dir_ / "run.yaml")
      << "name: tiny\n"
      << "training: {scenario: " << configs() << "/training/reduced.yaml, frames: 20, epochs: 3}\n"
      << "quantize: {precision: " << configs() << "/precision/default.yaml, lanes: 4}\n"
      << "evaluation: {config: eval.yaml, hardware: [fixed]}\n"
      << "cosim: {frames: 20, backends: [fixed, hls]}\n";
  const auto first = carmen_run("run.yaml");
  ASSERT_EQ(first.code, 0) << first.output;
  for (const char* f :
       {"report.md", "run.json", "training/train.ds", "training/carmen.json", "net/manifest.json",
        "net/w1_lane0.mem", "net/carmen_core.vc", "evaluation/results.json",
        "evaluation/psf_atm2_carmen_fixed.fits", "cosim/report.json", "stages/training.json"})
    EXPECT_TRUE(fs::exists(out() / f)) << f;
  const std::string report = slurp(out() / "report.md");
  for (const char* s : {"| training |", "| quantize |", "| evaluation |", "| cosim |", "### atm2",
                        "carmen_fixed", "## The hardware", "What the numbers mean"})
    EXPECT_NE(report.find(s), std::string::npos) << s;
  const nlohmann::json cos = json_of(out() / "cosim/report.json");
  EXPECT_EQ(cos["mismatches"]["hls"], 0);
  EXPECT_EQ(cos["frames"], 20);
  EXPECT_TRUE(json_of(out() / "run.json")["passed"].get<bool>());

  // The same run again: every stage reused, nothing rewritten.
  const auto weights_time = fs::last_write_time(out() / "training/carmen.json");
  const auto again = carmen_run("run.yaml");
  ASSERT_EQ(again.code, 0) << again.output;
  for (const char* s :
       {"training: reused", "quantize: reused", "evaluation: reused", "cosim: reused"})
    EXPECT_NE(again.output.find(s), std::string::npos) << s << "\n" << again.output;
  EXPECT_EQ(fs::last_write_time(out() / "training/carmen.json"), weights_time);

  // An edited evaluation file reruns the evaluation only.
  std::string eval = slurp(dir_ / "eval.yaml");
  eval.replace(eval.find("frames: 60"), 10, "frames: 70");
  std::ofstream(dir_ / "eval.yaml") << eval;
  const auto edited = carmen_run("run.yaml");
  ASSERT_EQ(edited.code, 0) << edited.output;
  EXPECT_NE(edited.output.find("training: reused"), std::string::npos) << edited.output;
  EXPECT_NE(edited.output.find("cosim: reused"), std::string::npos) << edited.output;
  EXPECT_EQ(edited.output.find("evaluation: reused"), std::string::npos) << edited.output;
  EXPECT_EQ(json_of(out() / "evaluation/results.json")["cases"][0]["frames"], 70);

  // A damaged output is found by its checksum: its stage runs again.
  std::ofstream(out() / "cosim/report.json") << "{}";
  const auto damaged = carmen_run("run.yaml");
  ASSERT_EQ(damaged.code, 0) << damaged.output;
  EXPECT_EQ(damaged.output.find("cosim: reused"), std::string::npos) << damaged.output;
  EXPECT_EQ(json_of(out() / "cosim/report.json")["frames"], 20);

  // --force reruns everything.
  const auto forced = carmen_run("run.yaml", "--force --quiet");
  ASSERT_EQ(forced.code, 0) << forced.output;
  EXPECT_EQ(forced.output.find("reused"), std::string::npos) << forced.output;
  EXPECT_NE(fs::last_write_time(out() / "training/carmen.json"), weights_time);
}

TEST_F(Run, GivenWeightsRunThroughTheRtlInTheMonteCarloAndTheCosim) {
  if (!CARMEN_HAVE_VERILATOR) GTEST_SKIP() << "Verilator was not found when carmen was configured";
  std::ofstream(dir_ / "run.yaml")
      << "training: {weights: " << testing_net::weights() << "}\n"
      << "quantize: {precision: " << configs() << "/precision/default.yaml, lanes: 4}\n"
      << "evaluation: {config: eval.yaml, hardware: [fixed, rtl]}\n"
      << "cosim: {frames: 40, backends: [fixed, hls, rtl]}\n";
  const auto r = carmen_run("run.yaml");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json res = json_of(out() / "evaluation/results.json");
  const nlohmann::json& recs = res["cases"][0]["reconstructors"];
  ASSERT_TRUE(recs.contains("carmen_rtl")) << res.dump();
  EXPECT_EQ(recs["carmen_rtl"]["wfe_nm"], recs["carmen_fixed"]["wfe_nm"]);
  EXPECT_EQ(res["cases"][0]["hardware"]["carmen_rtl"]["frames_differing_from_carmen_fixed"], 0);
  const nlohmann::json cos = json_of(out() / "cosim/report.json");
  EXPECT_EQ(cos["mismatches"]["rtl"], 0);
  EXPECT_EQ(cos["mismatches"]["hls"], 0);
  EXPECT_EQ(cos["rtl_cycles_per_frame"], cos["model_cycles_per_frame"]);
  const std::string report = slurp(out() / "report.md");
  EXPECT_EQ(report.find("| training |"), std::string::npos) << "no training stage ran";
  EXPECT_NE(report.find("carmen_rtl"), std::string::npos);
  EXPECT_NE(report.find("Synthesised as `up5k_l4`"), std::string::npos) << report;
}

TEST_F(Run, BadRunFilesAndOutputsExit2AndWriteNothing) {
  const auto bad = [&](const std::string& yaml, const std::string& needle) {
    std::ofstream(dir_ / "bad.yaml") << yaml;
    const auto r = carmen_run("bad.yaml");
    EXPECT_EQ(r.code, 2) << yaml << "\n" << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << yaml << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out())) << yaml << ": a refused run left its directory";
  };
  const std::string training =
      "training: {scenario: " + configs() + "/training/reduced.yaml, epochs: 2}\n";
  bad(training + "cosim: {frames: 20}\n", "add a quantize stage");
  bad(training + "evaluation: {config: eval.yaml, hardware: [rtl]}\n", "quantize stage");
  bad(training + "evaluation: {config: eval.yaml, hardware: [fpga]}\n", "evaluation.hardware");
  bad(training + "Cosim: {frames: 20}\n", "Cosim: unknown key");
  bad("training: {epochs: 2}\n", "exactly one of 'scenario'");
  std::ofstream(dir_ / "bad_eval.yaml") << "frames: 60\ncases: []\nreconstuctors: {}\n";
  bad(training + "evaluation: {config: bad_eval.yaml}\n", "bad_eval.yaml");
  bad("training: {scenario: nowhere.yaml}\n", "does not exist");
  fs::remove_all(out());
  fs::create_directories(out());
  std::ofstream(out() / "precious.txt") << "a user's file";
  std::ofstream(dir_ / "ok.yaml") << training;
  const auto occupied = carmen_run("ok.yaml");
  EXPECT_EQ(occupied.code, 2) << occupied.output;
  EXPECT_NE(occupied.output.find("no earlier run"), std::string::npos) << occupied.output;
  EXPECT_EQ(slurp(out() / "precious.txt"), "a user's file");
  // Weights inside a stage's folder of --out (which the stage empties) are refused.
  fs::remove_all(out());
  fs::create_directories(out() / "stages");
  fs::create_directories(out() / "net");
  fs::copy_file(testing_net::weights(), out() / "net" / "carmen.json");
  std::ofstream(dir_ / "inside.yaml")
      << "training: {weights: " << (out() / "net" / "carmen.json").string()
      << "}\nquantize: {precision: " << configs() << "/precision/default.yaml}\n";
  const auto inside = carmen_run("inside.yaml");
  EXPECT_EQ(inside.code, 2) << inside.output;
  EXPECT_NE(inside.output.find("training.weights"), std::string::npos) << inside.output;
  EXPECT_TRUE(fs::exists(out() / "net" / "carmen.json"));
}

}  // namespace
}  // namespace carmen::host
