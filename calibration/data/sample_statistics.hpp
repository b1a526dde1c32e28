#pragma once
// Mean and sample standard deviation of a few repeated values (replicate runs, repeated
// measurements); summed in order, so a result does not depend on the platform's vectorisation.
#include <cmath>
#include <cstddef>
#include <numeric>
#include <vector>

namespace calidem::data {

/// 0 for no values.
inline double mean(const std::vector<double>& v) {
  return v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

/// With the n - 1 denominator; 0 for fewer than two values.
inline double sample_sd(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  const double m = mean(v);
  double s = 0;
  for (const double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

} // namespace calidem::data
