#include <gtest/gtest.h>

#include <numeric>

#include <opencv2/imgproc.hpp>

#include "flyloc/detection/appearance.hpp"

namespace flyloc::detection {
namespace {

double sum(const std::vector<float>& h) { return std::accumulate(h.begin(), h.end(), 0.0); }

/// Grey background with a red and a blue "person" and a little seeded noise.
cv::Mat scene(unsigned seed, int shift) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::rectangle(img, cv::Rect(40 + shift, 60, 40, 100), cv::Scalar(30, 30, 200), cv::FILLED);
  cv::rectangle(img, cv::Rect(200 + shift, 60, 40, 100), cv::Scalar(200, 40, 30), cv::FILLED);
  cv::Mat noise(img.size(), CV_16SC3);
  cv::theRNG().state = seed;
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(6));
  cv::Mat out;
  cv::add(img, noise, out, cv::noArray(), CV_8UC3);
  return out;
}

TEST(ColourHistogram, NormalizedAndSized) {
  const cv::Mat img = scene(1, 0);
  const auto h = colour_histogram(img, {40, 60, 40, 100});
  ASSERT_EQ(h.size(), 64u);
  EXPECT_NEAR(sum(h), 1.0, 1e-5);
  const auto coarse = colour_histogram(img, {40, 60, 40, 100}, {.hue_bins = 8, .saturation_bins = 2});
  EXPECT_EQ(coarse.size(), 16u);
}

TEST(ColourHistogram, PureRedFallsInTheFirstHueAndTopSaturationBin) {
  const cv::Mat red(50, 50, CV_8UC3, cv::Scalar(0, 0, 255));  // hue 0, saturation 255
  const auto h = colour_histogram(red, {0, 0, 50, 50});
  EXPECT_NEAR(h[0 * 4 + 3], 1.0, 1e-6);
}

TEST(ColourHistogram, TellsRedFromBlueAndMatchesAcrossFrames) {
  const cv::Mat a = scene(1, 0), b = scene(2, 7);  // second frame: moved 7 px, new noise
  const Box red_a{38, 58, 44, 104}, blue_a{198, 58, 44, 104};   // loose boxes, some background
  const Box red_b{47, 57, 44, 104};
  const auto ra = colour_histogram(a, red_a), ba = colour_histogram(a, blue_a);
  const auto rb = colour_histogram(b, red_b);
  EXPECT_GT(histogram_distance(ra, ba), 0.9);
  EXPECT_LT(histogram_distance(ra, rb), 0.2);
  EXPECT_NEAR(histogram_distance(ra, ra), 0.0, 1e-6);
}

TEST(ColourHistogram, BoxesPartlyOrWhollyOutsideTheImage) {
  const cv::Mat img = scene(1, 0);
  const auto partly = colour_histogram(img, {-30, -50, 120, 200});
  EXPECT_NEAR(sum(partly), 1.0, 1e-5);
  const auto outside = colour_histogram(img, {400, 300, 40, 100});
  EXPECT_EQ(sum(outside), 0.0);
  EXPECT_EQ(histogram_distance(outside, partly), 1.0);
  EXPECT_EQ(sum(colour_histogram(img, {10, 10, 0, 0})), 0.0);
}

}  // namespace
}  // namespace flyloc::detection
