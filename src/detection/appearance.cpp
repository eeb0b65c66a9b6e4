#include "flyloc/detection/appearance.hpp"

#include <cmath>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "flyloc/core/check.hpp"
#include "flyloc/detection/detector.hpp"

namespace flyloc::detection {

std::vector<float> colour_histogram(const cv::Mat& bgr, const Box& box,
                                    const HistogramOptions& options) {
  FLYLOC_CHECK(bgr.type() == CV_8UC3, "colour_histogram: image must be 8-bit BGR");
  FLYLOC_CHECK(options.hue_bins > 0 && options.saturation_bins > 0, "colour_histogram: bins");
  const int n = options.hue_bins * options.saturation_bins;
  std::vector<float> out(static_cast<std::size_t>(n), 0.0f);
  const double iw = box.width * options.inner_width, ih = box.height * options.inner_height;
  const double l = box.left + (box.width - iw) / 2, t = box.top + (box.height - ih) / 2;
  const cv::Rect inner(static_cast<int>(std::floor(l)), static_cast<int>(std::floor(t)),
                       static_cast<int>(std::ceil(iw)), static_cast<int>(std::ceil(ih)));
  const cv::Rect roi = inner & cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (roi.empty() || !(box.width > 0 && box.height > 0)) return out;
  cv::Mat hsv;
  cv::cvtColor(bgr(roi), hsv, cv::COLOR_BGR2HSV);
  const int channels[] = {0, 1};
  const int sizes[] = {options.hue_bins, options.saturation_bins};
  const float h_range[] = {0, 180}, s_range[] = {0, 256};
  const float* ranges[] = {h_range, s_range};
  cv::Mat hist;
  cv::calcHist(&hsv, 1, channels, cv::Mat(), hist, 2, sizes, ranges);
  const double total = cv::sum(hist)[0];
  if (total <= 0) return out;
  for (int h = 0; h < options.hue_bins; ++h) {
    for (int s = 0; s < options.saturation_bins; ++s) {
      out[static_cast<std::size_t>(h * options.saturation_bins + s)] =
          static_cast<float>(hist.at<float>(h, s) / total);
    }
  }
  return out;
}

double histogram_distance(const std::vector<float>& a, const std::vector<float>& b) {
  FLYLOC_CHECK(a.size() == b.size(), "histogram_distance: sizes differ");
  const double sa = std::accumulate(a.begin(), a.end(), 0.0);
  const double sb = std::accumulate(b.begin(), b.end(), 0.0);
  if (a.empty() || sa <= 0 || sb <= 0) return 1.0;
  const cv::Mat ma(1, static_cast<int>(a.size()), CV_32F, const_cast<float*>(a.data()));
  const cv::Mat mb(1, static_cast<int>(b.size()), CV_32F, const_cast<float*>(b.data()));
  return cv::compareHist(ma, mb, cv::HISTCMP_BHATTACHARYYA);
}

}  // namespace flyloc::detection
