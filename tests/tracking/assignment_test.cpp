#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "flyloc/tracking/assignment.hpp"

namespace flyloc::tracking {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Best {
  int pairs = -1;
  double cost = 0;
};

// Exhaustive search over all partial one-to-one matchings that use feasible entries only:
// the most pairs, then the least cost.
Best brute_force(const Eigen::MatrixXd& c) {
  Best best;
  std::vector<char> used(static_cast<std::size_t>(c.cols()), 0);
  std::function<void(Eigen::Index, int, double)> rec = [&](Eigen::Index i, int pairs, double cost) {
    if (i == c.rows()) {
      if (pairs > best.pairs || (pairs == best.pairs && cost < best.cost)) best = {pairs, cost};
      return;
    }
    rec(i + 1, pairs, cost);  // row i unassigned
    for (Eigen::Index j = 0; j < c.cols(); ++j) {
      if (used[static_cast<std::size_t>(j)] || !std::isfinite(c(i, j))) continue;
      used[static_cast<std::size_t>(j)] = 1;
      rec(i + 1, pairs + 1, cost + c(i, j));
      used[static_cast<std::size_t>(j)] = 0;
    }
  };
  rec(0, 0, 0.0);
  return best;
}

// Checks the result is a valid feasible matching; returns its pair count and cost.
Best evaluate(const Eigen::MatrixXd& c, const std::vector<int>& m) {
  EXPECT_EQ(m.size(), static_cast<std::size_t>(c.rows()));
  Best b{0, 0};
  std::vector<char> used(static_cast<std::size_t>(c.cols()), 0);
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (m[i] < 0) continue;
    EXPECT_LT(m[i], c.cols());
    EXPECT_FALSE(used[static_cast<std::size_t>(m[i])]) << "column used twice";
    used[static_cast<std::size_t>(m[i])] = 1;
    const double v = c(static_cast<Eigen::Index>(i), m[i]);
    EXPECT_TRUE(std::isfinite(v)) << "infeasible pair assigned";
    ++b.pairs;
    b.cost += v;
  }
  return b;
}

TEST(Assignment, HandComputed) {
  Eigen::MatrixXd c(3, 3);
  c << 4, 1, 3,  //
      2, 0, 5,   //
      3, 2, 2;
  // Optimum: (0,1) 1 + (1,0) 2 + (2,2) 2 = 5.
  EXPECT_EQ(solve_assignment(c), (std::vector<int>{1, 0, 2}));
}

TEST(Assignment, PrefersMorePairsOverLowerCost) {
  Eigen::MatrixXd c(2, 2);
  c << 0, 10,  //
      kInf, kInf - kInf;  // NaN: infeasible too
  c(1, 0) = 1;
  // Both pairs (0,1)+(1,0) = 11 beat the single cheap pair (0,0) = 0.
  EXPECT_EQ(solve_assignment(c), (std::vector<int>{1, 0}));
}

TEST(Assignment, EmptyAndAllInfeasible) {
  EXPECT_TRUE(solve_assignment(Eigen::MatrixXd(0, 3)).empty());
  EXPECT_EQ(solve_assignment(Eigen::MatrixXd(2, 0)), (std::vector<int>{-1, -1}));
  EXPECT_EQ(solve_assignment(Eigen::MatrixXd::Constant(2, 3, kInf)), (std::vector<int>{-1, -1}));
}

TEST(Assignment, MatchesBruteForceOnRandomMatrices) {
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> size(1, 6);
  std::uniform_real_distribution<double> value(-5, 20);
  std::bernoulli_distribution infeasible(0.3);
  std::uniform_int_distribution<int> small(0, 3);
  for (int trial = 0; trial < 2000; ++trial) {
    const int r = size(rng), cc = size(rng);
    Eigen::MatrixXd c(r, cc);
    for (int i = 0; i < r; ++i) {
      for (int j = 0; j < cc; ++j) {
        // A quarter of the trials use small integers: many ties.
        c(i, j) = infeasible(rng) ? kInf : (trial % 4 == 0 ? small(rng) : value(rng));
      }
    }
    const Best want = brute_force(c);
    const Best got = evaluate(c, solve_assignment(c));
    ASSERT_EQ(got.pairs, want.pairs) << "trial " << trial << "\n" << c;
    ASSERT_NEAR(got.cost, want.cost, 1e-9) << "trial " << trial << "\n" << c;
  }
}

}  // namespace
}  // namespace flyloc::tracking
