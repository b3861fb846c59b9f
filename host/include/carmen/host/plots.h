// The PNG plots of carmen's results, drawn by the Python scripts compiled into carmen
// (scripts/plot_results.py, scripts/plot_quantisation.py), so that a moved or installed carmen
// plots too; they need /usr/bin/python3 with matplotlib and numpy (scripts/setup.sh).
#pragma once

#include <string>

namespace carmen::host {

/// Runs the embedded script `script` ("scripts/plot_results.py") on the directory `dir`; its
/// output goes to stderr (or nowhere when quiet). Returns false, with a warning on stderr
/// saying how to make them by hand, when the plots could not be made.
bool make_plots(const std::string& script, const std::string& dir, bool quiet);

/// Whether a command draws its PNG plots into its output directory (before that directory is
/// swapped in, so that they appear with it) and whether the script's output is shown.
struct Plots {
  bool make = false;
  bool quiet = false;
};

}  // namespace carmen::host
