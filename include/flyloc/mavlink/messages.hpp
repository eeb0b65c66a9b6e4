#pragma once
/// The MAVLink messages flyloc reads and sends (common.xml; MOUNT_STATUS from ardupilotmega.xml),
/// as plain structs whose fields keep their MAVLink names, types and units (docs/mavlink.md,
/// "Messages"). Field order here is the declaration order of the XML; the wire order (base fields
/// by type size, largest first, then the extensions as declared) lives in messages.cpp. Fields
/// marked [ext] are MAVLink 2 extensions: a v1 frame or an older sender leaves them out, and they
/// decode as zero.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <variant>
#include <vector>

#include "flyloc/mavlink/frame.hpp"

namespace flyloc::mavlink {

/// HEARTBEAT (0): read and sent, at >= 1 Hz, to say a system is alive.
struct Heartbeat {
  static constexpr std::uint32_t kId = 0;
  static constexpr const char* kName = "HEARTBEAT";
  static constexpr std::uint8_t kCrcExtra = 50;
  static constexpr std::size_t kBaseLength = 9, kLength = 9;

  std::uint8_t type = 0;            ///< MAV_TYPE
  std::uint8_t autopilot = 0;       ///< MAV_AUTOPILOT
  std::uint8_t base_mode = 0;       ///< MAV_MODE_FLAG bits
  std::uint32_t custom_mode = 0;    ///< autopilot-specific mode
  std::uint8_t system_status = 0;   ///< MAV_STATE
  std::uint8_t mavlink_version = 3; ///< MAVLink's own version field: 3 for MAVLink 1 and 2 alike
  bool operator==(const Heartbeat&) const = default;
};

/// ATTITUDE (30): Euler angles, aeronautical frame (FRD body, NED world).
struct Attitude {
  static constexpr std::uint32_t kId = 30;
  static constexpr const char* kName = "ATTITUDE";
  static constexpr std::uint8_t kCrcExtra = 39;
  static constexpr std::size_t kBaseLength = 28, kLength = 28;

  std::uint32_t time_boot_ms = 0;  ///< ms since the sender booted
  float roll = 0, pitch = 0, yaw = 0;                ///< rad
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0; ///< rad/s
  bool operator==(const Attitude&) const = default;
};

/// ATTITUDE_QUATERNION (31): q1..q4 = w, x, y, z of the body (FRD) to NED rotation.
struct AttitudeQuaternion {
  static constexpr std::uint32_t kId = 31;
  static constexpr const char* kName = "ATTITUDE_QUATERNION";
  static constexpr std::uint8_t kCrcExtra = 246;
  static constexpr std::size_t kBaseLength = 32, kLength = 48;

  std::uint32_t time_boot_ms = 0;                     ///< ms
  float q1 = 0, q2 = 0, q3 = 0, q4 = 0;               ///< w, x, y, z
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;  ///< rad/s
  std::array<float, 4> repr_offset_q{};  ///< [ext] rotation to the display frame; all zero = none
  bool operator==(const AttitudeQuaternion&) const = default;
};

/// LOCAL_POSITION_NED (32): position and velocity in the autopilot's local NED frame.
struct LocalPositionNed {
  static constexpr std::uint32_t kId = 32;
  static constexpr const char* kName = "LOCAL_POSITION_NED";
  static constexpr std::uint8_t kCrcExtra = 185;
  static constexpr std::size_t kBaseLength = 28, kLength = 28;

  std::uint32_t time_boot_ms = 0;  ///< ms
  float x = 0, y = 0, z = 0;       ///< m, north, east, down
  float vx = 0, vy = 0, vz = 0;    ///< m/s
  bool operator==(const LocalPositionNed&) const = default;
};

/// GLOBAL_POSITION_INT (33): the fused global position.
struct GlobalPositionInt {
  static constexpr std::uint32_t kId = 33;
  static constexpr const char* kName = "GLOBAL_POSITION_INT";
  static constexpr std::uint8_t kCrcExtra = 104;
  static constexpr std::size_t kBaseLength = 28, kLength = 28;

  std::uint32_t time_boot_ms = 0;  ///< ms
  std::int32_t lat = 0, lon = 0;   ///< degE7 (degrees * 1e7), WGS84
  std::int32_t alt = 0;            ///< mm above MSL
  std::int32_t relative_alt = 0;   ///< mm above home
  std::int16_t vx = 0, vy = 0, vz = 0;  ///< cm/s, north, east, down
  std::uint16_t hdg = 0;  ///< cdeg (degrees * 100), 0..35999; UINT16_MAX = unknown
  bool operator==(const GlobalPositionInt&) const = default;
};

/// COMMAND_LONG (76): sent to arm, take off, land, change mode, set message intervals.
struct CommandLong {
  static constexpr std::uint32_t kId = 76;
  static constexpr const char* kName = "COMMAND_LONG";
  static constexpr std::uint8_t kCrcExtra = 152;
  static constexpr std::size_t kBaseLength = 33, kLength = 33;

  std::uint8_t target_system = 0, target_component = 0;
  std::uint16_t command = 0;      ///< MAV_CMD
  std::uint8_t confirmation = 0;  ///< 0 first, then +1 per retransmission
  float param1 = 0, param2 = 0, param3 = 0, param4 = 0, param5 = 0, param6 = 0, param7 = 0;
  bool operator==(const CommandLong&) const = default;
};

/// COMMAND_ACK (77): the answer to a command.
struct CommandAck {
  static constexpr std::uint32_t kId = 77;
  static constexpr const char* kName = "COMMAND_ACK";
  static constexpr std::uint8_t kCrcExtra = 143;
  static constexpr std::size_t kBaseLength = 3, kLength = 10;

  std::uint16_t command = 0;         ///< MAV_CMD acknowledged
  std::uint8_t result = 0;           ///< MAV_RESULT
  std::uint8_t progress = 0;         ///< [ext] % while MAV_RESULT_IN_PROGRESS (255: unknown)
  std::int32_t result_param2 = 0;    ///< [ext] command-specific
  std::uint8_t target_system = 0;    ///< [ext] the system that sent the command
  std::uint8_t target_component = 0; ///< [ext]
  bool operator==(const CommandAck&) const = default;
};

/// SET_POSITION_TARGET_LOCAL_NED (84): sent as offboard setpoints (flyloc: velocities).
struct SetPositionTargetLocalNed {
  static constexpr std::uint32_t kId = 84;
  static constexpr const char* kName = "SET_POSITION_TARGET_LOCAL_NED";
  static constexpr std::uint8_t kCrcExtra = 143;
  static constexpr std::size_t kBaseLength = 53, kLength = 53;

  std::uint32_t time_boot_ms = 0;  ///< ms
  std::uint8_t target_system = 0, target_component = 0;
  std::uint8_t coordinate_frame = 0;  ///< MAV_FRAME (1 = LOCAL_NED)
  std::uint16_t type_mask = 0;        ///< POSITION_TARGET_TYPEMASK: set bits = ignore that field
  float x = 0, y = 0, z = 0;          ///< m
  float vx = 0, vy = 0, vz = 0;       ///< m/s
  float afx = 0, afy = 0, afz = 0;    ///< m/s^2 (or N with the force bit)
  float yaw = 0;                      ///< rad
  float yaw_rate = 0;                 ///< rad/s
  bool operator==(const SetPositionTargetLocalNed&) const = default;
};

/// HOME_POSITION (242): where the vehicle will return to.
struct HomePosition {
  static constexpr std::uint32_t kId = 242;
  static constexpr const char* kName = "HOME_POSITION";
  static constexpr std::uint8_t kCrcExtra = 104;
  static constexpr std::size_t kBaseLength = 52, kLength = 60;

  std::int32_t latitude = 0, longitude = 0;  ///< degE7, WGS84
  std::int32_t altitude = 0;                 ///< mm above MSL
  float x = 0, y = 0, z = 0;                 ///< m, local frame
  std::array<float, 4> q{};                  ///< w, x, y, z: surface orientation
  float approach_x = 0, approach_y = 0, approach_z = 0;  ///< m, local frame
  std::uint64_t time_usec = 0;  ///< [ext] us since boot or the UNIX epoch (by magnitude)
  bool operator==(const HomePosition&) const = default;
};

/// EXTENDED_SYS_STATE (245): read; its landed_state says when the vehicle is on the ground.
struct ExtendedSysState {
  static constexpr std::uint32_t kId = 245;
  static constexpr const char* kName = "EXTENDED_SYS_STATE";
  static constexpr std::uint8_t kCrcExtra = 130;
  static constexpr std::size_t kBaseLength = 2, kLength = 2;

  std::uint8_t vtol_state = 0;    ///< MAV_VTOL_STATE (0: undefined, not a VTOL)
  std::uint8_t landed_state = 0;  ///< MAV_LANDED_STATE: 0 undefined, 1 on ground, 2 in air, 3 takeoff, 4 landing
  bool operator==(const ExtendedSysState&) const = default;
};

/// CAMERA_TRACKING_GEO_STATUS (276): sent with each localized target.
struct CameraTrackingGeoStatus {
  static constexpr std::uint32_t kId = 276;
  static constexpr const char* kName = "CAMERA_TRACKING_GEO_STATUS";
  static constexpr std::uint8_t kCrcExtra = 18;
  static constexpr std::size_t kBaseLength = 49, kLength = 50;

  std::uint8_t tracking_status = 0;  ///< CAMERA_TRACKING_STATUS_FLAGS
  std::int32_t lat = 0, lon = 0;     ///< degE7, WGS84
  float alt = 0;                     ///< m, AMSL
  float h_acc = 0, v_acc = 0;        ///< m
  float vel_n = 0, vel_e = 0, vel_d = 0;  ///< m/s
  float vel_acc = 0;                 ///< m/s
  float dist = 0;                    ///< m from the camera; NaN = unknown
  float hdg = 0;                     ///< rad, 0 = north; NaN = unknown
  float hdg_acc = 0;                 ///< rad; NaN = unknown
  std::uint8_t camera_device_id = 0; ///< [ext] 0 = the component that sends it
  bool operator==(const CameraTrackingGeoStatus&) const = default;
};

/// GIMBAL_DEVICE_ATTITUDE_STATUS (285): the gimbal's orientation.
struct GimbalDeviceAttitudeStatus {
  static constexpr std::uint32_t kId = 285;
  static constexpr const char* kName = "GIMBAL_DEVICE_ATTITUDE_STATUS";
  static constexpr std::uint8_t kCrcExtra = 137;
  static constexpr std::size_t kBaseLength = 40, kLength = 49;

  std::uint8_t target_system = 0, target_component = 0;
  std::uint32_t time_boot_ms = 0;  ///< ms
  std::uint16_t flags = 0;         ///< GIMBAL_DEVICE_FLAGS (frame of q: vehicle or earth)
  std::array<float, 4> q{};        ///< w, x, y, z
  /// rad/s; NaN = unknown
  float angular_velocity_x = 0, angular_velocity_y = 0, angular_velocity_z = 0;
  std::uint32_t failure_flags = 0;  ///< GIMBAL_DEVICE_ERROR_FLAGS
  float delta_yaw = 0;              ///< [ext] rad, yaw relative to the vehicle; NaN = unknown
  float delta_yaw_velocity = 0;     ///< [ext] rad/s; NaN = unknown
  std::uint8_t gimbal_device_id = 0;  ///< [ext] 0 = the component that sends it
  bool operator==(const GimbalDeviceAttitudeStatus&) const = default;
};

/// MOUNT_STATUS (158, ArduPilot dialect ardupilotmega.xml): a camera mount's angles, read from
/// flight logs. Which frame the angles are in depends on the autopilot's mount driver
/// (docs/formats.md, "MAVLink tlog").
struct MountStatus {
  static constexpr std::uint32_t kId = 158;
  static constexpr const char* kName = "MOUNT_STATUS";
  static constexpr std::uint8_t kCrcExtra = 134;
  static constexpr std::size_t kBaseLength = 14, kLength = 15;

  std::uint8_t target_system = 0, target_component = 0;
  std::int32_t pointing_a = 0;  ///< cdeg, pitch
  std::int32_t pointing_b = 0;  ///< cdeg, roll
  std::int32_t pointing_c = 0;  ///< cdeg, yaw
  std::uint8_t mount_mode = 0;  ///< [ext] MAV_MOUNT_MODE
  bool operator==(const MountStatus&) const = default;
};

/// Every message above; decode_message picks one by id.
using Message = std::variant<Heartbeat, Attitude, AttitudeQuaternion, LocalPositionNed,
                             GlobalPositionInt, CommandLong, CommandAck, SetPositionTargetLocalNed,
                             HomePosition, CameraTrackingGeoStatus, GimbalDeviceAttitudeStatus,
                             MountStatus, ExtendedSysState>;

/// The message's full payload (M::kLength bytes) in wire order, little-endian.
template <class M>
[[nodiscard]] std::array<std::uint8_t, M::kLength> pack(const M& message);

/// The message of a payload: shorter ones (v2 truncation, v1, older senders) are padded with zeros,
/// bytes past M::kLength are ignored.
template <class M>
[[nodiscard]] M unpack(std::span<const std::uint8_t> payload);

/// A v2 frame of the message (trailing zeros truncated).
template <class M>
[[nodiscard]] std::vector<std::uint8_t> encode(const M& message, const Header& header) {
  const auto payload = pack(message);
  return encode_frame(header, M::kId, M::kCrcExtra, payload);
}

/// The frame's message when it is an M.
template <class M>
[[nodiscard]] std::optional<M> decode(const Frame& frame) {
  if (frame.msgid != M::kId) return std::nullopt;
  return unpack<M>(frame.payload);
}

/// The frame's message when its id is one of Message's.
[[nodiscard]] std::optional<Message> decode_message(const Frame& frame);

}  // namespace flyloc::mavlink
