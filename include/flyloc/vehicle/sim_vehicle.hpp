#pragma once
/// The simulated quadrotor behind Vehicle (docs/simulator.md, "The simulated vehicle"): the flight
/// model's dynamics (sim/scenario.hpp, docs/simulator.md sec. 2) driven by velocity setpoints.
/// Relative to the air, the velocity follows the setpoint with the time constant tau,
///   v(t) = v_sp + (v(t0) - v_sp) exp(-(t - t0) / tau),
/// integrated exactly (not stepped), so a step setpoint v_max from hover gives sim's kAccelerate
/// pattern at any dt; the wind carries it (ground velocity = air velocity + WindField::velocity).
/// The body tilts along the thrust (a + v / tau, g), a = dv/dt, as sim::bank_angle. With
/// wind_compensation the air velocity follows the setpoint minus the wind instead (an autopilot's
/// velocity loop on the ground velocity), updated every dt_s.
#include <optional>
#include <string>

#include "flyloc/sim/scenario.hpp"
#include "flyloc/vehicle/vehicle.hpp"

namespace flyloc::vehicle {

struct SimVehicleOptions {
  double dt_s = 0.01;    ///< integration step, s (the dynamics are exact; dt times events and wind)
  double tau_s = 2.0;    ///< velocity time constant and linear-drag time constant, s
  double max_horizontal_speed_mps = 12.0;  ///< clamp on the horizontal setpoint
  double max_vertical_speed_mps = 3.0;     ///< clamp on the vertical setpoint
  /// Clamp on the tilt atan(|a + v / tau| / g); with the first-order response a + v / tau =
  /// v_sp / tau, so it caps the horizontal setpoint at g tau tan(max_tilt) (13.7 m/s at 35 deg).
  double max_tilt_deg = 35.0;
  double max_yaw_rate_deg_s = 90.0;      ///< yaw turns toward its setpoint at most this fast
  double takeoff_climb_rate_mps = 1.5;   ///< take-off climbs at this constant rate, then hovers
  double landing_descent_rate_mps = 0.7; ///< landing descends at this constant rate to z = 0
  sim::WindOptions wind{};               ///< calm by default; time 0 is the vehicle's clock 0
  /// An autopilot's behaviour in wind (PX4/ArduPilot): velocity setpoints are relative to the
  /// ground (the autopilot knows the wind and leans into it), hold() holds its position and
  /// take-off and landing stay over their start. false: the flight model's drone (sim sec. 2.1,
  /// no position loop), whose setpoints are relative to the air and which drifts with the wind.
  /// In calm air the velocity setpoints fly the same; a hold (or a landing) begun in motion
  /// brakes and comes back to where it was commanded, as a loiter does, instead of coasting.
  bool wind_compensation = false;
  /// Body origin at time 0, ENU m (world origin: the take-off point). z = 0: on the ground,
  /// disarmed; z > 0: in the air, armed and hovering (a flight that starts where sim's does).
  Vec3 initial_position = Vec3::Zero();
  double initial_yaw_rad = 0;            ///< heading of body x, counter-clockwise from east
  std::optional<Geodetic> home{};        ///< reported in VehicleState::home
  /// What the vehicle does on its own when the link is cut (cut_link()).
  Failsafe link_loss_failsafe = Failsafe::kLand;

  /// Empty when valid; else a sentence that starts with the field's name ("tau_s must be a
  /// positive number", "wind.gust_time_s ...", "home.lat_deg ...").
  [[nodiscard]] std::string validate() const;
};

/// Vehicle on the flight model. Its clock starts at 0 and moves only in wait_until(). Commands
/// act at once (take-off and landing start); one in the wrong state is kRejected with a message
/// (take-off while disarmed, a setpoint on the ground, hold on the ground). The ground is z = 0:
/// a vehicle that reaches it (landing, or a descending setpoint: within one step) touches down
/// and disarms. Deterministic: the gusts are WindOptions::seed's.
class SimVehicle final : public Vehicle {
 public:
  /// Requires options.validate() to be empty (a broken invariant: aborts otherwise).
  explicit SimVehicle(const SimVehicleOptions& options = {});

  [[nodiscard]] VehicleState state() const override;
  [[nodiscard]] double now() const override { return t_; }
  /// Integrates to t_s in steps of at most dt_s (t_s <= now: nothing happens). False once the
  /// link is cut (the vehicle keeps flying its failsafe).
  bool wait_until(double t_s) override;

  CommandResult arm() override;
  CommandResult takeoff(double altitude_m) override;
  CommandResult set_velocity(const VelocitySetpoint& setpoint) override;
  /// Zero velocity setpoint: the vehicle stops relative to the air and, in wind, drifts with it
  /// (the flight model's drone has no position loop), or with wind_compensation holds the
  /// position it had (a loiter: a position loop of gain 1 / (4 tau), critically damped).
  CommandResult hold() override;
  CommandResult land() override;
  CommandResult stop(Failsafe failsafe) override;

  [[nodiscard]] bool link_ok() const override { return link_ok_; }

  /// Test hook: the link is lost from now on (link_ok() false, commands kLinkLost) and the vehicle
  /// applies options.link_loss_failsafe if it is in the air.
  void cut_link();

  [[nodiscard]] const SimVehicleOptions& options() const { return options_; }

 private:
  enum class Mode { kGround, kTakeoff, kVelocity, kLanding };

  void step(double h);
  void integrate(double h);  // within one mode, no event inside
  void touch_down();
  void start_landing();
  void set_hover();
  [[nodiscard]] Vec3 air_setpoint() const;  // what the air velocity follows now

  SimVehicleOptions options_;
  sim::WindField wind_;
  double t_ = 0;
  Mode mode_ = Mode::kGround;
  bool armed_ = false;
  bool link_ok_ = true;
  Vec3 p_ = Vec3::Zero();      // body origin, ENU m
  Vec3 v_air_ = Vec3::Zero();  // velocity relative to the air, ENU m/s
  Vec3 v_sp_ = Vec3::Zero();   // clamped velocity setpoint (kVelocity; horizontal part elsewhere)
  Vec3 p_hold_ = Vec3::Zero(); // the position a compensating hold, take-off or landing keeps
  bool holding_ = false;       // kVelocity from hold() / hover: the position loop (compensating)
  double yaw_ = 0, yaw_sp_ = 0;
  double takeoff_altitude_ = 0;
};

}  // namespace flyloc::vehicle
