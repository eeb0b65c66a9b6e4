// MAVLink telemetry as a live pose source: flightlog/live.hpp. Each message becomes a flight-log
// sample exactly as in a tlog (mavlink_samples.hpp), stamped by the receive clock.
#include "flyloc/flightlog/live.hpp"

#include <chrono>
#include <cmath>
#include <fmt/format.h>

#include "flyloc/core/error.hpp"
#include "flyloc/flightlog/flight_log.hpp"
#include "flyloc/geodesy/local_frame.hpp"
#include "flyloc/mavlink/messages.hpp"
#include "mavlink_samples.hpp"

namespace flyloc::flightlog {
namespace {

namespace mav = flyloc::mavlink;

// Our identity on the link: an onboard computer, as MavlinkVehicle (docs/mavlink.md).
constexpr std::uint8_t kOurSysid = 1, kOurCompid = 191, kTypeOnboardController = 18, kAutopilotInvalid = 8;

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

std::string MavlinkPoseOptions::validate() const {
  if (sysid && (*sysid < 1 || *sysid > 255)) return fmt::format("sysid must be from 1 to 255, not {}", *sysid);
  if (!(heartbeat_interval_s > 0 && heartbeat_interval_s <= 10)) return "heartbeat_interval_s must be in (0, 10] s";
  if (max_datagrams_per_poll < 1) return "max_datagrams_per_poll must be at least 1";
  return {};
}

MavlinkPoseSource::MavlinkPoseSource(MavlinkPoseOptions options) : options_(std::move(options)) {
  if (const std::string bad = options_.validate(); !bad.empty()) {
    const auto space = bad.find(' ');
    throw InputError("", 0, bad.substr(0, space), bad.substr(space + 1));
  }
  const mav::EndpointParse parsed = mav::parse_endpoint(options_.endpoint);
  if (!parsed.ok()) throw InputError("", 0, "endpoint", parsed.error);
  std::string error;
  udp_ = mav::UdpLink::open(parsed.endpoint, &error);
  if (!udp_) throw InputError(options_.endpoint, 0, "", error);
  gimbal_ = options_.poses.attitude == CameraAttitudeSource::kGimbal;
  log_.source = options_.endpoint;
  log_.format = "mavlink";
  log_.time_axis = LogTime::kUnix;
  next_heartbeat_s_ = now();
}

MavlinkPoseSource::~MavlinkPoseSource() = default;

double MavlinkPoseSource::now() const { return unix_now(); }

std::string MavlinkPoseSource::attitude_source() const {
  if (!gimbal_) return "mount";
  return log_.gimbal.empty() ? "gimbal" : gimbal_reference_name(log_.gimbal.front().reference);
}

void MavlinkPoseSource::heartbeat() {
  if (now() < next_heartbeat_s_) return;
  next_heartbeat_s_ = now() + options_.heartbeat_interval_s;
  if (!udp_->peer()) return;  // listening, nobody has sent yet
  const mav::Heartbeat hb{.type = kTypeOnboardController, .autopilot = kAutopilotInvalid};
  (void)udp_->send(mav::encode(hb, {.seq = seq_++, .sysid = kOurSysid, .compid = kOurCompid}));
}

PoseUpdate MavlinkPoseSource::poll(double timeout_s) {
  PoseUpdate out;
  heartbeat();
  // Each datagram stamped when it reached the socket (the kernel's stamp), else when it is read:
  // one per receive, so that a late read does not share a stamp with the next.
  for (int i = 0; i < options_.max_datagrams_per_poll; ++i) {
    std::vector<mav::Datagram> got = udp_->receive(i == 0 ? timeout_s : 0.0, 1);
    if (got.empty()) break;
    const double kernel_s = got.front().received_unix_s;
    const double stamp_s = std::isfinite(kernel_s) ? kernel_s : now();
    ++stats_.datagrams;
    for (const mav::Frame& f : parser_.push(got.front().bytes)) take(f, stamp_s, out);
  }
  camera_attitudes(out);
  heartbeat();
  return out;
}

void MavlinkPoseSource::take(const mav::Frame& frame, double stamp_s, PoseUpdate& out) {
  std::optional<detail::PoseMessage> m = detail::pose_message(frame);
  if (!m) return;
  const int sysid = frame.header.sysid, compid = frame.header.compid;
  const bool gimbal = detail::is_gimbal(*m);
  // The vehicle: the first system (and its component) that sends a position or an attitude.
  if (!gimbal && !compid_ && (!options_.sysid || *options_.sysid == sysid)) {
    sysid_ = sysid, compid_ = compid;
    stats_.sysid = sysid, stats_.compid = compid;
  }
  if (!sysid_ || sysid != *sysid_) return;
  if (gimbal) {
    if (!gimbal_compid_) gimbal_compid_ = compid;
    if (compid != *gimbal_compid_) return;
    // GIMBAL_DEVICE_ATTITUDE_STATUS wins over MOUNT_STATUS, as in a tlog.
    if (std::holds_alternative<mav::GimbalDeviceAttitudeStatus>(*m)) quaternions_gimbal_ = true;
    if (quaternions_gimbal_ && std::holds_alternative<mav::MountStatus>(*m)) return;
  } else {
    if (compid != *compid_) return;
    if (std::holds_alternative<mav::AttitudeQuaternion>(*m)) quaternions_ = true;
    if (quaternions_ && std::holds_alternative<mav::Attitude>(*m)) return;  // the quaternion wins
  }
  const auto index = static_cast<std::int64_t>(parser_.stats().frames);
  detail::Sample sample = detail::sample_of(*m, stamp_s, index, options_.mount_status_reference);
  const bool position = std::holds_alternative<LogPosition>(sample.value);
  if (!detail::add(log_, std::move(sample)) || !position) return;
  const LogPosition& p = log_.positions.back();
  if (!origin_) origin_ = options_.poses.origin ? *options_.poses.origin : *p.geodetic;
  PositionSample s{.time_s = p.time_s, .p_world = LocalFrame(*origin_).to_enu(*p.geodetic)};
  if (options_.poses.agl_from_relative_alt) s.agl_m = p.relative_alt_m;
  out.positions.push_back(s);
  ++stats_.positions;
}

void MavlinkPoseSource::camera_attitudes(PoseUpdate& out) {
  if (!gimbal_) {
    for (; attitudes_done_ < log_.attitudes.size(); ++attitudes_done_) {
      const LogAttitude& a = log_.attitudes[attitudes_done_];
      out.attitudes.push_back({.time_s = a.time_s, .q_world_cam = camera_attitude_from_body(a.q_ned_frd, options_.poses.mount)});
      ++stats_.attitudes;
    }
    return;
  }
  for (; gimbal_done_ < log_.gimbal.size(); ++gimbal_done_) {
    const LogGimbal& g = log_.gimbal[gimbal_done_];
    Quat body = Quat::Identity();
    if (g.reference != GimbalReference::kEarth) {
      const auto at = body_attitude_at(log_.attitudes, g.time_s);
      if (!at) {
        if (!log_.attitudes.empty() && g.time_s > log_.attitudes.back().time_s) break;  // wait for the next
        count_skip(log_, "gimbal_no_body");  // before the first body attitude
        continue;
      }
      body = *at;
    }
    out.attitudes.push_back({.time_s = g.time_s, .q_world_cam = camera_attitude_from_gimbal(g, body)});
    ++stats_.attitudes;
  }
  stats_.gimbal_waiting = static_cast<std::int64_t>(log_.gimbal.size() - gimbal_done_);
}

}  // namespace flyloc::flightlog
