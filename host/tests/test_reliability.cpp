// Issue 13's bad inputs, rerun through the carmen executable: each exits 2 (bad input) with a
// message naming the file and the key or flag, leaves its inputs as they were and writes no
// output, temporary or whole.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "run_carmen.h"

namespace {

namespace fs = std::filesystem;

using carmen::testing_cli::run;
using carmen::testing_cli::RunResult;
using carmen::testing_cli::slurp;

const std::string kConfigs = CARMEN_CONFIG_DIR;

class Reliability : public carmen::testing_cli::DirTest {
 protected:
  Reliability() : DirTest("reliability") {}

  std::string p(const std::string& name) const { return (dir_ / name).string(); }

  void write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name, std::ios::binary) << text;
  }

  /// The default scenario with `line` appended (a key of the top level) or `from` replaced.
  std::string scenario(const std::string& from = "", const std::string& to = "") const {
    std::string s = slurp(kConfigs + "/default.yaml");
    if (!from.empty()) {
      const auto at = s.find(from);
      EXPECT_NE(at, std::string::npos) << from;
      s.replace(at, from.size(), to);
    }
    return s;
  }

  /// A small dataset, and weights trained on it.
  void make_dataset_and_weights() {
    ASSERT_EQ(run("simulate --frames 60 --out " + p("d.ds") + " --quiet").code, 0);
    ASSERT_EQ(run("train --data " + p("d.ds") + " --out " + p("w.json") +
                  " --hidden 8 --epochs 2 --quiet")
                  .code,
              0);
  }

  /// Expects exit 2, every `names` in the message, and nothing in the directory but `keep`.
  void expect_refused(const RunResult& r, const std::vector<std::string>& names,
                      const std::set<std::string>& keep) const {
    EXPECT_EQ(r.code, 2) << r.output;
    for (const std::string& n : names)
      EXPECT_NE(r.output.find(n), std::string::npos) << n << "\n" << r.output;
    for (const auto& e : fs::directory_iterator(dir_))
      EXPECT_TRUE(keep.count(e.path().filename().string())) << "left behind: " << e.path();
  }
};

TEST_F(Reliability, AnOutputThatIsAnInputIsRefusedAndTheInputKept) {
  write("c.yaml", scenario());
  const std::string before = slurp(p("c.yaml"));
  expect_refused(run("simulate --config " + p("c.yaml") + " --out " + p("c.yaml")),
                 {"--out", "is also an input", "--config"}, {"c.yaml"});
  EXPECT_EQ(slurp(p("c.yaml")), before);

  make_dataset_and_weights();
  const std::string data = slurp(p("d.ds"));
  const std::set<std::string> made = {"c.yaml", "d.ds", "w.json", "w.curve.csv"};
  expect_refused(run("train --data " + p("d.ds") + " --out " + p("d.ds")), {"--out", "--data"},
                 made);
  EXPECT_EQ(slurp(p("d.ds")), data);
  expect_refused(
      run("train --data " + p("d.ds") + " --out " + p("x.json") + " --curve " + p("x.json")),
      {"--curve", "--out", "same place"}, made);
}

TEST_F(Reliability, AFailedTrainingKeepsTheEarlierWeightsAndLeavesNoTemporary) {
  make_dataset_and_weights();
  const std::string weights = slurp(p("w.json"));
  // The curve's directory does not exist: refused before training, the weights untouched.
  expect_refused(run("train --data " + p("d.ds") + " --out " + p("w.json") + " --curve " +
                     p("no/such/dir/c.csv") + " --epochs 1 --hidden 8"),
                 {"--curve", "does not exist"}, {"d.ds", "w.json", "w.curve.csv"});
  EXPECT_EQ(slurp(p("w.json")), weights);
}

TEST_F(Reliability, ConcurrentRunsToOneOutputEachWriteItWhole) {
  std::thread other([&] { run("simulate --frames 300 --seed 2 --out " + p("d.ds") + " --quiet"); });
  const RunResult r = run("simulate --frames 300 --seed 3 --out " + p("d.ds") + " --quiet");
  other.join();
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(run("info " + p("d.ds")).code, 0);  // whole: its size matches its header
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename(), "d.ds") << "left behind: " << e.path();
}

TEST_F(Reliability, AnInterruptedRunLeavesNothing) {
  const std::string cmd = std::string(CARMEN_EXE) + " simulate --frames 200000 --quiet --out " +
                          p("d.ds") + " >/dev/null 2>&1 & echo $!";
  FILE* f = popen(cmd.c_str(), "r");
  int pid = 0;
  ASSERT_EQ(fscanf(f, "%d", &pid), 1);
  pclose(f);
  // Until its temporary appears: the run is writing.
  for (int i = 0; i < 200 && fs::is_empty(dir_); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_FALSE(fs::is_empty(dir_)) << "the run never started writing";
  kill(pid, SIGINT);
  for (int i = 0; i < 200 && kill(pid, 0) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_TRUE(fs::is_empty(dir_)) << "an interrupted run left "
                                  << fs::directory_iterator(dir_)->path();
}

TEST_F(Reliability, SizesBeyondTheMachineAreRefusedBeforeAnyWork) {
  write("alt.yaml", scenario("altitude_m: 13500", "altitude_m: 1.0e7"));
  expect_refused(run("simulate --config " + p("alt.yaml") + " --out " + p("d.ds")),
                 {"alt.yaml", "altitude_m", "[0, 100000]"}, {"alt.yaml"});
  write("nsub.yaml", scenario() + "telescope: {nsub: 100000}\n");
  expect_refused(run("simulate --config " + p("nsub.yaml") + " --out " + p("d.ds")),
                 {"nsub.yaml", "telescope.nsub"}, {"alt.yaml", "nsub.yaml"});
  expect_refused(run("simulate --frames 99999999999 --out " + p("d.ds")), {"--frames"},
                 {"alt.yaml", "nsub.yaml"});
  const RunResult r = run("simulate --frames 20 --threads 40000 --quiet --out " + p("d.ds"));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("hardware threads"), std::string::npos) << r.output;
}

TEST_F(Reliability, YamlIsReadStrictly) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"name: a\nname: b\n", {"line 2", "duplicate key 'name'"}},
      {"frames: 10\n---\nframes: 20\n", {"second YAML document"}},
      {"frames: \"30\"\n", {"frames", "the string '30'"}},
      {"frames: 200.7\n", {"frames", "expected an integer"}},
      {"Frames: 200\n", {"Frames", "unknown key"}},
      {"atmosphere: {r0_m: 1.0e-9, L0_m: 30, layers: [{altitude_m: 0, fraction: 1}]}\n",
       {"atmosphere.r0_m", "must be in"}},
      {"asterism: {ring: {radius_arcsec: -30}}\n", {"asterism.ring.radius_arcsec"}},
      {"telescope: {diameter_m: 1000}\n", {"telescope.diameter_m"}},
  };
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const std::string name = "s" + std::to_string(k) + ".yaml";
    write(name, cases[k].first);
    std::vector<std::string> names = cases[k].second;
    names.push_back(name);
    const RunResult r = run("simulate --config " + p(name) + " --out " + p("d.ds"));
    EXPECT_EQ(r.code, 2) << cases[k].first << r.output;
    for (const std::string& n : names)
      EXPECT_NE(r.output.find(n), std::string::npos) << cases[k].first << n << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(p("d.ds")));
}

/// Rewrites a dataset's JSON header through `edit`, keeping the frames.
void edit_header(const std::string& path, const std::function<void(nlohmann::json&)>& edit) {
  std::string bytes = slurp(path);
  std::uint64_t len = 0;
  std::memcpy(&len, bytes.data() + 16, 8);
  nlohmann::json h = nlohmann::json::parse(bytes.substr(24, len));
  edit(h);
  const std::string text = h.dump(1);
  const std::uint64_t n = text.size();
  std::string out = bytes.substr(0, 16);
  out.append(reinterpret_cast<const char*>(&n), 8);
  out += text + bytes.substr(24 + len);
  std::ofstream(path, std::ios::binary) << out;
}

TEST_F(Reliability, ADatasetHeaderThatLiesIsRefused) {
  ASSERT_EQ(run("simulate --frames 20 --out " + p("d.ds") + " --quiet").code, 0);
  const std::string good = slurp(p("d.ds"));
  const std::vector<std::pair<std::function<void(nlohmann::json&)>, std::string>> lies = {
      {[](nlohmann::json& h) { h["nslopes"] = 216 + (1ULL << 62); }, "nslopes"},
      {[](nlohmann::json& h) { h["frames"] = 20.7; }, "frames"},
      {[](nlohmann::json& h) { h["scenario"]["telescope"]["nsub"] = 8; }, "config_hash"},
      {[](nlohmann::json& h) { std::swap(h["nslopes"], h["nmodes"]); }, "nslopes"},
  };
  for (const auto& [edit, key] : lies) {
    std::ofstream(p("d.ds"), std::ios::binary) << good;
    edit_header(p("d.ds"), edit);
    const RunResult r = run("info " + p("d.ds"));
    EXPECT_EQ(r.code, 2) << key << "\n" << r.output;
    EXPECT_NE(r.output.find(key), std::string::npos) << r.output;
  }
}

TEST_F(Reliability, AnEditedOrEscapingManifestIsRefused) {
  make_dataset_and_weights();
  ASSERT_EQ(run("quantize --weights " + p("w.json") + " --precision " + kConfigs +
                "/precision/default.yaml --calibration " + p("d.ds") + " --out " + p("net") +
                " --lanes 2")
                .code,
            0);
  const std::string manifest = slurp(p("net/manifest.json"));
  auto edited = [&](const std::string& from, const std::string& to) {
    std::string m = manifest;
    const auto at = m.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    m.replace(at, from.size(), to);
    std::ofstream(p("net/manifest.json"), std::ios::binary) << m;
    return run("vectors --net " + p("net") + " --frames 20 --out " + p("r.json"));
  };
  const nlohmann::json m = nlohmann::json::parse(manifest);
  const std::string w1 = m["formats"]["w1"].get<std::string>();
  RunResult r = edited("\"w1\": \"" + w1 + "\"", "\"w1\": \"ap_fixed<16,4>\"");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("manifest_sha256"), std::string::npos) << r.output;
  const std::string file = m["images"][0]["files"]["mem"]["file"].get<std::string>();
  r = edited("\"" + file + "\"", "\"../" + file + "\"");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_FALSE(fs::exists(p("r.json")));
  // The manifest is the network's: vectors into it is refused, and it stays.
  std::ofstream(p("net/manifest.json"), std::ios::binary) << manifest;
  r = run("vectors --net " + p("net") + " --frames 20 --out " + p("net/manifest.json"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_EQ(slurp(p("net/manifest.json")), manifest);
}

// Found by fuzz_precision and fuzz_evaluation: a name longer than the file system's limit (255
// bytes) made std::filesystem throw, which carmen reported as an internal error (exit 1).
TEST_F(Reliability, PathsTheSystemRefusesAreBadInputNamingTheFlagOrKey) {
  const std::string too_long(300, 'a');
  RunResult r = run("simulate --frames 5 --out " + p(too_long + ".ds") + " --quiet");
  expect_refused(r, {"--out", "File name too long"}, {});
  r = run("run --out " + p(too_long) + " --quiet");
  expect_refused(r, {"--out", "File name too long"}, {});
  r = run("merge " + p(too_long) + " " + p(too_long) + " --out " + p("m.ds"));
  expect_refused(r, {too_long, "File name too long"}, {});
  make_dataset_and_weights();
  std::string precision = slurp(kConfigs + "/precision/default.yaml");
  const auto sigmoid = precision.find("sigmoid: {");
  ASSERT_NE(sigmoid, std::string::npos);
  precision.replace(sigmoid, precision.find('\n', sigmoid) - sigmoid, "sigmoid: " + too_long);
  write("p.yaml", precision);
  r = run("quantize --weights " + p("w.json") + " --precision " + p("p.yaml") + " --out " +
          p("net"));
  expect_refused(r, {"p.yaml", "sigmoid", "File name too long"}, {"d.ds", "w.json", "w.curve.csv", "p.yaml"});
}

TEST_F(Reliability, MisleadingInputsGetMessagesThatNameThem) {
  make_dataset_and_weights();
  RunResult r = run("train --data " + p("d.ds") + " --out " + p("x.json") + " --epochs 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--epochs"), std::string::npos) << r.output;
  r = run("train --data " + p("d.ds") + " --out " + p("x.json") + " --seed -1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--seed"), std::string::npos) << r.output;
  fs::create_directory(p("dir.json"));
  r = run("quantize --weights " + p("dir.json") + " --precision " + kConfigs +
          "/precision/default.yaml --out " + p("net"));
  EXPECT_EQ(r.code, 2) << r.output;
  nlohmann::json w = nlohmann::json::parse(slurp(p("w.json")));
  w["weights"]["b2"][0] = 1e308;
  write("big.json", w.dump());
  r = run("quantize --weights " + p("big.json") + " --precision " + kConfigs +
          "/precision/default.yaml --out " + p("net"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("beyond single precision"), std::string::npos) << r.output;
  write("eval.yaml", "cases: [{scenario: " + kConfigs + "/sim/atm1.yaml, name: ../../escape}]\n");
  r = run("evaluate --config " + p("eval.yaml") + " --frames 10 --out " + p("ev"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("case name"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(p("ev")));
  EXPECT_FALSE(fs::exists(p("net")));
}

}  // namespace
