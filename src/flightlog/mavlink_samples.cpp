#include "mavlink_samples.hpp"

#include <cmath>

#include "flyloc/flightlog/flight_log.hpp"
#include "flyloc/vehicle/ned_enu.hpp"

namespace flyloc::flightlog::detail {
namespace {

namespace mav = flyloc::mavlink;

// GIMBAL_DEVICE_FLAGS (common.xml).
constexpr std::uint16_t kGimbalYawLock = 16, kGimbalYawInVehicleFrame = 32, kGimbalYawInEarthFrame = 64;
constexpr double kCdegToRad = kPi / 18000.0;

bool finite_unit(const Quat& q) {
  const double norm = q.norm();
  return std::isfinite(norm) && norm > 0.5 && norm < 1.5;
}

GimbalReference device_reference(std::uint16_t flags) {
  if ((flags & kGimbalYawInEarthFrame) != 0) return GimbalReference::kEarth;
  if ((flags & kGimbalYawInVehicleFrame) != 0) return GimbalReference::kEarthVehicleYaw;
  // Neither (older gimbals): YAW_LOCK means earth frame, else vehicle frame.
  return (flags & kGimbalYawLock) != 0 ? GimbalReference::kEarth : GimbalReference::kEarthVehicleYaw;
}

template <class M>
std::optional<PoseMessage> as(const mav::Frame& frame) {
  if (auto m = mav::decode<M>(frame)) return PoseMessage(*m);
  return std::nullopt;
}

Sample skip(const char* why) { return {.value = std::monostate{}, .skipped = why}; }

}  // namespace

std::optional<PoseMessage> pose_message(const mav::Frame& frame) {
  switch (frame.msgid) {
    case mav::GlobalPositionInt::kId: return as<mav::GlobalPositionInt>(frame);
    case mav::Attitude::kId: return as<mav::Attitude>(frame);
    case mav::AttitudeQuaternion::kId: return as<mav::AttitudeQuaternion>(frame);
    case mav::GimbalDeviceAttitudeStatus::kId: return as<mav::GimbalDeviceAttitudeStatus>(frame);
    case mav::MountStatus::kId: return as<mav::MountStatus>(frame);
    default: return std::nullopt;
  }
}

bool is_attitude(const PoseMessage& m) {
  return std::holds_alternative<mav::Attitude>(m) || std::holds_alternative<mav::AttitudeQuaternion>(m);
}
bool is_gimbal(const PoseMessage& m) {
  return std::holds_alternative<mav::GimbalDeviceAttitudeStatus>(m) || std::holds_alternative<mav::MountStatus>(m);
}

std::uint32_t time_boot_ms(const PoseMessage& m) {
  return std::visit(
      [](const auto& msg) -> std::uint32_t {
        if constexpr (requires { msg.time_boot_ms; }) {
          return msg.time_boot_ms;
        } else {
          return 0;
        }
      },
      m);
}

Sample sample_of(const PoseMessage& m, double t_s, std::int64_t index, GimbalReference mount_status_reference) {
  if (const auto* g = std::get_if<mav::GlobalPositionInt>(&m)) {
    if (g->lat == 0 && g->lon == 0) return skip("no_fix");
    const Geodetic geo{.lat_deg = g->lat / 1e7, .lon_deg = g->lon / 1e7, .alt_m = g->alt / 1e3};
    if (!geodetic_problem(geo).field.empty()) return skip("bad_value");
    return {.value = LogPosition{.time_s = t_s,
                                 .geodetic = geo,
                                 .local_ned = std::nullopt,
                                 .relative_alt_m = g->relative_alt / 1e3,
                                 .place = {mav::GlobalPositionInt::kName, index}},
            .skipped = {}};
  }
  if (const auto* a = std::get_if<mav::Attitude>(&m)) {
    const Quat q = vehicle::q_ned_frd_from_euler(a->roll, a->pitch, a->yaw);
    if (!finite_unit(q)) return skip("bad_value");
    return {.value = LogAttitude{.time_s = t_s, .q_ned_frd = q, .place = {mav::Attitude::kName, index}}, .skipped = {}};
  }
  if (const auto* aq = std::get_if<mav::AttitudeQuaternion>(&m)) {
    const Quat q(aq->q1, aq->q2, aq->q3, aq->q4);
    if (!finite_unit(q)) return skip("bad_value");
    return {.value = LogAttitude{.time_s = t_s,
                                 .q_ned_frd = q.normalized(),
                                 .place = {mav::AttitudeQuaternion::kName, index}},
            .skipped = {}};
  }
  if (const auto* d = std::get_if<mav::GimbalDeviceAttitudeStatus>(&m)) {
    const Quat q(d->q[0], d->q[1], d->q[2], d->q[3]);
    const bool both_frames =
        (d->flags & kGimbalYawInEarthFrame) != 0 && (d->flags & kGimbalYawInVehicleFrame) != 0;  // not allowed
    if (!finite_unit(q) || both_frames) return skip("bad_value");
    return {.value = LogGimbal{.time_s = t_s,
                               .q = q.normalized(),
                               .reference = device_reference(d->flags),
                               .place = {mav::GimbalDeviceAttitudeStatus::kName, index}},
            .skipped = {}};
  }
  const auto& mount = std::get<mav::MountStatus>(m);
  // pointing_a pitch, _b roll, _c yaw, applied yaw, pitch, roll (ArduPilot's Euler order).
  return {.value = LogGimbal{.time_s = t_s,
                             .q = vehicle::q_ned_frd_from_euler(mount.pointing_b * kCdegToRad,
                                                                mount.pointing_a * kCdegToRad,
                                                                mount.pointing_c * kCdegToRad),
                             .reference = mount_status_reference,
                             .place = {mav::MountStatus::kName, index}},
          .skipped = {}};
}

bool add(FlightLog& log, Sample sample) {
  return std::visit(
      [&](auto&& s) {
        if constexpr (std::is_same_v<std::decay_t<decltype(s)>, std::monostate>) {
          count_skip(log, sample.skipped);
          return false;
        } else {
          return append(log, std::move(s));
        }
      },
      std::move(sample.value));
}

}  // namespace flyloc::flightlog::detail
