// The interface's shared pieces: IoU, NMS, the default region search, the factory.
#include <gtest/gtest.h>

#include "flyloc/core/error.hpp"
#include "flyloc/detection/make_detector.hpp"

namespace flyloc::detection {
namespace {

TEST(Iou, HandComputedCases) {
  const Box a{0, 0, 10, 10};
  EXPECT_DOUBLE_EQ(iou(a, a), 1.0);
  EXPECT_DOUBLE_EQ(iou(a, {5, 0, 10, 10}), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(iou(a, {2, 2, 5, 5}), 25.0 / 100.0);
  EXPECT_DOUBLE_EQ(iou(a, {10, 0, 10, 10}), 0.0);  // touching
  EXPECT_DOUBLE_EQ(iou(a, {0, 0, 0, 10}), 0.0);    // empty
}

TEST(Nms, KeepsTheBestOfEachOverlappingGroup) {
  const std::vector<ScoredBox> boxes = {
      {{0, 0, 10, 10}, 0.5}, {{1, 0, 10, 10}, 0.9}, {{50, 50, 10, 10}, 0.3}, {{2, 1, 10, 10}, 0.7}};
  const auto kept = non_max_suppression(boxes, 0.4);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_DOUBLE_EQ(kept[0].score, 0.9);
  EXPECT_DOUBLE_EQ(kept[1].score, 0.3);
  // Negative scores (a HOG margin below a negative hit threshold) keep their order.
  const auto neg = non_max_suppression({{{0, 0, 10, 10}, -0.5}, {{1, 0, 10, 10}, -0.1}}, 0.4);
  ASSERT_EQ(neg.size(), 1u);
  EXPECT_DOUBLE_EQ(neg[0].score, -0.1);
  EXPECT_TRUE(non_max_suppression({}, 0.4).empty());
}

/// Returns one 10x20 box at (3, 4) of whatever image it is given, and the image sizes it saw.
class FixedDetector final : public Detector {
 public:
  std::vector<ScoredBox> detect(const cv::Mat& bgr, int) override {
    seen.push_back(bgr.size());
    return {{{3, 4, 10, 20}, 1.0}};
  }
  using Detector::detect;
  [[nodiscard]] std::string name() const override { return "fixed"; }
  std::vector<cv::Size> seen;
};

TEST(Detector, DefaultRegionSearchCropsShiftsAndFiltersHeights) {
  const cv::Mat img(100, 200, CV_8UC3, cv::Scalar::all(0));
  FixedDetector d;
  const std::vector<SearchRegion> regions = {
      {{50, 30, 40, 40}, 0, 0},        // found, shifted by (50, 30)
      {{-20, -10, 60, 50}, 0, 0},      // clipped to (0, 0, 40, 40)
      {{120, 0, 40, 40}, 25, 0},       // 20-px box shorter than expected: dropped
      {{300, 0, 40, 40}, 0, 0},        // outside the image: not searched
  };
  const auto found = d.detect(img, 0, regions);
  ASSERT_EQ(found.size(), 2u);
  ASSERT_EQ(d.seen.size(), 3u);
  EXPECT_EQ(d.seen[1], cv::Size(40, 40));
  std::vector<double> lefts = {found[0].box.left, found[1].box.left};
  std::sort(lefts.begin(), lefts.end());
  EXPECT_DOUBLE_EQ(lefts[0], 3);
  EXPECT_DOUBLE_EQ(lefts[1], 53);
}

TEST(MakeDetector, BuildsEachKindAndRejectsBadOptions) {
  EXPECT_EQ(DetectorOptions{}.validate(), "");
  EXPECT_EQ(make_detector({})->name(), "hog");
  EXPECT_EQ(make_detector({.kind = "mot"})->name(), "mot");
  const DetectorOptions bad_kind{.kind = "yolo"};
  EXPECT_NE(bad_kind.validate().find("kind"), std::string::npos);
  EXPECT_THROW((void)make_detector(bad_kind), InputError);
  DetectorOptions bad_hog;
  bad_hog.hog.scale = 0.9;
  EXPECT_NE(bad_hog.validate().find("hog.scale"), std::string::npos);
  EXPECT_THROW((void)make_detector(bad_hog), InputError);
  try {
    (void)make_detector({.kind = "dnn"});
    ADD_FAILURE() << "dnn without a model must throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "model_path");
  }
}

}  // namespace
}  // namespace flyloc::detection
