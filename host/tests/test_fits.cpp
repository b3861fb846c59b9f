#include <fitsio.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "carmen/host/fits.h"

namespace carmen::host {
namespace {

namespace fs = std::filesystem;

TEST(Fits, RoundTripKeepsValuesOrientationAndKeys) {
  const fs::path p = fs::temp_directory_path() / "carmen_test_fits.fits";
  sim::Map2D img(3, 5);
  for (int iy = 0; iy < 3; ++iy)
    for (int ix = 0; ix < 5; ++ix) img(iy, ix) = 10.0 * iy + ix + 0.25;
  write_fits(p.string(), img, {{"WAVELEN", 1650.0, "wavelength [nm]"}});
  const sim::Map2D back = read_fits(p.string());
  ASSERT_EQ(back.rows(), 3);
  ASSERT_EQ(back.cols(), 5);
  EXPECT_TRUE((back == img).all());
  // NAXIS1 is x (columns), as DS9 and astropy expect; the key is there with its value.
  fitsfile* f = nullptr;
  int status = 0;
  long naxis1 = 0;
  double wl = 0.0;
  fits_open_file(&f, p.c_str(), READONLY, &status);
  fits_read_key(f, TLONG, "NAXIS1", &naxis1, nullptr, &status);
  fits_read_key(f, TDOUBLE, "WAVELEN", &wl, nullptr, &status);
  fits_close_file(f, &status);
  EXPECT_EQ(status, 0);
  EXPECT_EQ(naxis1, 5);
  EXPECT_EQ(wl, 1650.0);
  fs::remove(p);
}

TEST(Fits, UnwritablePathFailsWithItsNameAndLeavesNothing) {
  const std::string p = "/nonexistent_dir/x.fits";
  try {
    write_fits(p, sim::Map2D::Zero(2, 2));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(p + ".partial"));
}

}  // namespace
}  // namespace carmen::host
