#include "flyloc/core/rotation.hpp"

#include <algorithm>
#include <cmath>

namespace flyloc {

Mat3 R_world_cam_from_ypr(double yaw, double pitch, double roll) {
  const Vec3 f(std::sin(yaw) * std::cos(pitch), std::cos(yaw) * std::cos(pitch), std::sin(pitch));
  const Vec3 r0(std::cos(yaw), -std::sin(yaw), 0.0);
  const Vec3 d0 = f.cross(r0);
  const Vec3 r = std::cos(roll) * r0 + std::sin(roll) * d0;
  const Vec3 d = -std::sin(roll) * r0 + std::cos(roll) * d0;
  Mat3 R;
  R.col(0) = r;
  R.col(1) = d;
  R.col(2) = f;
  return R;
}

YawPitchRoll ypr_from_R_world_cam(const Mat3& R) {
  const Vec3 r = R.col(0);
  const Vec3 f = R.col(2);
  YawPitchRoll out;
  out.pitch_rad = std::asin(std::clamp(f.z(), -1.0, 1.0));
  const double horiz = std::hypot(f.x(), f.y());
  if (horiz < 1e-12) {
    // Looking straight up or down: yaw is undefined; put all the rotation into roll about f.
    out.yaw_rad = 0.0;
    const Vec3 r0(1.0, 0.0, 0.0);
    const Vec3 d0 = f.cross(r0);
    out.roll_rad = std::atan2(r.dot(d0), r.dot(r0));
    return out;
  }
  out.yaw_rad = std::atan2(f.x(), f.y());
  const Vec3 r0(std::cos(out.yaw_rad), -std::sin(out.yaw_rad), 0.0);
  const Vec3 d0 = f.cross(r0);
  out.roll_rad = std::atan2(r.dot(d0), r.dot(r0));
  return out;
}

}  // namespace flyloc
