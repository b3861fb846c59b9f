// What every libFuzzer target of host/fuzz/ shares: a scratch directory of the process's own,
// the fuzz input written to a file there (the readers take paths), and the one rule of what a
// reader may do with bad input.
//
// The rule: a reader given bytes it cannot accept throws one of the errors `carmen` reports as
// bad input (exit 2: carmen/host/errors.h, which the CLI reads too). Anything else is
// a finding that libFuzzer reports: another exception type (the CLI would call it an internal
// error, exit 1) escapes LLVMFuzzerTestOneInput and aborts; a crash, an ASan or UBSan report, a
// hang (-timeout) or an allocation out of proportion to the input (-malloc_limit_mb,
// -rss_limit_mb) stop the run by themselves.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

namespace carmen::fuzz {

/// A directory of this process's own under $TMPDIR (or /tmp), created on first use and removed
/// when the process exits normally.
const std::filesystem::path& scratch_dir();

/// Writes the bytes to `path` (replacing it); aborts with a message if it cannot (the harness's
/// own failure, not the reader's).
void write_file(const std::filesystem::path& path, const std::uint8_t* data, std::size_t size);
void write_file(const std::filesystem::path& path, const std::string& bytes);

/// A copy of the source tree's configs/ (CARMEN_CONFIG_DIR) in the scratch directory, made on
/// first use, so that an input's relative paths (../sim/atm2.yaml) reach the shipped files.
const std::filesystem::path& configs_copy();

/// Runs `read`, swallowing the exceptions carmen reports as bad input; any other propagates.
void expect_bad_input_only(const std::function<void()>& read);

/// Aborts with `what` on stderr: the harness cannot set itself up (a missing fixture).
[[noreturn]] void harness_failure(const std::string& what);

}  // namespace carmen::fuzz
