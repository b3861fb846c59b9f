#include "carmen/host/fits.h"

#include <fitsio.h>

#include <stdexcept>

#include "carmen/recon/atomic_file.h"

namespace carmen::host {

namespace {

[[noreturn]] void fits_fail(const std::string& path, int status) {
  char text[FLEN_STATUS];
  fits_get_errstatus(status, text);
  throw std::runtime_error(path + ": FITS error: " + text);
}

}  // namespace

void write_fits(const std::string& path, const sim::Map2D& image,
                const std::vector<FitsKey>& keys) {
  recon::TempFile tmp(path);
  fitsfile* f = nullptr;
  int status = 0;
  long naxes[2] = {static_cast<long>(image.cols()), static_cast<long>(image.rows())};
  fits_create_file(&f, tmp.temp().c_str(), &status);
  fits_create_img(f, DOUBLE_IMG, 2, naxes, &status);
  // Row-major (iy, ix) storage is exactly FITS order: x fastest, first row = lowest y.
  sim::Map2D copy = image;  // cfitsio takes a non-const pointer
  fits_write_img(f, TDOUBLE, 1, static_cast<LONGLONG>(copy.size()), copy.data(), &status);
  for (const auto& k : keys) {
    switch (k.kind) {
      case FitsKey::Kind::kString:
        fits_update_key_str(f, k.name.c_str(), k.text.c_str(), k.comment.c_str(), &status);
        break;
      case FitsKey::Kind::kInteger: {
        LONGLONG v = k.integer;
        fits_update_key(f, TLONGLONG, k.name.c_str(), &v, k.comment.c_str(), &status);
        break;
      }
      case FitsKey::Kind::kReal: {
        double v = k.value;
        fits_update_key(f, TDOUBLE, k.name.c_str(), &v, k.comment.c_str(), &status);
        break;
      }
    }
  }
  fits_write_comment(f, "written by carmen", &status);
  int close_status = 0;
  fits_close_file(f, &close_status);
  if (status != 0 || close_status != 0) fits_fail(path, status != 0 ? status : close_status);
  tmp.commit();
}

sim::Map2D read_fits(const std::string& path) {
  fitsfile* f = nullptr;
  int status = 0, naxis = 0;
  long naxes[2] = {0, 0};
  fits_open_file(&f, path.c_str(), READONLY, &status);
  fits_get_img_dim(f, &naxis, &status);
  if (status == 0 && naxis != 2) {
    fits_close_file(f, &status);
    throw std::runtime_error(path + ": not a 2-D FITS image");
  }
  fits_get_img_size(f, 2, naxes, &status);
  sim::Map2D img(naxes[1], naxes[0]);
  int anynul = 0;
  fits_read_img(f, TDOUBLE, 1, static_cast<LONGLONG>(img.size()), nullptr, img.data(), &anynul,
                &status);
  int close_status = 0;
  fits_close_file(f, &close_status);
  if (status != 0) fits_fail(path, status);
  return img;
}

}  // namespace carmen::host
