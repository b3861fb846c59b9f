// Internal to carmen::host: running another program (Verilator, the compiler, the plot scripts)
// without a shell, so that no path is ever re-parsed.
#pragma once

#include <string>
#include <vector>

namespace carmen::host::detail {

/// Runs argv[0] (looked up on PATH) with the arguments; stdin from `input` when given (else
/// /dev/null), stdout and stderr appended to the file `log` (empty: inherited). Returns the exit
/// status, 127 when the program could not be started, 128 + n when signal n ended it.
int run_process(const std::vector<std::string>& argv, const std::string& log,
                const std::string* input = nullptr);

/// The first line a program prints on stdout (empty when it cannot be run or fails).
std::string first_output_line(const std::vector<std::string>& argv);

}  // namespace carmen::host::detail
