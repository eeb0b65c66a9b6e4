#include "flyloc/detection/hog_detector.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "flyloc/core/check.hpp"

namespace flyloc::detection {

namespace {
constexpr int kWinW = 64, kWinH = 128;
}  // namespace

std::string HogOptions::validate() const {
  if (!std::isfinite(hit_threshold)) return "hog.hit_threshold must be finite";
  if (win_stride_px <= 0 || win_stride_px % 8 != 0)
    return "hog.win_stride_px must be a positive multiple of 8";
  if (padding_px < 0 || padding_px % 8 != 0)
    return "hog.padding_px must be a non-negative multiple of 8";
  if (!(scale > 1.0 && scale < 4.0)) return "hog.scale must be in (1, 4)";
  if (group_threshold < 0) return "hog.group_threshold must be >= 0";
  if (!(nms_iou > 0)) return "hog.nms_iou must be > 0 (above 1 turns NMS off)";
  if (!(upscale >= 0 && upscale <= 8)) return "hog.upscale must be 0 (auto) or in (0, 8]";
  if (!(min_height_px > 0) || !std::isfinite(min_height_px)) return "hog.min_height_px must be finite and > 0";
  if (!(max_upscale >= 1 && max_upscale <= 8)) return "hog.max_upscale must be in [1, 8]";
  if (!(shrink_width > 0 && shrink_width <= 1)) return "hog.shrink_width must be in (0, 1]";
  if (!(shrink_height > 0 && shrink_height <= 1)) return "hog.shrink_height must be in (0, 1]";
  if (!(region_height_slack >= 1)) return "hog.region_height_slack must be >= 1";
  return {};
}

HogDetector::HogDetector(HogOptions options) : options_(std::move(options)) {
  const std::string err = options_.validate();
  FLYLOC_CHECK(err.empty(), err.c_str());
  hog_.winSize = cv::Size(kWinW, kWinH);
  hog_.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
}

double HogDetector::full_frame_upscale() const {
  if (options_.upscale > 0) return options_.upscale;
  // Allow downscaling (< 1) when only large people are wanted: it is then faster.
  return std::clamp(kHogPersonHeightPx / options_.min_height_px, 0.1, options_.max_upscale);
}

Box HogDetector::shrink(const Box& w) const {
  if (!options_.shrink_to_person) return w;
  const double nw = w.width * options_.shrink_width, nh = w.height * options_.shrink_height;
  return {w.left + (w.width - nw) / 2, w.top + (w.height - nh) / 2, nw, nh};
}

std::vector<ScoredBox> HogDetector::scan(const cv::Mat& img, double f, cv::Point2d origin,
                                         int nlevels) {
  cv::Mat scaled;
  if (std::abs(f - 1.0) < 1e-9) {
    scaled = img;
  } else {
    cv::resize(img, scaled, cv::Size(), f, f, f > 1 ? cv::INTER_LINEAR : cv::INTER_AREA);
  }
  std::vector<ScoredBox> out;
  if (scaled.cols < kWinW || scaled.rows < kWinH) return out;
  last_pixels_ += static_cast<double>(scaled.cols) * scaled.rows;
  hog_.nlevels = nlevels > 0 ? nlevels : cv::HOGDescriptor::DEFAULT_NLEVELS;
  std::vector<cv::Rect> found;
  std::vector<double> weights;
  const cv::Size stride(options_.win_stride_px, options_.win_stride_px);
  const cv::Size pad(options_.padding_px, options_.padding_px);
  hog_.detectMultiScale(scaled, found, weights, options_.hit_threshold, stride, pad,
                        options_.scale, options_.group_threshold,
                        options_.use_meanshift_grouping);
  out.reserve(found.size());
  for (std::size_t i = 0; i < found.size(); ++i) {
    const cv::Rect& r = found[i];
    const Box window{origin.x + r.x / f, origin.y + r.y / f, r.width / f, r.height / f};
    out.push_back({shrink(window), i < weights.size() ? weights[i] : 0.0});
  }
  return out;
}

std::vector<ScoredBox> HogDetector::detect(const cv::Mat& bgr, int /*frame*/) {
  FLYLOC_CHECK(bgr.type() == CV_8UC3, "HogDetector: image must be 8-bit BGR");
  last_pixels_ = 0;
  auto boxes = scan(bgr, full_frame_upscale(), {0, 0}, 0);
  return options_.nms_iou > 1 ? boxes : non_max_suppression(boxes, options_.nms_iou);
}

std::vector<ScoredBox> HogDetector::detect(const cv::Mat& bgr, int /*frame*/,
                                           std::span<const SearchRegion> regions) {
  FLYLOC_CHECK(bgr.type() == CV_8UC3, "HogDetector: image must be 8-bit BGR");
  last_pixels_ = 0;
  std::vector<ScoredBox> all;
  const cv::Rect image(0, 0, bgr.cols, bgr.rows);
  const double slack = options_.region_height_slack;
  for (const auto& region : regions) {
    // Height range of the tight person box to search.
    const double min_h = region.min_height_px > 0 ? region.min_height_px / slack
                                                  : options_.min_height_px;
    const double max_h = std::max(
        min_h, region.max_height_px > 0 ? region.max_height_px * slack : region.roi.height);
    // Resize so that the smallest expected person fills the window; pyramid up to the largest.
    const double f = std::clamp(kHogPersonHeightPx / min_h, 0.05, options_.max_upscale);
    const double found_min_h = kHogPersonHeightPx / f;  // smaller when the upscale was capped
    const int nlevels =
        1 + static_cast<int>(std::floor(std::log(max_h / found_min_h) / std::log(options_.scale)));
    // The crop must hold at least one window at the first level (plus a stride of slack).
    const double need_w = (kWinW + options_.win_stride_px) / f;
    const double need_h = (kWinH + options_.win_stride_px) / f;
    cv::Rect2d want = to_rect(region.roi);
    if (want.width < need_w) {
      want.x -= (need_w - want.width) / 2;
      want.width = need_w;
    }
    if (want.height < need_h) {
      want.y -= (need_h - want.height) / 2;
      want.height = need_h;
    }
    // Shift back inside the image where possible, then clip.
    want.x = std::clamp(want.x, 0.0, std::max(0.0, bgr.cols - want.width));
    want.y = std::clamp(want.y, 0.0, std::max(0.0, bgr.rows - want.height));
    const cv::Rect roi = cv::Rect(static_cast<int>(std::floor(want.x)),
                                  static_cast<int>(std::floor(want.y)),
                                  static_cast<int>(std::ceil(want.width)),
                                  static_cast<int>(std::ceil(want.height))) &
                         image;
    if (roi.empty()) continue;
    for (const ScoredBox& b : scan(bgr(roi), f, {double(roi.x), double(roi.y)}, nlevels)) {
      const double tight_h =
          options_.shrink_to_person ? b.box.height : b.box.height * options_.shrink_height;
      if (tight_h * slack < min_h || tight_h > max_h * slack) continue;
      all.push_back(b);
    }
  }
  return options_.nms_iou > 1 ? all : non_max_suppression(all, options_.nms_iou);
}

}  // namespace flyloc::detection
