#pragma once
/// Error metrics used by eval, the report and the tests.
#include "flyloc/core/types.hpp"
#include "flyloc/estimation/estimate.hpp"

namespace flyloc {

/// The paper's "depth error" of Tables 2-6 (docs/math.md §9):
/// | |p_est - c1| - |p_true - c1| | / |p_true - c1|, distances in the horizontal plane from the
/// camera position at the first image, c1. A fraction (multiply by 100 for %). NaN when the
/// truth lies at c1 in the horizontal plane, where the metric is undefined.
[[nodiscard]] double paper_depth_error(const Vec3& p_est, const Vec3& p_true, const Vec3& c1);

/// Horizontal position error (the paper's eq. 24), m.
[[nodiscard]] double horizontal_error(const Vec3& p_est, const Vec3& p_true);

/// 1-sigma of the range: the position covariance along the line of sight from `camera`, m.
[[nodiscard]] double range_sigma(const TargetState& state, const Vec3& camera);

}  // namespace flyloc
