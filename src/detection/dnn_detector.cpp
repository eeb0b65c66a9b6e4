#include "flyloc/detection/dnn_detector.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include <fmt/format.h>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>

#include "flyloc/core/check.hpp"
#include "flyloc/core/error.hpp"

namespace flyloc::detection {

Letterbox letterbox_for(int width, int height, int input_w, int input_h) {
  FLYLOC_CHECK(width > 0 && height > 0 && input_w > 0 && input_h > 0, "letterbox: empty size");
  const double r = std::min(double(input_w) / width, double(input_h) / height);
  const long nw = std::lround(width * r), nh = std::lround(height * r);
  Letterbox lb;
  lb.scale = r;
  lb.pad_x = static_cast<double>((input_w - nw) / 2);
  lb.pad_y = static_cast<double>((input_h - nh) / 2);
  return lb;
}

cv::Mat apply_letterbox(const cv::Mat& bgr, const Letterbox& lb, int input_w, int input_h) {
  const int nw = static_cast<int>(std::lround(bgr.cols * lb.scale));
  const int nh = static_cast<int>(std::lround(bgr.rows * lb.scale));
  cv::Mat out(input_h, input_w, bgr.type(), cv::Scalar::all(114));
  cv::Mat resized;
  cv::resize(bgr, resized, cv::Size(nw, nh), 0, 0, cv::INTER_LINEAR);
  const cv::Rect dst(static_cast<int>(lb.pad_x), static_cast<int>(lb.pad_y), nw, nh);
  resized.copyTo(out(dst & cv::Rect(0, 0, input_w, input_h)));
  return out;
}

std::vector<ScoredBox> decode_yolo(const cv::Mat& raw, const Letterbox& lb,
                                   const YoloDecodeOptions& options,
                                   std::vector<int>* class_of_box) {
  if (class_of_box) class_of_box->clear();
  if (raw.empty()) return {};
  // The tensor comes from the user's model file: a shape we cannot decode is bad input.
  const auto unexpected = [&](const char* why) {
    std::string shape;
    for (int i = 0; i < raw.dims; ++i) {
      if (i) shape += 'x';  // not (i ? "x" : "") + ...: gcc 12's false -Wstringop-overflow on it
      shape += std::to_string(raw.size[i]);
    }
    return InputError("", 0, "",
                      fmt::format("the model's output has shape [{}] (type {}): {}; a YOLO detector gives "
                                  "[N, 5+C], [1, N, 5+C] (v5) or [1, 4+C, N] (v8) of 32-bit floats",
                                  shape, cv::typeToString(raw.type()), why));
  };
  if (raw.type() != CV_32F) throw unexpected("not 32-bit floats");
  if (!(raw.dims == 2 || (raw.dims == 3 && raw.size[0] == 1))) throw unexpected("unexpected rank");
  if (!raw.isContinuous()) throw unexpected("not continuous");
  const int a = raw.size[raw.dims - 2], b = raw.size[raw.dims - 1];
  YoloLayout layout = options.layout;
  if (layout == YoloLayout::kAuto) layout = (raw.dims == 2 || a >= b) ? YoloLayout::kV5 : YoloLayout::kV8;
  cv::Mat m(a, b, CV_32F, const_cast<float*>(raw.ptr<float>()));
  cv::Mat rows = layout == YoloLayout::kV8 ? cv::Mat(m.t()) : m;  // one candidate per row
  const int first_class = layout == YoloLayout::kV5 ? 5 : 4;
  if (!(rows.cols > first_class)) throw unexpected("no class columns");

  std::map<int, std::vector<ScoredBox>> per_class;
  for (int i = 0; i < rows.rows; ++i) {
    const float* p = rows.ptr<float>(i);
    int best = first_class;
    for (int c = first_class + 1; c < rows.cols; ++c) {
      if (p[c] > p[best]) best = c;
    }
    const int cls = best - first_class;
    if (!options.class_ids.empty() &&
        std::find(options.class_ids.begin(), options.class_ids.end(), cls) ==
            options.class_ids.end()) {
      continue;
    }
    const double score = layout == YoloLayout::kV5 ? double(p[4]) * p[best] : double(p[best]);
    if (!(score >= options.confidence_threshold)) continue;
    const double w = p[2] / lb.scale, h = p[3] / lb.scale;
    const double cx = (p[0] - lb.pad_x) / lb.scale, cy = (p[1] - lb.pad_y) / lb.scale;
    if (!(w > 0 && h > 0)) continue;
    per_class[cls].push_back({Box{cx - w / 2, cy - h / 2, w, h}, score});
  }
  std::vector<std::pair<ScoredBox, int>> kept;
  for (const auto& [cls, boxes] : per_class) {
    for (const ScoredBox& s : non_max_suppression(boxes, options.nms_iou)) kept.push_back({s, cls});
  }
  std::stable_sort(kept.begin(), kept.end(),
                   [](const auto& x, const auto& y) { return x.first.score > y.first.score; });
  std::vector<ScoredBox> out;
  out.reserve(kept.size());
  for (const auto& [s, cls] : kept) {
    out.push_back(s);
    if (class_of_box) class_of_box->push_back(cls);
  }
  return out;
}

std::string DnnOptions::validate() const {
  if (model_path.empty()) return "dnn.model_path must name an ONNX model file";
  if (input_width <= 0 || input_width % 32 != 0 || input_height <= 0 || input_height % 32 != 0)
    return "dnn.input_width and dnn.input_height must be positive multiples of 32";
  if (!(decode.confidence_threshold >= 0 && decode.confidence_threshold <= 1))
    return "dnn.decode.confidence_threshold must be in [0, 1]";
  if (!(decode.nms_iou > 0)) return "dnn.decode.nms_iou must be > 0";
  return {};
}

DnnDetector::DnnDetector(DnnOptions options) : options_(std::move(options)) {
  const std::string& path = options_.model_path;
  if (path.empty()) {
    throw InputError("", 0, "model_path",
                     "the dnn detector needs a YOLO ONNX model file (none was given)");
  }
  if (const std::string err = options_.validate(); !err.empty()) throw InputError(err);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(path, 0, "", "ONNX model file not found");
  }
  const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  try {
    net_ = cv::dnn::readNetFromONNX(path);
    cv::utils::logging::setLogLevel(level);
  } catch (const cv::Exception& e) {
    cv::utils::logging::setLogLevel(level);
    throw InputError(path, 0, "", "cannot load ONNX model: " + e.err);
  }
  if (net_.empty()) throw InputError(path, 0, "", "cannot load ONNX model (empty network)");
}

std::vector<ScoredBox> DnnDetector::detect(const cv::Mat& bgr, int /*frame*/) {
  FLYLOC_CHECK(bgr.type() == CV_8UC3, "DnnDetector: image must be 8-bit BGR");
  const int iw = options_.input_width, ih = options_.input_height;
  const Letterbox lb = letterbox_for(bgr.cols, bgr.rows, iw, ih);
  const cv::Mat input = apply_letterbox(bgr, lb, iw, ih);
  const cv::Mat blob = cv::dnn::blobFromImage(input, 1.0 / 255.0, cv::Size(iw, ih), cv::Scalar(),
                                              /*swapRB=*/true, /*crop=*/false);
  cv::Mat out;
  // OpenCV logs its own error lines before throwing: ours says it once, naming the model.
  const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  try {
    net_.setInput(blob);
    out = net_.forward();
    cv::utils::logging::setLogLevel(level);
  } catch (const cv::Exception& e) {
    cv::utils::logging::setLogLevel(level);
    throw InputError(options_.model_path, 0, "",
                     fmt::format("the model failed on a {}x{} input: {}", iw, ih, e.err));
  }
  try {
    return decode_yolo(out, lb, options_.decode);
  } catch (const InputError& e) {
    throw InputError(options_.model_path, 0, "", e.what());
  }
}

}  // namespace flyloc::detection
