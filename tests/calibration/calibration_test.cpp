// Chessboard calibration against OpenCV's own reference (samples/data/left*.jpg
// and left_intrinsics.yml, shipped by Debian's opencv-doc) and the paper's
// one-measurement R.
#include "flyloc/calibration/calibration.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <tuple>

#include "flyloc/core/error.hpp"
#include "flyloc/io/camera_file.hpp"
#include "support/require_installed.hpp"

namespace flyloc::calibration {
namespace {

namespace fs = std::filesystem;
const fs::path kData = "/usr/share/doc/opencv-doc/examples/data";

/// leftNN.jpg that exist (left10.jpg is missing from OpenCV's samples
/// since 2.x).
std::vector<std::string> left_images() {
  std::vector<std::string> paths;
  for (int i = 1; i <= 14; ++i) {
    const fs::path p = kData / (i < 10 ? "left0" + std::to_string(i) : "left" + std::to_string(i));
    if (fs::exists(p.string() + ".jpg")) paths.push_back(p.string() + ".jpg");
  }
  return paths;
}

/// A fresh directory under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("flyloc_calib_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

struct Reference {
  cv::Mat K, dist;
  double rms = 0;
  int width = 0, height = 0, nframes = 0;
};

Reference read_reference() {
  cv::FileStorage fs((kData / "left_intrinsics.yml").string(), cv::FileStorage::READ);
  Reference r;
  fs["camera_matrix"] >> r.K;
  fs["distortion_coefficients"] >> r.dist;
  fs["avg_reprojection_error"] >> r.rms;
  fs["image_width"] >> r.width;
  fs["image_height"] >> r.height;
  fs["nframes"] >> r.nframes;
  return r;
}

// OpenCV's sample chessboards left01..14.jpg and their reference calibration (opencv-doc).
#define REQUIRE_SAMPLES()                                                    \
  do {                                                                      \
    FLYLOC_REQUIRE_INSTALLED(kData / "left_intrinsics.yml", "opencv-doc"); \
    ASSERT_GE(left_images().size(), 3u) << kData << " has too few left*.jpg"; \
  } while (false)

// OpenCV's reference was made with `calibration -w=9 -h=6 -s=0.025 -a=1` (flags
// 2 = CALIB_FIX_ASPECT_RATIO): one focal length. Tolerances: focal 0.5 %,
// principal point 2 px.
TEST(CalibrateCamera, ReproducesOpenCvReferenceOnLeftImages) {
  REQUIRE_SAMPLES();
  const Reference ref = read_reference();
  const auto images = left_images();
  const CalibrationResult r = calibrate_camera(images, {9, 6}, 0.025, {.fix_aspect_ratio = true});
  EXPECT_EQ(r.camera.width(), ref.width);
  EXPECT_EQ(r.camera.height(), ref.height);
  EXPECT_EQ(static_cast<int>(r.used_views.size()), ref.nframes);
  EXPECT_TRUE(r.rejected_views.empty());
  const double f_ref = ref.K.at<double>(0, 0);
  EXPECT_NEAR(r.camera.fx(), f_ref, 0.005 * f_ref);
  EXPECT_NEAR(r.camera.fy(), ref.K.at<double>(1, 1), 0.005 * f_ref);
  EXPECT_DOUBLE_EQ(r.camera.fx(), r.camera.fy());
  EXPECT_NEAR(r.camera.cx(), ref.K.at<double>(0, 2), 2.0);
  EXPECT_NEAR(r.camera.cy(), ref.K.at<double>(1, 2), 2.0);
  EXPECT_LT(r.rms_px, 0.5);
  ASSERT_EQ(r.camera.distortion().size(), 5u);
  EXPECT_NEAR(r.camera.distortion()[0], ref.dist.at<double>(0),
              0.02);  // k1 ~ -0.27
  ASSERT_EQ(r.per_view_rms_px.size(), r.used_views.size());
  // calibrateCamera's RMS is the root of the mean of the per-view mean squares
  // (equal counts).
  double ms = 0;
  for (const double e : r.per_view_rms_px) ms += e * e;
  EXPECT_NEAR(std::sqrt(ms / static_cast<double>(r.per_view_rms_px.size())), r.rms_px, 1e-6);
}

// Without the aspect constraint fx and fy are free; they still agree with the
// reference.
TEST(CalibrateCamera, FreeAspectRatioStaysNearReference) {
  REQUIRE_SAMPLES();
  const Reference ref = read_reference();
  const CalibrationResult r = calibrate_camera(left_images(), {9, 6}, 0.025);
  const double f_ref = ref.K.at<double>(0, 0);
  EXPECT_NEAR(r.camera.fx(), f_ref, 0.01 * f_ref);
  EXPECT_NEAR(r.camera.fy(), f_ref, 0.01 * f_ref);
  EXPECT_LT(r.rms_px, 0.5);
}

TEST(CalibrateCamera, ViewWithoutBoardIsRejectedAndFileRoundTrips) {
  REQUIRE_SAMPLES();
  const TempDir dir;
  const std::string blank = dir.file("blank.png");
  ASSERT_TRUE(cv::imwrite(blank, cv::Mat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128))));
  auto images = left_images();
  images.insert(images.begin() + 2, blank);
  const CalibrationResult r = calibrate_camera(images, {9, 6}, 0.025, {.fix_aspect_ratio = true});
  ASSERT_EQ(r.rejected_views.size(), 1u);
  EXPECT_EQ(r.rejected_views[0].path, blank);
  EXPECT_EQ(r.used_views.size(), images.size() - 1);

  const std::string yaml = dir.file("camera.yaml");
  write_text(yaml, calibration_to_yaml(r));
  const CameraModel back = io::read_camera_file(yaml);
  EXPECT_EQ(back.width(), 640);
  EXPECT_EQ(back.height(), 480);
  EXPECT_DOUBLE_EQ(back.fx(), r.camera.fx());
  EXPECT_DOUBLE_EQ(back.fy(), r.camera.fy());
  EXPECT_DOUBLE_EQ(back.cx(), r.camera.cx());
  EXPECT_DOUBLE_EQ(back.cy(), r.camera.cy());
  EXPECT_EQ(back.distortion(), r.camera.distortion());
  cv::FileStorage fs(yaml, cv::FileStorage::READ);
  EXPECT_DOUBLE_EQ(static_cast<double>(fs["avg_reprojection_error"]), r.rms_px);
  cv::Mat per_view;
  fs["per_view_reprojection_errors"] >> per_view;
  ASSERT_EQ(per_view.total(), r.per_view_rms_px.size());
  EXPECT_DOUBLE_EQ(per_view.at<double>(0), r.per_view_rms_px[0]);
  EXPECT_EQ(static_cast<int>(fs["nframes"]), static_cast<int>(r.used_views.size()));
}

TEST(CalibrateCamera, UnreadableImageNamesTheFile) {
  const TempDir dir;
  const std::string missing = dir.file("nope.jpg");
  try {
    (void)calibrate_camera({missing}, {9, 6}, 0.025);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), missing);
  }
  const std::string junk = dir.file("junk.jpg");
  write_text(junk, "not an image");
  try {
    (void)calibrate_camera({junk}, {9, 6}, 0.025);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), junk);
  }
}

TEST(CalibrateCamera, FewerThanThreeBoardsThrowsNamingTheRejected) {
  const TempDir dir;
  const std::string blank = dir.file("blank.png");
  ASSERT_TRUE(cv::imwrite(blank, cv::Mat(480, 640, CV_8UC1, cv::Scalar(200))));
  std::vector<std::string> images{blank};
  REQUIRE_SAMPLES();
  {  // two 640x480 boards + the blank: still too few
    const auto left = left_images();
    images.insert(images.end(), left.begin(), left.begin() + 2);
  }
  try {
    (void)calibrate_camera(images, {9, 6}, 0.025);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "images");
    EXPECT_NE(std::string(e.what()).find(blank), std::string::npos) << e.what();
  }
}

TEST(CalibrateCamera, InvalidArgumentsNameTheArgument) {
  try {
    (void)calibrate_camera({}, {1, 6}, 0.025);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "board");
  }
  try {
    (void)calibrate_camera({}, {9, 6}, 0.0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "square_m");
  }
  EXPECT_FALSE(CalibrationOptions{.min_views = 0}.validate().empty());
  EXPECT_TRUE(CalibrationOptions{}.validate().empty());
}

// Paper Table 1: P = 57 cm, p = 320 px, R = 516.49 px, so Z = R P / p =
// 0.91999... m.
TEST(Ratio, ReproducesPaperTable1) {
  const double Z = 516.49 * 0.57 / 320.0;
  EXPECT_NEAR(Z, 0.92, 5e-5);
  EXPECT_NEAR(ratio_from_measurement(Z, 0.57, 320.0), 516.49, 1e-9);
  // Hand-computed: 100 px at 2 m for 0.5 m offset -> R = 400 px.
  EXPECT_DOUBLE_EQ(ratio_from_measurement(2.0, 0.5, 100.0), 400.0);
}

TEST(Ratio, PaperCameraFileRoundTrips) {
  const TempDir dir;
  const double R = ratio_from_measurement(516.49 * 0.57 / 320.0, 0.57, 320.0);
  const std::string path = dir.file("paper.yaml");
  write_text(path, paper_camera_to_yaml(1280, 720, R));
  const CameraModel c = io::read_camera_file(path);
  EXPECT_EQ(c.width(), 1280);
  EXPECT_EQ(c.height(), 720);
  EXPECT_DOUBLE_EQ(c.fx(), R);
  EXPECT_DOUBLE_EQ(c.fy(), R);
  EXPECT_DOUBLE_EQ(c.cx(), (1280 - 1) / 2.0);
  EXPECT_DOUBLE_EQ(c.cy(), (720 - 1) / 2.0);
  EXPECT_FALSE(c.has_distortion());
}

TEST(Ratio, InvalidInputNamesTheArgument) {
  for (const auto& [z, P, p, field] : std::vector<std::tuple<double, double, double, std::string>>{
           {0.0, 0.5, 100.0, "depth_m"},
           {1.0, -1.0, 100.0, "offset_m"},
           {1.0, 0.5, std::nan(""), "offset_px"}}) {
    try {
      (void)ratio_from_measurement(z, P, p);
      FAIL() << field;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field);
    }
  }
  EXPECT_THROW((void)paper_camera_to_yaml(0, 720, 500.0), InputError);
  EXPECT_THROW((void)paper_camera_to_yaml(1280, 720, -1.0), InputError);
}

}  // namespace
}  // namespace flyloc::calibration
