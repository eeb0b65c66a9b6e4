#pragma once
/// Camera calibration: OpenCV chessboard calibration (many views of a planar
/// board), and the paper's one-measurement calibration of its single constant R
/// (Yow & Kim 2020, §3.2.1). Math and procedure: docs/calibration.md. Like
/// detection, this module's headers show OpenCV types (cv::Size); no other
/// module's do.
#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

#include "flyloc/geometry/camera.hpp"

namespace flyloc::calibration {

struct CalibrationOptions {
  /// Estimate one focal length (fx = fy), OpenCV's CALIB_FIX_ASPECT_RATIO with
  /// ratio 1, as OpenCV's sample calibration (samples/cpp/calibration.cpp -a 1)
  /// does. false: fx, fy free.
  bool fix_aspect_ratio = false;
  /// Fix the tangential coefficients p1 = p2 = 0 (CALIB_ZERO_TANGENT_DIST).
  bool zero_tangent_dist = false;
  /// Half the side of cv::cornerSubPix's search window, pixels: the window is
  /// 2n+1 square (OpenCV's sample calibration: 11, a 23x23 window).
  int subpix_half_window_px = 11;
  /// Minimum views with the board found; fewer throws InputError.
  int min_views = 3;
  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// A view whose board was not found (its image is readable but
/// findChessboardCorners failed).
struct RejectedView {
  std::string path;
  std::string reason;
};

struct CalibrationResult {
  CameraModel camera;                   ///< fx, fy, cx, cy; distortion k1,k2,p1,p2,k3
  double rms_px = 0.0;                  ///< cv::calibrateCamera's RMS reprojection error
  std::vector<std::string> used_views;  ///< paths, in input order
  std::vector<double> per_view_rms_px;  ///< RMS reprojection error of each used view
  std::vector<RejectedView> rejected_views;
  int board_cols = 0, board_rows = 0;  ///< inner corners
  double square_m = 0.0;
  int flags = 0;  ///< the cv::calibrateCamera flags used
};

/// Chessboard calibration (cv::findChessboardCorners + cv::cornerSubPix +
/// cv::calibrateCamera) of the images, all of one size. board_inner_corners =
/// (columns, rows) of inner corners, e.g. (9, 6); square_m is the square side
/// (the intrinsics do not depend on it, the extrinsics do). Throws InputError
/// naming the file for an unreadable image or an image whose size differs from
/// the first, and when fewer than options.min_views images show the board;
/// InputError naming the argument for invalid board, square size or options.
[[nodiscard]] CalibrationResult calibrate_camera(const std::vector<std::string>& image_paths,
                                                 cv::Size board_inner_corners, double square_m,
                                                 const CalibrationOptions& options = {});

/// The camera file (docs/formats.md, written by io::camera_to_yaml) plus the
/// keys OpenCV's calibration sample adds: nframes, board_width, board_height,
/// square_size, flags, avg_reprojection_error, per_view_reprojection_errors
/// (Nx1). io::read_camera_file reads it.
[[nodiscard]] std::string calibration_to_yaml(const CalibrationResult& result);

/// The paper's one-measurement calibration (§3.2.1, eq. for R): a point at
/// lateral offset offset_m from the optical axis at depth depth_m appears
/// offset_px from the image centre, so tan(theta) = offset_m / depth_m =
/// offset_px / R, i.e. R = offset_px * depth_m / offset_m. Throws InputError
/// naming the argument ("depth_m", ...) unless all three are finite and > 0.
[[nodiscard]] double ratio_from_measurement(double depth_m, double offset_m, double offset_px);

/// The paper-model camera file: image_width, image_height, R_px
/// (docs/formats.md). Throws InputError naming the argument for a non-positive
/// size or R.
[[nodiscard]] std::string paper_camera_to_yaml(int width, int height, double R_px);

}  // namespace flyloc::calibration
