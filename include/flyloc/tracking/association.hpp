#pragma once
/// The association measures the tracker combines into a cost (docs/tracking.md, "Gating and
/// cost"). Pure functions, exposed for tests and for tools that inspect a tracker's decisions.
#include <span>

#include "flyloc/core/types.hpp"

namespace flyloc::tracking {

/// Intersection over union (core/types.hpp).
using flyloc::iou;

/// Bhattacharyya distance of two histograms: sqrt(1 - sum_i sqrt(p_i q_i)), in [0, 1].
/// Each histogram is divided by its sum first, so L1 normalization is not required; 1 when either
/// is empty or sums to zero. Negative bins count as zero.
/// Precondition (FLYLOC_CHECK): equal sizes, or one of them empty.
[[nodiscard]] double bhattacharyya_distance(std::span<const float> p, std::span<const float> q);

/// Quantile of the chi-square distribution with 3 degrees of freedom,
/// CDF F(x) = erf(sqrt(x/2)) - sqrt(2x/pi) exp(-x/2), inverted by bisection to 1e-10.
/// Precondition (FLYLOC_CHECK): 0 < probability < 1. E.g. 0.99 -> 11.345.
[[nodiscard]] double chi2_3dof_quantile(double probability);

}  // namespace flyloc::tracking
