// `carmen cosim` on the trained network, as a user runs it: the report, the exit codes, the hex
// report of a mismatch, a prebuilt model of other formats refused naming the field, vectors of
// `carmen vectors` replayed, a waveform.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include "carmen/quant/manifest.h"
#include "run_carmen.h"
#include "trained_net.h"

namespace carmen::host {
namespace {

namespace fs = std::filesystem;
using testing_cli::run;
using testing_cli::slurp;

class Cosim : public testing_cli::DirTest {
 protected:
  Cosim() : DirTest("cosim") {}
  /// `carmen cosim --net NET ARGS --threads THREADS --out DIR/r.json` on the build tree's
  /// model cache.
  testing_cli::RunResult cosim(const std::string& net, const std::string& args,
                               int threads = 2) const {
    return run("cosim --net " + net + " " + args + " --threads " + std::to_string(threads) +
               " --model-cache " + CARMEN_TEST_MODEL_CACHE + " --out " +
               (dir_ / "r.json").string());
  }
  nlohmann::json report() const { return nlohmann::json::parse(slurp(dir_ / "r.json")); }
  /// The test network quantised at configs/precision/<precision> on `lanes` lanes into
  /// DIR/<name>; returns the directory.
  std::string quantised(const std::string& name, const std::string& precision, int lanes) const {
    QuantizeOptions q;
    q.weights = testing_net::weights();
    q.precision = std::string(CARMEN_CONFIG_DIR) + "/precision/" + precision;
    q.out_dir = (dir_ / name).string();
    q.lanes = lanes;
    q.command = "test";
    run_quantize(q);
    return q.out_dir;
  }
};

TEST_F(Cosim, TheTrainedNetworkThroughEveryBackendMatchesWithTheModelsCycles) {
  const std::string backends = CARMEN_HAVE_VERILATOR ? "fixed,hls,rtl" : "fixed,hls";
  const auto r = cosim(testing_net::dir(), "--backends " + backends + " --frames 300");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = report();
  EXPECT_EQ(j["frames"], 300);
  EXPECT_EQ(j["reference"], "fixed");
  EXPECT_TRUE(j["first_mismatch"].is_null());
  EXPECT_EQ(j["mismatches"]["hls"], 0);
  if (!CARMEN_HAVE_VERILATOR) return;
  EXPECT_EQ(j["mismatches"]["rtl"], 0);
  EXPECT_EQ(j["max_abs_lsb"]["rtl"], 0);
  EXPECT_EQ(j["rtl_cycles_per_frame"], j["model_cycles_per_frame"]);
  EXPECT_EQ(j["rtl_ii_cycles"], j["model_ii_cycles"]);
  EXPECT_TRUE(j["passed"].get<bool>());
}

TEST_F(Cosim, MoreRtlInstancesThanHardwareThreadsAreCappedWithANote) {
  if (!CARMEN_HAVE_VERILATOR) GTEST_SKIP() << "Verilator was not found when carmen was configured";
  const auto r = cosim(testing_net::dir(), "--backends fixed,rtl --frames 20", 100000);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("--threads 100000 is more than the"), std::string::npos) << r.output;
  EXPECT_EQ(report()["mismatches"]["rtl"], 0);
}

TEST_F(Cosim, VectorsOfCarmenVectorsReplayWithoutAMismatch) {
  const std::string v = (dir_ / "v.txt").string();
  ASSERT_EQ(run("vectors --net " + testing_net::dir() + " --frames 200 --out " + v).code, 0);
  const std::string backends = CARMEN_HAVE_VERILATOR ? "fixed,hls,rtl" : "fixed,hls";
  const auto r = cosim(testing_net::dir(), "--backends " + backends + " --vectors " + v);
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = report();
  EXPECT_EQ(j["reference"], "vectors");
  EXPECT_EQ(j["frames"], 200);
  for (const auto& [b, n] : j["mismatches"].items()) EXPECT_EQ(n, 0) << b;
  EXPECT_TRUE(j["mismatches"].contains("fixed"));
}

// A network altered after its vectors were written (b2[0] raised by four output LSBs): every
// backend now differs from the vectors, and cosim says where, in hex.
TEST_F(Cosim, AnAlteredNetworkFailsWithTheFirstMismatchInHex) {
  const std::string v = (dir_ / "v.txt").string();
  ASSERT_EQ(run("vectors --net " + testing_net::dir() + " --frames 100 --out " + v).code, 0);
  quant::LaidOutNetwork net = quant::read_network(testing_net::dir());
  const int shift = net.q.b2.frac_bits() - net.q.precision.output.frac_bits();
  net.q.b2_raw(0) += std::int64_t{4} << shift;
  const std::string altered = (dir_ / "altered").string();
  quant::write_network(altered, net, {"altered by test_cosim"}, {});
  const std::string backends = CARMEN_HAVE_VERILATOR ? "fixed,hls,rtl" : "fixed,hls";
  const auto r = cosim(altered, "--backends " + backends + " --vectors " + v);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("differs from the vectors at frame 0, mode 0: 0x"), std::string::npos)
      << r.output;
  const nlohmann::json j = report();
  EXPECT_FALSE(j["passed"].get<bool>());
  EXPECT_EQ(j["first_mismatch"]["frame"], 0);
  EXPECT_EQ(j["first_mismatch"]["mode"], 0);
  EXPECT_EQ(j["first_mismatch"]["got"].get<std::string>().substr(0, 2), "0x");
  const long n = j["mismatches"]["fixed"];
  EXPECT_GT(n, 50) << "mode 0 of most frames moves by 4 LSB";
  for (const auto& [b, m] : j["mismatches"].items()) EXPECT_EQ(m, n) << b << ": same bits";
}

TEST_F(Cosim, APrebuiltModelOfOtherFormatsIsRefusedWithExit2NamingTheField) {
  const std::string kind = CARMEN_HAVE_VERILATOR ? "rtl" : "hls";
  const auto model = open_backend(parse_backend(kind), testing_net::dir(), testing_net::options());
  const fs::path other = dir_ / "w13";
  testing_net::quantize_with_wider_w1(other);
  const auto r = cosim(other.string(), "--backends " + kind + " --frames 20 --" + kind +
                                           "-model " + model->model_dir());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("formats.w1"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "r.json"));
}

TEST_F(Cosim, WritesTheWaveformOfTheFirstFrames) {
  if (!CARMEN_HAVE_VERILATOR) GTEST_SKIP() << "Verilator was not found when carmen was configured";
  const fs::path fst = dir_ / "w.fst";
  const auto r = cosim(testing_net::dir(),
                       "--backends rtl --frames 10 --fst " + fst.string() + " --fst-frames 1");
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_TRUE(fs::exists(fst));
  EXPECT_GT(fs::file_size(fst), 1000u);
  EXPECT_EQ(report()["mismatches"]["rtl"], 0);
}

TEST_F(Cosim, AModelThatCannotBeBuiltIsAClearError) {
  // No compiler on the PATH and an empty cache: the HLS model cannot be built.
  const auto r = run("cosim --net " + testing_net::dir() + " --backends hls --frames 10 " +
                         "--model-cache " + (dir_ / "cache").string() + " --out " +
                         (dir_ / "r.json").string(),
                     "PATH=/nonexistent");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("c++ not found"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "r.json"));
  EXPECT_FALSE(fs::exists(dir_ / "cache") && !fs::is_empty(dir_ / "cache") &&
               std::any_of(fs::directory_iterator(dir_ / "cache"), fs::directory_iterator(),
                           [](const fs::directory_entry& e) { return e.is_directory(); }))
      << "a failed build left a model directory behind";
}

TEST_F(Cosim, BadRequestsExit2AndWriteNothing) {
  EXPECT_EQ(cosim(testing_net::dir(), "--backends float").code, 2);
  EXPECT_EQ(cosim(testing_net::dir(), "--backends fixed,fpga").code, 2);
  EXPECT_EQ(cosim(testing_net::dir(), "--backends hls,hls").code, 2);
  EXPECT_EQ(cosim(testing_net::dir(), "--backends hls --fst x.fst").code, 2);
  const auto alone = cosim(testing_net::dir(), "--backends fixed");
  EXPECT_EQ(alone.code, 2) << alone.output;
  EXPECT_NE(alone.output.find("--vectors"), std::string::npos) << alone.output;
  const auto inside = run("cosim --net " + testing_net::dir() + " --backends fixed,hls --out " +
                          (fs::path(testing_net::dir()) / "r.json").string());
  EXPECT_EQ(inside.code, 2) << inside.output;
  EXPECT_NE(inside.output.find("is inside the input directory"), std::string::npos)
      << inside.output;
  EXPECT_FALSE(fs::exists(fs::path(testing_net::dir()) / "r.json"));
  const auto blank = run("cosim --net " + testing_net::dir() + " --backends fixed,hls --out " +
                         (dir_ / "r.json").string() + " --model-cache '" +
                         (dir_ / "a cache").string() + "'");
  EXPECT_EQ(blank.code, 2) << blank.output;
  EXPECT_NE(blank.output.find("make cannot build"), std::string::npos) << blank.output;
  EXPECT_FALSE(fs::exists(dir_ / "a cache"));
  const std::string v = (dir_ / "v.txt").string();
  ASSERT_EQ(run("vectors --net " + testing_net::dir() + " --frames 10 --out " + v).code, 0);
  const std::string before = slurp(v);
  const auto self = run("cosim --net " + testing_net::dir() + " --backends fixed --vectors " + v +
                        " --out " + v);
  EXPECT_EQ(self.code, 2) << self.output;
  EXPECT_NE(self.output.find("also an input"), std::string::npos) << self.output;
  EXPECT_EQ(slurp(v), before);
  EXPECT_FALSE(fs::exists(dir_ / "r.json"));
}

TEST_F(Cosim, OneLaneCannotHoldItsWeightsInAnSpramAndSaysSo) {
  if (!CARMEN_HAVE_VERILATOR) GTEST_SKIP() << "Verilator was not found when carmen was configured";
  const auto r =
      cosim(quantised("l1", "default.yaml", 1), "--backends rtl --weight-ram spram --frames 10");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("lanes: 1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("SPRAM"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "r.json"));
}

TEST_F(Cosim, SpramPairsRefuseAWideW1AndAnOddLaneCountByName) {
  if (!CARMEN_HAVE_VERILATOR) GTEST_SKIP() << "Verilator was not found when carmen was configured";
  const std::string pairs = "--backends rtl --weight-ram spram_pairs --frames 10";
  const auto wide = cosim(quantised("l8", "default.yaml", 8), pairs);  // 12-bit w1
  EXPECT_EQ(wide.code, 2) << wide.output;
  EXPECT_NE(wide.output.find("formats.w1"), std::string::npos) << wide.output;
  EXPECT_NE(wide.output.find("8 bits"), std::string::npos) << wide.output;
  const auto odd = cosim(quantised("l9", "up5k.yaml", 9), pairs);  // 8-bit w1, 9 lanes
  EXPECT_EQ(odd.code, 2) << odd.output;
  EXPECT_NE(odd.output.find("lanes: 9"), std::string::npos) << odd.output;
  EXPECT_FALSE(fs::exists(dir_ / "r.json"));
}

}  // namespace
}  // namespace carmen::host
