// Presets: docs/simulator.md sec. 7.
#include <cmath>
#include <functional>
#include <sstream>
#include <utility>

#include "flyloc/core/rotation.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::sim {
namespace {

constexpr double kBriefMaxSpeed = 11.11;  // the AR.Drone's top speed in the brief, m/s

std::string number_text(double x) {
  std::ostringstream os;
  os << x;  // 45 -> "45", 22.5 -> "22.5"
  return os.str();
}

// The paper's target on a given flight: straight ahead at depth_m at frame ahead_frame.
TargetOptions paper_target(const FlightOptions& f, const PaperPreset& p, int id) {
  const double t = frame_time(f, p.ahead_frame);
  const Vec3 c = f.start_position + flight_distance(f, t) * flight_direction(f);
  const double phi = deg2rad(p.direction_deg);
  TargetOptions target;
  target.id = id;
  target.motion = TargetMotion::kLinear;
  target.position = Vec3(c.x(), c.y() + p.depth_m, p.target_height_m);
  const double away = p.toward ? -1.0 : 1.0;
  target.velocity = p.speed_mps * Vec3(-std::cos(phi), away * std::sin(phi), 0);
  target.reference_time_s = t;
  return target;
}

Scenario paper_like(const std::string& name, const FlightOptions& f, const PaperPreset& p = {}) {
  Scenario sc;
  sc.name = name;
  sc.flight = f;
  sc.targets.push_back(paper_target(f, p, 1));
  return sc;
}

// A target on the ground (centre at half its height), at the point where the camera's optical
// axis meets the plane of its centre at time t: in the middle of the image then.
TargetOptions on_axis_on_ground(const FlightOptions& f, double t) {
  TargetOptions target;
  const double z = target.height_m / 2;
  const Pose3 T_world_cam = camera_pose_at(f, t).T_world_cam;
  const Vec3 axis = T_world_cam.R.col(2);
  target.position = T_world_cam.t + (z - T_world_cam.t.z()) / axis.z() * axis;
  target.position.z() = z;  // exactly, whatever the rounding above
  target.reference_time_s = t;
  return target;
}

// max_speed_mps of a flight such that its last frame is `distance_m` from its first.
double speed_to_cover(FlightOptions f, double distance_m) {
  f.max_speed_mps = 1.0;
  return distance_m / flight_distance(f, frame_time(f, f.first_frame + f.num_frames - 1));
}

const std::vector<std::pair<std::string, std::function<Scenario()>>>& table() {
  static const std::vector<std::pair<std::string, std::function<Scenario()>>> presets = {
      {"paper",
       [] {
         Scenario sc = paper_scenario({});
         sc.name = "paper";
         return sc;
       }},
      {"paper-0", [] { return paper_scenario({.direction_deg = 0}); }},
      {"paper-30", [] { return paper_scenario({.direction_deg = 30}); }},
      {"paper-45", [] { return paper_scenario({.direction_deg = 45}); }},
      {"paper-60", [] { return paper_scenario({.direction_deg = 60}); }},
      {"paper-90", [] { return paper_scenario({.direction_deg = 90}); }},
      {"stationary", [] { return stationary_scenario(9.0); }},
      {"constant-speed",
       [] { return paper_like("constant-speed", {.pattern = FlightPattern::kConstant,
                                                 .max_speed_mps = 2.65}); }},
      {"sine",
       [] {
         FlightOptions f{.pattern = FlightPattern::kSine, .sine_period_s = 4.0};
         f.max_speed_mps = speed_to_cover(f, 15.5);  // same baseline as the paper profile
         return paper_like("sine", f);
       }},
      {"curved",
       [] {
         Scenario sc = paper_like("curved", {});
         sc.targets[0].motion = TargetMotion::kCurved;
         sc.targets[0].turn_rate_deg_s = -20.0;  // clockwise: bends away, stays in view
         return sc;
       }},
      {"erratic",
       [] {
         Scenario sc = paper_like("erratic", {});
         sc.targets[0].motion = TargetMotion::kErratic;
         return sc;
       }},
      {"two-targets",
       [] {
         Scenario sc = paper_like("two-targets", {});
         sc.targets.push_back(paper_target(
             sc.flight, {.direction_deg = 30, .depth_m = 14, .speed_mps = 1.2, .toward = true,
                         .ahead_frame = 30}, 2));
         return sc;
       }},
      {"forward-accelerating",
       [] {
         // The paper's profile flown forward from 10 m, looking 10 deg down; a pedestrian on the
         // ground walks across, 30.5 m ahead at the first image and 15.0 m at the last.
         Scenario sc;
         sc.name = "forward-accelerating";
         sc.flight = {.direction = Side::kForward, .start_position = Vec3(0, 0, 10),
                      .camera_pitch_deg = -10};
         TargetOptions target;
         target.position = Vec3(-2, 30.5, target.height_m / 2);
         target.velocity = Vec3(0.5, 0, 0);  // east, across the flight line
         sc.targets.push_back(target);
         return sc;
       }},
      {"descending",
       [] {
         // 5 m/s forward while descending at 1 m/s from 50 m, looking 45 deg down; a pedestrian
         // on the ground walks across at 1.4 m/s, in the image centre at frame 21 (t = 4 s).
         Scenario sc;
         sc.name = "descending";
         sc.flight = {.pattern = FlightPattern::kConstant, .max_speed_mps = 5.0,
                      .direction = Side::kForward, .start_position = Vec3(0, 0, 50),
                      .climb_rate_mps = -1.0, .camera_pitch_deg = -45};
         TargetOptions target = on_axis_on_ground(sc.flight, frame_time(sc.flight, 21));
         target.velocity = Vec3(1.4, 0, 0);  // east, across the flight line
         sc.targets.push_back(target);
         return sc;
       }},
      {"false-detections",
       [] {
         Scenario sc = paper_scenario({});
         sc.name = "false-detections";
         sc.measurement.false_detection_probability = 0.1;
         return sc;
       }},
  };
  return presets;
}

}  // namespace

Scenario paper_scenario(const PaperPreset& p) {
  FlightOptions f;
  if (p.brief_profile) f.max_speed_mps = kBriefMaxSpeed;
  const std::string name = "paper-" + number_text(p.direction_deg) + (p.toward ? "-toward" : "") +
                           (p.brief_profile ? "-brief" : "");
  return paper_like(name, f, p);
}

Scenario stationary_scenario(double depth_m) {
  Scenario sc;
  sc.name = "stationary";
  TargetOptions target;
  target.motion = TargetMotion::kStationary;
  target.position = sc.flight.start_position + Vec3(0, depth_m, 0);
  sc.targets.push_back(target);
  return sc;
}

std::optional<Scenario> preset(const std::string& name) {
  for (const auto& [n, make] : table()) {
    if (n == name) return make();
  }
  return std::nullopt;
}

std::vector<std::string> preset_names() {
  std::vector<std::string> names;
  for (const auto& entry : table()) names.push_back(entry.first);
  return names;
}

}  // namespace flyloc::sim
