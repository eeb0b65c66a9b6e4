// Option checks. Each sentence starts with the field's scenario-JSON key (docs/simulator.md
// sec. 6), so the JSON reader can name the field without a second table of names.
#include <climits>
#include <cmath>
#include <string>
#include <unordered_map>

#include "flyloc/sim/scenario.hpp"

namespace flyloc::sim {
namespace {

bool finite(const Vec3& v) { return v.allFinite(); }
bool non_negative(double x) { return std::isfinite(x) && x >= 0; }
bool positive(double x) { return std::isfinite(x) && x > 0; }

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
  if (auto e = wind.validate(); !e.empty()) return "wind." + e;
  return {};
}

std::string TargetOptions::validate() const {
  if (id < 1) return "id must be at least 1";
  if (!finite(position)) return "position_m must be finite";
  if (!finite(velocity)) return "velocity_mps must be finite";
  if (!std::isfinite(reference_time_s)) return "reference_time_s must be finite";
  if (!std::isfinite(turn_rate_deg_s)) return "turn_rate_deg_s must be finite";
  if (!non_negative(erratic_accel_mps2)) return "erratic_accel_mps2 must be a number >= 0";
  if (!positive(height_m)) return "height_m must be a positive number";
  if (!positive(width_m)) return "width_m must be a positive number";
  return {};
}

std::string MeasurementOptions::validate() const {
  if (!non_negative(pixel_sigma)) return "pixel_sigma must be a number >= 0";
  if (!non_negative(box_size_sigma)) return "box_size_sigma must be a number >= 0";
  if (!(dropout_probability >= 0 && dropout_probability <= 1)) {
    return "dropout_probability must be in [0, 1]";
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
