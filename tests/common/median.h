#pragma once
// The median of a sample, as the tests report and bound it; 0 for an empty sample.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace imgiv::testing {

inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace imgiv::testing
