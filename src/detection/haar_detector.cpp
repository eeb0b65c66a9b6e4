#include "flyloc/detection/haar_detector.hpp"

#include <cmath>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "flyloc/core/check.hpp"
#include "flyloc/core/error.hpp"

namespace flyloc::detection {

std::string HaarOptions::validate() const {
  if (cascade_path.empty()) return "haar.cascade_path must not be empty";
  if (!(scale_factor > 1.0 && scale_factor < 4.0)) return "haar.scale_factor must be in (1, 4)";
  if (min_neighbors < 0) return "haar.min_neighbors must be >= 0";
  if (!(min_height_px >= 0) || !std::isfinite(min_height_px)) return "haar.min_height_px must be finite and >= 0";
  if (!(max_height_px >= 0)) return "haar.max_height_px must be >= 0";
  if (max_height_px > 0 && max_height_px < min_height_px)
    return "haar.max_height_px must be 0 or >= haar.min_height_px";
  if (!(nms_iou > 0)) return "haar.nms_iou must be > 0 (above 1 turns NMS off)";
  return {};
}

HaarDetector::HaarDetector(HaarOptions options) : options_(std::move(options)) {
  if (const std::string err = options_.validate(); !err.empty()) throw InputError(err);
  const std::string& path = options_.cascade_path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(path, 0, "",
                     "Haar cascade not found (Debian's opencv-data package provides it; "
                     "scripts/install-deps.sh installs it)");
  }
  bool loaded = false;
  try {
    loaded = cascade_.load(path);
  } catch (const cv::Exception& e) {
    throw InputError(path, 0, "", std::string("cannot load Haar cascade: ") + e.what());
  }
  if (!loaded || cascade_.empty()) throw InputError(path, 0, "", "not a Haar cascade file");
}

std::vector<ScoredBox> HaarDetector::detect(const cv::Mat& bgr, int /*frame*/) {
  FLYLOC_CHECK(bgr.type() == CV_8UC3, "HaarDetector: image must be 8-bit BGR");
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  cv::equalizeHist(gray, gray);
  // The full-body cascade's window is 14 x 28 (width = height / 2).
  auto size_of = [](double h) {
    const int hi = static_cast<int>(std::lround(h));
    return cv::Size(hi / 2, hi);
  };
  const cv::Size min_size = options_.min_height_px > 0 ? size_of(options_.min_height_px) : cv::Size();
  const cv::Size max_size = options_.max_height_px > 0 ? size_of(options_.max_height_px) : cv::Size();
  std::vector<cv::Rect> found;
  std::vector<int> levels;
  std::vector<double> weights;
  cascade_.detectMultiScale(gray, found, levels, weights, options_.scale_factor,
                            options_.min_neighbors, 0, min_size, max_size, true);
  std::vector<ScoredBox> out;
  out.reserve(found.size());
  for (std::size_t i = 0; i < found.size(); ++i) {
    out.push_back({to_box(found[i]), i < weights.size() ? weights[i] : 0.0});
  }
  return options_.nms_iou > 1 ? out : non_max_suppression(out, options_.nms_iou);
}

}  // namespace flyloc::detection
