// The precision YAML (carmen quantize --precision, qstudy's base, hwmodel --precision):
// parse_precision, then what carmen quantize computes from it before writing a file: the
// quantised network (the fixture's tiny weights, its dataset's slopes for the 'auto' data
// tensors), its images on two lanes, hls/'s header and the RTL's parameters.
#include "carmen/host/dataset.h"
#include "carmen/host/quantize.h"
#include "carmen/quant/artefacts.h"
#include "carmen/quant/contract.h"
#include "carmen/recon/weights_file.h"
#include "fuzz.h"

namespace {

struct Fixture {
  carmen::recon::Mlp net;
  Eigen::MatrixXf calibration;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    using namespace carmen;
    try {
      Fixture x;
      x.net = recon::load_mlp(CARMEN_FUZZ_FIXTURES "/tiny.json");
      x.calibration = host::read_dataset(CARMEN_FUZZ_FIXTURES "/tiny.ds").slopes.transpose();
      return x;
    } catch (const std::exception& e) {
      fuzz::harness_failure(std::string(e.what()) + " (regenerate: scripts/fuzz_seeds.sh)");
    }
  }();
  return f;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace carmen;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const Fixture& f = fixture();
  fuzz::expect_bad_input_only([&] {
    const quant::Precision p = host::parse_precision(text, "fuzz.yaml");
    const quant::QuantizedNetwork q = quant::quantize(f.net, p, &f.calibration);
    constexpr int kLanes = 2;
    quant::images(q, kLanes);
    quant::rtl_parameters(q, kLanes, "");
    quant::hls_config_header(q, kLanes, {});
  });
  return 0;
}
