// Internal to carmen::sim: the one lock around FFTW's planner.
#pragma once

#include <mutex>

namespace carmen::sim::detail {

/// FFTW's planner and plan destruction are not thread-safe (execution is): every
/// fftw_plan_* and fftw_destroy_plan call in the library holds this lock.
std::mutex& fftw_planner_mutex();

}  // namespace carmen::sim::detail
