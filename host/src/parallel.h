// Internal to carmen::host: deterministic static partition of frame ranges over threads.
#pragma once

#include <algorithm>
#include <cstdio>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace carmen::host::detail {

/// Number of worker threads for a request (0: all hardware threads). More than the machine
/// has gains nothing (and tens of thousands cannot be started): capped, with a note on stderr.
inline int resolve_threads(int requested) {
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (requested > hw) {
    static std::once_flag noted;
    std::call_once(noted, [&] {
      std::fprintf(stderr,
                   "carmen: --threads %d is more than the %d hardware threads here: using %d\n",
                   requested, hw, hw);
    });
    return hw;
  }
  return requested > 0 ? requested : hw;
}

/// Calls fn(thread, k) for k in [0, count), thread t taking the contiguous share
/// [count t / T, count (t+1) / T). Which thread computes which frame never changes the result
/// when fn(k) depends on k alone.
inline void parallel_for(long count, int threads, const std::function<void(int, long)>& fn) {
  auto work = [&](int t) {
    const long lo = count * t / threads, hi = count * (t + 1) / threads;
    for (long k = lo; k < hi; ++k) fn(t, k);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& th : pool) th.join();
}

}  // namespace carmen::host::detail
