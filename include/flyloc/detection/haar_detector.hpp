#pragma once
/// Viola-Jones Haar cascade, full body (haarcascade_fullbody.xml from Debian's opencv-data).
/// docs/detection.md#haar
#include <string>

#include <opencv2/objdetect.hpp>

#include "flyloc/detection/detector.hpp"

namespace flyloc::detection {

inline constexpr const char* kDefaultFullbodyCascade =
    "/usr/share/opencv4/haarcascades/haarcascade_fullbody.xml";

struct HaarOptions {
  std::string cascade_path = kDefaultFullbodyCascade;
  double scale_factor = 1.1;  ///< pyramid step (> 1)
  int min_neighbors = 3;      ///< neighbours a box needs to be kept
  double min_height_px = 0;   ///< smallest box searched (0: the cascade's 28-px window)
  double max_height_px = 0;   ///< largest box searched (0: unlimited)
  double nms_iou = 0.4;       ///< final non-maximum suppression (> 1: off)

  [[nodiscard]] std::string validate() const;
};

class HaarDetector final : public Detector {
 public:
  /// Throws flyloc::InputError naming the cascade path when it is missing or does not load.
  explicit HaarDetector(HaarOptions options = {});
  std::vector<ScoredBox> detect(const cv::Mat& bgr, int frame) override;
  using Detector::detect;
  [[nodiscard]] std::string name() const override { return "haar"; }

 private:
  HaarOptions options_;
  cv::CascadeClassifier cascade_;
};

}  // namespace flyloc::detection
