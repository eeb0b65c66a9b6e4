#pragma once
/// HOG + linear SVM pedestrian detector (Dalal & Triggs; OpenCV's default people detector, the
/// paper's choice, as in OpenCV's samples/cpp/peopledetect.cpp). docs/detection.md#hog
#include <string>
#include <vector>

#include <opencv2/objdetect.hpp>

#include "flyloc/detection/detector.hpp"

namespace flyloc::detection {

struct HogOptions {
  double hit_threshold = 0.0;  ///< SVM margin a window must exceed (peopledetect: 0)
  int win_stride_px = 8;       ///< window step, multiple of the 8-px cell
  int padding_px = 8;          ///< image padding before the scan, multiple of 8
  double scale = 1.05;         ///< pyramid step (> 1)
  int group_threshold = 2;     ///< groupRectangles: a box needs > this many neighbours (0: none)
  bool use_meanshift_grouping = false;
  double nms_iou = 0.4;        ///< final non-maximum suppression (> 1: off)
  /// Full-frame search: image upscale before the scan. 0 = automatic from min_height_px.
  double upscale = 0.0;
  /// Full-frame search: the smallest person height (tight box, pixels) to find. The default
  /// detector's window finds people of about kHogPersonHeightPx at native scale and larger;
  /// smaller ones need the image upscaled by kHogPersonHeightPx / min_height_px (auto upscale).
  double min_height_px = 96.0;
  double max_upscale = 3.0;    ///< cap on the automatic upscale (time grows with its square)
  /// Shrink the 64x128 window to the person inside it (docs/detection.md#box-shrink).
  bool shrink_to_person = true;
  double shrink_width = 0.5;   ///< tight width  = shrink_width  * window width
  double shrink_height = 0.75; ///< tight height = shrink_height * window height
  /// Region search: slack on the expected height range (search [min/slack, max*slack]).
  double region_height_slack = 1.1;

  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// Tight height (pixels) of the person in the default detector's 128-px window.
inline constexpr double kHogPersonHeightPx = 96.0;

class HogDetector final : public Detector {
 public:
  /// Aborts (FLYLOC_CHECK) on options that fail validate().
  explicit HogDetector(HogOptions options = {});
  std::vector<ScoredBox> detect(const cv::Mat& bgr, int frame) override;
  /// Searches each region at the scales that map its expected heights onto the window: the crop
  /// is resized so that the smallest expected person fills the window, and the pyramid stops at
  /// the largest. Pixels outside the regions are never touched.
  std::vector<ScoredBox> detect(const cv::Mat& bgr, int frame,
                                std::span<const SearchRegion> regions) override;
  [[nodiscard]] std::string name() const override { return "hog"; }

  [[nodiscard]] const HogOptions& options() const { return options_; }
  /// Pixels scanned at the first pyramid level by the last detect() call (its cost, roughly).
  [[nodiscard]] double last_pixels_searched() const { return last_pixels_; }
  /// The upscale factor used by a full-frame search with these options.
  [[nodiscard]] double full_frame_upscale() const;

 private:
  /// Detect in img (already resized by factor f from original coordinates, offset by origin),
  /// pyramid limited to nlevels (0: all); boxes mapped back to the original image.
  std::vector<ScoredBox> scan(const cv::Mat& img, double f, cv::Point2d origin, int nlevels);
  [[nodiscard]] Box shrink(const Box& window) const;

  HogOptions options_;
  cv::HOGDescriptor hog_;
  double last_pixels_ = 0;
};

}  // namespace flyloc::detection
