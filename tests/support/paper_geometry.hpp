#pragma once
// Test support: the paper's geometry built directly from docs/math.md §1, independently of
// flyloc's simulator, so that the estimators are checked against a separate construction.
#include <cmath>
#include <random>
#include <vector>

#include "flyloc/core/rotation.hpp"
#include "flyloc/estimation/estimate.hpp"
#include "flyloc/estimation/observation.hpp"
#include "flyloc/geometry/camera.hpp"

namespace flyloc::testing {

enum class Profile { kPaper, kBrief, kConstant, kHover };

/// Distance flown along the line at time t (docs/math.md §1 profiles).
inline double flown(Profile p, double t) {
  const double tau = 2.0;
  switch (p) {
    case Profile::kPaper: return 2.6537 * (t - tau * (1 - std::exp(-t / tau)));
    case Profile::kBrief: return 11.11 * (t - tau * (1 - std::exp(-t / tau)));
    case Profile::kConstant: return 2.0 * t;
    case Profile::kHover: return 0.0;
  }
  return 0;
}

struct Geometry {
  Profile profile = Profile::kPaper;
  int frames = 40;
  double dt = 0.2;
  double height = 1.5;      // camera height
  double yaw_deg = 0;       // camera heading; the flight goes to the camera's left
  double pitch_deg = 0;
  double roll_deg = 0;
  double climb_mps = 0;     // vertical camera velocity
};

/// Camera poses: looking along yaw, flying to its left; frame n at t = (n - 1) dt.
inline std::vector<std::pair<double, Pose3>> poses(const Geometry& g) {
  std::vector<std::pair<double, Pose3>> out;
  const double yaw = deg2rad(g.yaw_deg);
  const Vec3 left(-std::cos(yaw), std::sin(yaw), 0.0);
  for (int n = 1; n <= g.frames; ++n) {
    const double t = (n - 1) * g.dt;
    Pose3 T;
    T.R = R_world_cam_from_ypr(yaw, deg2rad(g.pitch_deg), deg2rad(g.roll_deg));
    T.t = Vec3(0, 0, g.height + g.climb_mps * t) + flown(g.profile, t) * left;
    out.emplace_back(t, T);
  }
  return out;
}

/// Bearing observations of a constant-velocity target (state at `truth.time_s`), with optional
/// pixel noise; frames where the target is behind the camera are skipped.
inline std::vector<Observation> observe(const Geometry& g, const TargetState& truth,
                                        const CameraModel& cam, double sigma_px,
                                        std::mt19937_64* rng, bool fov = false) {
  std::vector<Observation> obs;
  std::normal_distribution<double> noise(0.0, 1.0);
  int frame = 1;
  for (const auto& [t, T] : poses(g)) {
    const Vec3 p_cam = T.inverse() * truth.position_at(t);
    const auto px = cam.project(p_cam);
    if (px) {
      Vec2 m = *px;
      if (rng) m += sigma_px * Vec2(noise(*rng), noise(*rng));
      if (!fov || cam.in_image(m)) {
        auto o = make_observation(cam, T, frame, t, m, sigma_px);
        if (o) obs.push_back(*o);
      }
    }
    ++frame;
  }
  return obs;
}

/// Paper geometry target: direction phi from the flight line, left and away (or toward), straight
/// ahead of the camera at `depth` at frame `ahead` (p = 0 there). State reported at `ref_frame`.
inline TargetState paper_target(const Geometry& g, double phi_deg, double depth, double speed,
                                bool toward, int ahead, int ref_frame) {
  const auto P = poses(g);
  const double phi = deg2rad(phi_deg);
  const double yaw = deg2rad(g.yaw_deg);
  const Vec3 left(-std::cos(yaw), std::sin(yaw), 0.0);
  const Vec3 fwd(std::sin(yaw), std::cos(yaw), 0.0);
  const Vec3 v = speed * (std::cos(phi) * left + (toward ? -1.0 : 1.0) * std::sin(phi) * fwd);
  const auto& [ta, Ta] = P[ahead - 1];
  const Vec3 p_ahead = Ta.t + depth * fwd;
  TargetState s;
  s.frame = ref_frame;
  s.time_s = P[ref_frame - 1].first;
  s.velocity = v;
  s.position = p_ahead + v * (s.time_s - ta);
  return s;
}

}  // namespace flyloc::testing
