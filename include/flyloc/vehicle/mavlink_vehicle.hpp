#pragma once
/// A PX4 or ArduPilot autopilot flown in offboard velocity control over MAVLink/UDP (issue #11;
/// docs/mavlink.md, "The offboard vehicle"). flyloc is an onboard computer (MAV_TYPE_ONBOARD_CONTROLLER,
/// component 191): it sends its heartbeat at heartbeat_rate_hz and, while in velocity control, the
/// current SET_POSITION_TARGET_LOCAL_NED at setpoint_rate_hz; commands go out as COMMAND_LONG and
/// wait for their COMMAND_ACK, retransmitted (confirmation + 1) on timeout.
///
/// Single-threaded: the link is read and written only inside the calls (wait_until and the
/// commands), so the mission loop must keep calling wait_until; if it stalls, setpoints stop and
/// the autopilot's own offboard-loss failsafe takes over. Every wait is bounded by the steady clock.
///
/// Heartbeat loss: when no heartbeat of the vehicle arrived for link_timeout_s, setpoints stop at
/// once, link_ok() turns false, commands answer kLinkLost, and the configured failsafe (hold or
/// land) is sent without waiting, then retransmitted each command_timeout_s up to command_retries
/// times until acknowledged. Heartbeats that come back make link_ok() true again; velocity control
/// does not resume until the next set_velocity.
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flyloc/core/records.hpp"
#include "flyloc/core/types.hpp"
#include "flyloc/mavlink/link.hpp"
#include "flyloc/mavlink/messages.hpp"
#include "flyloc/vehicle/vehicle.hpp"

namespace flyloc::vehicle {

/// Whose mode numbers and command conventions (docs/mavlink.md, "Modes").
enum class AutopilotFlavour { kPx4, kArduPilot };

/// The modes flyloc commands.
enum class FlightMode {
  kVelocity,  ///< PX4 OFFBOARD, ArduPilot GUIDED
  kHold,      ///< PX4 AUTO.LOITER, ArduPilot LOITER
  kLand,      ///< PX4 AUTO.LAND, ArduPilot LAND
  kTakeoff,   ///< PX4 AUTO.TAKEOFF; ArduPilot takes off in GUIDED
};

/// MAV_CMD_DO_SET_MODE (176) for `mode`: param1 = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, param2 = the
/// custom (PX4: main) mode, param3 = PX4's sub mode (0 for ArduPilot). Targets left 0.
[[nodiscard]] mavlink::CommandLong set_mode_command(AutopilotFlavour flavour, FlightMode mode);
/// `mode` as HEARTBEAT.custom_mode reports it (PX4: main << 16 | sub << 24).
[[nodiscard]] std::uint32_t custom_mode_of(AutopilotFlavour flavour, FlightMode mode);
/// A readable name of a HEARTBEAT custom_mode ("OFFBOARD", "AUTO.LOITER", "GUIDED", or
/// "custom mode N").
[[nodiscard]] std::string mode_name(AutopilotFlavour flavour, std::uint32_t custom_mode);
/// "MAV_RESULT_DENIED (2)" and the like.
[[nodiscard]] std::string mav_result_name(std::uint8_t result);

struct MavlinkVehicleOptions {
  std::string endpoint = "udp://:14540";  ///< mavlink/udp.hpp; PX4 SITL's offboard port
  int sysid = 1;     ///< ours: an onboard computer shares its autopilot's system id
  int compid = 191;  ///< ours: MAV_COMP_ID_ONBOARD_COMPUTER
  int target_sysid = 0;   ///< the autopilot's; 0 = that of the first autopilot heartbeat
  int target_compid = 0;  ///< the autopilot's; 0 = that of the first autopilot heartbeat
  AutopilotFlavour autopilot = AutopilotFlavour::kPx4;
  double heartbeat_rate_hz = 2;   ///< ours; the issue's floor is 2 Hz
  double setpoint_rate_hz = 20;   ///< in velocity control; the issue's floor is 10 Hz
  double telemetry_rate_hz = 20;  ///< asked for: LOCAL_POSITION_NED, GLOBAL_POSITION_INT, ATTITUDE_QUATERNION
  /// Asked for: EXTENDED_SYS_STATE (landed_state, VehicleState::landed); 0 = not asked.
  double landed_state_rate_hz = 5;
  /// Asked of the autopilot for its HEARTBEAT (SET_MESSAGE_INTERVAL); 0 = leave its rate alone.
  /// PX4 and ArduPilot send 1 Hz by default, too slow for link_timeout_s = 0.5.
  double autopilot_heartbeat_rate_hz = 4;
  /// No vehicle heartbeat for this long = link lost. connect() refuses it when it is shorter than
  /// 1.5 times the longest gap between the autopilot's heartbeats it saw.
  double link_timeout_s = 0.5;
  double connect_timeout_s = 10;   ///< for the first heartbeat, and again for a usable state
  double command_timeout_s = 0.5;  ///< per try
  int command_retries = 3;         ///< retransmissions after the first try
  /// PX4 accepts OFFBOARD only while setpoints stream: they go out this long before the switch.
  double offboard_warmup_s = 0.5;
  Failsafe failsafe = Failsafe::kHold;  ///< on heartbeat loss
  [[nodiscard]] std::string validate() const;  ///< empty when valid, else a sentence naming the field
};

/// One localized target for CAMERA_TRACKING_GEO_STATUS (tracking_geo_status below).
struct TrackedTarget {
  /// lat/lon (deg) and altitude (m) in the autopilot's altitude datum (MAVLink: AMSL; the home
  /// position flyloc reads is in the same datum, so what flyloc computes from it comes back in it).
  Geodetic position;
  Mat3 P_world = Mat3::Zero();    ///< position covariance, ENU, m^2
  Vec3 v_world = Vec3::Zero();    ///< ENU, m/s
  Mat3 P_v_world = Mat3::Zero();  ///< velocity covariance, ENU, (m/s)^2
  double distance_m = std::numeric_limits<double>::quiet_NaN();  ///< camera to target; NaN = unknown
};

/// The message for one target (docs/mavlink.md, "Tracking status"): tracking_status ACTIVE;
/// h_acc = sqrt of the larger eigenvalue of P_world's horizontal 2x2 block (1 σ along the worst
/// horizontal direction), v_acc = sqrt(P_world(2,2)); vel_n, vel_e, vel_d from v_world; vel_acc =
/// sqrt of the largest eigenvalue of P_v_world (1 σ along the worst direction); dist as given;
/// hdg, hdg_acc NaN (flyloc estimates a velocity, not a heading); camera_device_id 0.
[[nodiscard]] mavlink::CameraTrackingGeoStatus tracking_geo_status(const TrackedTarget& target);

struct MavlinkVehicleStats {
  std::uint64_t heartbeats_sent = 0, setpoints_sent = 0, commands_sent = 0;
  std::uint64_t heartbeats_received = 0;  ///< from the vehicle
  std::uint64_t acks_received = 0;        ///< from the vehicle, for any command
  std::uint64_t frames_ignored = 0;       ///< from other systems or components
  int link_losses = 0;
  std::optional<double> last_heartbeat_s;    ///< when the vehicle's last heartbeat arrived
  std::optional<double> link_lost_at_s;      ///< the latest loss
  std::optional<double> failsafe_sent_at_s;  ///< its failsafe command, first transmission
  bool failsafe_acknowledged = false;
  bool velocity_mode_left = false;  ///< the autopilot left velocity control on its own
};

/// What the vehicle's heartbeats say.
struct AutopilotStatus {
  bool seen = false;
  std::uint8_t sysid = 0, compid = 0;
  std::uint8_t type = 0;       ///< MAV_TYPE
  std::uint8_t autopilot = 0;  ///< MAV_AUTOPILOT
  std::uint8_t base_mode = 0, system_status = 0;
  std::uint32_t custom_mode = 0;
};

class MavlinkVehicle final : public Vehicle {
 public:
  /// open()'s answer: the vehicle, or why there is none (invalid options, a socket refused).
  struct Opened {
    std::unique_ptr<MavlinkVehicle> vehicle;
    std::string error;  ///< empty when vehicle is set; options errors name the field
  };
  /// Validates the options and opens the socket; the vehicle clock starts here. Sends and waits
  /// for nothing (connect() does).
  [[nodiscard]] static Opened open(const MavlinkVehicleOptions& options);

  /// Waits for the first autopilot heartbeat (autopilot != MAV_AUTOPILOT_INVALID, the target ids
  /// if set), asks for the streams it needs (SET_MESSAGE_INTERVAL; a refusal is reported in the
  /// message, not fatal), then for a usable state (position and attitude) and three heartbeats to
  /// check link_timeout_s against. Bounded by 2 connect_timeout_s plus the commands' timeouts.
  /// Until it succeeds every command answers kLinkLost and sends nothing (no heartbeat loss is
  /// watched before).
  CommandResult connect();

  [[nodiscard]] VehicleState state() const override;
  [[nodiscard]] double now() const override;
  bool wait_until(double t_s) override;
  CommandResult arm() override;
  /// PX4: MAV_CMD_NAV_TAKEOFF to home altitude + altitude_m AMSL (needs HOME_POSITION or
  /// GLOBAL_POSITION_INT). ArduPilot: GUIDED, then NAV_TAKEOFF to altitude_m above home.
  CommandResult takeoff(double altitude_m) override;
  CommandResult set_velocity(const VelocitySetpoint& setpoint) override;
  CommandResult hold() override;
  CommandResult land() override;
  CommandResult stop(Failsafe failsafe) override;
  [[nodiscard]] bool link_ok() const override { return link_ok_; }
  [[nodiscard]] bool real_time() const override { return true; }

  /// Sends CAMERA_TRACKING_GEO_STATUS for one target (no answer expected). False when not
  /// connected, the link is lost, or the socket did not take it.
  bool send_tracking_status(const TrackedTarget& target);

  [[nodiscard]] const MavlinkVehicleStats& stats() const { return stats_; }
  [[nodiscard]] const AutopilotStatus& autopilot_status() const { return status_; }
  [[nodiscard]] const mavlink::Link& link() const { return link_; }
  [[nodiscard]] const MavlinkVehicleOptions& options() const { return options_; }
  /// True while setpoints stream (velocity control, or its warm-up).
  [[nodiscard]] bool streaming_setpoints() const { return streaming_; }

 private:
  MavlinkVehicle(const MavlinkVehicleOptions& options, mavlink::Link link);

  struct PendingAck {
    std::uint16_t command = 0;
    std::optional<std::uint8_t> result;
  };

  // One pass: waits for datagrams until the earliest of `deadline_s` and the next thing due, reads
  // them, then sends what is due and checks the heartbeat.
  void pass(double deadline_s);
  // Passes until t_s; false when the link is lost.
  bool run_until(double t_s);
  void handle(const mavlink::Frame& frame, double t_s);
  void service(double t_s);
  void lose_link(double t_s);
  void send_heartbeat();
  void send_setpoint(double t_s);
  // Why no command may go out now (not connected, heartbeat lost), or nullopt.
  [[nodiscard]] std::optional<CommandResult> unavailable(const std::string& what) const;
  CommandResult command(const std::string& what, mavlink::CommandLong cmd);
  CommandResult set_mode(const std::string& what, FlightMode mode);
  mavlink::CommandLong failsafe_command(Failsafe failsafe) const;
  mavlink::CommandLong land_command() const;
  CommandResult stop_streaming_and(const std::string& what, const mavlink::CommandLong& cmd);

  MavlinkVehicleOptions options_;
  mavlink::Link link_;
  std::int64_t epoch_ns_ = 0;  // steady clock at open()

  AutopilotStatus status_;
  bool have_target_ = false;
  bool connected_ = false;   // connect() succeeded: heartbeat loss is watched from then on
  bool connecting_ = false;  // inside connect(): its interval requests may go out
  bool link_ok_ = false;    // true from the first heartbeat until one is missing for link_timeout_s
  double last_heartbeat_s_ = 0;
  bool recording_heartbeats_ = false;  // connect() measures the gaps between heartbeats
  std::vector<double> heartbeat_times_;

  // Telemetry, as the autopilot reports it.
  std::optional<mavlink::LocalPositionNed> local_;
  double local_time_s_ = 0;
  std::optional<mavlink::GlobalPositionInt> global_;
  std::optional<Quat> q_ned_frd_;
  bool have_attitude_quaternion_ = false;
  std::optional<mavlink::HomePosition> home_;
  std::optional<std::uint8_t> landed_state_;  // EXTENDED_SYS_STATE's MAV_LANDED_STATE

  // Our schedule.
  double next_heartbeat_s_ = 0;
  bool streaming_ = false;       // setpoints go out
  bool velocity_mode_ = false;   // the autopilot accepted velocity control
  double velocity_mode_since_s_ = 0;
  double next_setpoint_s_ = 0;
  mavlink::SetPositionTargetLocalNed setpoint_;

  std::optional<PendingAck> pending_;
  // The heartbeat-loss failsafe, retransmitted until acknowledged.
  std::optional<mavlink::CommandLong> failsafe_;
  double next_failsafe_s_ = 0;
  int failsafe_tries_left_ = 0;

  MavlinkVehicleStats stats_;
};

}  // namespace flyloc::vehicle
