#pragma once
/// A vehicle flyloc can fly (issue #11; docs/mission.md): the simulated quadrotor (sim_vehicle.hpp)
/// and a MAVLink autopilot in offboard mode (mavlink_vehicle.hpp) behind one interface, so the
/// mission loop never knows which it drives. Conventions (docs/notation.md): world = local ENU with
/// its origin at the take-off point, body = FLU (x forward, y left, z up); SI units, radians.
///
/// Time is the vehicle's: a simulated vehicle advances its clock only in wait_until(), a MAVLink
/// vehicle runs on the steady clock and reads and writes its link while waiting. Commands return
/// a CommandResult instead of throwing: a refused arm or a lost link is an outcome the loop
/// handles (docs/mission.md, "Safety"). Bad configuration is Options::validate()'s.
#include <optional>
#include <string>

#include "flyloc/core/records.hpp"
#include "flyloc/core/types.hpp"

namespace flyloc::vehicle {

/// Whether, and how, the vehicle says it is on the ground (the mission's `landed`).
enum class Landed {
  kNo,
  kOnGround,  ///< it says so: MAVLink EXTENDED_SYS_STATE.landed_state ON_GROUND; simulated: on the ground
  kDisarmed,  ///< MAVLink: disarmed (what PX4 and ArduPilot do after touch-down), no ON_GROUND seen
};

/// What the vehicle reports about itself; all of it on the vehicle's clock.
struct VehicleState {
  double time_s = 0;               ///< vehicle clock, s (simulated, or steady clock since connect)
  Vec3 p_world = Vec3::Zero();     ///< body origin, ENU m (origin: take-off point / home)
  Vec3 v_world = Vec3::Zero();     ///< ENU m/s
  Quat q_world_body = Quat::Identity();  ///< unit quaternion of R_world_body (body FLU)
  bool armed = false;
  bool in_air = false;
  Landed landed = Landed::kNo;
  std::optional<Geodetic> home{};  ///< geodetic position of the world origin, when known
  bool valid = false;              ///< false until a first position and attitude have arrived
};

/// A velocity setpoint in the world frame; yaw_rad is the heading of body x, counter-clockwise
/// from east (ENU yaw), absent: keep the current heading.
struct VelocitySetpoint {
  Vec3 v_world = Vec3::Zero();
  std::optional<double> yaw_rad{};
};

enum class CommandStatus {
  kAccepted,  ///< done (or, for take-off and landing, started and confirmed)
  kRejected,  ///< the vehicle refused (message says why: the autopilot's MAV_RESULT, a limit)
  kTimeout,   ///< no answer in time (retries included)
  kLinkLost,  ///< the vehicle's heartbeat stopped; nothing was sent
};

struct CommandResult {
  CommandStatus status = CommandStatus::kRejected;
  std::string message;  ///< always set; safe to show a user
  [[nodiscard]] bool ok() const { return status == CommandStatus::kAccepted; }
};

/// What a vehicle does on its own when flyloc stops commanding (heartbeat loss, operator stop).
enum class Failsafe { kHold, kLand };

class Vehicle {
 public:
  virtual ~Vehicle() = default;

  /// The latest state (no waiting).
  [[nodiscard]] virtual VehicleState state() const = 0;
  /// The vehicle clock now, s.
  [[nodiscard]] virtual double now() const = 0;
  /// Advances to vehicle time t (simulated: integrates the dynamics; MAVLink: sleeps while
  /// reading telemetry and sending heartbeats and the current setpoint at their rates).
  /// Returns false when the link is lost (then no more setpoints are sent).
  virtual bool wait_until(double t_s) = 0;

  virtual CommandResult arm() = 0;
  /// Climbs to altitude_m above the take-off point and hovers there (returns once started).
  virtual CommandResult takeoff(double altitude_m) = 0;
  /// Switches to velocity control (offboard) and holds `setpoint` until the next call. The
  /// vehicle clamps it to its limits.
  virtual CommandResult set_velocity(const VelocitySetpoint& setpoint) = 0;
  /// Stops commanding and hovers in place (the autopilot's hold / loiter mode).
  virtual CommandResult hold() = 0;
  virtual CommandResult land() = 0;
  /// Stops commanding and applies `failsafe` (heartbeat loss, operator signal).
  virtual CommandResult stop(Failsafe failsafe) = 0;

  /// True while the vehicle's heartbeat arrives (a simulated vehicle: always, unless a test cut it).
  [[nodiscard]] virtual bool link_ok() const = 0;

  /// True when the vehicle's clock runs on its own (a MAVLink autopilot): time spent between
  /// wait_until calls is flight time without setpoints. False: the clock moves only in wait_until.
  [[nodiscard]] virtual bool real_time() const { return false; }
};

}  // namespace flyloc::vehicle
