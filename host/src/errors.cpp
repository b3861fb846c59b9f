#include "carmen/host/errors.h"

#include <stdexcept>

#include "carmen/host/config.h"
#include "carmen/host/dataset.h"
#include "carmen/quant/manifest.h"
#include "carmen/quant/rom.h"
#include "carmen/quant/vectors.h"
#include "carmen/recon/input_file.h"
#include "carmen/recon/weights_file.h"

namespace carmen::host {

namespace {

template <class Error>
bool is(const std::exception& e) {
  return dynamic_cast<const Error*>(&e) != nullptr;
}

}  // namespace

const char* bad_input_kind(const std::exception& e) {
  if (is<ConfigError>(e)) return "configuration error";
  if (is<DatasetError>(e)) return "dataset error";
  if (is<quant::RomError>(e)) return "ROM image error";
  if (is<quant::ManifestError>(e)) return "quantised network error";
  if (is<quant::VectorsError>(e)) return "test vectors error";
  if (is<recon::WeightsError>(e)) return "weight file error";
  if (is<recon::InputFileError>(e)) return "input file error";
  if (is<std::invalid_argument>(e)) return "invalid input";
  return nullptr;
}

}  // namespace carmen::host
