#pragma once
/// MAVLink's frames to flyloc's (docs/mavlink.md, "Frames"). MAVLink reports positions and
/// velocities in a local NED frame (x north, y east, z down) and attitude as the rotation of the
/// body FRD frame (x forward, y right, z down) into NED; flyloc's world is ENU and its body FLU
/// (docs/notation.md, vehicle.hpp):
///   p_enu = R_enu_ned p_ned,  R_enu_ned = [0 1 0; 1 0 0; 0 0 -1]  (its own inverse)
///   R_enu_flu = R_enu_ned R_ned_frd R_frd_flu,  R_frd_flu = diag(1, -1, -1)
/// As quaternions, q_enu_ned = (0, 1/√2, 1/√2, 0) (half a turn about the bisector of north and
/// east) and q_frd_flu = (0, 1, 0, 0) (half a turn about x), so for q_ned_frd = (w, x, y, z)
///   q_enu_flu = q_enu_ned ⊗ q_ned_frd ⊗ q_frd_flu = (w + z, x + y, x − y, w − z) / √2
/// (up to the sign every quaternion has). Yaw: NED yaw is clockwise from north, ENU yaw counter-
/// clockwise from east, ψ_ned = π/2 − ψ_enu.
#include <cmath>

#include "flyloc/core/rotation.hpp"
#include "flyloc/core/types.hpp"

namespace flyloc::vehicle {

/// R_enu_ned: swaps north and east and turns down into up.
[[nodiscard]] inline Mat3 R_enu_ned() {
  Mat3 R;
  R << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return R;
}

/// R_frd_flu = R_flu_frd: the body's y and z axes reversed.
[[nodiscard]] inline Mat3 R_frd_flu() { return Vec3(1, -1, -1).asDiagonal(); }

/// A NED vector (position, velocity) in ENU: (y, x, −z).
[[nodiscard]] inline Vec3 enu_from_ned(const Vec3& v_ned) { return {v_ned.y(), v_ned.x(), -v_ned.z()}; }
/// An ENU vector in NED: (y, x, −z), the same swap.
[[nodiscard]] inline Vec3 ned_from_enu(const Vec3& v_enu) { return {v_enu.y(), v_enu.x(), -v_enu.z()}; }

/// q_enu_flu of an autopilot attitude q_ned_frd (formula above), normalized.
[[nodiscard]] inline Quat q_enu_flu_from_ned_frd(const Quat& q_ned_frd) {
  const double w = q_ned_frd.w(), x = q_ned_frd.x(), y = q_ned_frd.y(), z = q_ned_frd.z();
  return Quat(w + z, x + y, x - y, w - z).normalized();
}

/// The inverse of q_enu_flu_from_ned_frd: q_ned_frd = q_ned_enu ⊗ q_enu_flu ⊗ q_flu_frd, which for
/// q_enu_flu = (w, x, y, z) is (w + z, x + y, x − y, w − z) / √2 again (both factors are their own
/// inverses up to sign).
[[nodiscard]] inline Quat q_ned_frd_from_enu_flu(const Quat& q_enu_flu) {
  return q_enu_flu_from_ned_frd(q_enu_flu);
}

/// q_ned_frd of MAVLink's ATTITUDE Euler angles (aerospace Z-Y-X: yaw about down, then pitch,
/// then roll): R_ned_frd = Rz(yaw) Ry(pitch) Rx(roll).
[[nodiscard]] inline Quat q_ned_frd_from_euler(double roll_rad, double pitch_rad, double yaw_rad) {
  return Quat(Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch_rad, Vec3::UnitY()) *
              Eigen::AngleAxisd(roll_rad, Vec3::UnitX()));
}

/// An angle wrapped to (−π, π].
[[nodiscard]] inline double wrap_pi(double a_rad) {
  double a = std::remainder(a_rad, 2 * kPi);  // [−π, π]
  if (a <= -kPi) a += 2 * kPi;
  return a;
}

/// NED yaw (clockwise from north) of an ENU yaw (counter-clockwise from east), in (−π, π].
[[nodiscard]] inline double yaw_ned_from_enu(double yaw_enu_rad) { return wrap_pi(kPi / 2 - yaw_enu_rad); }
/// ENU yaw of a NED yaw, in (−π, π]: the same reflection.
[[nodiscard]] inline double yaw_enu_from_ned(double yaw_ned_rad) { return wrap_pi(kPi / 2 - yaw_ned_rad); }

}  // namespace flyloc::vehicle
