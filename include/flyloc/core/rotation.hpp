#pragma once
/// Camera orientation from yaw/pitch/roll as the telemetry format defines them (docs/formats.md):
/// yaw = heading of the optical axis clockwise from north, pitch = elevation of the optical axis
/// above the horizon, roll = rotation about the optical axis, positive turning camera x downward.
///   f = (sin yaw cos pitch, cos yaw cos pitch, sin pitch), r0 = (cos yaw, -sin yaw, 0),
///   d0 = f x r0, r = cos roll r0 + sin roll d0, d = -sin roll r0 + cos roll d0, R_world_cam = [r d f].
#include "flyloc/core/types.hpp"

namespace flyloc {

/// R_world_cam (ENU world, OpenCV camera) from angles in radians.
[[nodiscard]] Mat3 R_world_cam_from_ypr(double yaw_rad, double pitch_rad, double roll_rad);

struct YawPitchRoll {
  double yaw_rad = 0, pitch_rad = 0, roll_rad = 0;
};
/// Inverse of R_world_cam_from_ypr. At pitch = +-90 deg yaw is undefined; yaw is set to 0 there.
[[nodiscard]] YawPitchRoll ypr_from_R_world_cam(const Mat3& R_world_cam);

constexpr double kPi = 3.14159265358979323846;
constexpr double deg2rad(double d) { return d * kPi / 180.0; }
constexpr double rad2deg(double r) { return r * 180.0 / kPi; }

}  // namespace flyloc
