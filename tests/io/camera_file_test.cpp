#include "flyloc/io/camera_file.hpp"

#include <gtest/gtest.h>

#include "io_test_util.hpp"

namespace flyloc::io {
namespace {

using flyloc::testing::expect_input_error;
using flyloc::testing::TempDir;

// Written by cv::FileStorage 4.6 with the keys and layout of OpenCV's samples/cpp/calibration.cpp
// (saveCameraParams): extra keys, 5x1 distortion, %YAML:1.0 header.
TEST(CameraFile, ReadsOpenCvCalibrationOutput) {
  const CameraModel cam = read_camera_file(FLYLOC_TEST_DATA_DIR "/opencv_calibration.yml");
  EXPECT_EQ(cam.width(), 1920);
  EXPECT_EQ(cam.height(), 1080);
  EXPECT_EQ(cam.fx(), 1402.5);
  EXPECT_EQ(cam.fy(), 1398.75);
  EXPECT_EQ(cam.cx(), 961.25);
  EXPECT_EQ(cam.cy(), 538.5);
  EXPECT_EQ(cam.distortion(), (std::vector<double>{-0.125, 0.0625, 0.001, -0.0005, -0.015625}));
}

TEST(CameraFile, PaperModelPutsPrincipalPointAtImageCentre) {
  const TempDir dir;
  const auto path = dir.write(
      "paper.yaml", "%YAML:1.0\n---\nimage_width: 1280\nimage_height: 720\nR_px: 516.49\n");
  const CameraModel cam = read_camera_file(path);
  EXPECT_EQ(cam.fx(), 516.49);
  EXPECT_EQ(cam.fy(), 516.49);
  EXPECT_EQ(cam.cx(), 639.5);  // (W - 1) / 2: pixel (0,0) is the centre of the top-left pixel
  EXPECT_EQ(cam.cy(), 359.5);
  EXPECT_TRUE(cam.distortion().empty());
}

TEST(CameraFile, CameraMatrixWinsOverRpx) {
  const TempDir dir;
  const auto path = dir.write("both.yaml", R"(%YAML:1.0
---
image_width: 640
image_height: 480
R_px: 100.
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500., 0., 320., 0., 505., 240., 0., 0., 1. ]
)");
  const CameraModel cam = read_camera_file(path);
  EXPECT_EQ(cam.fx(), 500.0);
  EXPECT_EQ(cam.fy(), 505.0);
}

// ROS camera_info YAML: no %YAML directive, matrices without the opencv-matrix tag, 1x5
// distortion, and keys flyloc does not use.
TEST(CameraFile, ReadsRosStyleYaml) {
  const TempDir dir;
  const auto path = dir.write("ros.yaml", R"(image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [500.5, 0, 319.5, 0, 501, 239.5, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.1, -0.2, 0.001, 0.002, 0]
)");
  const CameraModel cam = read_camera_file(path);
  EXPECT_EQ(cam.fx(), 500.5);
  EXPECT_EQ(cam.cy(), 239.5);
  EXPECT_EQ(cam.distortion(), (std::vector<double>{0.1, -0.2, 0.001, 0.002, 0}));
}

TEST(CameraFile, RoundTrip) {
  const TempDir dir;
  for (const CameraModel& cam : {CameraModel(1920, 1080, 1402.123456789012, 1398.1, 961.25, 538.5,
                                             {-0.1, 0.01, 1e-4, -2e-4, 0.3}),
                                 CameraModel::paper(1280, 720, 516.49)}) {
    write_camera_file(dir.path("cam.yaml"), cam);
    EXPECT_EQ(dir.read("cam.yaml"), camera_to_yaml(cam));
    const CameraModel back = read_camera_file(dir.path("cam.yaml"));
    EXPECT_EQ(back.width(), cam.width());
    EXPECT_EQ(back.height(), cam.height());
    EXPECT_EQ(back.fx(), cam.fx());  // exact: FileStorage writes 17 significant digits
    EXPECT_EQ(back.fy(), cam.fy());
    EXPECT_EQ(back.cx(), cam.cx());
    EXPECT_EQ(back.cy(), cam.cy());
    EXPECT_EQ(back.distortion(), cam.distortion());
  }
  EXPECT_NE(dir.read("cam.yaml").find("camera_matrix: !!opencv-matrix"), std::string::npos);
}

// FileStorage throws cv::Exception on a syntax error; it becomes an InputError with the line.
TEST(CameraFile, SyntaxErrorNamesLine) {
  const TempDir dir;
  const auto tagged =
      dir.write("a.yaml", "%YAML:1.0\n---\nimage_width: 640\nimage_height: \"480\n");
  EXPECT_NE(expect_input_error([&] { (void)read_camera_file(tagged); }, tagged, 4, "")
                .find("YAML syntax error"),
            std::string::npos);
  // Without the %YAML line (which the reader adds for OpenCV): still the file's own line.
  const auto untagged = dir.write("b.yaml", "image_width: 640\nimage_height: \"480\n");
  expect_input_error([&] { (void)read_camera_file(untagged); }, untagged, 2, "");
}

TEST(CameraFile, ReadsFileStorageXml) {
  const TempDir dir;
  const auto path = dir.write("cam.xml", R"(<?xml version="1.0"?>
<opencv_storage>
<image_width>640</image_width>
<image_height>480</image_height>
<camera_matrix type_id="opencv-matrix">
  <rows>3</rows><cols>3</cols><dt>d</dt>
  <data>500. 0. 319.5 0. 500. 239.5 0. 0. 1.</data></camera_matrix>
</opencv_storage>
)");
  const CameraModel cam = read_camera_file(path);
  EXPECT_EQ(cam.fx(), 500.0);
  EXPECT_EQ(cam.cx(), 319.5);
}

TEST(CameraFile, Errors) {
  const TempDir dir;
  const std::string size = "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n";
  const auto matrix = [](const std::string& rows_cols, const std::string& data) {
    return "camera_matrix: !!opencv-matrix\n   " + rows_cols + "\n   dt: d\n   data: [ " + data +
           " ]\n";
  };
  const auto fails = [&](const std::string& name, const std::string& content,
                         const std::string& key) {
    const auto path = dir.write(name, content);
    return expect_input_error([&] { (void)read_camera_file(path); }, path, 0, key);
  };
  expect_input_error([&] { (void)read_camera_file(dir.path("none.yaml")); }, dir.path("none.yaml"),
                     0, "");
  fails("no_width.yaml", "%YAML:1.0\n---\nimage_height: 480\nR_px: 500\n", "image_width");
  fails("text_width.yaml", "%YAML:1.0\n---\nimage_width: wide\nimage_height: 480\nR_px: 500\n",
        "image_width");
  fails("no_height.yaml", "%YAML:1.0\n---\nimage_width: 640\nR_px: 500\n", "image_height");
  fails("no_intrinsics.yaml", size, "camera_matrix");
  fails("text_rpx.yaml", size + "R_px: big\n", "R_px");
  fails("k2x3.yaml", size + matrix("rows: 2\n   cols: 3", "500., 0., 320., 0., 500., 240."),
        "camera_matrix");
  fails("short.yaml", size + matrix("rows: 3\n   cols: 3", "500., 0., 320."), "camera_matrix");
  EXPECT_NE(
      fails("skew.yaml",
            size + matrix("rows: 3\n   cols: 3", "500., 0.5, 320., 0., 500., 240., 0., 0., 1."),
            "camera_matrix")
          .find("skew"),
      std::string::npos);
  fails("row3.yaml",
        size + matrix("rows: 3\n   cols: 3", "500., 0., 320., 0., 500., 240., 0., 0., 2."),
        "camera_matrix");
  fails("dist2d.yaml",
        size + matrix("rows: 3\n   cols: 3", "500., 0., 320., 0., 500., 240., 0., 0., 1.") +
            "distortion_coefficients: !!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n   data: "
            "[ 0., 0., 0., 0. ]\n",
        "distortion_coefficients");
  // Parsed but not a usable camera: CameraModel::validate's sentence names the key.
  EXPECT_NE(fails("neg.yaml", size + "R_px: -5\n", "").find("focal lengths"), std::string::npos);
  EXPECT_NE(fails("zero_w.yaml", "image_width: 0\nimage_height: 480\nR_px: 500\n", "")
                .find("image_width"),
            std::string::npos);
}

}  // namespace
}  // namespace flyloc::io
