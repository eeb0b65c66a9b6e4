#include "flyloc/flightlog/telemetry.hpp"

#include <algorithm>
#include <fmt/format.h>

#include "flyloc/core/error.hpp"
#include "flyloc/geodesy/local_frame.hpp"
#include "flyloc/vehicle/ned_enu.hpp"

namespace flyloc::flightlog {
namespace {

const Quat& q_enu_ned() {
  static const Quat q(vehicle::R_enu_ned());
  return q;
}

const char* reference_name(GimbalReference r) {
  switch (r) {
    case GimbalReference::kEarth: return "gimbal (earth)";
    case GimbalReference::kEarthVehicleYaw: return "gimbal (vehicle yaw)";
    case GimbalReference::kBody: return "gimbal (body)";
  }
  return "gimbal";
}

std::vector<PositionSample> positions_of(const FlightLog& log, const LogPoseOptions& options,
                                         std::optional<Geodetic>& origin, std::string& kind) {
  const bool all_geodetic = std::all_of(log.positions.begin(), log.positions.end(),
                                        [](const LogPosition& p) { return p.geodetic.has_value(); });
  const bool all_local = std::all_of(log.positions.begin(), log.positions.end(),
                                     [](const LogPosition& p) { return p.local_ned.has_value(); });
  std::vector<PositionSample> out;
  out.reserve(log.positions.size());
  if (all_geodetic) {
    kind = "geodetic";
    origin = options.origin ? *options.origin : log.positions.front().geodetic.value();
    const LocalFrame frame(*origin);
    for (const LogPosition& p : log.positions) out.push_back({.time_s = p.time_s, .p_world = frame.to_enu(*p.geodetic)});
    return out;
  }
  if (!all_local) {
    throw InputError(log.source, 0, "", "its positions mix geodetic and local samples with neither "
                                        "kind in every sample: cannot put them in one frame");
  }
  kind = "local_ned";
  // Local NED about the log's own origin; shifted to the requested origin when both are known.
  Vec3 shift = Vec3::Zero();
  if (options.origin && log.local_origin) {
    shift = LocalFrame(*options.origin).to_enu(*log.local_origin);
    origin = options.origin;
  } else {
    origin = log.local_origin;  // may be empty: then the result has no geodetic output
  }
  for (const LogPosition& p : log.positions) {
    out.push_back({.time_s = p.time_s, .p_world = vehicle::enu_from_ned(*p.local_ned) + shift});
  }
  return out;
}

}  // namespace

std::optional<Quat> body_attitude_at(const std::vector<LogAttitude>& attitudes, double t) {
  if (attitudes.empty() || t < attitudes.front().time_s || t > attitudes.back().time_s) return std::nullopt;
  const auto after = std::upper_bound(attitudes.begin(), attitudes.end(), t,
                                      [](double v, const LogAttitude& a) { return v < a.time_s; });
  if (after == attitudes.end()) return attitudes.back().q_ned_frd;
  const auto before = std::prev(after);  // after != begin: t >= front
  const double u = (t - before->time_s) / (after->time_s - before->time_s);
  return before->q_ned_frd.slerp(u, after->q_ned_frd);
}

const char* gimbal_reference_name(GimbalReference r) { return reference_name(r); }

Mat3 R_frd_cam() {
  Mat3 R;  // columns: camera x = gimbal y (right), camera y = gimbal z (down), camera z = gimbal x
  R << 0, 0, 1,
       1, 0, 0,
       0, 1, 0;
  return R;
}

Quat camera_attitude_from_body(const Quat& q_ned_frd, const vehicle::CameraMount& mount) {
  const Quat q_enu_flu = vehicle::q_enu_flu_from_ned_frd(q_ned_frd);
  Quat q_world_body = q_enu_flu;
  if (mount.gimbal_stabilised) q_world_body = Quat(Eigen::AngleAxisd(vehicle::heading_rad(q_enu_flu), Vec3::UnitZ()));
  return (q_world_body * Quat(vehicle::R_body_cam(mount))).normalized();
}

Quat camera_attitude_from_gimbal(const LogGimbal& gimbal, const Quat& q_ned_frd_body) {
  Quat q_ned_gimbal = gimbal.q;
  if (gimbal.reference == GimbalReference::kEarthVehicleYaw) {
    // The body's heading, a rotation about NED's down (heading_rad's formula holds in any frame).
    q_ned_gimbal = Quat(Eigen::AngleAxisd(vehicle::heading_rad(q_ned_frd_body), Vec3::UnitZ())) * gimbal.q;
  }
  if (gimbal.reference == GimbalReference::kBody) q_ned_gimbal = q_ned_frd_body * gimbal.q;
  return (q_enu_ned() * q_ned_gimbal * Quat(R_frd_cam())).normalized();
}

TelemetryStreams telemetry_from_log(const FlightLog& log, const LogPoseOptions& options, LogPoseSummary* summary) {
  const std::string what = log.format.empty() ? "flight log" : log.format;
  if (log.positions.size() < 2) {
    throw InputError(log.source, 0, "", fmt::format("the {} has {} position sample(s): camera poses need "
                                                    "at least 2", what, log.positions.size()));
  }
  const bool gimbal = options.attitude == CameraAttitudeSource::kGimbal ||
                      (options.attitude == CameraAttitudeSource::kAuto && !log.gimbal.empty());
  if (gimbal && log.gimbal.empty()) {
    throw InputError(log.source, 0, "", fmt::format("the {} has no gimbal attitude: use the mount "
                                                    "(the body attitude and the camera's mounting)", what));
  }
  TelemetryStreams s;
  s.position_source = s.attitude_source = log.source;
  std::string position_kind;
  s.positions = positions_of(log, options, s.origin, position_kind);
  if (options.agl_from_relative_alt) {
    for (std::size_t i = 0; i < s.positions.size(); ++i) {
      const LogPosition& p = log.positions[i];
      if (!p.relative_alt_m) {
        throw InputError(log.source, 0, p.place.message,
                         fmt::format("position {} at {} s has no height above home for the camera's height "
                                     "above the ground", p.place.index, p.time_s));
      }
      s.positions[i].agl_m = *p.relative_alt_m;
    }
  }

  std::string attitude_kind = "mount";
  if (gimbal) {
    attitude_kind = reference_name(log.gimbal.front().reference);
    for (const LogGimbal& g : log.gimbal) {
      Quat body = Quat::Identity();
      if (g.reference != GimbalReference::kEarth) {
        const auto at = body_attitude_at(log.attitudes, g.time_s);
        if (!at) continue;  // the vehicle's heading is not known then
        body = *at;
      }
      s.attitudes.push_back({.time_s = g.time_s, .q_world_cam = camera_attitude_from_gimbal(g, body)});
    }
  } else {
    for (const LogAttitude& a : log.attitudes) {
      s.attitudes.push_back({.time_s = a.time_s, .q_world_cam = camera_attitude_from_body(a.q_ned_frd, options.mount)});
    }
  }
  if (s.attitudes.size() < 2) {
    throw InputError(log.source, 0, "", fmt::format(
        "the {} gives {} camera attitude(s) ({}): camera poses need at least 2{}", what, s.attitudes.size(),
        gimbal ? "from its gimbal samples" : "from its vehicle attitude",
        gimbal || !log.attitudes.empty() ? "" : " (the log has no attitude at all)"));
  }
  if (summary) {
    *summary = {.position_source = position_kind, .attitude_source = attitude_kind,
                .positions = static_cast<int>(s.positions.size()), .attitudes = static_cast<int>(s.attitudes.size())};
  }
  return s;
}

}  // namespace flyloc::flightlog
