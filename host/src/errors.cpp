#include "carmen/host/errors.h"

#include <filesystem>
#include <stdexcept>
#include <system_error>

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

/// A file-system error that the path given causes (the codes errors.h lists): the user's to fix.
/// Others (a full disk, an I/O error) are not bad input.
bool caused_by_path(const std::exception& e) {
  const auto* f = dynamic_cast<const std::filesystem::filesystem_error*>(&e);
  if (f == nullptr) return false;
  for (const std::errc c :
       {std::errc::filename_too_long, std::errc::too_many_symbolic_link_levels,
        std::errc::not_a_directory, std::errc::is_a_directory, std::errc::no_such_file_or_directory,
        std::errc::permission_denied, std::errc::read_only_file_system})
    if (f->code() == c) return true;
  return false;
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
  if (caused_by_path(e)) return "file system error";
  return nullptr;
}

}  // namespace carmen::host
