#include "flyloc/detection/detector.hpp"

#include <algorithm>

#include <opencv2/dnn.hpp>

namespace flyloc::detection {

cv::Rect2d to_rect(const Box& b) { return {b.left, b.top, b.width, b.height}; }
Box to_box(const cv::Rect2d& r) { return {r.x, r.y, r.width, r.height}; }

std::vector<ScoredBox> non_max_suppression(const std::vector<ScoredBox>& boxes,
                                           double iou_threshold) {
  std::vector<ScoredBox> out;
  if (boxes.empty()) return out;
  // NMSBoxes wants scores >= its (non-negative) threshold: shift negative scores (HOG margins
  // below a negative hit threshold) up; only their order matters.
  double lowest = 0;
  for (const auto& b : boxes) lowest = std::min(lowest, b.score);
  std::vector<cv::Rect2d> rects;
  std::vector<float> scores;
  rects.reserve(boxes.size());
  scores.reserve(boxes.size());
  for (const auto& b : boxes) {
    rects.push_back(to_rect(b.box));
    scores.push_back(static_cast<float>(b.score - lowest));
  }
  std::vector<int> keep;
  cv::dnn::NMSBoxes(rects, scores, 0.0f, static_cast<float>(iou_threshold), keep);
  out.reserve(keep.size());
  for (int i : keep) out.push_back(boxes[static_cast<std::size_t>(i)]);
  std::stable_sort(out.begin(), out.end(),
                   [](const ScoredBox& a, const ScoredBox& b) { return a.score > b.score; });
  return out;
}

std::vector<ScoredBox> Detector::detect(const cv::Mat& bgr, int frame,
                                        std::span<const SearchRegion> regions) {
  std::vector<ScoredBox> all;
  const cv::Rect image(0, 0, bgr.cols, bgr.rows);
  for (const auto& region : regions) {
    const cv::Rect roi = cv::Rect(to_rect(region.roi)) & image;
    if (roi.empty()) continue;
    for (ScoredBox b : detect(bgr(roi), frame)) {
      b.box.left += roi.x;
      b.box.top += roi.y;
      if (region.min_height_px > 0 && b.box.height < region.min_height_px) continue;
      if (region.max_height_px > 0 && b.box.height > region.max_height_px) continue;
      all.push_back(b);
    }
  }
  return regions.size() > 1 ? non_max_suppression(all, 0.5) : all;
}

}  // namespace flyloc::detection
