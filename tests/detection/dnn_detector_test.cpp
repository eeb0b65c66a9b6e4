// YOLO output decoding on synthetic tensors of both layouts (no model can be downloaded here),
// letterboxing, and the DnnDetector's input errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "flyloc/core/error.hpp"
#include "flyloc/detection/dnn_detector.hpp"

namespace flyloc::detection {
namespace {

/// One candidate: box in network-input pixels (centre, size), objectness, class scores.
struct Candidate {
  float cx, cy, w, h, obj;
  std::vector<float> cls;
};

/// [1, N, 5+C] (YOLOv5).
cv::Mat v5_tensor(const std::vector<Candidate>& cs) {
  const int n = int(cs.size()), c = int(cs[0].cls.size());
  const int sizes[] = {1, n, 5 + c};
  cv::Mat t(3, sizes, CV_32F);
  float* p = t.ptr<float>();
  for (const auto& k : cs) {
    *p++ = k.cx, *p++ = k.cy, *p++ = k.w, *p++ = k.h, *p++ = k.obj;
    for (float s : k.cls) *p++ = s;
  }
  return t;
}

/// [1, 4+C, N] (YOLOv8): attributes along dimension 1.
cv::Mat v8_tensor(const std::vector<Candidate>& cs) {
  const int n = int(cs.size()), c = int(cs[0].cls.size());
  const int sizes[] = {1, 4 + c, n};
  cv::Mat t(3, sizes, CV_32F);
  cv::Mat m(4 + c, n, CV_32F, t.ptr<float>());
  for (int i = 0; i < n; ++i) {
    const auto& k = cs[static_cast<std::size_t>(i)];
    m.at<float>(0, i) = k.cx, m.at<float>(1, i) = k.cy, m.at<float>(2, i) = k.w,
    m.at<float>(3, i) = k.h;
    for (int j = 0; j < c; ++j) m.at<float>(4 + j, i) = k.cls[static_cast<std::size_t>(j)];
  }
  return t;
}

/// Three classes (0 person, 1 bicycle, 2 car); more candidates than attributes so that the
/// automatic layout guess is unambiguous.
std::vector<Candidate> candidates() {
  std::vector<Candidate> cs = {
      {320, 320, 40, 100, 0.9f, {0.9f, 0.05f, 0.05f}},  // person, score 0.81 (v5) / 0.9 (v8)
      {322, 318, 42, 98, 0.8f, {0.8f, 0.1f, 0.1f}},     // duplicate of it: suppressed
      {100, 200, 30, 80, 0.6f, {0.7f, 0.2f, 0.1f}},     // second person, 0.42 / 0.7
      {500, 400, 80, 60, 0.9f, {0.1f, 0.1f, 0.8f}},     // car: filtered by class
      {400, 100, 30, 80, 0.2f, {0.2f, 0.1f, 0.1f}},     // weak person: below threshold
  };
  for (int i = 0; i < 8; ++i) cs.push_back({50.f + 20.f * float(i), 50, 10, 10, 0.01f, {0.01f, 0.f, 0.f}});
  return cs;
}

TEST(Letterbox, FitsTheFrameAndCentresThePadding) {
  const Letterbox lb = letterbox_for(1280, 720, 640, 640);
  EXPECT_DOUBLE_EQ(lb.scale, 0.5);
  EXPECT_DOUBLE_EQ(lb.pad_x, 0);
  EXPECT_DOUBLE_EQ(lb.pad_y, 140);  // 720 * 0.5 = 360; (640 - 360) / 2
  const cv::Mat frame(720, 1280, CV_8UC3, cv::Scalar(10, 20, 30));
  const cv::Mat in = apply_letterbox(frame, lb, 640, 640);
  ASSERT_EQ(in.size(), cv::Size(640, 640));
  EXPECT_EQ(in.at<cv::Vec3b>(10, 10), cv::Vec3b(114, 114, 114));
  EXPECT_EQ(in.at<cv::Vec3b>(320, 320), cv::Vec3b(10, 20, 30));
}

void expect_decoded(const std::vector<ScoredBox>& out, const Letterbox& lb, double s0, double s1) {
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].score, s0, 1e-6);
  EXPECT_NEAR(out[1].score, s1, 1e-6);
  // Input (320, 320, 40x100) back through the letterbox (scale 0.5, pad_y 140).
  EXPECT_NEAR(out[0].box.width, 40 / lb.scale, 1e-4);
  EXPECT_NEAR(out[0].box.height, 100 / lb.scale, 1e-4);
  EXPECT_NEAR(out[0].box.center().x(), (320 - lb.pad_x) / lb.scale, 1e-4);
  EXPECT_NEAR(out[0].box.center().y(), (320 - lb.pad_y) / lb.scale, 1e-4);
  EXPECT_NEAR(out[1].box.left, (100 - 15 - lb.pad_x) / lb.scale, 1e-4);
  EXPECT_NEAR(out[1].box.top, (200 - 40 - lb.pad_y) / lb.scale, 1e-4);
}

TEST(DecodeYolo, V5Layout) {
  const Letterbox lb = letterbox_for(1280, 720, 640, 640);
  const cv::Mat t = v5_tensor(candidates());
  expect_decoded(decode_yolo(t, lb, {}), lb, 0.81, 0.42);
  expect_decoded(decode_yolo(t, lb, {.layout = YoloLayout::kV5}), lb, 0.81, 0.42);
}

TEST(DecodeYolo, V8Layout) {
  const Letterbox lb = letterbox_for(1280, 720, 640, 640);
  const cv::Mat t = v8_tensor(candidates());
  expect_decoded(decode_yolo(t, lb, {}), lb, 0.9, 0.7);
  expect_decoded(decode_yolo(t, lb, {.layout = YoloLayout::kV8}), lb, 0.9, 0.7);
}

TEST(DecodeYolo, TwoDimensionalV5Rows) {
  cv::Mat t3 = v5_tensor(candidates());
  const cv::Mat t2(t3.size[1], t3.size[2], CV_32F, t3.ptr<float>());
  const Letterbox lb = letterbox_for(1280, 720, 640, 640);
  expect_decoded(decode_yolo(t2, lb, {}), lb, 0.81, 0.42);
}

TEST(DecodeYolo, ClassFilterThresholdAndNms) {
  const Letterbox identity;
  const cv::Mat t = v8_tensor(candidates());
  std::vector<int> cls;
  const auto all = decode_yolo(t, identity, {.class_ids = {}}, &cls);
  ASSERT_EQ(all.size(), 3u);  // two people and the car
  ASSERT_EQ(cls.size(), 3u);
  EXPECT_EQ(std::count(cls.begin(), cls.end(), 2), 1);
  const auto cars = decode_yolo(t, identity, {.class_ids = {2}});
  ASSERT_EQ(cars.size(), 1u);
  EXPECT_NEAR(cars[0].box.left, 460, 1e-4);
  EXPECT_EQ(decode_yolo(t, identity, {.confidence_threshold = 0.95}).size(), 0u);
  EXPECT_EQ(decode_yolo(t, identity, {.confidence_threshold = 0.75}).size(), 1u);  // 0.9 only
  // With NMS effectively off the duplicate person survives.
  EXPECT_EQ(decode_yolo(t, identity, {.nms_iou = 1.01}).size(), 3u);
  EXPECT_TRUE(decode_yolo(cv::Mat(), identity, {}).empty());
}

TEST(DnnDetector, NoModelIsAnInputError) {
  try {
    DnnDetector d(DnnOptions{});
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "model_path");
    EXPECT_NE(std::string(e.what()).find("ONNX"), std::string::npos);
  }
}

TEST(DnnDetector, MissingOrBrokenModelFileNamesThePath) {
  const std::string missing = "/nonexistent/yolov8n.onnx";
  try {
    DnnDetector d({.model_path = missing});
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), missing);
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos);
  }
  const auto broken = std::filesystem::temp_directory_path() / "flyloc_broken_model.onnx";
  std::ofstream(broken) << "not a protobuf";
  try {
    DnnDetector d({.model_path = broken.string()});
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), broken.string());
  }
  std::filesystem::remove(broken);
}

TEST(DnnOptions, ValidateNamesTheField) {
  EXPECT_EQ(DnnOptions{.model_path = "m.onnx"}.validate(), "");
  const DnnOptions odd{.model_path = "m.onnx", .input_width = 100};
  EXPECT_NE(odd.validate().find("input_width"), std::string::npos);
}

// A model that is not a YOLO detector gives tensors decode_yolo cannot read: bad input, with the
// shape in the message (these aborted before).
TEST(DecodeYolo, UnexpectedShapesAreInputErrorsNamingTheShape) {
  const Letterbox lb = letterbox_for(640, 640, 640, 640);
  const auto message = [&](const cv::Mat& raw) -> std::string {
    try {
      (void)decode_yolo(raw, lb, {});
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  const int four_d[] = {1, 3, 8, 8};
  EXPECT_NE(message(cv::Mat(4, four_d, CV_32F, cv::Scalar(0))).find("[1x3x8x8]"), std::string::npos);
  EXPECT_NE(message(cv::Mat(10, 6, CV_64F, cv::Scalar(0))).find("not 32-bit floats"), std::string::npos);
  EXPECT_NE(message(cv::Mat(10, 5, CV_32F, cv::Scalar(0))).find("no class columns"), std::string::npos);
}

}  // namespace
}  // namespace flyloc::detection
