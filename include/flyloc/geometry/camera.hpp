#pragma once
/// Pinhole camera with OpenCV's distortion model, and the paper's single-constant model
/// (theta = atan(p / R): fx = fy = R, principal point at the image centre, no distortion).
///
/// Pixel convention: (0,0) is the centre of the top-left pixel; u to the right, v down.
/// Camera frame: OpenCV optical (x right, y down, z forward). Valid domain: points with z > 0.
#include <optional>
#include <string>
#include <vector>

#include "flyloc/core/types.hpp"

namespace flyloc {

/// How far, px, an undistorted ray may project from its pixel before the pixel counts as outside
/// the distortion model's valid region.
inline constexpr double kUndistortRoundTripPx = 0.01;

class CameraModel {
 public:
  CameraModel() = default;
  /// @param distortion  OpenCV order (k1,k2,p1,p2[,k3[,k4,k5,k6[,s1,s2,s3,s4[,tx,ty]]]]);
  ///                    4, 5, 8, 12 or 14 values, or empty for none.
  CameraModel(int width, int height, double fx, double fy, double cx, double cy,
              std::vector<double> distortion = {});

  /// The paper's model: fx = fy = R_px, cx = (width-1)/2, cy = (height-1)/2.
  [[nodiscard]] static CameraModel paper(int width, int height, double R_px);

  /// Empty when the parameters describe a usable camera; else a sentence naming the field.
  [[nodiscard]] std::string validate() const;

  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  [[nodiscard]] double fx() const { return fx_; }
  [[nodiscard]] double fy() const { return fy_; }
  [[nodiscard]] double cx() const { return cx_; }
  [[nodiscard]] double cy() const { return cy_; }
  [[nodiscard]] const std::vector<double>& distortion() const { return distortion_; }
  [[nodiscard]] bool has_distortion() const;

  /// Unit bearing b_cam of a pixel (distortion removed). J_b_px (3x2), if non-null, receives
  /// the derivative of b_cam with respect to the pixel. Empty if undistortion fails, or if the
  /// undistorted ray does not project back to within kUndistortRoundTripPx of the pixel (the
  /// pixel lies outside the distortion model's valid region).
  [[nodiscard]] std::optional<Vec3> bearing(const Vec2& px, Mat32* J_b_px = nullptr) const;

  /// Pixel of a camera-frame point (distortion applied); empty if z <= 0.
  [[nodiscard]] std::optional<Vec2> project(const Vec3& p_cam) const;

  /// True if the pixel lies inside the image (pixel centres 0..width-1, 0..height-1, +- 0.5).
  [[nodiscard]] bool in_image(const Vec2& px) const;

  /// Covariance of b_cam (3x3, rank 2) for isotropic pixel noise sigma_px on the image point.
  [[nodiscard]] Mat3 bearing_covariance(const Vec2& px, double sigma_px) const;

 private:
  int width_ = 0, height_ = 0;
  double fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0;
  std::vector<double> distortion_;
};

}  // namespace flyloc
