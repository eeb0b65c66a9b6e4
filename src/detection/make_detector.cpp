#include "flyloc/detection/make_detector.hpp"

#include "flyloc/core/error.hpp"
#include "flyloc/detection/mot_file_detector.hpp"

namespace flyloc::detection {

std::string DetectorOptions::validate() const {
  if (kind == "hog") return hog.validate();
  if (kind == "haar") return haar.validate();
  if (kind == "dnn") return dnn.validate();
  if (kind == "mot") return {};
  return "kind must be one of hog, haar, dnn, mot (got '" + kind + "')";
}

std::unique_ptr<Detector> make_detector(const DetectorOptions& options) {
  // The dnn detector's own message about a missing model is the clearer one.
  if (options.kind == "dnn") return std::make_unique<DnnDetector>(options.dnn);
  if (const std::string err = options.validate(); !err.empty()) {
    throw InputError("", 0, "detector", err);
  }
  if (options.kind == "hog") return std::make_unique<HogDetector>(options.hog);
  if (options.kind == "haar") return std::make_unique<HaarDetector>(options.haar);
  return std::make_unique<MotFileDetector>(options.mot);
}

}  // namespace flyloc::detection
