#pragma once
// Internal: the order statistic both evaluations report (medians and 90th percentiles).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace flyloc::eval::detail {

/// Linear interpolation between order statistics (type 7); NaN when empty.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

}  // namespace flyloc::eval::detail
