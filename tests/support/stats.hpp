#pragma once
// Test support: small statistics helpers whose tolerances come from theory.
#include <algorithm>
#include <cmath>
#include <vector>

namespace flyloc::testing {

/// Chi-square quantile by the Wilson-Hilferty approximation (relative error < 1e-3 for k > 30).
/// z: the standard normal quantile of the wanted probability (1.959964 for 97.5 %).
inline double chi2_quantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace flyloc::testing
