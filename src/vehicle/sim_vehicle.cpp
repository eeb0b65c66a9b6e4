// The simulated quadrotor: docs/simulator.md, "The simulated vehicle".
#include "flyloc/vehicle/sim_vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "flyloc/core/check.hpp"
#include "flyloc/core/rotation.hpp"

namespace flyloc::vehicle {
namespace {

bool positive(double x) { return std::isfinite(x) && x > 0; }

std::string number_text(double x) {
  std::ostringstream os;
  os << x;  // 6 significant digits
  return os.str();
}

double wrap_angle(double a) { return std::remainder(a, 2 * kPi); }  // [-pi, pi]

CommandResult accepted(std::string message) { return {CommandStatus::kAccepted, std::move(message)}; }
CommandResult rejected(std::string message) { return {CommandStatus::kRejected, std::move(message)}; }
CommandResult link_lost(const char* command) {
  return {CommandStatus::kLinkLost, std::string(command) + ": the link is lost; nothing was sent"};
}

}  // namespace

std::string SimVehicleOptions::validate() const {
  if (!positive(dt_s)) return "dt_s must be a positive number";
  if (!positive(tau_s)) return "tau_s must be a positive number";
  if (!positive(max_horizontal_speed_mps)) return "max_horizontal_speed_mps must be a positive number";
  if (!positive(max_vertical_speed_mps)) return "max_vertical_speed_mps must be a positive number";
  if (!(max_tilt_deg > 0 && max_tilt_deg < 90)) return "max_tilt_deg must be in (0, 90)";
  if (!positive(max_yaw_rate_deg_s)) return "max_yaw_rate_deg_s must be a positive number";
  if (!positive(takeoff_climb_rate_mps)) return "takeoff_climb_rate_mps must be a positive number";
  if (!positive(landing_descent_rate_mps)) return "landing_descent_rate_mps must be a positive number";
  if (auto e = wind.validate(); !e.empty()) return "wind." + e;
  if (!initial_position.allFinite()) return "initial_position must be finite";
  if (!(initial_position.z() >= 0)) {
    return "initial_position must have z >= 0 (the ground is z = 0), not " +
           number_text(initial_position.z()) + " m";
  }
  if (!std::isfinite(initial_yaw_rad)) return "initial_yaw_rad must be finite";
  if (home) {
    if (const auto bad = geodetic_problem(*home); !bad.field.empty()) {
      return "home." + bad.field + " " + bad.message;
    }
  }
  return {};
}

SimVehicle::SimVehicle(const SimVehicleOptions& options) : options_(options), wind_(options.wind) {
  FLYLOC_CHECK(options_.validate().empty(), "SimVehicle needs valid options (SimVehicleOptions::validate)");
  p_ = options_.initial_position;
  yaw_ = yaw_sp_ = wrap_angle(options_.initial_yaw_rad);
  if (p_.z() > 0) {  // starts in the air, hovering
    set_hover();
    armed_ = true;
    // An autopilot's hover is at rest over the ground: the air streams past it.
    if (options_.wind_compensation) v_air_.head<2>() = -wind_.velocity(0).head<2>();
  }
}

VehicleState SimVehicle::state() const {
  VehicleState s;
  s.time_s = t_;
  s.p_world = p_;
  const bool in_air = mode_ != Mode::kGround;
  if (in_air) s.v_world = v_air_ + wind_.velocity(t_);
  // Thrust along (a + v / tau, g) relative to the air; with the first-order response
  // a + v / tau = v_sp / tau (horizontal; the climb does not tilt the body, as in sim). Body x lies
  // in the vertical plane of the heading, so the body's yaw is exactly yaw_.
  Vec3 thrust(0, 0, sim::kGravity);
  if (mode_ == Mode::kVelocity || (options_.wind_compensation && in_air)) {
    thrust.head<2>() = air_setpoint().head<2>() / options_.tau_s;
  }
  const Vec3 z_b = thrust.normalized();
  const Vec3 y_heading(-std::sin(yaw_), std::cos(yaw_), 0.0);
  const Vec3 x_b = y_heading.cross(z_b).normalized();
  Mat3 R;
  R << x_b, z_b.cross(x_b), z_b;
  s.q_world_body = Quat(R).normalized();
  s.armed = armed_;
  s.in_air = in_air;
  s.landed = in_air ? Landed::kNo : Landed::kOnGround;
  s.home = options_.home;
  s.valid = true;
  return s;
}

bool SimVehicle::wait_until(double t_s) {
  FLYLOC_CHECK(std::isfinite(t_s), "wait_until needs a finite time");
  while (t_ < t_s) step(t_s - t_ <= options_.dt_s ? t_s : t_ + options_.dt_s);
  return link_ok_;
}

// One step to t_next, split at the events inside it (take-off altitude reached, touch-down), so
// that they happen at their exact times whatever dt is.
void SimVehicle::step(double t_next) {
  if (mode_ == Mode::kTakeoff) {
    const double t_event = t_ + (takeoff_altitude_ - p_.z()) / options_.takeoff_climb_rate_mps;
    if (t_event < t_next) {
      if (t_event > t_) {
        integrate(t_event);
        p_.z() = takeoff_altitude_;
      }  // else at or above it already (a repeated take-off to a lower altitude): hover there
      v_air_.z() = 0;  // the take-off controller stops the climb at the altitude; then hover
      const Vec3 start = p_hold_;
      set_hover();
      if (options_.wind_compensation) p_hold_.head<2>() = start.head<2>();  // over the take-off point
    }
  } else if (mode_ == Mode::kLanding) {
    const double t_event = t_ + p_.z() / options_.landing_descent_rate_mps;
    if (t_event < t_next) {
      integrate(t_event);
      touch_down();
    }
  }
  integrate(t_next);
  if (mode_ == Mode::kVelocity && p_.z() <= 0) touch_down();  // a descending setpoint hit the ground
  t_ = t_next;
}

// The air velocity's setpoint. The flight model's drone: the velocity setpoint (kVelocity; 0
// horizontally in take-off and landing). Compensating: the ground velocity wanted (the setpoint,
// or the position loop toward p_hold_) minus the wind, its horizontal part capped by the tilt.
Vec3 SimVehicle::air_setpoint() const {
  if (!options_.wind_compensation) return mode_ == Mode::kVelocity ? v_sp_ : Vec3::Zero();
  Vec3 ground = v_sp_;
  const double gain = 1 / (4 * options_.tau_s);  // with the first-order lag: critically damped
  if (mode_ != Mode::kVelocity || holding_) {
    ground.head<2>() = gain * (p_hold_ - p_).head<2>();
    if (holding_) ground.z() = gain * (p_hold_.z() - p_.z());
  }
  Vec3 air = ground - wind_.velocity(t_);
  air.z() = ground.z();
  const double tilt_cap = sim::kGravity * options_.tau_s * std::tan(deg2rad(options_.max_tilt_deg));
  if (const double speed = air.head<2>().norm(); speed > tilt_cap) air.head<2>() *= tilt_cap / speed;
  air.z() = std::clamp(air.z(), -options_.max_vertical_speed_mps, options_.max_vertical_speed_mps);
  return air;
}

// Exact solution over [t_, t_end] within one mode: per axis, with e = expm1(-h / tau) (< 0),
//   v(t_end) = v + (v - v_sp) e,   displacement = v_sp h - (v - v_sp) tau e;
// the climb and descent of take-off and landing are at constant rate; the wind adds its drift.
void SimVehicle::integrate(double t_end) {
  const double h = t_end - t_;
  if (h <= 0) return;
  if (mode_ != Mode::kGround) {
    const double tau = options_.tau_s;
    const double e = std::expm1(-h / tau);
    const int axes = mode_ == Mode::kVelocity ? 3 : 2;
    const Vec3 a = air_setpoint();  // held over the step (at most dt_s)
    for (int i = 0; i < axes; ++i) {
      const double v_sp = a[i];
      const double dv = v_air_[i] - v_sp;
      p_[i] += v_sp * h - dv * tau * e;
      v_air_[i] += dv * e;
    }
    if (mode_ == Mode::kTakeoff) v_air_.z() = options_.takeoff_climb_rate_mps;
    if (mode_ == Mode::kLanding) v_air_.z() = -options_.landing_descent_rate_mps;
    if (axes == 2) p_.z() += v_air_.z() * h;
    if (!options_.wind.calm()) p_ += wind_.drift(t_end) - wind_.drift(t_);
    const double max_turn = deg2rad(options_.max_yaw_rate_deg_s) * h;
    yaw_ = wrap_angle(yaw_ + std::clamp(wrap_angle(yaw_sp_ - yaw_), -max_turn, max_turn));
  }
  t_ = t_end;
}

void SimVehicle::touch_down() {
  p_.z() = 0;
  v_air_.setZero();
  v_sp_.setZero();
  yaw_sp_ = yaw_;
  mode_ = Mode::kGround;
  holding_ = false;
  armed_ = false;  // landed: the autopilot disarms
}

void SimVehicle::start_landing() {
  mode_ = Mode::kLanding;
  p_hold_ = p_;
  holding_ = false;
  v_sp_.setZero();
  v_air_.z() = -options_.landing_descent_rate_mps;
  yaw_sp_ = yaw_;
  if (p_.z() <= 0) touch_down();
}

void SimVehicle::set_hover() {
  mode_ = Mode::kVelocity;
  v_sp_.setZero();
  p_hold_ = p_;
  holding_ = true;
  yaw_sp_ = yaw_;
}

CommandResult SimVehicle::arm() {
  if (!link_ok_) return link_lost("arm");
  if (mode_ != Mode::kGround) return accepted("arm: already armed (in the air)");
  if (armed_) return accepted("arm: already armed");
  armed_ = true;
  return accepted("armed");
}

CommandResult SimVehicle::takeoff(double altitude_m) {
  if (!link_ok_) return link_lost("takeoff");
  if (!positive(altitude_m)) return rejected("takeoff: altitude_m must be a positive number");
  if (mode_ == Mode::kGround && !armed_) return rejected("takeoff: the vehicle is not armed (arm first)");
  if (mode_ != Mode::kGround && mode_ != Mode::kTakeoff) {
    return rejected("takeoff: already in the air (use set_velocity to change height)");
  }
  if (mode_ == Mode::kGround) {
    p_hold_ = p_;  // a repeated take-off keeps its point
    // At rest on the ground the air streams past: an autopilot leaves it with that air velocity.
    if (options_.wind_compensation) v_air_.head<2>() = -wind_.velocity(t_).head<2>();
  }
  mode_ = Mode::kTakeoff;
  holding_ = false;
  takeoff_altitude_ = altitude_m;
  v_sp_.setZero();
  v_air_.z() = options_.takeoff_climb_rate_mps;
  return accepted("taking off to " + number_text(altitude_m) + " m");
}

CommandResult SimVehicle::set_velocity(const VelocitySetpoint& setpoint) {
  if (!link_ok_) return link_lost("set_velocity");
  if (mode_ == Mode::kGround) return rejected("set_velocity: the vehicle is on the ground (take off first)");
  if (!setpoint.v_world.allFinite() || (setpoint.yaw_rad && !std::isfinite(*setpoint.yaw_rad))) {
    return rejected("set_velocity: the setpoint must be finite");
  }
  std::string message = "velocity setpoint accepted";
  Vec3 v = setpoint.v_world;
  // The tilt limit caps |v_sp,h| / tau (a + v / tau for the first-order response).
  const double tilt_cap = sim::kGravity * options_.tau_s * std::tan(deg2rad(options_.max_tilt_deg));
  const double cap = std::min(options_.max_horizontal_speed_mps, tilt_cap);
  if (const double speed = v.head<2>().norm(); speed > cap) {
    v.head<2>() *= cap / speed;
    message += "; horizontal speed clamped to " + number_text(cap) + " m/s (" +
               (cap == tilt_cap ? "max_tilt_deg" : "max_horizontal_speed_mps") + ")";
  }
  if (std::abs(v.z()) > options_.max_vertical_speed_mps) {
    v.z() = std::copysign(options_.max_vertical_speed_mps, v.z());
    message += "; vertical speed clamped to " + number_text(options_.max_vertical_speed_mps) +
               " m/s (max_vertical_speed_mps)";
  }
  mode_ = Mode::kVelocity;
  v_sp_ = v;
  holding_ = false;
  yaw_sp_ = setpoint.yaw_rad ? wrap_angle(*setpoint.yaw_rad) : yaw_;
  return accepted(message);
}

CommandResult SimVehicle::hold() {
  if (!link_ok_) return link_lost("hold");
  if (mode_ == Mode::kGround) return rejected("hold: the vehicle is on the ground");
  set_hover();
  return accepted("holding (zero velocity setpoint)");
}

CommandResult SimVehicle::land() {
  if (!link_ok_) return link_lost("land");
  if (mode_ == Mode::kGround) return accepted("land: already on the ground");
  if (mode_ == Mode::kLanding) return accepted("land: already landing");
  start_landing();
  return accepted(mode_ == Mode::kGround ? "landed" : "landing");
}

CommandResult SimVehicle::stop(Failsafe failsafe) {
  if (!link_ok_) return link_lost("stop");
  if (mode_ == Mode::kGround) return accepted("stop: on the ground, nothing to stop");
  return failsafe == Failsafe::kHold ? hold() : land();
}

void SimVehicle::cut_link() {
  if (!link_ok_) return;
  link_ok_ = false;
  if (mode_ == Mode::kGround) return;
  if (options_.link_loss_failsafe == Failsafe::kHold) {
    set_hover();
  } else if (mode_ != Mode::kLanding) {
    start_landing();
  }
}

}  // namespace flyloc::vehicle
