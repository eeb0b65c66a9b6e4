#pragma once
// Test support: small statistics helpers whose tolerances come from theory.
#include <algorithm>
#include <cmath>
#include <utility>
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

/// The central interval [lo, hi] of the number of successes in n Bernoulli(p) trials, with at
/// most alpha/2 probability below lo and at most alpha/2 above hi (exact binomial sums).
inline std::pair<int, int> binomial_interval(int n, double p, double alpha) {
  const auto pmf = [&](int k) {
    return std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) + k * std::log(p) +
                    (n - k) * std::log1p(-p));
  };
  int lo = 0;
  for (double below = pmf(0); lo < n && below <= alpha / 2; below += pmf(++lo)) {
  }
  int hi = n;
  for (double above = pmf(n); hi > 0 && above <= alpha / 2; above += pmf(--hi)) {
  }
  return {lo, hi};
}

}  // namespace flyloc::testing
