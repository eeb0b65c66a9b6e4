#pragma once
/// Basic math types and the rigid transform. Conventions: docs/notation.md.
#include <Eigen/Core>
#include <algorithm>
#include <Eigen/Geometry>

namespace flyloc {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat2 = Eigen::Matrix2d;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat23 = Eigen::Matrix<double, 2, 3>;
using Mat32 = Eigen::Matrix<double, 3, 2>;
using Quat = Eigen::Quaterniond;

/// Rigid transform T_a_b: maps coordinates in frame b into frame a, p_a = R * p_b + t.
/// A camera pose is T_world_cam: R = R_world_cam (camera axes as world columns), t = camera centre.
struct Pose3 {
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();

  [[nodiscard]] Vec3 operator*(const Vec3& p_b) const { return R * p_b + t; }
  [[nodiscard]] Pose3 inverse() const { return {R.transpose(), -(R.transpose() * t)}; }
  [[nodiscard]] Vec3 rotate(const Vec3& v_b) const { return R * v_b; }
  [[nodiscard]] Vec3 unrotate(const Vec3& v_a) const { return R.transpose() * v_a; }
};

/// Axis-aligned image box in pixels (OpenCV convention: (0,0) is the centre of the top-left pixel).
struct Box {
  double left = 0, top = 0, width = 0, height = 0;
  [[nodiscard]] Vec2 center() const { return {left + width / 2, top + height / 2}; }
};

/// Intersection over union of two boxes, in [0, 1]; 0 when either has no area.
[[nodiscard]] inline double iou(const Box& a, const Box& b) {
  if (!(a.width > 0 && a.height > 0 && b.width > 0 && b.height > 0)) return 0;
  const double w = std::min(a.left + a.width, b.left + b.width) - std::max(a.left, b.left);
  const double h = std::min(a.top + a.height, b.top + b.height) - std::max(a.top, b.top);
  if (!(w > 0 && h > 0)) return 0;
  const double inter = w * h;
  return inter / (a.width * a.height + b.width * b.height - inter);
}

}  // namespace flyloc
