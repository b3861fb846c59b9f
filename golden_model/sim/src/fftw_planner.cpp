#include "fftw_planner.h"

namespace carmen::sim::detail {

std::mutex& fftw_planner_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace carmen::sim::detail
