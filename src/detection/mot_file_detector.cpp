#include "flyloc/detection/mot_file_detector.hpp"

namespace flyloc::detection {

MotFileDetector::MotFileDetector(const std::vector<Detection>& detections) {
  for (const Detection& d : detections) by_frame_[d.frame].push_back({d.box, d.confidence});
}

std::vector<ScoredBox> MotFileDetector::detect(const cv::Mat& /*bgr*/, int frame) {
  const auto it = by_frame_.find(frame);
  return it == by_frame_.end() ? std::vector<ScoredBox>{} : it->second;
}

std::vector<ScoredBox> MotFileDetector::detect(const cv::Mat& bgr, int frame,
                                               std::span<const SearchRegion> regions) {
  std::vector<ScoredBox> out;
  for (const ScoredBox& b : detect(bgr, frame)) {
    const Vec2 c = b.box.center();
    for (const SearchRegion& r : regions) {
      const bool inside = c.x() >= r.roi.left && c.x() < r.roi.left + r.roi.width &&
                          c.y() >= r.roi.top && c.y() < r.roi.top + r.roi.height;
      const bool tall_enough = r.min_height_px <= 0 || b.box.height >= r.min_height_px;
      const bool short_enough = r.max_height_px <= 0 || b.box.height <= r.max_height_px;
      if (inside && tall_enough && short_enough) {
        out.push_back(b);
        break;
      }
    }
  }
  return out;
}

}  // namespace flyloc::detection
