// The quantised network's manifest (carmen vectors, cosim, evaluate's hardware backends):
// read_network on a copy of the fixture's network whose manifest.json is the input (its
// images stay the fixture's, so a manifest that matches them reaches from_images), then one
// frame through the integer reference, as carmen vectors and cosim run it. An input that is a
// JSON object gets its manifest_sha256 made right first, as a writer that edited the manifest
// and its checksum would leave it: what the checksum guards is fuzzed too, not only the check.
#include "carmen/quant/manifest.h"
#include "carmen/quant/network.h"
#include "fuzz.h"

namespace {

const std::filesystem::path& net_dir() {
  static const std::filesystem::path dir = [] {
    namespace fs = std::filesystem;
    const fs::path d = carmen::fuzz::scratch_dir() / "net";
    std::error_code ec;
    fs::copy(CARMEN_FUZZ_FIXTURES "/net", d, fs::copy_options::recursive, ec);
    if (ec) carmen::fuzz::harness_failure("cannot copy the fixture's network: " + ec.message());
    return d;
  }();
  return dir;
}

std::string sealed(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  nlohmann::json m = nlohmann::json::parse(text, nullptr, false);
  if (!m.is_object()) return text;
  m[carmen::quant::kManifestChecksumKey] = carmen::quant::manifest_checksum(m);
  return m.dump(1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace carmen;
  fuzz::write_file(net_dir() / quant::kManifestFile, sealed(data, size));
  fuzz::expect_bad_input_only([&] {
    const quant::LaidOutNetwork net = quant::read_network(net_dir().string());
    const quant::RawVector in = quant::RawVector::Zero(net.q.n_in());
    quant::RawVector out(net.q.n_out());
    quant::reference_frame(net.q, in.data(), out.data());
  });
  return 0;
}
