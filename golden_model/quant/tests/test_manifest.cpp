// A quantised-network directory and test vectors: written, read back, refused when damaged.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "carmen/quant/artefacts.h"
#include "carmen/quant/manifest.h"
#include "carmen/quant/rom.h"
#include "carmen/quant/vectors.h"
#include "test_nets.h"

namespace carmen::quant {
namespace {

namespace fs = std::filesystem;

class NetworkDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("carmen_test_manifest_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    Precision p;
    p.sigmoid = {SigmoidMethod::kInterp, 64, 3};
    net_.q = quantize(test_network(11), p);
    net_.lanes = 6;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir() const { return (dir_ / "net").string(); }
  fs::path dir_;
  LaidOutNetwork net_;
};

TEST_F(NetworkDir, WritesEveryArtefactAndReadsBackTheSameNetwork) {
  const nlohmann::json m = write_network(dir(), net_, {"made by a test"}, {{"command", "test"}});
  EXPECT_EQ(m["command"], "test");
  EXPECT_EQ(m["images"].size(), 2u * 6 + 3);
  EXPECT_EQ(m["images"][0]["tensor"], "w1");
  for (const char* f : {kManifestFile, kHlsConfigFile, kRtlParameterFile})
    EXPECT_TRUE(fs::exists(fs::path(dir()) / f)) << f;
  nlohmann::json back_manifest;
  const LaidOutNetwork back = read_network(dir(), &back_manifest);
  EXPECT_EQ(back_manifest, m);
  EXPECT_EQ(back.lanes, 6);
  const QuantizedNetwork& a = net_.q;
  const QuantizedNetwork& b = back.q;
  EXPECT_TRUE(a.w1 == b.w1 && a.w2 == b.w2 && a.b1_raw == b.b1_raw && a.b2_raw == b.b2_raw &&
              a.sigmoid == b.sigmoid);
  for (const TensorSpec& s : kTensors)
    EXPECT_EQ(format(a, s.id).name(), format(b, s.id).name()) << s.name;
  EXPECT_EQ(a.acc1_drop, b.acc1_drop);
  EXPECT_EQ(a.acc2_bound, b.acc2_bound);
  // The generated files are what the generators give for the network read back.
  std::ifstream vc(fs::path(dir()) / kRtlParameterFile);
  const std::string text((std::istreambuf_iterator<char>(vc)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, verilator_parameter_file(
                      rtl_parameters(b, 6, fs::absolute(dir()).string()), {"made by a test"}));
  EXPECT_EQ(m["hls_header"]["sha256"],
            sha256(hls_config_header(b, 6, {"made by a test"})));
}

TEST_F(NetworkDir, AManifestOfAnotherFormatOrVersionOrTypeIsRefusedNamingFormat) {
  const nlohmann::json m = write_network(dir(), net_, {}, {});
  const fs::path path = fs::path(dir()) / kManifestFile;
  for (const auto& [key, value] : std::vector<std::pair<std::string, nlohmann::json>>{
           {"format", 3}, {"format", "other"}, {"version", "1"}, {"version", 99}}) {
    nlohmann::json edited = m;
    edited[key] = value;
    std::ofstream(path) << edited.dump();
    try {
      read_network(dir());
      FAIL() << key << " = " << value.dump() << " was accepted";
    } catch (const ManifestError& e) {
      EXPECT_NE(std::string(e.what()).find(path.string() + ": format"), std::string::npos)
          << e.what();
    }
  }
  std::ofstream(path) << "[1, 2]";
  EXPECT_THROW(read_network(dir()), ManifestError);
}

// Found by fuzz_manifest: an act_in coarser than the sigmoid table's step indexed the table by a
// negative shift (UB); read_network now makes quantize's check.
TEST_F(NetworkDir, AnActInCoarserThanTheSigmoidTableIsRefused) {
  write_network(dir(), net_, {}, {});
  const fs::path path = fs::path(dir()) / kManifestFile;
  nlohmann::json m = nlohmann::json::parse(std::ifstream(path));
  Format coarse = net_.q.precision.act_in;
  coarse.int_bits = coarse.width - 2;  // 2 fractional bits: 64 bins over [0, 8) need 3
  m["formats"]["act_in"] = coarse.name();
  m[kManifestChecksumKey] = manifest_checksum(m);
  std::ofstream(path) << m.dump(2);
  try {
    read_network(dir());
    FAIL() << "act_in " << coarse.name() << " was accepted";
  } catch (const ManifestError& e) {
    EXPECT_NE(std::string(e.what()).find("sigmoid: quantize: act_in " + coarse.name()),
              std::string::npos)
        << e.what();
  }
}

TEST_F(NetworkDir, ANetworkTheRtlCannotTakeWritesNothing) {
  net_.q.precision.output.is_signed = true;
  net_.q.precision.act_out.is_signed = true;  // the sigmoid's output must be unsigned
  try {
    write_network(dir(), net_, {}, {});
    FAIL() << "a signed act_out was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("formats.act_out"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir()));
}

TEST_F(NetworkDir, VectorsRoundTripAndRefuseAnotherNetworksFormats) {
  TestVectors v;
  v.inputs = quantize_inputs(net_.q, slopes(7, 3.0, 1));
  v.outputs = reference_batch(net_.q, v.inputs);
  v.comments = {"seven frames"};
  fs::create_directories(dir_);
  const std::string path = (dir_ / "v.txt").string();
  write_vectors(path, net_.q, v);
  const TestVectors back = read_vectors(path, net_.q);
  EXPECT_TRUE(back.inputs == v.inputs && back.outputs == v.outputs);
  EXPECT_EQ(back.comments, v.comments);

  // Another network: the message names the field that differs, and only that one.
  for (const char* field : {"formats.input", "formats.output"}) {
    QuantizedNetwork other = net_.q;
    (std::string(field) == "formats.input" ? other.precision.input : other.precision.output)
        .width += 1;
    try {
      read_vectors(path, other);
      ADD_FAILURE() << "vectors of another " << field << " were accepted";
    } catch (const VectorsError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(":2:"), std::string::npos) << what;
      EXPECT_NE(what.find(field), std::string::npos) << what;
      EXPECT_EQ(
          what.find(std::string(field) == "formats.input" ? "formats.output" : "formats.input"),
          std::string::npos)
          << what;
    }
  }
  // A truncated last line and a word too wide for its format, each named by line.
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(path) << text.substr(0, text.size() - 10) << "\n";
  EXPECT_THROW(read_vectors(path, net_.q), VectorsError);
  const std::size_t first_word = text.find('\n', text.find("seven frames")) + 1;
  std::string wide = text;
  wide.replace(first_word, 1, "fffffff");
  std::ofstream(path) << wide;
  try {
    read_vectors(path, net_.q);
    FAIL() << "a word wider than the input format was accepted";
  } catch (const VectorsError& e) {
    EXPECT_NE(std::string(e.what()).find(":4:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace carmen::quant
