// Inputs that the libFuzzer targets in fuzz/ found to crash, hang or misbehave, kept as
// regression cases: each must now be rejected with an InputError naming the file, line and field.
// Cases marked UB were undefined behaviour (signed int overflow); those fail without their fix
// only where UB is detected, under `make sanitize` (UBSan without recovery).
#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <memory>
#include <string>
#include <thread>

#include "flyloc/io/camera_file.hpp"
#include "flyloc/io/result_json.hpp"
#include "flyloc/io/scenario_json.hpp"
#include "flyloc/io/truth.hpp"
#include "io_test_util.hpp"

namespace flyloc::io {
namespace {

using flyloc::testing::expect_input_error;
using flyloc::testing::TempDir;

// Reads a camera file on another thread, so that a parser that never returns fails the test
// instead of hanging the suite; returns the InputError's what() ("" if none).
std::string camera_error_within_10s(const std::string& path, int line, const std::string& field) {
  auto done = std::make_shared<std::promise<std::string>>();
  auto result = done->get_future();
  std::thread([done, path] {
    try {
      (void)read_camera_file(path);
      done->set_value("");
    } catch (...) {
      done->set_exception(std::current_exception());
    }
  }).detach();
  if (result.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
    ADD_FAILURE() << path << ": read_camera_file did not return within 10 s";
    return {};
  }
  return expect_input_error([&] { (void)result.get(); }, path, line, field);
}

// OpenCV 4.6's YAML parser looped forever when the top-level map ended before the end of the
// file (indented, or closed by "...") and a line starting with '-' followed.
TEST(FuzzRegressions, CameraYamlThatHungOpenCv) {
  const TempDir dir;
  EXPECT_NE(camera_error_within_10s(dir.write("indented.yaml", " h:0\ne0\n-"), 1, "")
                .find("first column"),
            std::string::npos);
  EXPECT_NE(camera_error_within_10s(dir.write("end.yaml", "image_width: 640\n...\n- x\n"), 2, "")
                .find("'...'"),
            std::string::npos);
  EXPECT_NE(
      camera_error_within_10s(dir.write("tagged.yaml", "%YAML:1.0\n---\n image_width: 640\nb\n-"),
                              3, "")
          .find("first column"),
      std::string::npos);
}

// A top level that is a sequence: cv::FileNode::operator[] threw cv::Exception (an assertion).
TEST(FuzzRegressions, CameraTopLevelSequence) {
  const TempDir dir;
  camera_error_within_10s(dir.write("seq.yaml", "%YAML:1.0\n---\n- 1\n- 2\n"), 3, "");
  camera_error_within_10s(dir.write("flow.yaml", "[1, 2]\n"), 1, "");
}

// OpenCV's parser threw std::length_error (not a cv::Exception), which escaped the reader.
TEST(FuzzRegressions, CameraYamlThatThrewLengthError) {
  const TempDir dir;
  EXPECT_NE(camera_error_within_10s(dir.write("len.yaml", "x:w:3\n  :"), 0, "")
                .find("not a valid OpenCV FileStorage file"),
            std::string::npos);
}

// rows * cols overflowed int (UB); with wrap-around 65536 x 65536 matched an empty data list and
// the distortion coefficients were silently accepted as none.
TEST(FuzzRegressions, CameraMatrixSizeOverflow) {
  const TempDir dir;
  const auto path = dir.write("dist.yaml", "image_width: 640\nimage_height: 480\n"
                                           "camera_matrix:\n  rows: 3\n  cols: 3\n"
                                           "  data: [500, 0, 319.5, 0, 500, 239.5, 0, 0, 1]\n"
                                           "distortion_coefficients:\n  rows: 65536\n"
                                           "  cols: 65536\n  data: []\n");
  EXPECT_NE(camera_error_within_10s(path, 0, "distortion_coefficients").find("rows x cols"),
            std::string::npos);
  const auto big = dir.write("big.yaml", "image_width: 640\nimage_height: 480\n"
                                         "camera_matrix:\n  rows: 100000\n  cols: 100000\n"
                                         "  data: [1]\n");
  EXPECT_NE(camera_error_within_10s(big, 0, "camera_matrix").find("rows x cols"),
            std::string::npos);
}

// UB: CameraModel::paper computed width - 1 in int for image_width = INT_MIN.
TEST(FuzzRegressions, CameraPaperModelMinimumWidth) {
  const TempDir dir;
  const auto path =
      dir.write("min.yaml", "image_width: -2147483648\nimage_height: 480\nR_px: 500\n");
  EXPECT_NE(camera_error_within_10s(path, 0, "").find("image_width must be a positive integer"),
            std::string::npos);
}

// nlohmann's out_of_range.406 (a number beyond a double) escaped read_result_file: only its
// parse_error was caught.
TEST(FuzzRegressions, ResultJsonNumberOverflow) {
  const TempDir dir;
  const auto path = dir.write("r.json",
                              "{\n  \"schema\": \"flyloc.localization/1\",\n"
                              "  \"targets\": [10e2222222225]\n}\n");
  const std::string what =
      expect_input_error([&] { (void)read_result_file(path); }, path, 3, "");
  EXPECT_NE(what.find("number overflow"), std::string::npos) << what;
}

// Found while fixing the above (same classes, not by the fuzzer): a result integer beyond int was
// silently wrapped by get<int>() (4294967297 read as 1).
TEST(FuzzRegressions, ResultJsonIntegerOutOfRange) {
  const TempDir dir;
  const auto path = dir.write("r.json",
                              R"({"schema": "flyloc.localization/1", "targets": [{"id": 4294967297,
                              "status": "failed", "message": "", "method": "mle", "frame": 1,
                              "time_s": 0, "frames_used": []}]})");
  expect_input_error([&] { (void)read_result_file(path); }, path, 0, "targets[0].id");
}

// A header's duplicate check searched the columns so far for each column: quadratic, minutes
// for 200000 columns (the fuzzer's inputs stay below 4 kB, too small to time out).
TEST(FuzzRegressions, CsvWideHeaderIsLinear) {
  const TempDir dir;
  std::string header = "frame,id,time_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps";
  std::string row = "1,1,0,0,0,0,0,0,0";
  for (int i = 0; i < 200000; ++i) {
    header += ",c" + std::to_string(i);
    row += ",";
  }
  const auto path = dir.write("truth.csv", header + "\n" + row + "\n" + row + "\n");
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(read_truth(path).size(), 2u);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 10.0);  // 0.4 s with a set; over a minute with the quadratic check
}

// UB: the principal point's shift (w - base.width()) and (w - 1) overflowed int.
TEST(FuzzRegressions, ScenarioCameraMinimumWidth) {
  for (const std::string text : {R"({"camera": {"image_width": -2147483648}})",
                                 R"({"camera": {"image_width": -2147483648, "R_px": 5}})",
                                 R"({"camera": {"image_height": -2147483648}})"}) {
    expect_input_error([&] { (void)parse_scenario_json(text, "s.json"); }, "s.json", 0,
                       text.find("height") != std::string::npos ? "camera.image_height"
                                                                : "camera.image_width");
  }
}

}  // namespace
}  // namespace flyloc::io
