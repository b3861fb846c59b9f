// Which exceptions are bad input: the one list that `carmen` (exit 2 for these, 1 for any other)
// and the fuzz targets (host/fuzz/: any other is a finding) both read.
#pragma once

#include <exception>

namespace carmen::host {

/// What `e` reports, as the CLI's message prefix ("configuration error", "dataset error", ...),
/// when it is one of the errors a reader raises for bad input (ConfigError, DatasetError,
/// RomError, ManifestError, VectorsError, WeightsError, InputFileError, std::invalid_argument,
/// and a std::filesystem::filesystem_error that the path given causes: a name too long, a loop
/// of links, a file where a directory must be or the reverse, no such file, no permission, a
/// read-only file system); nullptr for anything else, an internal error.
const char* bad_input_kind(const std::exception& e);

}  // namespace carmen::host
