#pragma once
/// Colour appearance descriptor for telling tracked objects apart. docs/detection.md#appearance
#include <vector>

#include <opencv2/core.hpp>

#include "flyloc/core/types.hpp"

namespace flyloc::detection {

struct HistogramOptions {
  int hue_bins = 16;
  int saturation_bins = 4;
  /// Central part of the box used (fractions of its width and height), to leave out background.
  double inner_width = 0.6, inner_height = 0.8;
};

/// HSV hue-saturation histogram of the inner part of a box, L1-normalized (sums to 1), laid out
/// hue-major: index = h * saturation_bins + s. The box is clipped to the image; a box with no
/// pixel inside gives all zeros. Size hue_bins * saturation_bins.
[[nodiscard]] std::vector<float> colour_histogram(const cv::Mat& bgr, const Box& box,
                                                  const HistogramOptions& options = {});

/// Bhattacharyya distance (cv::compareHist, HISTCMP_BHATTACHARYYA) of two histograms of the same
/// size: 0 identical, 1 disjoint. 1 when either is all zeros.
[[nodiscard]] double histogram_distance(const std::vector<float>& a, const std::vector<float>& b);

}  // namespace flyloc::detection
