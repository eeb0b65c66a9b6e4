#include "flyloc/io/camera_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <opencv2/core.hpp>

#include "flyloc/core/error.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "text_file.hpp"

namespace flyloc::io {
namespace {

struct Matrix {
  int rows = 0, cols = 0;
  std::vector<double> data;  // row-major
};

int read_int(const cv::FileNode& node, const std::string& path, const std::string& key) {
  if (node.empty() || node.isNone()) throw InputError(path, 0, key, "missing");
  const double v = node.real();
  const bool integral = node.isReal() && v == std::floor(v) && std::abs(v) < 1e9;
  if (!node.isInt() && !integral) {
    throw InputError(path, 0, key, "must be an integer");
  }
  return static_cast<int>(v);
}

double read_real(const cv::FileNode& node, const std::string& path, const std::string& key) {
  if (!node.isInt() && !node.isReal()) throw InputError(path, 0, key, "must be a number");
  return node.real();
}

// An opencv-matrix map (rows, cols, dt, data), the same map without the tag as ROS writes it,
// or a plain sequence of numbers (read as 1 x N).
Matrix read_matrix(const cv::FileNode& node, const std::string& path, const std::string& key) {
  Matrix m;
  cv::FileNode data = node;
  if (node.isMap()) {
    m.rows = read_int(node["rows"], path, key + ".rows");
    m.cols = read_int(node["cols"], path, key + ".cols");
    data = node["data"];
  }
  if (!data.isSeq()) throw InputError(path, 0, key, "must be a matrix (rows, cols, data)");
  for (const cv::FileNode& v : data) m.data.push_back(read_real(v, path, key));
  if (!node.isMap()) {
    m.rows = 1;
    m.cols = static_cast<int>(m.data.size());
  }
  // The product in size_t: rows * cols overflows int for sizes like 100000 x 100000.
  if (m.rows < 0 || m.cols < 0 ||
      m.data.size() != static_cast<std::size_t>(m.rows) * static_cast<std::size_t>(m.cols)) {
    throw InputError(path, 0, key, "data does not hold rows x cols values");
  }
  return m;
}

CameraModel from_camera_matrix(const cv::FileNode& root, const std::string& path, int width,
                               int height) {
  const Matrix K = read_matrix(root["camera_matrix"], path, "camera_matrix");
  if (K.rows != 3 || K.cols != 3) {
    throw InputError(path, 0, "camera_matrix",
                     fmt::format("must be 3x3, not {}x{}", K.rows, K.cols));
  }
  const auto k = [&](int r, int c) { return K.data[static_cast<std::size_t>(r * 3 + c)]; };
  if (k(0, 1) != 0) {
    throw InputError(path, 0, "camera_matrix",
                     fmt::format("has skew (K[0][1] = {}); flyloc's camera model has none: "
                                 "recalibrate without skew",
                                 k(0, 1)));
  }
  if (k(1, 0) != 0 || k(2, 0) != 0 || k(2, 1) != 0 || k(2, 2) != 1) {
    throw InputError(path, 0, "camera_matrix", "must have the form [fx 0 cx; 0 fy cy; 0 0 1]");
  }
  std::vector<double> distortion;
  const cv::FileNode d = root["distortion_coefficients"];
  if (!d.empty() && !d.isNone()) {
    const Matrix D = read_matrix(d, path, "distortion_coefficients");
    if (D.rows != 1 && D.cols != 1 && !D.data.empty()) {
      throw InputError(path, 0, "distortion_coefficients", "must be 1xN or Nx1");
    }
    distortion = D.data;
  }
  return CameraModel(width, height, k(0, 0), k(1, 1), k(0, 2), k(1, 2), std::move(distortion));
}

// OpenCV reports a YAML syntax error as "(<line>): <what>", in cv::Exception::func in OpenCV 4.6
// (err and func swapped), so both are searched. `added_lines`: lines we put before the file's.
InputError syntax_error(const cv::Exception& e, const std::string& path, int added_lines) {
  for (const std::string& s : {e.func, e.err}) {
    int line = 0;
    const auto [end, ec] =
        std::from_chars(s.data() + std::min<std::size_t>(1, s.size()), s.data() + s.size(), line);
    if (s.starts_with('(') && ec == std::errc() && std::string_view(end).starts_with("): ")) {
      return InputError(path, line - added_lines, "", "YAML syntax error: " + std::string(end + 3));
    }
  }
  return InputError(path, 0, "", "not a valid OpenCV FileStorage file: " + e.err);
}

// OpenCV 4.6's YAML parser never returns when a document ends before the end of the text and a
// line starting with '-' follows: after an end-of-document "..." line, or when the top level is
// indented (or a flow collection) and a less indented line ends it early. A camera file is one
// block map whose keys start in the first column, so anything else is rejected before parsing.
void check_yaml_layout(std::string_view text, const std::string& path) {
  bool top_level_seen = false;
  int number = 0;
  for (std::string_view rest = text; !rest.empty();) {
    const auto nl = rest.find('\n');
    std::string_view line = rest.substr(0, nl);
    rest = nl == std::string_view::npos ? std::string_view{} : rest.substr(nl + 1);
    ++number;
    if (line.starts_with("...")) {
      throw InputError(path, number, "",
                       "'...' (end of a YAML document) is not supported: a camera file is one "
                       "YAML document");
    }
    if (top_level_seen) continue;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos || line[first] == '#' || line[first] == '%') continue;
    if (first == 0 && line.starts_with("---")) {
      const auto after = line.find_first_not_of(" \t\r", 3);
      if (after == std::string_view::npos || line[after] == '#') continue;
      throw InputError(path, number, "", "'---' must be alone on its line in a camera file");
    }
    if (first != 0 || std::string_view("-[{").find(line[0]) != std::string_view::npos) {
      throw InputError(path, number, "",
                       "the top level of a camera file must be a map with its keys in the "
                       "first column (image_width: ..., image_height: ...)");
    }
    top_level_seen = true;
  }
}

}  // namespace

CameraModel read_camera_file(const std::string& path) {
  const std::string text = read_text_file(path);
  // OpenCV recognises YAML only by its "%YAML" directive, which ROS and hand-written files lack.
  const auto first = text.find_first_not_of(" \t\r\n");
  const bool tagged = first != std::string::npos &&
                      std::string_view("%<{").find(text[first]) != std::string_view::npos;
  const std::string content = tagged ? text : "%YAML:1.0\n" + text;
  if (!tagged || text[first] == '%') check_yaml_layout(text, path);
  cv::FileStorage fs;
  try {
    fs.open(content, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  } catch (const cv::Exception& e) {
    throw syntax_error(e, path, tagged ? 0 : 1);
  } catch (const std::exception& e) {
    // OpenCV's parsers also let standard exceptions out (std::length_error on "x:w:3\n  :").
    throw InputError(path, 0, "", std::string("not a valid OpenCV FileStorage file: ") + e.what());
  }
  if (!fs.isOpened()) throw InputError(path, 0, "", "not a valid OpenCV FileStorage file");
  const cv::FileNode root = fs.root();
  // FileNode::operator[] asserts (cv::Exception) on a sequence or a value (an empty file's root
  // is none: its keys are then reported missing).
  if (!root.isMap() && !root.isNone()) {
    throw InputError(path, 0, "",
                     "not a camera file: the top level must be a map of keys (image_width, "
                     "image_height, camera_matrix or R_px), not a sequence or a value");
  }
  const int width = read_int(root["image_width"], path, "image_width");
  const int height = read_int(root["image_height"], path, "image_height");
  CameraModel camera;
  if (!root["camera_matrix"].empty()) {
    camera = from_camera_matrix(root, path, width, height);
  } else if (!root["R_px"].empty()) {
    camera = CameraModel::paper(width, height, read_real(root["R_px"], path, "R_px"));
  } else {
    throw InputError(path, 0, "camera_matrix", "missing (give camera_matrix or R_px)");
  }
  if (const std::string problem = camera.validate(); !problem.empty()) {
    throw InputError(path, 0, "", "invalid camera: " + problem);
  }
  return camera;
}

std::string camera_to_yaml(const CameraModel& camera) {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "image_width" << camera.width() << "image_height" << camera.height();
  const cv::Matx33d K(camera.fx(), 0, camera.cx(), 0, camera.fy(), camera.cy(), 0, 0, 1);
  fs << "camera_matrix" << cv::Mat(K);
  if (!camera.distortion().empty()) fs << "distortion_coefficients" << cv::Mat(camera.distortion());
  return fs.releaseAndGetString();
}

void write_camera_file(const std::string& path, const CameraModel& camera) {
  write_file_atomic(path, camera_to_yaml(camera));
}

}  // namespace flyloc::io
