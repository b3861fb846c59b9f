// The hardware inside the Monte-Carlo: `carmen evaluate` with carmen_fixed and carmen_rtl
// entries on the trained network. Their bits are the same, so their WFE and PSFs are too; the
// float CARMEN differs from them by the quantisation, measured on the same frames.
#include <fitsio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "carmen/host/evaluate.h"
#include "carmen/host/fits.h"
#include "trained_net.h"

namespace carmen::host {
namespace {

namespace fs = std::filesystem;

std::string header_string(const std::string& path, const char* key) {
  fitsfile* f = nullptr;
  int status = 0;
  char value[FLEN_VALUE] = "", comment[FLEN_COMMENT] = "";
  fits_open_file(&f, path.c_str(), READONLY, &status);
  fits_read_key(f, TSTRING, key, value, comment, &status);
  fits_close_file(f, &status);
  return status == 0 ? value : "(missing)";
}

TEST(EvaluateHardware, FixedAndRtlGiveIdenticalWfeAndPsfsBesideTheFloatNetwork) {
  const fs::path dir = fs::temp_directory_path() / ("carmen_eval_hw_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string rtl = CARMEN_HAVE_VERILATOR ? "rtl" : "hls";
  std::ofstream(dir / "eval.yaml")
      << "name: hil\nframes: 120\nseed: 41\ncases: [" << CARMEN_CONFIG_DIR << "/sim/atm2.yaml]\n"
      << "reconstructors:\n  carmen: {weights: " << testing_net::weights() << "}\n"
      << "  carmen_fixed: {net: " << testing_net::dir() << "}\n"
      << "  carmen_" << rtl << ": {net: " << testing_net::dir() << "}\n";
  EvaluateOptions opt;
  opt.config = (dir / "eval.yaml").string();
  opt.out_dir = (dir / "out").string();
  opt.model_cache = CARMEN_TEST_MODEL_CACHE;
  const nlohmann::json r = run_evaluate(opt);
  const auto& c = r["cases"][0];
  const auto& fixed = c["reconstructors"]["carmen_fixed"];
  const auto& hw = c["reconstructors"]["carmen_" + rtl];
  EXPECT_EQ(fixed["wfe_nm"], hw["wfe_nm"]);
  EXPECT_EQ(fixed["mode_var_nm2"], hw["mode_var_nm2"]);
  EXPECT_EQ(fixed["strehl"], hw["strehl"]);
  const sim::Map2D a = read_fits((dir / "out" / fixed["psf_fits"].get<std::string>()).string());
  const sim::Map2D b = read_fits((dir / "out" / hw["psf_fits"].get<std::string>()).string());
  EXPECT_TRUE((a == b).all()) << "the PSFs of identical bits differ";
  EXPECT_EQ(c["hardware"]["carmen_" + rtl]["frames_differing_from_carmen_fixed"], 0);
  // The quantisation costs something, and the paired error is far below the WFE's own.
  const double delta = c["hardware"]["carmen_fixed"]["wfe_delta_nm"];
  const double delta_err = c["hardware"]["carmen_fixed"]["wfe_delta_err_nm"];
  EXPECT_NE(delta, 0.0);
  EXPECT_LT(delta_err, fixed["wfe_err_nm"].get<double>() / 3.0);
  EXPECT_NEAR(delta, fixed["wfe_nm"].get<double>() - c["reconstructors"]["carmen"]["wfe_nm"].get<double>(),
              1e-9);
  // The FITS headers say what they are.
  const std::string fits = (dir / "out" / hw["psf_fits"].get<std::string>()).string();
  EXPECT_EQ(header_string(fits, "CASE"), "atm2");
  EXPECT_EQ(header_string(fits, "RECON"), "carmen_" + rtl);
  EXPECT_EQ(header_string(fits, "SEED"), "41");
  EXPECT_EQ(header_string(fits, "FRAMES"), "120");
  EXPECT_NE(header_string(fits, "STREHL"), "(missing)");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace carmen::host
