#include "flyloc/calibration/calibration.hpp"

#include <fmt/format.h>

#include <cfloat>
#include <cmath>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "flyloc/core/check.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/io/camera_file.hpp"

namespace flyloc::calibration {
namespace {

/// Board corners in the board frame, in findChessboardCorners' order (row by
/// row).
std::vector<cv::Point3f> board_points(cv::Size inner, double square_m) {
  std::vector<cv::Point3f> pts;
  pts.reserve(static_cast<std::size_t>(inner.area()));
  for (int r = 0; r < inner.height; ++r)
    for (int c = 0; c < inner.width; ++c)
      pts.emplace_back(static_cast<float>(c * square_m), static_cast<float>(r * square_m), 0.0f);
  return pts;
}

/// FileStorage text without its "%YAML:1.0\n---\n" header, to append keys to
/// another document.
std::string strip_yaml_header(const std::string& text) {
  const auto pos = text.find("---\n");
  return pos == std::string::npos ? text : text.substr(pos + 4);
}

bool positive_finite(double x) { return std::isfinite(x) && x > 0.0; }

}  // namespace

std::string CalibrationOptions::validate() const {
  if (subpix_half_window_px < 1) return "subpix_half_window_px must be at least 1";
  if (min_views < 1) return "min_views must be at least 1";
  return {};
}

CalibrationResult calibrate_camera(const std::vector<std::string>& image_paths,
                                   cv::Size board_inner_corners, double square_m,
                                   const CalibrationOptions& options) {
  if (const auto bad = options.validate(); !bad.empty()) throw InputError("", 0, "options", bad);
  if (board_inner_corners.width < 2 || board_inner_corners.height < 2)
    throw InputError("", 0, "board",
                     fmt::format("needs at least 2x2 inner corners, got {}x{}",
                                 board_inner_corners.width, board_inner_corners.height));
  if (!positive_finite(square_m))
    throw InputError("", 0, "square_m", fmt::format("must be positive, got {}", square_m));

  CalibrationResult result;
  result.board_cols = board_inner_corners.width;
  result.board_rows = board_inner_corners.height;
  result.square_m = square_m;

  const std::vector<cv::Point3f> board = board_points(board_inner_corners, square_m);
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  cv::Size image_size;
  const int half = options.subpix_half_window_px;
  for (const std::string& path : image_paths) {
    if (!std::filesystem::is_regular_file(path))
      throw InputError(path, 0, "", "cannot read image: no such file");
    const cv::Mat gray = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (gray.empty()) throw InputError(path, 0, "", "cannot read image: not an image OpenCV reads");
    if (image_size.area() == 0) {
      image_size = gray.size();
    } else if (gray.size() != image_size) {
      throw InputError(path, 0, "",
                       fmt::format("image is {}x{}, the first image is {}x{}", gray.cols, gray.rows,
                                   image_size.width, image_size.height));
    }
    std::vector<cv::Point2f> corners;
    const bool found = cv::findChessboardCorners(
        gray, board_inner_corners, corners,
        cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
    if (!found) {
      result.rejected_views.push_back(
          {path, fmt::format("no {}x{} chessboard found", board_inner_corners.width,
                             board_inner_corners.height)});
      continue;
    }
    cv::cornerSubPix(gray, corners, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 1e-4));
    image_points.push_back(std::move(corners));
    object_points.push_back(board);
    result.used_views.push_back(path);
  }
  if (static_cast<int>(image_points.size()) < options.min_views) {
    std::string names;
    for (const auto& r : result.rejected_views) names += (names.empty() ? "" : ", ") + r.path;
    throw InputError("", 0, "images",
                     fmt::format("the board was found in {} of {} images, need at least {}{}",
                                 image_points.size(), image_paths.size(), options.min_views,
                                 names.empty() ? "" : "; not found in: " + names));
  }

  int flags = 0;
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  if (options.fix_aspect_ratio) flags |= cv::CALIB_FIX_ASPECT_RATIO;  // keeps fx/fy of K: 1
  if (options.zero_tangent_dist) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  cv::Mat dist = cv::Mat::zeros(5, 1, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat std_intrinsics, std_extrinsics, per_view;
  try {
    result.rms_px = cv::calibrateCamera(
        object_points, image_points, image_size, K, dist, rvecs, tvecs, std_intrinsics,
        std_extrinsics, per_view, flags,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, DBL_EPSILON));
  } catch (const cv::Exception& e) {
    throw InputError("", 0, "images", fmt::format("the views do not determine the camera: {}", e.err));
  }
  result.flags = flags;
  per_view.convertTo(per_view, CV_64F);
  result.per_view_rms_px.assign(per_view.begin<double>(), per_view.end<double>());

  std::vector<double> d(5);
  for (int i = 0; i < 5; ++i) d[static_cast<std::size_t>(i)] = dist.at<double>(i);
  // K[0][1] is 0: calibrateCamera estimates no skew.
  result.camera = CameraModel(image_size.width, image_size.height, K.at<double>(0, 0),
                              K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2), d);
  // Degenerate views (e.g. every board seen head-on from one place) can drive calibrateCamera to a
  // non-finite or negative focal length: that is the images' fault, not an internal error.
  if (const auto bad = result.camera.validate(); !bad.empty() || !std::isfinite(result.rms_px)) {
    throw InputError("", 0, "images",
                     fmt::format("the views do not determine the camera ({}): take the board at "
                                 "several angles and distances",
                                 bad.empty() ? "the reprojection error is not finite" : bad));
  }
  return result;
}

std::string calibration_to_yaml(const CalibrationResult& result) {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "nframes" << static_cast<int>(result.used_views.size());
  fs << "board_width" << result.board_cols << "board_height" << result.board_rows;
  fs << "square_size" << result.square_m << "flags" << result.flags;
  fs << "avg_reprojection_error" << result.rms_px;
  fs << "per_view_reprojection_errors" << cv::Mat(result.per_view_rms_px);
  return io::camera_to_yaml(result.camera) + strip_yaml_header(fs.releaseAndGetString());
}

double ratio_from_measurement(double depth_m, double offset_m, double offset_px) {
  if (!positive_finite(depth_m)) throw InputError("", 0, "depth_m", "must be positive");
  if (!positive_finite(offset_m)) throw InputError("", 0, "offset_m", "must be positive");
  if (!positive_finite(offset_px)) throw InputError("", 0, "offset_px", "must be positive");
  return offset_px * depth_m / offset_m;
}

std::string paper_camera_to_yaml(int width, int height, double R_px) {
  if (width <= 0) throw InputError("", 0, "image_width", "must be positive");
  if (height <= 0) throw InputError("", 0, "image_height", "must be positive");
  if (!positive_finite(R_px)) throw InputError("", 0, "R_px", "must be positive");
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "image_width" << width << "image_height" << height << "R_px" << R_px;
  return fs.releaseAndGetString();
}

}  // namespace flyloc::calibration
