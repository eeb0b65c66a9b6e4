#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "flyloc/tracking/association.hpp"

namespace flyloc::tracking {
namespace {

TEST(Iou, HandComputed) {
  const Box a{0, 0, 10, 10}, b{5, 0, 10, 10};
  EXPECT_DOUBLE_EQ(iou(a, b), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(iou(a, a), 1.0);
  EXPECT_DOUBLE_EQ(iou(a, Box{10, 0, 5, 5}), 0.0);  // touching edges
  EXPECT_DOUBLE_EQ(iou(a, Box{2, 2, 0, 5}), 0.0);   // no area
  EXPECT_DOUBLE_EQ(iou(a, Box{2, 2, 4, 4}), 16.0 / 100.0);
}

TEST(Bhattacharyya, HandComputed) {
  const std::vector<float> p{0.5f, 0.5f, 0.0f}, q{0.0f, 0.5f, 0.5f}, r{0.0f, 0.0f, 1.0f};
  EXPECT_NEAR(bhattacharyya_distance(p, p), 0.0, 1e-7);
  // BC = sqrt(0.25) = 0.5 -> sqrt(0.5).
  EXPECT_NEAR(bhattacharyya_distance(p, q), std::sqrt(0.5), 1e-7);
  EXPECT_NEAR(bhattacharyya_distance(p, r), 1.0, 1e-7);  // disjoint
  EXPECT_NEAR(bhattacharyya_distance(p, q), bhattacharyya_distance(q, p), 1e-12);
  // Scale does not matter: histograms are normalized by their sums.
  const std::vector<float> p3{1.5f, 1.5f, 0.0f};
  EXPECT_NEAR(bhattacharyya_distance(p3, q), std::sqrt(0.5), 1e-7);
  EXPECT_DOUBLE_EQ(bhattacharyya_distance({}, q), 1.0);
  EXPECT_DOUBLE_EQ(bhattacharyya_distance(std::vector<float>{0, 0, 0}, q), 1.0);
}

TEST(Chi2, KnownQuantiles) {
  // Tables (3 dof): 0.95 -> 7.8147, 0.99 -> 11.3449, 0.5 -> 2.3660.
  EXPECT_NEAR(chi2_3dof_quantile(0.95), 7.814728, 1e-5);
  EXPECT_NEAR(chi2_3dof_quantile(0.99), 11.344867, 1e-5);
  EXPECT_NEAR(chi2_3dof_quantile(0.5), 2.365974, 1e-5);
}

}  // namespace
}  // namespace flyloc::tracking
