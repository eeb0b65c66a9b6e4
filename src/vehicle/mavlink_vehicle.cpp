// The MAVLink offboard vehicle (docs/mavlink.md, "The offboard vehicle"). Everything happens in
// pass(): one wait on the socket until the next thing due, the frames read, then what is due sent.
#include "flyloc/vehicle/mavlink_vehicle.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <utility>

#include "flyloc/mavlink/udp.hpp"
#include "flyloc/vehicle/ned_enu.hpp"

namespace flyloc::vehicle {
namespace {

// common.xml enums, the values flyloc uses.
constexpr std::uint8_t kMavTypeOnboardController = 18;
constexpr std::uint8_t kMavAutopilotInvalid = 8;
constexpr std::uint8_t kMavStateActive = 4;
constexpr std::uint8_t kModeFlagCustomModeEnabled = 1;
constexpr std::uint8_t kModeFlagSafetyArmed = 128;
constexpr std::uint8_t kMavFrameLocalNed = 1;
constexpr std::uint8_t kMavResultAccepted = 0;
constexpr std::uint8_t kMavResultInProgress = 5;
constexpr std::uint8_t kCameraTrackingStatusActive = 1;
constexpr std::uint16_t kCmdNavLand = 21;
constexpr std::uint16_t kCmdNavTakeoff = 22;
constexpr std::uint16_t kCmdDoSetMode = 176;
constexpr std::uint16_t kCmdComponentArmDisarm = 400;
constexpr std::uint16_t kCmdSetMessageInterval = 511;
// POSITION_TARGET_TYPEMASK: a set bit means "ignore". Velocity only: position (1, 2, 4) and
// acceleration (64, 128, 256) ignored; then either yaw used and yaw rate ignored (2048), or yaw
// ignored (1024) and a yaw rate of 0 used, which holds the heading (ArduPilot would otherwise
// turn the nose along the velocity).
constexpr std::uint16_t kTypeMaskVelocity = 1 | 2 | 4 | 64 | 128 | 256;
constexpr std::uint16_t kTypeMaskYawIgnore = 1024, kTypeMaskYawRateIgnore = 2048;

constexpr std::uint8_t kMavLandedStateOnGround = 1;
constexpr double kInAirHeightM = 0.5;  // armed and higher than this above home: in the air
constexpr double kModeGraceS = 1.0;    // heartbeats this soon after a mode change may predate it
constexpr int kConnectHeartbeats = 3;  // heartbeats watched by connect() for their gaps
constexpr double kHeartbeatGapFactor = 1.5;

// PX4's custom mode: main mode in bits 16-23, sub mode in bits 24-31 (px4_custom_mode.h).
constexpr std::uint8_t kPx4Auto = 4, kPx4Offboard = 6;
constexpr std::uint8_t kPx4AutoTakeoff = 2, kPx4AutoLoiter = 3, kPx4AutoLand = 6;
// ArduPilot copter modes (ArduCopter/mode.h).
constexpr std::uint32_t kApGuided = 4, kApLoiter = 5, kApLand = 9;

struct ModeNumbers {
  std::uint32_t main = 0, sub = 0;
};

ModeNumbers mode_numbers(AutopilotFlavour flavour, FlightMode mode) {
  if (flavour == AutopilotFlavour::kPx4) {
    switch (mode) {
      case FlightMode::kVelocity: return {kPx4Offboard, 0};
      case FlightMode::kHold: return {kPx4Auto, kPx4AutoLoiter};
      case FlightMode::kLand: return {kPx4Auto, kPx4AutoLand};
      case FlightMode::kTakeoff: return {kPx4Auto, kPx4AutoTakeoff};
    }
  }
  switch (mode) {
    case FlightMode::kVelocity: return {kApGuided, 0};
    case FlightMode::kHold: return {kApLoiter, 0};
    case FlightMode::kLand: return {kApLand, 0};
    case FlightMode::kTakeoff: return {kApGuided, 0};
  }
  return {};
}

bool in_velocity_mode(AutopilotFlavour flavour, std::uint32_t custom_mode) {
  if (flavour == AutopilotFlavour::kPx4) return ((custom_mode >> 16) & 0xFF) == kPx4Offboard;
  return custom_mode == kApGuided;
}

const char* flavour_name(AutopilotFlavour flavour) {
  return flavour == AutopilotFlavour::kPx4 ? "PX4" : "ArduPilot";
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f s", s);
  return buf;
}

std::string range_problem(const char* field, double value, double lo, double hi) {
  if (value >= lo && value <= hi) return "";
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s must be from %g to %g (is %g)", field, lo, hi, value);
  return buf;
}

std::string positive_problem(const char* field, double value) {
  if (value > 0 && std::isfinite(value)) return "";
  return std::string(field) + " must be a positive number of seconds";
}

std::int32_t deg_e7(double deg) {
  const double v = std::round(deg * 1e7);
  return static_cast<std::int32_t>(std::clamp(v, -2147483648.0, 2147483647.0));
}

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

mavlink::CommandLong set_mode_command(AutopilotFlavour flavour, FlightMode mode) {
  const ModeNumbers n = mode_numbers(flavour, mode);
  return {.command = kCmdDoSetMode,
          .param1 = kModeFlagCustomModeEnabled,
          .param2 = static_cast<float>(n.main),
          .param3 = static_cast<float>(n.sub)};
}

std::uint32_t custom_mode_of(AutopilotFlavour flavour, FlightMode mode) {
  const ModeNumbers n = mode_numbers(flavour, mode);
  if (flavour == AutopilotFlavour::kPx4) return n.main << 16 | n.sub << 24;
  return n.main;
}

std::string mode_name(AutopilotFlavour flavour, std::uint32_t custom_mode) {
  if (flavour == AutopilotFlavour::kPx4) {
    const std::uint32_t main = (custom_mode >> 16) & 0xFF, sub = (custom_mode >> 24) & 0xFF;
    static const char* kMain[] = {"", "MANUAL", "ALTCTL", "POSCTL", "AUTO",
                                  "ACRO", "OFFBOARD", "STABILIZED", "RATTITUDE"};
    static const char* kAuto[] = {"", "READY", "TAKEOFF", "LOITER", "MISSION", "RTL", "LAND"};
    if (main == kPx4Auto && sub >= 1 && sub <= 6) return std::string("AUTO.") + kAuto[sub];
    if (main >= 1 && main <= 8 && (main != kPx4Auto || sub == 0)) return kMain[main];
  } else {
    switch (custom_mode) {
      case 0: return "STABILIZE";
      case 2: return "ALT_HOLD";
      case 3: return "AUTO";
      case kApGuided: return "GUIDED";
      case kApLoiter: return "LOITER";
      case 6: return "RTL";
      case kApLand: return "LAND";
      case 16: return "POSHOLD";
      case 17: return "BRAKE";
      default: break;
    }
  }
  return "custom mode " + std::to_string(custom_mode);
}

std::string mav_result_name(std::uint8_t result) {
  static const char* kNames[] = {"ACCEPTED", "TEMPORARILY_REJECTED", "DENIED", "UNSUPPORTED",
                                 "FAILED", "IN_PROGRESS", "CANCELLED", "COMMAND_LONG_ONLY",
                                 "COMMAND_INT_ONLY", "COMMAND_UNSUPPORTED_MAV_FRAME"};
  const std::string name = result < std::size(kNames) ? kNames[result] : "unknown";
  return "MAV_RESULT_" + name + " (" + std::to_string(result) + ")";
}

std::string MavlinkVehicleOptions::validate() const {
  if (const mavlink::EndpointParse p = mavlink::parse_endpoint(endpoint); !p.ok()) {
    return "endpoint: " + p.error;
  }
  for (const std::string& problem : {
           range_problem("sysid", sysid, 1, 255),
           range_problem("compid", compid, 1, 255),
           range_problem("target_sysid", target_sysid, 0, 255),
           range_problem("target_compid", target_compid, 0, 255),
           range_problem("heartbeat_rate_hz", heartbeat_rate_hz, 2, 50),
           range_problem("setpoint_rate_hz", setpoint_rate_hz, 10, 100),
           range_problem("telemetry_rate_hz", telemetry_rate_hz, 1, 200),
           range_problem("autopilot_heartbeat_rate_hz", autopilot_heartbeat_rate_hz, 0, 50),
           range_problem("landed_state_rate_hz", landed_state_rate_hz, 0, 50),
           positive_problem("link_timeout_s", link_timeout_s),
           positive_problem("connect_timeout_s", connect_timeout_s),
           positive_problem("command_timeout_s", command_timeout_s),
           range_problem("command_retries", command_retries, 0, 10),
           range_problem("offboard_warmup_s", offboard_warmup_s, 0, 10),
       }) {
    if (!problem.empty()) return problem;
  }
  return "";
}

mavlink::CameraTrackingGeoStatus tracking_geo_status(const TrackedTarget& target) {
  const Mat3& P = target.P_world;
  // Larger eigenvalue of the symmetric 2x2 [a b; b c]: (a + c)/2 + sqrt(((a - c)/2)^2 + b^2).
  const double a = P(0, 0), c = P(1, 1), b = 0.5 * (P(0, 1) + P(1, 0));
  const double h_var = 0.5 * (a + c) + std::hypot(0.5 * (a - c), b);
  const Eigen::SelfAdjointEigenSolver<Mat3> velocity(
      0.5 * (target.P_v_world + target.P_v_world.transpose()), Eigen::EigenvaluesOnly);
  const double v_var = velocity.eigenvalues().maxCoeff();  // ascending order; max for NaN safety
  const Vec3 v_ned = ned_from_enu(target.v_world);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  return {.tracking_status = kCameraTrackingStatusActive,
          .lat = deg_e7(target.position.lat_deg),
          .lon = deg_e7(target.position.lon_deg),
          .alt = static_cast<float>(target.position.alt_m),
          .h_acc = static_cast<float>(std::sqrt(std::max(0.0, h_var))),
          .v_acc = static_cast<float>(std::sqrt(std::max(0.0, P(2, 2)))),
          .vel_n = static_cast<float>(v_ned.x()),
          .vel_e = static_cast<float>(v_ned.y()),
          .vel_d = static_cast<float>(v_ned.z()),
          .vel_acc = static_cast<float>(std::sqrt(std::max(0.0, v_var))),
          .dist = static_cast<float>(target.distance_m),
          .hdg = nan,
          .hdg_acc = nan,
          .camera_device_id = 0};
}

MavlinkVehicle::Opened MavlinkVehicle::open(const MavlinkVehicleOptions& options) {
  if (std::string problem = options.validate(); !problem.empty()) return {nullptr, problem};
  const mavlink::EndpointParse p = mavlink::parse_endpoint(options.endpoint);
  std::string error;
  std::optional<mavlink::UdpLink> udp = mavlink::UdpLink::open(p.endpoint, &error);
  if (!udp) return {nullptr, error};
  mavlink::Link link(std::move(*udp), static_cast<std::uint8_t>(options.sysid),
                     static_cast<std::uint8_t>(options.compid));
  return {std::unique_ptr<MavlinkVehicle>(new MavlinkVehicle(options, std::move(link))), ""};
}

MavlinkVehicle::MavlinkVehicle(const MavlinkVehicleOptions& options, mavlink::Link link)
    : options_(options), link_(std::move(link)), epoch_ns_(steady_ns()) {}

double MavlinkVehicle::now() const { return static_cast<double>(steady_ns() - epoch_ns_) * 1e-9; }

VehicleState MavlinkVehicle::state() const {
  VehicleState s;
  s.time_s = local_time_s_;
  if (local_) {
    Vec3 p_ned(local_->x, local_->y, local_->z);
    if (home_) p_ned -= Vec3(home_->x, home_->y, home_->z);  // the world origin is home
    s.p_world = enu_from_ned(p_ned);
    s.v_world = enu_from_ned(Vec3(local_->vx, local_->vy, local_->vz));
  }
  if (q_ned_frd_) s.q_world_body = q_enu_flu_from_ned_frd(*q_ned_frd_);
  s.armed = status_.seen && (status_.base_mode & kModeFlagSafetyArmed) != 0;
  s.in_air = s.armed && s.p_world.z() > kInAirHeightM;
  // On the ground by the autopilot's land detector if it reports one, else by its disarming.
  if (landed_state_ && *landed_state_ == kMavLandedStateOnGround) {
    s.landed = Landed::kOnGround;
  } else if (status_.seen && !s.armed) {
    s.landed = Landed::kDisarmed;
  }
  if (home_) s.home = Geodetic{home_->latitude * 1e-7, home_->longitude * 1e-7, home_->altitude * 1e-3};
  s.valid = local_.has_value() && q_ned_frd_.has_value();
  return s;
}

// --- the pass ------------------------------------------------------------------------------------

void MavlinkVehicle::pass(double deadline_s) {
  const double t = now();
  double due = std::min(deadline_s, next_heartbeat_s_);
  if (streaming_) due = std::min(due, next_setpoint_s_);
  if (link_ok_ && connected_) due = std::min(due, last_heartbeat_s_ + options_.link_timeout_s);
  if (failsafe_) due = std::min(due, next_failsafe_s_);
  const std::vector<mavlink::Frame> frames = link_.receive(std::max(0.0, due - t));
  const double t_read = now();
  for (const mavlink::Frame& f : frames) handle(f, t_read);
  service(now());
}

bool MavlinkVehicle::run_until(double t_s) {
  pass(t_s);  // at least once: wait_until(now()) still reads what is queued
  while (now() < t_s) pass(t_s);
  return link_ok_;
}

bool MavlinkVehicle::wait_until(double t_s) { return run_until(t_s); }

void MavlinkVehicle::service(double t) {
  // The heartbeat first: no setpoint leaves once the link is known lost.
  if (link_ok_ && connected_ && t - last_heartbeat_s_ >= options_.link_timeout_s) lose_link(t);
  const auto reschedule = [t](double& next, double period) {
    next += period;  // keeps the average rate exact
    if (next <= t) next = t + period;  // after a stall: no burst
  };
  if (t >= next_heartbeat_s_) {
    send_heartbeat();
    reschedule(next_heartbeat_s_, 1.0 / options_.heartbeat_rate_hz);
  }
  if (streaming_ && t >= next_setpoint_s_) {
    send_setpoint(t);
    reschedule(next_setpoint_s_, 1.0 / options_.setpoint_rate_hz);
  }
  if (failsafe_ && t >= next_failsafe_s_) {
    if (failsafe_tries_left_ > 0) {
      --failsafe_tries_left_;
      failsafe_->confirmation = static_cast<std::uint8_t>(failsafe_->confirmation + 1);
      link_.send(*failsafe_);
      ++stats_.commands_sent;
      next_failsafe_s_ += options_.command_timeout_s;
    } else {
      failsafe_.reset();  // sent 1 + command_retries times; nothing more to do
    }
  }
}

void MavlinkVehicle::lose_link(double t) {
  link_ok_ = false;
  streaming_ = false;
  velocity_mode_ = false;
  ++stats_.link_losses;
  stats_.link_lost_at_s = t;
  // Best effort: the link may be dead. Sent now, then retransmitted from service().
  mavlink::CommandLong cmd = failsafe_command(options_.failsafe);
  cmd.confirmation = 0;
  link_.send(cmd);
  ++stats_.commands_sent;
  failsafe_ = cmd;
  failsafe_tries_left_ = options_.command_retries;
  next_failsafe_s_ = t + options_.command_timeout_s;
  stats_.failsafe_sent_at_s = t;
  stats_.failsafe_acknowledged = false;
}

void MavlinkVehicle::handle(const mavlink::Frame& frame, double t) {
  const std::uint8_t sysid = frame.header.sysid, compid = frame.header.compid;
  if (sysid == link_.sysid() && compid == link_.compid()) {  // our own, echoed
    ++stats_.frames_ignored;
    return;
  }
  if (!have_target_) {
    const auto hb = mavlink::decode<mavlink::Heartbeat>(frame);
    const bool wanted = hb && hb->autopilot != kMavAutopilotInvalid &&
                        (options_.target_sysid == 0 || options_.target_sysid == sysid) &&
                        (options_.target_compid == 0 || options_.target_compid == compid);
    if (!wanted) {
      ++stats_.frames_ignored;
      return;
    }
    have_target_ = true;
    status_.sysid = sysid;
    status_.compid = compid;
  }
  if (sysid != status_.sysid || compid != status_.compid) {
    ++stats_.frames_ignored;
    return;
  }
  switch (frame.msgid) {
    case mavlink::Heartbeat::kId: {
      const auto hb = *mavlink::decode<mavlink::Heartbeat>(frame);
      status_.seen = true;
      status_.type = hb.type;
      status_.autopilot = hb.autopilot;
      status_.base_mode = hb.base_mode;
      status_.system_status = hb.system_status;
      status_.custom_mode = hb.custom_mode;
      last_heartbeat_s_ = t;
      stats_.last_heartbeat_s = t;
      ++stats_.heartbeats_received;
      link_ok_ = true;
      if (recording_heartbeats_) heartbeat_times_.push_back(t);
      if (velocity_mode_ && t - velocity_mode_since_s_ > kModeGraceS &&
          !in_velocity_mode(options_.autopilot, hb.custom_mode)) {
        // Someone else (a pilot, the autopilot's own failsafe) took the vehicle out of velocity
        // control: flyloc stops commanding and does not take it back (set_velocity refuses).
        velocity_mode_ = false;
        streaming_ = false;
        stats_.velocity_mode_left = true;
      }
      break;
    }
    case mavlink::CommandAck::kId: {
      const auto ack = *mavlink::decode<mavlink::CommandAck>(frame);
      ++stats_.acks_received;
      // The extension fields name the commander when set; an answer to someone else is not ours.
      if ((ack.target_system != 0 && ack.target_system != link_.sysid()) ||
          (ack.target_component != 0 && ack.target_component != link_.compid())) {
        break;
      }
      if (pending_ && ack.command == pending_->command) pending_->result = ack.result;
      if (failsafe_ && ack.command == failsafe_->command && ack.result != kMavResultInProgress) {
        stats_.failsafe_acknowledged = ack.result == kMavResultAccepted;
        failsafe_.reset();
      }
      break;
    }
    case mavlink::LocalPositionNed::kId:
      local_ = *mavlink::decode<mavlink::LocalPositionNed>(frame);
      local_time_s_ = t;
      break;
    case mavlink::GlobalPositionInt::kId:
      global_ = *mavlink::decode<mavlink::GlobalPositionInt>(frame);
      break;
    case mavlink::AttitudeQuaternion::kId: {
      const auto m = *mavlink::decode<mavlink::AttitudeQuaternion>(frame);
      const Quat q(m.q1, m.q2, m.q3, m.q4);
      if (std::isfinite(q.norm()) && q.norm() > 0.5) {  // not a garbage quaternion
        q_ned_frd_ = q.normalized();
        have_attitude_quaternion_ = true;
      }
      break;
    }
    case mavlink::Attitude::kId: {
      if (have_attitude_quaternion_) break;  // the quaternion is preferred when both come
      const auto m = *mavlink::decode<mavlink::Attitude>(frame);
      if (std::isfinite(m.roll) && std::isfinite(m.pitch) && std::isfinite(m.yaw)) {
        q_ned_frd_ = q_ned_frd_from_euler(m.roll, m.pitch, m.yaw);
      }
      break;
    }
    case mavlink::HomePosition::kId:
      home_ = *mavlink::decode<mavlink::HomePosition>(frame);
      break;
    case mavlink::ExtendedSysState::kId:
      landed_state_ = mavlink::decode<mavlink::ExtendedSysState>(frame)->landed_state;
      break;
    default:
      break;
  }
}

void MavlinkVehicle::send_heartbeat() {
  link_.send(mavlink::Heartbeat{.type = kMavTypeOnboardController,
                                .autopilot = kMavAutopilotInvalid,
                                .base_mode = 0,
                                .custom_mode = 0,
                                .system_status = kMavStateActive,
                                .mavlink_version = 3});
  ++stats_.heartbeats_sent;
}

void MavlinkVehicle::send_setpoint(double t) {
  setpoint_.time_boot_ms = static_cast<std::uint32_t>(static_cast<std::int64_t>(t * 1e3));
  setpoint_.target_system = status_.sysid;
  setpoint_.target_component = status_.compid;
  link_.send(setpoint_);
  ++stats_.setpoints_sent;
}

// --- commands ------------------------------------------------------------------------------------

std::optional<CommandResult> MavlinkVehicle::unavailable(const std::string& what) const {
  if (!connected_ && !connecting_) {
    // Without connect() no heartbeat loss is watched: nothing may fly.
    return CommandResult{CommandStatus::kLinkLost,
                         what + ": not connected (connect() first); nothing was sent"};
  }
  if (!link_ok_) {
    return CommandResult{
        CommandStatus::kLinkLost,
        what + ": the vehicle's heartbeat stopped" +
            (stats_.link_lost_at_s ? " at t = " + seconds_text(*stats_.link_lost_at_s) : "") +
            "; nothing was sent"};
  }
  return std::nullopt;
}

CommandResult MavlinkVehicle::command(const std::string& what, mavlink::CommandLong cmd) {
  if (auto r = unavailable(what)) return *r;
  cmd.target_system = status_.sysid;
  cmd.target_component = status_.compid;
  const int tries = options_.command_retries + 1;
  const double timeout = options_.command_timeout_s;
  const double start = now(), end = start + tries * timeout;
  pending_ = PendingAck{cmd.command, std::nullopt};
  int sent = 0;
  bool in_progress = false;
  // Bounded by `end`: every pass returns at its deadline at the latest.
  for (;;) {
    const double t = now();
    if (!in_progress && sent < tries && t >= start + sent * timeout) {
      cmd.confirmation = static_cast<std::uint8_t>(sent);  // 0, then +1 per retransmission
      link_.send(cmd);
      ++stats_.commands_sent;
      ++sent;
    }
    if (t >= end) break;
    pass(in_progress ? end : std::min(end, start + sent * timeout));
    if (!link_ok_) {
      pending_.reset();
      return {CommandStatus::kLinkLost,
              what + ": the vehicle's heartbeat stopped while waiting for its COMMAND_ACK"};
    }
    if (pending_->result) {
      const std::uint8_t r = *pending_->result;
      pending_->result.reset();
      if (r == kMavResultInProgress) {  // an answer will follow: no more retransmissions
        in_progress = true;
        continue;
      }
      pending_.reset();
      if (r == kMavResultAccepted) return {CommandStatus::kAccepted, what + ": accepted"};
      return {CommandStatus::kRejected, what + ": the autopilot answered " + mav_result_name(r)};
    }
  }
  pending_.reset();
  if (in_progress) {
    return {CommandStatus::kTimeout,
            what + ": still in progress (MAV_RESULT_IN_PROGRESS) after " + seconds_text(end - start)};
  }
  return {CommandStatus::kTimeout,
          what + ": no COMMAND_ACK from system " + std::to_string(status_.sysid) + " component " +
              std::to_string(status_.compid) + " after " + std::to_string(tries) + " tries, " +
              seconds_text(timeout) + " each"};
}

CommandResult MavlinkVehicle::set_mode(const std::string& what, FlightMode mode) {
  return command(what, set_mode_command(options_.autopilot, mode));
}

mavlink::CommandLong MavlinkVehicle::land_command() const {
  // PX4 reads NaN latitude/longitude/yaw as "here, as now"; ArduPilot reads 0 so.
  const float here = options_.autopilot == AutopilotFlavour::kPx4
                         ? std::numeric_limits<float>::quiet_NaN()
                         : 0.0f;
  return {.command = kCmdNavLand, .param4 = here, .param5 = here, .param6 = here, .param7 = 0};
}

mavlink::CommandLong MavlinkVehicle::failsafe_command(Failsafe failsafe) const {
  mavlink::CommandLong cmd = failsafe == Failsafe::kHold
                                 ? set_mode_command(options_.autopilot, FlightMode::kHold)
                                 : land_command();
  cmd.target_system = status_.sysid;
  cmd.target_component = status_.compid;
  return cmd;
}

CommandResult MavlinkVehicle::stop_streaming_and(const std::string& what,
                                                 const mavlink::CommandLong& cmd) {
  streaming_ = false;
  velocity_mode_ = false;
  return command(what, cmd);
}

CommandResult MavlinkVehicle::connect() {
  const std::string where = options_.endpoint;
  if (connected_ && link_ok_) return {CommandStatus::kAccepted, "connect: already connected"};
  connected_ = false;
  connecting_ = true;  // its own commands may go out
  struct Done {
    bool& flag;
    ~Done() { flag = false; }
  } done{connecting_};
  const double deadline = now() + options_.connect_timeout_s;
  while (!have_target_ && now() < deadline) pass(deadline);
  if (!have_target_) {
    return {CommandStatus::kTimeout,
            "connect: no autopilot heartbeat on " + where + " within " +
                seconds_text(options_.connect_timeout_s) + " (" +
                std::to_string(link_.udp().stats().datagrams_received) + " datagrams received)"};
  }
  std::string notes;
  struct Interval {
    std::uint32_t id;
    const char* name;
    double rate_hz;
  };
  std::vector<Interval> intervals;
  if (options_.autopilot_heartbeat_rate_hz > 0) {
    intervals.push_back({mavlink::Heartbeat::kId, "HEARTBEAT", options_.autopilot_heartbeat_rate_hz});
  }
  for (const Interval& i : {Interval{mavlink::LocalPositionNed::kId, "LOCAL_POSITION_NED", 0},
                            Interval{mavlink::GlobalPositionInt::kId, "GLOBAL_POSITION_INT", 0},
                            Interval{mavlink::AttitudeQuaternion::kId, "ATTITUDE_QUATERNION", 0}}) {
    intervals.push_back({i.id, i.name, options_.telemetry_rate_hz});
  }
  intervals.push_back({mavlink::HomePosition::kId, "HOME_POSITION", 1.0});
  if (options_.landed_state_rate_hz > 0) {
    intervals.push_back({mavlink::ExtendedSysState::kId, "EXTENDED_SYS_STATE", options_.landed_state_rate_hz});
  }
  for (const Interval& i : intervals) {
    const CommandResult r =
        command(std::string("SET_MESSAGE_INTERVAL ") + i.name,
                {.command = kCmdSetMessageInterval,
                 .param1 = static_cast<float>(i.id),
                 .param2 = static_cast<float>(1e6 / i.rate_hz)});  // microseconds
    if (r.status == CommandStatus::kLinkLost) return {r.status, "connect: " + r.message};
    if (!r.ok()) notes += "; " + r.message;
  }
  // A usable state, and the autopilot's heartbeat gaps to hold link_timeout_s against.
  heartbeat_times_.clear();
  recording_heartbeats_ = true;
  const double deadline2 = now() + options_.connect_timeout_s;
  while (now() < deadline2 &&
         (!state().valid || heartbeat_times_.size() < static_cast<std::size_t>(kConnectHeartbeats))) {
    pass(deadline2);
  }
  recording_heartbeats_ = false;
  const VehicleState s = state();
  if (!s.valid) {
    return {CommandStatus::kTimeout,
            std::string("connect: no ") + (local_ ? "attitude (ATTITUDE_QUATERNION or ATTITUDE)"
                                                  : "LOCAL_POSITION_NED") +
                " from the autopilot within " + seconds_text(options_.connect_timeout_s) + notes};
  }
  double gap = 0;
  for (std::size_t i = 1; i < heartbeat_times_.size(); ++i) {
    gap = std::max(gap, heartbeat_times_[i] - heartbeat_times_[i - 1]);
  }
  if (heartbeat_times_.size() < static_cast<std::size_t>(kConnectHeartbeats)) {
    gap = std::max(gap, options_.connect_timeout_s);  // a rate too slow to measure
  }
  if (options_.link_timeout_s < kHeartbeatGapFactor * gap) {
    return {CommandStatus::kRejected,
            "connect: the autopilot's heartbeats came up to " + seconds_text(gap) +
                " apart, and link_timeout_s (" + seconds_text(options_.link_timeout_s) +
                ") must be at least 1.5 times that, or the link would be declared lost between "
                "heartbeats; raise link_timeout_s or the autopilot's heartbeat rate" + notes};
  }
  connected_ = true;
  return {CommandStatus::kAccepted,
          "connect: " + std::string(flavour_name(options_.autopilot)) + " system " +
              std::to_string(status_.sysid) + " component " + std::to_string(status_.compid) +
              " on " + where + ", heartbeats up to " + seconds_text(gap) + " apart" + notes};
}

CommandResult MavlinkVehicle::arm() {
  return command("arm", {.command = kCmdComponentArmDisarm, .param1 = 1});
}

CommandResult MavlinkVehicle::takeoff(double altitude_m) {
  if (!(altitude_m > 0) || !std::isfinite(altitude_m)) {
    return {CommandStatus::kRejected, "takeoff: altitude_m must be a positive number of metres"};
  }
  if (auto r = unavailable("takeoff")) return *r;
  streaming_ = false;
  velocity_mode_ = false;
  if (options_.autopilot == AutopilotFlavour::kArduPilot) {
    const CommandResult guided = set_mode("takeoff: GUIDED", FlightMode::kTakeoff);
    if (!guided.ok()) return guided;
    return command("takeoff", {.command = kCmdNavTakeoff,
                               .param7 = static_cast<float>(altitude_m)});  // m above home
  }
  // PX4: param7 is AMSL, in the datum of the autopilot's own altitudes.
  std::optional<double> home_amsl_m;
  if (home_) {
    home_amsl_m = home_->altitude * 1e-3;
  } else if (global_) {
    home_amsl_m = (global_->alt - global_->relative_alt) * 1e-3;
  }
  if (!home_amsl_m) {
    return {CommandStatus::kRejected,
            "takeoff: the home altitude is not known yet (no HOME_POSITION or GLOBAL_POSITION_INT)"};
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  return command("takeoff", {.command = kCmdNavTakeoff,
                             .param1 = nan, .param2 = nan, .param3 = nan, .param4 = nan,
                             .param5 = nan, .param6 = nan,
                             .param7 = static_cast<float>(*home_amsl_m + altitude_m)});
}

CommandResult MavlinkVehicle::set_velocity(const VelocitySetpoint& setpoint) {
  if (auto r = unavailable("set_velocity")) return *r;
  if (!setpoint.v_world.allFinite() || (setpoint.yaw_rad && !std::isfinite(*setpoint.yaw_rad))) {
    return {CommandStatus::kRejected, "set_velocity: the setpoint is not finite"};
  }
  if (stats_.velocity_mode_left) {
    return {CommandStatus::kRejected,
            "set_velocity: the autopilot left " +
                mode_name(options_.autopilot, custom_mode_of(options_.autopilot, FlightMode::kVelocity)) +
                " on its own (now " + mode_name(options_.autopilot, status_.custom_mode) +
                "); flyloc does not take control back"};
  }
  const Vec3 v_ned = ned_from_enu(setpoint.v_world);
  setpoint_ = {.coordinate_frame = kMavFrameLocalNed,
               .type_mask = static_cast<std::uint16_t>(
                   kTypeMaskVelocity | (setpoint.yaw_rad ? kTypeMaskYawRateIgnore : kTypeMaskYawIgnore)),
               .vx = static_cast<float>(v_ned.x()),
               .vy = static_cast<float>(v_ned.y()),
               .vz = static_cast<float>(v_ned.z()),
               .yaw = static_cast<float>(setpoint.yaw_rad ? yaw_ned_from_enu(*setpoint.yaw_rad) : 0.0),
               .yaw_rate = 0};
  const double t = now();
  const bool was_streaming = streaming_;
  streaming_ = true;
  send_setpoint(t);  // the change takes effect now, not at the next period
  next_setpoint_s_ = t + 1.0 / options_.setpoint_rate_hz;
  const std::string mode =
      mode_name(options_.autopilot, custom_mode_of(options_.autopilot, FlightMode::kVelocity));
  if (velocity_mode_) return {CommandStatus::kAccepted, "set_velocity: " + mode + ", setpoint updated"};
  if (options_.autopilot == AutopilotFlavour::kPx4 && !was_streaming) {
    // PX4 switches to OFFBOARD only while setpoints stream.
    if (!run_until(t + options_.offboard_warmup_s)) {
      return {CommandStatus::kLinkLost,
              "set_velocity: the vehicle's heartbeat stopped while setpoints warmed up for " + mode};
    }
  }
  const CommandResult r = set_mode("set_velocity: " + mode, FlightMode::kVelocity);
  if (!r.ok()) {
    streaming_ = false;
    return r;
  }
  velocity_mode_ = true;
  velocity_mode_since_s_ = now();
  return r;
}

CommandResult MavlinkVehicle::hold() {
  return stop_streaming_and("hold", set_mode_command(options_.autopilot, FlightMode::kHold));
}

CommandResult MavlinkVehicle::land() { return stop_streaming_and("land", land_command()); }

CommandResult MavlinkVehicle::stop(Failsafe failsafe) {
  if (!connected_) return *unavailable("stop");
  if (!link_ok_) {
    // Nothing is sent: the heartbeat-loss failsafe went out when the link was lost.
    return {CommandStatus::kLinkLost,
            std::string("stop: the vehicle's heartbeat stopped; its failsafe (") +
                (options_.failsafe == Failsafe::kHold ? "hold" : "land") + ") was sent" +
                (stats_.failsafe_sent_at_s ? " at t = " + seconds_text(*stats_.failsafe_sent_at_s)
                                           : "") +
                (stats_.failsafe_acknowledged ? " and accepted" : ", unconfirmed")};
  }
  return failsafe == Failsafe::kHold ? hold() : land();
}

bool MavlinkVehicle::send_tracking_status(const TrackedTarget& target) {
  if (!connected_ || !link_ok_) return false;
  return link_.send(tracking_geo_status(target));
}

}  // namespace flyloc::vehicle
