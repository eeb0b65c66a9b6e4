#include "flyloc/tracking/assignment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace flyloc::tracking {

namespace {

// Hungarian algorithm with row/column potentials for an n x m matrix, n <= m, every entry finite
// (Kuhn-Munkres in the shortest-augmenting-path form; O(n^2 m)). Returns the column of each row.
std::vector<int> hungarian(const Eigen::MatrixXd& a) {
  const auto n = static_cast<int>(a.rows()), m = static_cast<int>(a.cols());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // 1-based: index 0 of p/way is the virtual column the augmenting path starts from.
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(m + 1, kInf);
    std::vector<char> used(m + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = a(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {  // flip the augmenting path
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> col_of_row(n, -1);
  for (int j = 1; j <= m; ++j) {
    if (p[j] != 0) col_of_row[p[j] - 1] = j - 1;
  }
  return col_of_row;
}

}  // namespace

std::vector<int> solve_assignment(const Eigen::MatrixXd& cost) {
  const Eigen::Index rows = cost.rows(), cols = cost.cols();
  std::vector<int> result(static_cast<std::size_t>(rows), -1);
  if (rows == 0 || cols == 0) return result;

  // Feasible costs shifted to [0, R]; infeasible entries become M = (R + 1)(k + 1), k = min(rows,
  // cols). Every complete matching of the smaller side costs M (k - f) + C_f with f feasible pairs
  // and C_f in [0, f R]; since M > k R, one more feasible pair always wins: the optimum has the
  // most feasible pairs, then the least feasible cost (docs/tracking.md, "Assignment").
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (Eigen::Index j = 0; j < cols; ++j) {
      const double c = cost(i, j);
      if (std::isfinite(c)) {
        lo = std::min(lo, c);
        hi = std::max(hi, c);
      }
    }
  }
  if (!(lo <= hi)) return result;  // nothing feasible
  const double k = static_cast<double>(std::min(rows, cols));
  const double big = (hi - lo + 1.0) * (k + 1.0);
  const bool transpose = rows > cols;
  Eigen::MatrixXd a(transpose ? cols : rows, transpose ? rows : cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (Eigen::Index j = 0; j < cols; ++j) {
      const double c = cost(i, j);
      const double shifted = std::isfinite(c) ? c - lo : big;
      if (transpose) {
        a(j, i) = shifted;
      } else {
        a(i, j) = shifted;
      }
    }
  }
  const std::vector<int> match = hungarian(a);
  for (std::size_t r = 0; r < match.size(); ++r) {
    const int c = match[r];
    if (c < 0) continue;
    const auto i = static_cast<Eigen::Index>(transpose ? c : static_cast<int>(r));
    const auto j = static_cast<Eigen::Index>(transpose ? static_cast<int>(r) : c);
    if (std::isfinite(cost(i, j))) result[static_cast<std::size_t>(i)] = static_cast<int>(j);
  }
  return result;
}

}  // namespace flyloc::tracking
