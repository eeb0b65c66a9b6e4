#pragma once
/// Camera poses from a flight log (docs/formats.md, "Camera poses from a flight log"): the
/// log's positions become the camera-centre stream in flyloc's ENU world, and the camera's
/// attitude comes from the gimbal's attitude when the log has one, else from the body attitude
/// and how the camera is mounted. The result is the pair of streams localize interpolates at
/// the frame times (core/telemetry_streams.hpp), as from flyloc's own CSV streams.
#include <optional>
#include <string>
#include <vector>

#include "flyloc/core/flight_log.hpp"
#include "flyloc/core/telemetry_streams.hpp"
#include "flyloc/vehicle/mount.hpp"

namespace flyloc::flightlog {

/// How the camera's attitude is made.
enum class CameraAttitudeSource {
  kAuto,    ///< the gimbal's attitude when the log has one, else the body attitude and the mount
  kGimbal,  ///< the gimbal's attitude; an error when the log has none
  kMount,   ///< the body attitude and the mount, ignoring any gimbal samples
};

struct LogPoseOptions {
  /// The camera on the airframe when no gimbal attitude is used (vehicle/mount.hpp).
  vehicle::CameraMount mount{};
  CameraAttitudeSource attitude = CameraAttitudeSource::kAuto;
  /// The world origin; default: the log's local origin when its positions are local NED only,
  /// else its first geodetic position.
  std::optional<Geodetic> origin{};
  /// The log's height above home as the camera's height above the ground (agl_m, for the ground
  /// cue): right over flat ground at the home's height. An error when the log has no such height.
  bool agl_from_relative_alt = false;
};

/// What telemetry_from_log decided, for the run's assumptions.
struct LogPoseSummary {
  std::string position_source;  ///< "geodetic" or "local_ned"
  std::string attitude_source;  ///< "gimbal (earth)", "gimbal (vehicle yaw)", "gimbal (body)" or "mount"
  int positions = 0, attitudes = 0;
};

/// R_gimbal_cam: the camera's optical frame (x right, y down, z forward) in a gimbal's FRD frame
/// whose x is the optical axis.
[[nodiscard]] Mat3 R_frd_cam();

/// The camera's attitude q_world_cam (world ENU) of a body attitude q_ned_frd and a mount.
[[nodiscard]] Quat camera_attitude_from_body(const Quat& q_ned_frd, const vehicle::CameraMount& mount);

/// The camera's attitude of a gimbal sample; `q_ned_frd_body` is the vehicle's attitude at the
/// same time (needed for kEarthVehicleYaw and kBody; ignored for kEarth).
[[nodiscard]] Quat camera_attitude_from_gimbal(const LogGimbal& gimbal, const Quat& q_ned_frd_body);

/// The vehicle's attitude at t, slerp between its neighbours in `attitudes` (increasing time);
/// empty outside their span.
[[nodiscard]] std::optional<Quat> body_attitude_at(const std::vector<LogAttitude>& attitudes, double t);

/// "gimbal (earth)", "gimbal (vehicle yaw)" or "gimbal (body)": LogPoseSummary::attitude_source.
[[nodiscard]] const char* gimbal_reference_name(GimbalReference reference);

/// The streams of a log. Throws InputError (source: the log's file) when the log cannot give
/// poses: fewer than 2 positions or attitudes, no gimbal samples with kGimbal, local NED
/// positions with no origin for a geodetic one, or positions of both kinds with neither complete,
/// or agl_from_relative_alt for a log whose positions lack relative_alt_m.
/// Gimbal samples that need the vehicle's attitude outside its span are dropped.
[[nodiscard]] TelemetryStreams telemetry_from_log(const FlightLog& log, const LogPoseOptions& options,
                                                  LogPoseSummary* summary = nullptr);

}  // namespace flyloc::flightlog
