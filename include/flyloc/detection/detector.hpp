#pragma once
/// The detector interface: boxes with scores, over a whole frame or only inside predicted regions.
/// This module (with calibration) is the one whose headers show OpenCV types. Guide:
/// docs/detection.md.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "flyloc/core/types.hpp"

namespace flyloc::detection {

/// A detection in pixels; score is the detector's own confidence (SVM margin for HOG, level
/// weight for Haar, class probability for DNN, file confidence for MOT): comparable only within
/// one detector.
struct ScoredBox {
  Box box;
  double score = 0;
};

/// A region to search, with the expected object height range in pixels (from a tracker's
/// prediction). A height of 0 means "not known": min 0 searches down to the detector's smallest
/// size, max 0 up to the region's height.
struct SearchRegion {
  Box roi;
  double min_height_px = 0, max_height_px = 0;
};

class Detector {
 public:
  virtual ~Detector() = default;
  /// Whole frame. bgr: 8-bit, 3 channels. frame: index, used by detectors that replay files.
  virtual std::vector<ScoredBox> detect(const cv::Mat& bgr, int frame) = 0;
  /// Only inside regions, at the expected sizes. Default: for each region, crop (clamped to the
  /// image), detect, shift back, keep boxes whose height lies in the region's range, then NMS
  /// across regions. HogDetector overrides it to search only the expected heights.
  virtual std::vector<ScoredBox> detect(const cv::Mat& bgr, int frame,
                                        std::span<const SearchRegion> regions);
  [[nodiscard]] virtual std::string name() const = 0;
};

/// Intersection over union (core/types.hpp).
using flyloc::iou;

/// Greedy non-maximum suppression (cv::dnn::NMSBoxes): keeps the best-scoring box of every group
/// overlapping by more than iou_threshold; result sorted by decreasing score.
[[nodiscard]] std::vector<ScoredBox> non_max_suppression(const std::vector<ScoredBox>& boxes,
                                                         double iou_threshold);

/// Box <-> cv::Rect2d.
[[nodiscard]] cv::Rect2d to_rect(const Box& b);
[[nodiscard]] Box to_box(const cv::Rect2d& r);

}  // namespace flyloc::detection
