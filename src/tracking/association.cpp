#include "flyloc/tracking/association.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "flyloc/core/check.hpp"

namespace flyloc::tracking {

double bhattacharyya_distance(std::span<const float> p, std::span<const float> q) {
  if (p.empty() || q.empty()) return 1;
  FLYLOC_CHECK(p.size() == q.size(), "histograms of different sizes");
  double sp = 0, sq = 0, bc = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double pi = std::max(0.0, static_cast<double>(p[i]));
    const double qi = std::max(0.0, static_cast<double>(q[i]));
    sp += pi;
    sq += qi;
    bc += std::sqrt(pi * qi);
  }
  if (!(sp > 0 && sq > 0)) return 1;
  bc /= std::sqrt(sp * sq);  // the Bhattacharyya coefficient of the normalized histograms
  return std::sqrt(std::max(0.0, 1.0 - bc));
}

double chi2_3dof_quantile(double probability) {
  FLYLOC_CHECK(probability > 0 && probability < 1, "probability must be in (0, 1)");
  const auto cdf = [](double x) {
    return std::erf(std::sqrt(x / 2)) - std::sqrt(2 * x / std::numbers::pi) * std::exp(-x / 2);
  };
  double lo = 0, hi = 1;
  while (cdf(hi) < probability) hi *= 2;
  while (hi - lo > 1e-10 * std::max(1.0, hi)) {
    const double mid = 0.5 * (lo + hi);
    (cdf(mid) < probability ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace flyloc::tracking
