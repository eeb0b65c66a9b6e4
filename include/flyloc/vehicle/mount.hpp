#pragma once
/// The camera on the vehicle: its pose T_world_cam from the body pose and how it is mounted
/// (docs/simulator.md, "The simulated vehicle"). Frames (docs/notation.md): body FLU (x forward,
/// y left, z up), cam OpenCV optical (x right, y down, z forward).
#include "flyloc/core/types.hpp"
#include "flyloc/vehicle/vehicle.hpp"

namespace flyloc::vehicle {

/// How the camera sits on the body, radians. With all angles 0 it looks along body x, its x axis
/// is body -y (right), its y axis body -z (down):
///   R_body_cam = Rz(yaw) Ry(-pitch) R0 Rz(roll),   R0 = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]
/// (Rz, Ry: rotations about body z and y; the last Rz is about the optical axis). The angles have
/// the telemetry's meaning (docs/notation.md) with the body in place of the world, except that yaw
/// turns counter-clockwise seen from above, as the vehicle's yaw does.
struct CameraMount {
  double yaw_rad = 0;    ///< azimuth of the optical axis from body x, toward body y (left)
  double pitch_rad = 0;  ///< elevation of the optical axis above the body x-y plane (< 0: down)
  double roll_rad = 0;   ///< about the optical axis, positive turning camera x downward
  /// true: a gimbal holds the camera against the body's roll and pitch; only the heading (the
  /// body's yaw) turns it, so the angles above are relative to a level body.
  bool gimbal_stabilised = false;
};

/// R_body_cam of the mount (the formula above).
[[nodiscard]] Mat3 R_body_cam(const CameraMount& mount);

/// Heading of body x, rad, counter-clockwise from east (the yaw of VelocitySetpoint): the azimuth
/// of body x's horizontal projection. For a body pointing straight up or down it is 0.
[[nodiscard]] double heading_rad(const Quat& q_world_body);

/// Camera pose of a vehicle state: the camera centre at the body origin (no lever arm),
/// R_world_cam = R_world_body R_body_cam, or Rz(heading) R_body_cam with gimbal_stabilised.
[[nodiscard]] Pose3 camera_pose(const VehicleState& state, const CameraMount& mount);

}  // namespace flyloc::vehicle
