// Determinism: every output of the pipeline is the same whatever --threads. A tiny pipeline
// (simulate -> train -> quantize -> evaluate, and qstudy) runs at --threads 1, 2 and 3 (carmen
// caps --threads at the machine's hardware threads: on two, the third run is a second run at
// two) in the same directory, so that the paths the files record are the same, and each run's
// directory is moved aside after it. Every file of the 2- and 3-thread runs must be the
// 1-thread run's byte for byte, but for what records the command line rather than a result:
// the "--threads N" of the command the weights and the study record, the SHA-256 of the
// weights file (which holds that command) in the manifest, the manifest's own checksum, and
// the training curve's last column, each epoch's wall-clock seconds.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include "carmen/quant/manifest.h"
#include "carmen/quant/rom.h"
#include "run_carmen.h"

namespace {

namespace fs = std::filesystem;
using carmen::testing_cli::run;
using carmen::testing_cli::slurp;

const std::string kConfigs = CARMEN_CONFIG_DIR;
const char* const kCurve = "carmen.curve.csv";

/// Every regular file under root (relative name -> bytes).
std::map<std::string, std::string> files_under(const fs::path& root) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) m[fs::relative(e.path(), root).generic_string()] = slurp(e.path());
  return m;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

/// The curve without its last column (seconds per epoch).
std::string without_seconds(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

/// The manifest without the value of its own checksum (which covers the weights' checksum).
std::string without_manifest_checksum(const std::string& manifest) {
  const std::string key = std::string("\"") + carmen::quant::kManifestChecksumKey + "\": \"";
  static const std::regex sum(key + "[0-9a-f]{64}\"");
  return std::regex_replace(manifest, sum, key + "\"");
}

/// The offset of the first byte where a and b differ (their common length if one is a prefix).
std::size_t first_difference(const std::string& a, const std::string& b) {
  std::size_t i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i]) ++i;
  return i;
}

class Determinism : public carmen::testing_cli::DirTest {
 protected:
  Determinism() : DirTest("determinism") {}
  void SetUp() override {
    DirTest::SetUp();
    // 300 frames: a full and a partial block of the Monte-Carlo engine, split unevenly over
    // 3 threads; every reconstructor, CARMEN and its integer reference.
    std::ofstream(dir_ / "eval.yaml")
        << "name: tiny\nframes: 300\nseed: 7\ncases: [" << kConfigs << "/sim/atm2.yaml]\n"
        << "reconstructors:\n"
           "  ls: {calibration_frames: 200, altitude_sets: [[0]], pitches_m: [0.6], "
           "conditionings: [1e-2]}\n"
           "  la: {learn_frames: 300, regularisation: 1e-6}\n"
           "  carmen_linear: {training: "
        << kConfigs << "/training/reduced.yaml, frames_per_altitude: 20}\n";
    std::ofstream(dir_ / "study.yaml")
        << "name: tiny\ncases: [" << kConfigs << "/sim/atm1.yaml, " << kConfigs
        << "/sim/atm3.yaml]\nframes: 140\ncalibration_frames: 21\npsf_frames: 10\nseed: 9\n"
        << "base: " << kConfigs << "/precision/study_base.yaml\n"
        << "widths: {input: [6, 10], w2: [6, 12]}\nsigmoid: {table: [64], plan: true}\n"
        << "accumulators: [16, 24]\nthresholds: {relative: 0.01, absolute_nm: 0.5}\n";
  }

  /// The pipeline at `threads` in dir_/work, then moved to dir_/threads<N>.
  fs::path pipeline(int threads) {
    const fs::path w = dir_ / "work";
    fs::create_directories(w);
    const std::string t = " --threads " + std::to_string(threads) + " --quiet";
    const std::string steps[] = {
        // 640 frames: 576 to train on, in 4 full batches of 128 and one of 64.
        "simulate --config " + kConfigs + "/training/reduced.yaml --frames 20 --out " +
            (w / "train.ds").string() + t,
        "train --data " + (w / "train.ds").string() + " --out " + (w / "carmen.json").string() +
            " --epochs 3" + t,
        "quantize --weights " + (w / "carmen.json").string() + " --precision " + kConfigs +
            "/precision/default.yaml --lanes 4 --out " + (w / "net").string(),
        "evaluate --config " + (dir_ / "eval.yaml").string() + " --weights " +
            (w / "carmen.json").string() + " --hardware fixed --net " + (w / "net").string() +
            " --out " + (w / "evaluation").string() + t,
        "qstudy --config " + (dir_ / "study.yaml").string() + " --weights " +
            (w / "carmen.json").string() + " --out " + (w / "qstudy").string() + t};
    for (const std::string& s : steps) {
      const auto r = run(s);
      EXPECT_EQ(r.code, 0) << "carmen " << s << "\n" << r.output;
    }
    const fs::path done = dir_ / ("threads" + std::to_string(threads));
    fs::rename(w, done);
    return done;
  }
};

TEST_F(Determinism, DatasetsWeightsRomImagesAndResultsAreTheSameAtOneTwoAndThreeThreads) {
  const std::map<std::string, std::string> one = files_under(pipeline(1));
  ASSERT_FALSE(HasFailure());
  for (const char* f : {"train.ds", "carmen.json", kCurve, "net/manifest.json", "net/w1_lane0.mem",
                        "net/w2_lane3.bin", "net/sigmoid.coe", "net/b1.mif", "net/carmen_net.h",
                        "evaluation/results.json", "evaluation/results.csv",
                        "evaluation/psf_atm2_carmen.fits", "evaluation/psf_atm2_carmen_fixed.fits",
                        "evaluation/psf_atm2_carmen_linear.fits", "qstudy/quantisation.json"})
    EXPECT_EQ(one.count(f), 1u) << f << " was not written";
  const std::string weights_sha =
      carmen::quant::sha256_file((dir_ / "threads1/carmen.json").string());
  for (int threads : {2, 3}) {
    const fs::path d = pipeline(threads);
    const std::map<std::string, std::string> other = files_under(d);
    std::vector<std::string> names_one, names_other;
    for (const auto& [name, bytes] : one) names_one.push_back(name);
    for (const auto& [name, bytes] : other) names_other.push_back(name);
    ASSERT_EQ(names_one, names_other) << threads << " threads wrote other files";
    const std::string n = std::to_string(threads);
    const std::string sha = carmen::quant::sha256_file((d / "carmen.json").string());
    for (const auto& [name, bytes] : one) {
      std::string want = replace_all(replace_all(bytes, " --threads 1 ", " --threads " + n + " "),
                                     weights_sha, sha);
      std::string got = other.at(name);
      if (name == kCurve) {
        want = without_seconds(want);
        got = without_seconds(got);
      }
      if (name == "net/manifest.json") {
        want = without_manifest_checksum(want);
        got = without_manifest_checksum(got);
      }
      EXPECT_TRUE(got == want) << name << " at " << threads
                               << " threads differs from 1 thread's at byte "
                               << first_difference(got, want) << " of " << want.size();
    }
  }
}

}  // namespace
