#pragma once
/// Build a detector from options (what the CLI and pipeline configure). docs/detection.md
#include <memory>
#include <string>
#include <vector>

#include "flyloc/core/records.hpp"
#include "flyloc/detection/detector.hpp"
#include "flyloc/detection/dnn_detector.hpp"
#include "flyloc/detection/haar_detector.hpp"
#include "flyloc/detection/hog_detector.hpp"

namespace flyloc::detection {

struct DetectorOptions {
  std::string kind = "hog";  ///< "hog", "haar", "dnn" or "mot"
  HogOptions hog{};
  HaarOptions haar{};
  DnnOptions dnn{};
  std::vector<Detection> mot{};  ///< detections replayed by kind "mot"

  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// Throws flyloc::InputError for invalid options (the validate() sentence) and for the
/// detectors' own input errors (missing cascade or model).
[[nodiscard]] std::unique_ptr<Detector> make_detector(const DetectorOptions& options);

}  // namespace flyloc::detection
