#pragma once
/// A YOLO-style ONNX detector run with OpenCV's dnn module (the model is user-supplied).
/// docs/detection.md#dnn
#include <string>
#include <vector>

#include <opencv2/dnn.hpp>

#include "flyloc/detection/detector.hpp"

namespace flyloc::detection {

/// Output layout of a YOLO export.
enum class YoloLayout {
  kAuto,  ///< [1, N, 5+C] if N >= the row length, else [1, 4+C, N]
  kV5,    ///< [1, N, 5+C]: cx, cy, w, h, objectness, C class scores (score = obj * class)
  kV8,    ///< [1, 4+C, N]: cx, cy, w, h, C class scores (transposed)
};

/// How a frame was letterboxed into the network input: input = frame * scale + pad.
struct Letterbox {
  double scale = 1.0;
  double pad_x = 0, pad_y = 0;
};

/// Letterbox parameters for fitting a width x height frame into an input_w x input_h input
/// (aspect kept, centred padding).
[[nodiscard]] Letterbox letterbox_for(int width, int height, int input_w, int input_h);

/// Resize + pad (value 114, as in the YOLO repos) a frame into the network input.
[[nodiscard]] cv::Mat apply_letterbox(const cv::Mat& bgr, const Letterbox& lb, int input_w,
                                      int input_h);

struct YoloDecodeOptions {
  YoloLayout layout = YoloLayout::kAuto;
  std::vector<int> class_ids = {0};  ///< classes kept (COCO person = 0); empty: all
  double confidence_threshold = 0.25;
  double nms_iou = 0.45;
};

/// Decodes raw YOLO outputs (CV_32F, dims [1, N, 5+C], [N, 5+C] or [1, 4+C, N]; coordinates in
/// input pixels) into boxes in frame pixels (letterbox undone), score-thresholded, class-filtered
/// and NMS'd per class. A pure function: the unit tests feed it synthetic tensors.
/// Returns an empty vector for an empty tensor. A tensor of another type, rank or width (the model
/// is not a YOLO detector) throws InputError naming the shape seen.
[[nodiscard]] std::vector<ScoredBox> decode_yolo(const cv::Mat& raw, const Letterbox& lb,
                                                 const YoloDecodeOptions& options,
                                                 std::vector<int>* class_of_box = nullptr);

struct DnnOptions {
  std::string model_path;  ///< ONNX file; required
  int input_width = 640, input_height = 640;
  YoloDecodeOptions decode{};

  [[nodiscard]] std::string validate() const;
};

class DnnDetector final : public Detector {
 public:
  /// Throws flyloc::InputError when model_path is empty, missing or does not load as ONNX.
  explicit DnnDetector(DnnOptions options);
  std::vector<ScoredBox> detect(const cv::Mat& bgr, int frame) override;
  using Detector::detect;
  [[nodiscard]] std::string name() const override { return "dnn"; }

 private:
  DnnOptions options_;
  cv::dnn::Net net_;
};

}  // namespace flyloc::detection
