// Medians and timed repeats for the benchmarks: on this shared machine one run is noise, the median
// of several is the number to quote.
#pragma once

#include <algorithm>
#include <chrono>
#include <functional>
#include <vector>

namespace oedo::bench {

inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Median wall time of f over `repeat` runs [s].
inline double time_median(int repeat, const std::function<void()>& f) {
  std::vector<double> t;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return median(t);
}

}  // namespace oedo::bench
