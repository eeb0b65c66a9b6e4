// Camera pose from the body pose and the mount: include/flyloc/vehicle/mount.hpp.
#include "flyloc/vehicle/mount.hpp"

#include <cmath>

namespace flyloc::vehicle {
namespace {

Mat3 Rz(double a) { return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(); }
Mat3 Ry(double a) { return Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix(); }

}  // namespace

Mat3 R_body_cam(const CameraMount& m) {
  Mat3 R0;  // columns: camera x = body -y (right), camera y = body -z (down), camera z = body x
  R0 << 0, 0, 1,
       -1, 0, 0,
        0, -1, 0;
  return Rz(m.yaw_rad) * Ry(-m.pitch_rad) * R0 * Rz(m.roll_rad);
}

double heading_rad(const Quat& q_world_body) {
  const Vec3 x_b = q_world_body * Vec3::UnitX();
  if (x_b.head<2>().isZero()) return 0.0;
  return std::atan2(x_b.y(), x_b.x());
}

Pose3 camera_pose(const VehicleState& state, const CameraMount& mount) {
  const Mat3 R_world_body = mount.gimbal_stabilised ? Rz(heading_rad(state.q_world_body))
                                                    : state.q_world_body.normalized().toRotationMatrix();
  return {R_world_body * R_body_cam(mount), state.p_world};
}

}  // namespace flyloc::vehicle
