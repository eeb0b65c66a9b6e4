#include <gtest/gtest.h>

#include <filesystem>

#include "flyloc/core/error.hpp"
#include "flyloc/detection/haar_detector.hpp"
#include "support/require_installed.hpp"

namespace flyloc::detection {
namespace {

TEST(Haar, LoadsAndRunsTheFullBodyCascade) {
  FLYLOC_REQUIRE_INSTALLED(kDefaultFullbodyCascade, "opencv-data");
  HaarDetector haar;
  EXPECT_EQ(haar.name(), "haar");
  // A flat image has no people; the call must run and find none.
  const cv::Mat flat(240, 320, CV_8UC3, cv::Scalar(90, 120, 100));
  EXPECT_TRUE(haar.detect(flat, 0).empty());
  // Region search (the interface's default) runs too.
  const SearchRegion region{{10, 10, 100, 200}, 0, 0};
  EXPECT_TRUE(haar.detect(flat, 0, std::span(&region, 1)).empty());
}

TEST(Haar, MissingCascadeNamesThePathAndTheFix) {
  const std::string path = "/nonexistent/haarcascade_fullbody.xml";
  try {
    HaarDetector haar({.cascade_path = path});
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), path);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("install-deps.sh"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("opencv-data"), std::string::npos);
  }
}

TEST(Haar, AFileThatIsNotACascadeIsAnInputError) {
  const auto path = std::filesystem::temp_directory_path() / "flyloc_not_a_cascade.xml";
  { std::FILE* f = std::fopen(path.c_str(), "w"); std::fputs("<x/>\n", f); std::fclose(f); }
  EXPECT_THROW(HaarDetector({.cascade_path = path.string()}), InputError);
  std::filesystem::remove(path);
}

TEST(Haar, ValidateNamesTheField) {
  EXPECT_EQ(HaarOptions{}.validate(), "");
  EXPECT_NE(HaarOptions{.scale_factor = 1.0}.validate().find("scale_factor"), std::string::npos);
  const HaarOptions inverted{.min_height_px = 50, .max_height_px = 20};
  EXPECT_NE(inverted.validate().find("max_height_px"), std::string::npos);
}

}  // namespace
}  // namespace flyloc::detection
