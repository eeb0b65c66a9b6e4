#pragma once
/// An 8-bit BGR image as plain data, so that modules other than detection and calibration
/// exchange pixels without OpenCV types in their headers (wrap it in a cv::Mat without a copy:
/// cv::Mat(height, width, CV_8UC3, data.data())).
#include <cstdint>
#include <vector>

namespace flyloc {

struct ImageBGR {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> data;  ///< row-major, 3 bytes per pixel (B, G, R), no padding

  ImageBGR() = default;
  ImageBGR(int w, int h) : width(w), height(h), data(static_cast<std::size_t>(w) * h * 3, 0) {}
  [[nodiscard]] bool empty() const { return data.empty(); }
};

}  // namespace flyloc
