#pragma once
// Timing helper shared by the benchmarks.
#include <chrono>

namespace sprintsim::bench {

/// Mean wall time of f() over `repeats` calls [µs].
template <class F>
double time_us(F&& f, int repeats) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < repeats; ++i) f();
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / repeats;
}

}  // namespace sprintsim::bench
