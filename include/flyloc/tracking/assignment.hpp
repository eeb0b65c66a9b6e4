#pragma once
/// One-to-one assignment (the Hungarian algorithm, O(n^2 m) with potentials). Math and the
/// treatment of infeasible pairs: docs/tracking.md, "Assignment".
#include <Eigen/Core>
#include <vector>

namespace flyloc::tracking {

/// Assigns rows to columns one-to-one.
/// @param cost  rows x cols (either may be 0); an entry that is +infinity or NaN is infeasible
///              (never assigned); finite entries may be negative.
/// @return for each row the assigned column, or -1. Among all matchings that use only feasible
///         entries, the result has the most pairs and, among those, the least total cost.
[[nodiscard]] std::vector<int> solve_assignment(const Eigen::MatrixXd& cost);

}  // namespace flyloc::tracking
