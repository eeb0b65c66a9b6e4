#pragma once
/// Replays detections read from a MOTChallenge file (flyloc::io reads it). docs/detection.md#mot
#include <map>
#include <vector>

#include "flyloc/core/records.hpp"
#include "flyloc/detection/detector.hpp"

namespace flyloc::detection {

class MotFileDetector final : public Detector {
 public:
  explicit MotFileDetector(const std::vector<Detection>& detections);
  /// The boxes of the frame (score = confidence), in file order; the image is not looked at.
  std::vector<ScoredBox> detect(const cv::Mat& bgr, int frame) override;
  /// The frame's boxes whose centre lies inside a region and whose height is in its range.
  std::vector<ScoredBox> detect(const cv::Mat& bgr, int frame,
                                std::span<const SearchRegion> regions) override;
  [[nodiscard]] std::string name() const override { return "mot"; }

 private:
  std::map<int, std::vector<ScoredBox>> by_frame_;
};

}  // namespace flyloc::detection
