// Flight model: docs/simulator.md sec. 2.
#include <algorithm>
#include <cmath>
#include <optional>

#include "flyloc/core/rotation.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::sim {
namespace {

// Acceleration along the flight line, m/s^2.
double flight_acceleration(const FlightOptions& f, double t) {
  const double vm = f.max_speed_mps;
  switch (f.pattern) {
    case FlightPattern::kAccelerate:
      return vm / f.time_constant_s * std::exp(-t / f.time_constant_s);
    case FlightPattern::kSine: {
      const double w = 2 * kPi / f.sine_period_s;
      return vm / 2 * w * std::sin(w * t);
    }
    case FlightPattern::kConstant:
    case FlightPattern::kHover: return 0.0;
  }
  return 0.0;
}

}  // namespace

double frame_time(const FlightOptions& f, int frame) {
  return static_cast<double>(frame - f.first_frame) * f.frame_interval_s;
}

double flight_distance(const FlightOptions& f, double t) {
  const double vm = f.max_speed_mps;
  switch (f.pattern) {
    case FlightPattern::kAccelerate: {
      const double tau = f.time_constant_s;
      return vm * (t + tau * std::expm1(-t / tau));  // expm1: accurate for t << tau
    }
    case FlightPattern::kConstant: return vm * t;
    case FlightPattern::kSine: {
      const double w = 2 * kPi / f.sine_period_s;
      return vm / 2 * (t - std::sin(w * t) / w);
    }
    case FlightPattern::kHover: return 0.0;
  }
  return 0.0;
}

double flight_speed(const FlightOptions& f, double t) {
  const double vm = f.max_speed_mps;
  switch (f.pattern) {
    case FlightPattern::kAccelerate: return -vm * std::expm1(-t / f.time_constant_s);
    case FlightPattern::kConstant: return vm;
    case FlightPattern::kSine: return vm / 2 * (1 - std::cos(2 * kPi * t / f.sine_period_s));
    case FlightPattern::kHover: return 0.0;
  }
  return 0.0;
}

Vec3 flight_direction(const FlightOptions& f) {
  const double yaw = deg2rad(f.camera_yaw_deg);
  const Vec3 r0(std::cos(yaw), -std::sin(yaw), 0.0);  // right vector at zero roll
  const Vec3 f0(std::sin(yaw), std::cos(yaw), 0.0);   // heading of the optical axis
  switch (f.direction) {
    case Side::kLeft: return -r0;
    case Side::kRight: return r0;
    case Side::kForward: return f0;
    case Side::kBackward: return -f0;
  }
  return r0;
}

double bank_angle(const FlightOptions& f, double t) {
  if (f.pattern == FlightPattern::kHover) return 0.0;
  // Linear drag: holding speed v takes a lateral specific force v / tau on top of the acceleration.
  const double lateral = flight_acceleration(f, t) + flight_speed(f, t) / f.time_constant_s;
  return std::atan(lateral / kGravity);
}

namespace {

CameraSample pose_at(const FlightOptions& f, const WindField* wind, double t) {
  CameraSample s;
  s.frame = f.first_frame + static_cast<int>(std::lround(t / f.frame_interval_s));
  s.time_s = t;
  // Banking toward the flight direction lifts the camera's trailing side: flying left (-x of
  // the camera) raises its right side, which is a negative roll. The bank follows the air-relative
  // pattern: the wind carries the drone without tilting it (sec. 2.1). Flying forward or backward
  // the airframe pitches instead, and the gimbal holds the camera's pitch: no roll.
  // (Sideways, the expression is kept as it was, so that a level roll stays -0 flying left and
  // existing outputs are bit-identical.)
  double roll = 0.0;
  if (f.direction == Side::kLeft || f.direction == Side::kRight) {
    const double bank = f.stabilised ? 0.0 : bank_angle(f, t);
    roll = f.direction == Side::kLeft ? -bank : bank;
  }
  s.T_world_cam.R = R_world_cam_from_ypr(deg2rad(f.camera_yaw_deg), deg2rad(f.camera_pitch_deg), roll);
  s.T_world_cam.t = f.start_position + flight_distance(f, t) * flight_direction(f);
  if (wind) s.T_world_cam.t += wind->drift(t);
  // Only when climbing or descending: a level flight's z stays exactly as before (even -0).
  if (f.climb_rate_mps != 0) s.T_world_cam.t.z() += f.climb_rate_mps * t;
  return s;
}

}  // namespace

CameraSample camera_pose_at(const FlightOptions& f, double t) {
  if (f.wind.calm()) return pose_at(f, nullptr, t);
  const WindField wind(f.wind);
  return pose_at(f, &wind, t);
}

std::vector<CameraSample> simulate_flight(const FlightOptions& f) {
  std::optional<WindField> wind;  // gust modes drawn once per flight
  if (!f.wind.calm()) wind.emplace(f.wind);
  std::vector<CameraSample> samples;
  samples.reserve(static_cast<std::size_t>(std::max(f.num_frames, 0)));
  for (int i = 0; i < f.num_frames; ++i) {
    const int frame = f.first_frame + i;
    CameraSample s = pose_at(f, wind ? &*wind : nullptr, frame_time(f, frame));
    s.frame = frame;
    samples.push_back(s);
  }
  return samples;
}

}  // namespace flyloc::sim
