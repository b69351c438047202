#pragma once
// Timing helper shared by the benchmarks.
#include <algorithm>
#include <chrono>
#include <vector>

namespace sprintsim::bench {

/// Wall time of one f() call [µs]: the mean over `repeats` calls, or, with
/// batches > 1, the median of `batches` such means (robust to the other jobs
/// of a shared machine).
template <class F>
double time_us(F&& f, int repeats, int batches = 1) {
  std::vector<double> t;
  for (int b = 0; b < batches; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < repeats; ++i) f();
    t.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / repeats);
  }
  std::nth_element(t.begin(), t.begin() + static_cast<long>(t.size() / 2), t.end());
  return t[t.size() / 2];
}

}  // namespace sprintsim::bench
