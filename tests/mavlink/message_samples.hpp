#pragma once
// One message of every type with every field non-zero, extensions included, and the same message
// with its extension fields zero, for the round trips (messages_test.cpp) and the cross tests
// against node-mavlink (tests/peers/). Float values are exact in binary so they survive JSON.
#include <tuple>
#include <type_traits>

#include "flyloc/mavlink/messages.hpp"

namespace flyloc::mavlink::testing {

inline Heartbeat full_heartbeat() {
  return {.type = 2, .autopilot = 12, .base_mode = 0x51, .custom_mode = 0x00040000,
          .system_status = 4, .mavlink_version = 3};
}
inline Attitude full_attitude() {
  return {.time_boot_ms = 123456, .roll = 0.125f, .pitch = -0.25f, .yaw = 3.0f,
          .rollspeed = 0.5f, .pitchspeed = -0.75f, .yawspeed = 1.5f};
}
inline AttitudeQuaternion full_attitude_quaternion() {
  return {.time_boot_ms = 4000000000u, .q1 = 0.5f, .q2 = -0.5f, .q3 = 0.5f, .q4 = -0.5f,
          .rollspeed = 0.0625f, .pitchspeed = 2.0f, .yawspeed = -4.0f,
          .repr_offset_q = {1.0f, 0.0f, -0.25f, 0.125f}};
}
inline LocalPositionNed full_local_position_ned() {
  return {.time_boot_ms = 77, .x = 10.5f, .y = -20.25f, .z = -30.0f, .vx = 1.0f, .vy = -2.0f,
          .vz = 0.375f};
}
inline GlobalPositionInt full_global_position_int() {
  return {.time_boot_ms = 99, .lat = 450000000, .lon = -71234567, .alt = 300500,
          .relative_alt = -1500, .vx = -123, .vy = 456, .vz = -32768, .hdg = 35999};
}
inline CommandLong full_command_long() {
  return {.target_system = 1, .target_component = 1, .command = 400, .confirmation = 2,
          .param1 = 1.0f, .param2 = 21196.0f, .param3 = -3.5f, .param4 = 4.25f,
          .param5 = 47.5f, .param6 = 8.125f, .param7 = 100.0f};
}
inline CommandAck full_command_ack() {
  return {.command = 511, .result = 5, .progress = 50, .result_param2 = -123456,
          .target_system = 200, .target_component = 191};
}
inline SetPositionTargetLocalNed full_set_position_target_local_ned() {
  return {.time_boot_ms = 5000, .target_system = 1, .target_component = 1,
          .coordinate_frame = 1, .type_mask = 0x0DC7, .x = 1.5f, .y = 2.5f, .z = -3.5f,
          .vx = 4.0f, .vy = -5.0f, .vz = 0.5f, .afx = 0.25f, .afy = -0.125f, .afz = 9.75f,
          .yaw = 1.25f, .yaw_rate = -0.5f};
}
inline HomePosition full_home_position() {
  return {.latitude = -337654321, .longitude = 1512345678, .altitude = 42000, .x = 1.0f,
          .y = -2.0f, .z = 3.0f, .q = {1.0f, 0.0f, 0.5f, -0.5f}, .approach_x = 4.0f,
          .approach_y = -5.0f, .approach_z = 6.0f, .time_usec = 1700000000123456ull};
}
inline CameraTrackingGeoStatus full_camera_tracking_geo_status() {
  return {.tracking_status = 1, .lat = 451234567, .lon = 71234567, .alt = 312.5f,
          .h_acc = 2.25f, .v_acc = 4.5f, .vel_n = 1.25f, .vel_e = -0.5f, .vel_d = 0.125f,
          .vel_acc = 0.75f, .dist = 40.5f, .hdg = 1.5f, .hdg_acc = 0.25f,
          .camera_device_id = 3};
}
inline GimbalDeviceAttitudeStatus full_gimbal_device_attitude_status() {
  return {.target_system = 1, .target_component = 154, .time_boot_ms = 31337, .flags = 0x0C,
          .q = {0.5f, 0.5f, -0.5f, 0.5f}, .angular_velocity_x = 0.125f,
          .angular_velocity_y = -0.25f, .angular_velocity_z = 0.5f, .failure_flags = 0x101,
          .delta_yaw = -1.5f, .delta_yaw_velocity = 0.0625f, .gimbal_device_id = 2};
}
inline MountStatus full_mount_status() {
  return {.target_system = 255, .target_component = 190, .pointing_a = -2090,
          .pointing_b = 4864, .pointing_c = -17999, .mount_mode = 3};
}

inline ExtendedSysState full_extended_sys_state() { return {.vtol_state = 3, .landed_state = 1}; }

/// The message with its extension fields zero (what a v1 frame or an older sender carries).
template <class M>
M without_extensions(M m) {
  if constexpr (std::is_same_v<M, AttitudeQuaternion>) m.repr_offset_q = {};
  if constexpr (std::is_same_v<M, CommandAck>) {
    m.progress = 0, m.result_param2 = 0, m.target_system = 0, m.target_component = 0;
  }
  if constexpr (std::is_same_v<M, HomePosition>) m.time_usec = 0;
  if constexpr (std::is_same_v<M, CameraTrackingGeoStatus>) m.camera_device_id = 0;
  if constexpr (std::is_same_v<M, GimbalDeviceAttitudeStatus>) {
    m.delta_yaw = 0, m.delta_yaw_velocity = 0, m.gimbal_device_id = 0;
  }
  if constexpr (std::is_same_v<M, MountStatus>) m.mount_mode = 0;
  return m;
}

/// One full sample of every message type.
inline auto all_samples() {
  return std::make_tuple(full_heartbeat(), full_attitude(), full_attitude_quaternion(),
                         full_local_position_ned(), full_global_position_int(),
                         full_command_long(), full_command_ack(),
                         full_set_position_target_local_ned(), full_home_position(),
                         full_camera_tracking_geo_status(),
                         full_gimbal_device_attitude_status(), full_mount_status(),
                         full_extended_sys_state());
}

}  // namespace flyloc::mavlink::testing
