#include "carmen/host/plots.h"

#include <cstdio>

#include "embedded_files.h"
#include "process.h"

namespace carmen::host {

bool make_plots(const std::string& script, const std::string& dir, bool quiet) {
  const std::string text = detail::embedded_file(script);
  constexpr char kPython[] = "/usr/bin/python3";
  // The script on stdin ("python3 - DIR"): nothing is read from the source tree.
  const int status = detail::run_process({kPython, "-", dir}, quiet ? "/dev/null" : "/dev/stderr",
                                         &text);
  if (status == 0) return true;
  std::fprintf(stderr,
               "carmen: warning: PNG plots not made (%s exit %d; it needs python3-matplotlib and "
               "python3-numpy: bash scripts/setup.sh); by hand: %s %s %s\n",
               script.c_str(), status, kPython, script.c_str(), dir.c_str());
  return false;
}

}  // namespace carmen::host
