// Option checks. Each sentence starts with the field's scenario-JSON key (docs/simulator.md
// sec. 6), so the JSON reader can name the field without a second table of names.
#include <climits>
#include <cmath>
#include <sstream>
#include <string>
#include <unordered_map>

#include "flyloc/sim/scenario.hpp"

namespace flyloc::sim {
namespace {

bool finite(const Vec3& v) { return v.allFinite(); }
bool non_negative(double x) { return std::isfinite(x) && x >= 0; }
bool positive(double x) { return std::isfinite(x) && x > 0; }
bool probability(double x) { return x >= 0 && x <= 1; }  // false for NaN

std::string number_text(double x) {
  std::ostringstream os;
  os << x;  // 6 significant digits: -3.2, 42.2
  return os.str();
}

}  // namespace

std::string FlightOptions::validate() const {
  if (num_frames < 2) return "num_frames must be at least 2";
  if (num_frames > kMaxFrames) return "num_frames must be at most " + std::to_string(kMaxFrames);
  if (first_frame < 1) return "first_frame must be at least 1";
  if (first_frame > INT_MAX - num_frames) return "first_frame is too large for num_frames";
  if (!positive(frame_interval_s)) return "frame_interval_s must be a positive number";
  if (!non_negative(max_speed_mps)) return "max_speed_mps must be a number >= 0";
  if (!positive(time_constant_s)) return "time_constant_s must be a positive number";
  if (!positive(sine_period_s)) return "sine_period_s must be a positive number";
  if (!finite(start_position)) return "start_position_m must be finite";
  if (!std::isfinite(camera_yaw_deg)) return "camera_yaw_deg must be finite";
  if (!(std::abs(camera_pitch_deg) <= 90)) return "camera_pitch_deg must be in [-90, 90]";
  if (!std::isfinite(climb_rate_mps)) return "climb_rate_mps must be finite";
  if (climb_rate_mps != 0) {
    // z is linear in t, so above the ground at both ends is above it throughout. (A level flight
    // keeps accepting any height, as it always did.)
    const double t_last = static_cast<double>(num_frames - 1) * frame_interval_s;
    const double z_last = start_position.z() + climb_rate_mps * t_last;
    if (!(start_position.z() > 0)) {
      return "climb_rate_mps needs the camera above z = 0: start_position_m has z = " +
             number_text(start_position.z()) + " m";
    }
    if (!(z_last > 0)) {
      return "climb_rate_mps takes the camera to z = " + number_text(z_last) +
             " m at the last frame (t = " + number_text(t_last) + " s): it must stay above z = 0";
    }
  }
  if (auto e = wind.validate(); !e.empty()) return "wind." + e;
  return {};
}

std::string TargetOptions::validate() const {
  if (id < 1) return "id must be at least 1";
  if (!finite(position)) return "position_m must be finite";
  if (!finite(velocity)) return "velocity_mps must be finite";
  if (!std::isfinite(reference_time_s)) return "reference_time_s must be finite";
  if (!std::isfinite(turn_rate_deg_s)) return "turn_rate_deg_s must be finite";
  if (turn_start_s && !std::isfinite(*turn_start_s)) return "turn_start_s must be finite";
  if (turn_end_s && !std::isfinite(*turn_end_s)) return "turn_end_s must be finite";
  if (turn_start_s && turn_end_s && !(*turn_end_s >= *turn_start_s)) {
    return "turn_end_s must not be before turn_start_s";
  }
  if (!non_negative(erratic_accel_mps2)) return "erratic_accel_mps2 must be a number >= 0";
  if (!positive(height_m)) return "height_m must be a positive number";
  if (!positive(width_m)) return "width_m must be a positive number";
  return {};
}

std::string MeasurementOptions::validate() const {
  if (!non_negative(pixel_sigma)) return "pixel_sigma must be a number >= 0";
  if (!non_negative(box_size_sigma)) return "box_size_sigma must be a number >= 0";
  if (!probability(dropout_probability)) return "dropout_probability must be in [0, 1]";
  if (!probability(false_detection_probability)) {
    return "false_detection_probability must be in [0, 1]";
  }
  if (!non_negative(position_noise_m)) return "position_noise_m must be a number >= 0";
  if (!non_negative(attitude_noise_deg)) return "attitude_noise_deg must be a number >= 0";
  return {};
}

std::string PaperPreset::validate() const {
  if (!std::isfinite(direction_deg)) return "direction_deg must be finite";
  if (!positive(depth_m)) return "depth_m must be a positive number";
  if (!non_negative(speed_mps)) return "speed_mps must be a number >= 0";
  if (ahead_frame < 1) return "ahead_frame must be at least 1";
  if (!std::isfinite(target_height_m)) return "target_height_m must be finite";
  return {};
}

std::string Scenario::validate() const {
  if (auto e = camera.validate(); !e.empty()) return "camera." + e;
  if (auto e = flight.validate(); !e.empty()) return "flight." + e;
  std::unordered_map<int, std::size_t> index_of_id;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const std::string path = "targets[" + std::to_string(i) + "].";
    if (auto e = targets[i].validate(); !e.empty()) return path + e;
    if (auto [it, fresh] = index_of_id.emplace(targets[i].id, i); !fresh) {
      return path + "id must be unique: targets[" + std::to_string(it->second) +
             "] also has id " + std::to_string(targets[i].id);
    }
  }
  if (auto e = measurement.validate(); !e.empty()) return "measurement." + e;
  if (origin) {
    if (const auto bad = geodetic_problem(*origin); !bad.field.empty()) {
      return "origin." + bad.field + " " + bad.message;  // "field sentence", as every validate()
    }
  }
  return {};
}

}  // namespace flyloc::sim
