#include "flyloc/estimation/metrics.hpp"

#include <limits>

#include <algorithm>
#include <cmath>

namespace flyloc {

double paper_depth_error(const Vec3& p_est, const Vec3& p_true, const Vec3& c1) {
  const double d_est = (p_est - c1).head<2>().norm();
  const double d_true = (p_true - c1).head<2>().norm();
  if (!(d_true > 0)) return std::numeric_limits<double>::quiet_NaN();  // undefined: truth at c1
  return std::abs(d_est - d_true) / d_true;
}

double horizontal_error(const Vec3& p_est, const Vec3& p_true) {
  return (p_est - p_true).head<2>().norm();
}

double range_sigma(const TargetState& state, const Vec3& camera) {
  const Vec3 u = (state.position - camera).normalized();
  return std::sqrt(std::max(0.0, double(u.transpose() * state.covariance.topLeftCorner<3, 3>() * u)));
}

}  // namespace flyloc
