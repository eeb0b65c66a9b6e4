// The planner's pieces: options, manoeuvre setpoints, burst prediction, the advisor, the limits
// (docs/mission.md).
#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "flyloc/core/rotation.hpp"
#include "flyloc/estimation/crlb.hpp"
#include "flyloc/mission/mission.hpp"

namespace flyloc::mission {
namespace {

bool positive(double x) { return std::isfinite(x) && x > 0; }
bool non_negative(double x) { return std::isfinite(x) && x >= 0; }

// Level camera pose at `p`, the body yawed to `yaw` (no roll: the planner ignores the tilt).
Pose3 level_camera(const MissionOptions& o, const Vec3& p, double yaw) {
  vehicle::VehicleState s;
  s.p_world = p;
  s.q_world_body = Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ()));
  return vehicle::camera_pose(s, o.mount);
}

}  // namespace

std::string to_string(Pattern p) {
  switch (p) {
    case Pattern::kAccelerate: return "accelerate";
    case Pattern::kSine: return "sine";
    case Pattern::kConstant: return "constant";
  }
  return "?";
}

std::string Manoeuvre::name() const {
  return to_string(pattern) + (side == FlightSide::kRight ? "-right" : "-left");
}

std::string to_string(Phase p) {
  switch (p) {
    case Phase::kGround: return "ground";
    case Phase::kTakeoff: return "takeoff";
    case Phase::kStabilise: return "stabilise";
    case Phase::kRunup: return "runup";
    case Phase::kBurst: return "burst";
    case Phase::kReposition: return "reposition";
    case Phase::kLand: return "land";
    case Phase::kFailsafe: return "failsafe";
  }
  return "?";
}

std::string to_string(Outcome o) {
  switch (o) {
    case Outcome::kCompleted: return "completed";
    case Outcome::kFailsafe: return "failsafe";
    case Outcome::kAborted: return "aborted";
  }
  return "?";
}

std::string MissionOptions::validate() const {
  if (cycles < 1 || cycles > 100) return "cycles must be in 1..100";
  if (!positive(takeoff_altitude_m)) return "takeoff_altitude_m must be a positive number";
  if (burst_frames < 3 || burst_frames > 10000) return "burst_frames must be in 3..10000";
  if (!positive(frame_interval_s)) return "frame_interval_s must be a positive number";
  if (!positive(control_interval_s) || control_interval_s > frame_interval_s)
    return "control_interval_s must be positive and at most frame_interval_s";
  const double ratio = frame_interval_s / control_interval_s;
  if (std::abs(ratio - std::round(ratio)) > 1e-6)
    return "control_interval_s must divide frame_interval_s into a whole number of steps";
  if (!positive(pattern_speed_mps)) return "pattern_speed_mps must be a positive number";
  if (!positive(sine_period_s)) return "sine_period_s must be a positive number";
  if (!non_negative(constant_runup_s)) return "constant_runup_s must be >= 0";
  if (!positive(vehicle_tau_s)) return "vehicle_tau_s must be a positive number";
  if (!positive(stable_speed_mps)) return "stable_speed_mps must be a positive number";
  if (!non_negative(stable_time_s)) return "stable_time_s must be >= 0";
  if (!positive(stable_timeout_s)) return "stable_timeout_s must be a positive number";
  if (!positive(reposition_range_m)) return "reposition_range_m must be a positive number";
  if (!positive(reposition_speed_mps)) return "reposition_speed_mps must be a positive number";
  if (!positive(reposition_tolerance_m)) return "reposition_tolerance_m must be a positive number";
  if (!positive(reposition_timeout_s)) return "reposition_timeout_s must be a positive number";
  if (!positive(first_guess_range_m)) return "first_guess_range_m must be a positive number";
  if (!positive(limits.max_altitude_m)) return "limits.max_altitude_m must be a positive number";
  if (takeoff_altitude_m >= limits.max_altitude_m) return "takeoff_altitude_m must be below limits.max_altitude_m";
  if (!positive(limits.max_distance_m)) return "limits.max_distance_m must be a positive number";
  if (!limits.geofence_center.allFinite()) return "limits.geofence_center must be finite";
  if (!positive(limits.geofence_radius_m)) return "limits.geofence_radius_m must be a positive number";
  if (limits.geofence_center.norm() >= limits.geofence_radius_m)
    return "limits.geofence_radius_m must put the take-off point inside the geofence";
  if (!limits.geofence_polygons.empty()) {
    if (const std::string bad = fence_problem(limits.geofence_polygons); !bad.empty()) {
      return "limits.geofence_polygons: " + bad;
    }
  }
  if (!non_negative(limits.lookahead_s)) return "limits.lookahead_s must be >= 0";
  if (!non_negative(limits.breach_margin_m)) return "limits.breach_margin_m must be >= 0";
  if (!non_negative(failsafe_observe_s)) return "failsafe_observe_s must be >= 0";
  if (!positive(land_timeout_s)) return "land_timeout_s must be a positive number";
  if (!positive(pixel_sigma)) return "pixel_sigma must be a positive number";
  if (!positive(max_mission_time_s)) return "max_mission_time_s must be a positive number";
  return "";
}

std::vector<Manoeuvre> advisor_candidates() {
  std::vector<Manoeuvre> out;
  for (Pattern p : {Pattern::kAccelerate, Pattern::kSine, Pattern::kConstant}) {
    for (FlightSide s : {FlightSide::kLeft, FlightSide::kRight}) out.push_back({p, s});
  }
  return out;
}

Vec3 pattern_setpoint(const MissionOptions& o, Pattern p, double t, const Vec3& dir) {
  const double v = o.pattern_speed_mps;
  switch (p) {
    case Pattern::kAccelerate: return t >= 0 ? Vec3(v * dir) : Vec3::Zero();
    case Pattern::kConstant: return t >= -o.constant_runup_s ? Vec3(v * dir) : Vec3::Zero();
    case Pattern::kSine: {
      if (t < 0) return Vec3::Zero();
      // v_sp = s + tau ds/dt makes the first-order response follow s(t) = v/2 (1 - cos(w t)).
      const double w = 2 * kPi / o.sine_period_s;
      return (v / 2 * (1 - std::cos(w * t)) + o.vehicle_tau_s * v / 2 * w * std::sin(w * t)) * dir;
    }
  }
  return Vec3::Zero();
}

Vec3 across_line_of_sight(const Vec3& camera, const Vec3& target, FlightSide s) {
  Vec3 los = target - camera;
  los.z() = 0;
  if (los.norm() < 1e-9) los = Vec3::UnitY();
  los.normalize();
  const Vec3 left(-los.y(), los.x(), 0);
  return s == FlightSide::kRight ? Vec3(-left) : left;
}

namespace {

double yaw_toward(const Vec3& from, const Vec3& to) { return std::atan2(to.y() - from.y(), to.x() - from.x()); }

}  // namespace

std::vector<CameraSample> predict_burst(const MissionOptions& o, const Manoeuvre& m, const Vec3& start,
                                        double t_start, const TargetState& guess, int first_frame) {
  const double h = o.control_interval_s, tau = o.vehicle_tau_s;
  const int per_frame = static_cast<int>(std::lround(o.frame_interval_s / h));
  const Vec3 dir = across_line_of_sight(start, guess.position_at(t_start), m.side);
  const double t0 = m.pattern == Pattern::kConstant ? -o.constant_runup_s : 0.0;
  const int runup_steps = static_cast<int>(std::lround(-t0 / h));
  Vec3 p = start, v = Vec3::Zero();
  std::vector<CameraSample> out;
  const int steps = runup_steps + (o.burst_frames - 1) * per_frame;
  for (int i = 0; i <= steps; ++i) {
    const double t = t0 + i * h;  // since the first frame
    if (i >= runup_steps && (i - runup_steps) % per_frame == 0) {
      const double ta = t_start + t;
      const int k = (i - runup_steps) / per_frame;
      out.push_back({first_frame + k, ta, level_camera(o, p, yaw_toward(p, guess.position_at(ta))), std::nullopt});
    }
    // Exact first-order step under a constant setpoint (as SimVehicle integrates in calm air).
    const Vec3 sp = pattern_setpoint(o, m.pattern, t, dir);
    const double e = std::exp(-h / tau);
    p += sp * h + (v - sp) * tau * (1 - e);
    v = sp + (v - sp) * e;
  }
  return out;
}

std::vector<CandidateScore> score_candidates(const MissionOptions& o, const CameraModel& camera,
                                             const std::vector<Manoeuvre>& candidates, const Vec3& start,
                                             double t_start, const TargetState& guess,
                                             const std::vector<Observation>& past) {
  std::vector<CandidateScore> out;
  const int first_frame = 1 << 20;  // past the mission's frames; only distinct numbers matter
  for (const Manoeuvre& m : candidates) {
    std::vector<Observation> obs = past;
    const auto poses = predict_burst(o, m, start, t_start, guess, first_frame);
    for (const CameraSample& s : poses) {
      const auto pc = camera.project(s.T_world_cam.inverse() * guess.position_at(s.time_s));
      if (!pc || !camera.in_image(*pc)) continue;
      if (auto ob = make_observation(camera, s.T_world_cam, s.frame, s.time_s, *pc, o.pixel_sigma)) obs.push_back(*ob);
    }
    CandidateScore score{m};
    if (!poses.empty() && obs.size() >= 3) {
      TargetState at = guess;
      at.time_s = poses.back().time_s;
      at.position = guess.position_at(at.time_s);
      if (const auto bound = crlb(at, obs)) {
        const double tr = bound->topLeftCorner<3, 3>().trace();
        if (std::isfinite(tr) && tr > 0) score.position_trace_m2 = tr;
      }
    }
    out.push_back(score);
  }
  return out;
}

namespace {

// The point of the ring nearest q, improving on `best` (at distance best_d).
void nearest_on_ring(const std::vector<Vec2>& poly, const Vec2& q, Vec2& best, double& best_d) {
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2& a = poly[i];
    const Vec2 e = poly[(i + 1) % poly.size()] - a;
    const double t = std::clamp((q - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    const Vec2 c = a + t * e;
    if ((q - c).norm() < best_d) best = c, best_d = (q - c).norm();
  }
}

// The boundary point of the allowed region nearest q, for q outside it: the nearest point of
// every ring, outer or hole. (For q outside each polygon-minus-holes, the nearest point of that
// set lies on one of its rings, so the minimum over all rings is the region's nearest point even
// where polygons overlap.)
Vec2 nearest_on_fence(const std::vector<FencePolygon>& fence, const Vec2& q) {
  Vec2 best = fence.front().outer.front();
  double best_d = INFINITY;
  for (const FencePolygon& p : fence) {
    nearest_on_ring(p.outer, q, best, best_d);
    for (const auto& h : p.holes) nearest_on_ring(h, q, best, best_d);
  }
  return best;
}

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Whether segments ab and cd cross or touch.
bool segments_meet(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a), d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  const auto on = [](const Vec2& p, const Vec2& q, const Vec2& r) {  // r on segment pq, given collinear
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) && std::min(p.y(), q.y()) <= r.y() &&
           r.y() <= std::max(p.y(), q.y());
  };
  return (d1 == 0 && on(a, b, c)) || (d2 == 0 && on(a, b, d)) || (d3 == 0 && on(c, d, a)) || (d4 == 0 && on(c, d, b));
}

}  // namespace

bool inside_polygon(const std::vector<Vec2>& poly, const Vec2& q) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

std::string ring_problem(const std::vector<Vec2>& poly) {
  if (poly.size() < 3) return fmt::format("needs at least 3 vertices, not {}", poly.size());
  for (std::size_t i = 0; i < poly.size(); ++i) {
    if (!poly[i].allFinite()) return fmt::format("vertex {} is not finite", i);
  }
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;  // neighbours share a vertex
      if (segments_meet(poly[i], poly[(i + 1) % n], poly[j], poly[(j + 1) % n])) {
        return fmt::format("edges {} and {} cross: not a simple polygon", i, j);
      }
    }
  }
  double area2 = 0;
  for (std::size_t i = 0; i < n; ++i) area2 += cross(poly[i], poly[(i + 1) % n]);
  if (!(std::abs(area2) > 1e-6)) return "has no area";
  return "";
}

std::string polygon_problem(const std::vector<Vec2>& poly, const Vec2& home) {
  if (std::string bad = ring_problem(poly); !bad.empty()) return bad;
  if (!inside_polygon(poly, home)) return "must put the take-off point inside the geofence";
  return "";
}

namespace {

// Whether an edge of ring a meets (crosses or touches) an edge of ring b.
bool rings_meet(const std::vector<Vec2>& a, const std::vector<Vec2>& b, std::size_t* ea, std::size_t* eb) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = 0; j < b.size(); ++j) {
      if (segments_meet(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()])) {
        *ea = i, *eb = j;
        return true;
      }
    }
  }
  return false;
}

}  // namespace

std::string fence_polygon_problem(const FencePolygon& p, int* ring) {
  const auto at = [&](int r, std::string s) {
    if (ring) *ring = r;
    return s;
  };
  if (ring) *ring = -1;
  if (std::string bad = ring_problem(p.outer); !bad.empty()) return at(0, bad);
  for (std::size_t h = 0; h < p.holes.size(); ++h) {
    const int r = static_cast<int>(h) + 1;
    const auto& hole = p.holes[h];
    if (std::string bad = ring_problem(hole); !bad.empty()) return at(r, bad);
    std::size_t e = 0, f = 0;
    if (rings_meet(hole, p.outer, &e, &f)) {
      return at(r, fmt::format("is a hole whose edge {} meets the outer ring's edge {}: a hole must lie inside it", e, f));
    }
    if (!inside_polygon(p.outer, hole.front())) return at(r, "is a hole outside its outer ring: a hole must lie inside it");
    for (std::size_t k = 0; k < h; ++k) {
      if (rings_meet(hole, p.holes[k], &e, &f)) {
        return at(r, fmt::format("is a hole whose edge {} meets an edge of hole {} (ring {})", e, k + 1, k + 1));
      }
      if (inside_polygon(p.holes[k], hole.front()) || inside_polygon(hole, p.holes[k].front())) {
        return at(r, fmt::format("is a hole nested with hole {} (ring {})", k + 1, k + 1));
      }
    }
  }
  return at(-1, "");
}

bool inside_fence(const std::vector<FencePolygon>& fence, const Vec2& q) {
  for (const FencePolygon& p : fence) {
    if (!inside_polygon(p.outer, q)) continue;
    bool in_hole = false;
    for (const auto& h : p.holes) in_hole = in_hole || inside_polygon(h, q);
    if (!in_hole) return true;
  }
  return false;
}

std::string fence_problem(const std::vector<FencePolygon>& fence, const Vec2& home) {
  for (std::size_t i = 0; i < fence.size(); ++i) {
    int ring = -1;
    if (std::string bad = fence_polygon_problem(fence[i], &ring); !bad.empty()) {
      return fmt::format("polygon {} ring {}: {}", i, ring, bad);
    }
  }
  if (!inside_fence(fence, home)) return "must put the take-off point inside the geofence (outside every hole)";
  return "";
}

LimitedSetpoint apply_limits(const vehicle::VehicleState& s, const vehicle::VelocitySetpoint& sp,
                             const SafetyLimits& L) {
  LimitedSetpoint out{sp, "", ""};
  Vec3& v = out.setpoint.v_world;
  const Vec3 stop = s.p_world + s.v_world * L.lookahead_s;
  // Altitude.
  if (s.p_world.z() > L.max_altitude_m + L.breach_margin_m) out.breach = "max_altitude_m";
  if (s.p_world.z() > L.max_altitude_m) {
    v.z() = std::min(v.z(), -1.0);
    out.limit = "max_altitude_m";
  } else if (stop.z() >= L.max_altitude_m && v.z() > 0) {
    v.z() = 0;
    out.limit = "max_altitude_m";
  }
  // Horizontal circles: distance from home, and the geofence.
  const auto circle = [&](const Vec2& centre, double radius, const char* field) {
    const Vec2 r = s.p_world.head<2>() - centre, rs = stop.head<2>() - centre;
    if (r.norm() > radius + L.breach_margin_m && out.breach.empty()) out.breach = field;
    const Vec2 n = (r.norm() > 1e-9 ? r : rs).normalized();
    if (!n.allFinite()) return;
    const double outward = v.head<2>().dot(n);
    if (r.norm() > radius) {
      v.head<2>() += (-outward - 1.0) * n;  // outward part removed, 1 m/s inward
      out.limit = field;
    } else if (rs.norm() >= radius && outward > 0) {
      v.head<2>() -= outward * n;
      out.limit = field;
    }
  };
  circle(Vec2::Zero(), L.max_distance_m, "max_distance_m");
  circle(L.geofence_center, L.geofence_radius_m, "geofence_radius_m");
  // The polygons, as the circles: outward = from the nearest boundary point (of an outer ring or
  // a hole) toward the point past it.
  if (!L.geofence_polygons.empty()) {
    const Vec2 p = s.p_world.head<2>(), ps = stop.head<2>();
    const char* field = "geofence_polygons";
    if (!inside_fence(L.geofence_polygons, p)) {
      const Vec2 c = nearest_on_fence(L.geofence_polygons, p);
      if ((p - c).norm() > L.breach_margin_m && out.breach.empty()) out.breach = field;
      const Vec2 n = (p - c).normalized();
      if (n.allFinite()) {
        v.head<2>() += (-v.head<2>().dot(n) - 1.0) * n;  // outward part removed, 1 m/s inward
        out.limit = field;
      }
    } else if (!inside_fence(L.geofence_polygons, ps)) {
      const Vec2 n = (ps - nearest_on_fence(L.geofence_polygons, ps)).normalized();
      const double outward = v.head<2>().dot(n);
      if (n.allFinite() && outward > 0) {
        v.head<2>() -= outward * n;
        out.limit = field;
      }
    }
  }
  return out;
}

}  // namespace flyloc::mission
