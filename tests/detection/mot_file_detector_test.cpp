#include <gtest/gtest.h>

#include "flyloc/detection/mot_file_detector.hpp"

namespace flyloc::detection {
namespace {

TEST(MotFileDetector, ReturnsTheBoxesOfAFrame) {
  const std::vector<Detection> dets = {
      {.frame = 1, .id = 1, .box = {10, 20, 30, 60}, .confidence = 0.9},
      {.frame = 2, .id = 1, .box = {12, 20, 30, 60}, .confidence = 0.8},
      {.frame = 2, .id = 2, .box = {200, 50, 20, 40}, .confidence = 0.5},
  };
  MotFileDetector d(dets);
  const cv::Mat none;  // the image is not looked at
  const auto f2 = d.detect(none, 2);
  ASSERT_EQ(f2.size(), 2u);
  EXPECT_DOUBLE_EQ(f2[0].box.left, 12);
  EXPECT_DOUBLE_EQ(f2[0].score, 0.8);
  EXPECT_DOUBLE_EQ(f2[1].box.width, 20);
  EXPECT_EQ(d.detect(none, 1).size(), 1u);
  EXPECT_TRUE(d.detect(none, 3).empty());

  // Regions keep the boxes whose centre is inside and whose height is in range.
  const std::vector<SearchRegion> near_first = {{{0, 0, 100, 100}, 0, 0}};
  const auto r = d.detect(none, 2, near_first);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_DOUBLE_EQ(r[0].box.left, 12);
  const std::vector<SearchRegion> too_tall = {{{0, 0, 100, 100}, 80, 120}};
  EXPECT_TRUE(d.detect(none, 2, too_tall).empty());
}

}  // namespace
}  // namespace flyloc::detection
