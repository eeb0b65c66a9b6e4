// The simulated quadrotor (docs/simulator.md, "The simulated vehicle"): the flight model's pattern
// reproduced exactly, wind, limits, take-off and landing, commands, yaw, options, the link.
#include "flyloc/vehicle/sim_vehicle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "flyloc/core/rotation.hpp"
#include "flyloc/vehicle/mount.hpp"

namespace flyloc::vehicle {
namespace {

using sim::kGravity;

// Angle between body z and world up, rad.
double tilt(const VehicleState& s) {
  return std::acos(std::clamp((s.q_world_body * Vec3::UnitZ()).z(), -1.0, 1.0));
}

// In the air at (0, 0, 1.5), heading north: where sim's default flight starts.
SimVehicleOptions paper_start(double dt_s) {
  return {.dt_s = dt_s, .initial_position = Vec3(0, 0, 1.5), .initial_yaw_rad = kPi / 2};
}

TEST(sim_vehicle, StepSetpointIsTheFlightModelsAcceleratePatternAtAnyDt) {
  const sim::FlightOptions flight;  // the paper's profile: kAccelerate, tau 2 s, flying left (west)
  const double v_max = flight.max_speed_mps;
  for (double dt : {0.01, 0.137}) {
    SimVehicle vehicle(paper_start(dt));
    ASSERT_TRUE(vehicle.set_velocity({.v_world = Vec3(-v_max, 0, 0)}).ok());
    for (double t : {0.05, 0.2, 1.0, 3.3, 7.8}) {
      ASSERT_TRUE(vehicle.wait_until(t));
      const VehicleState s = vehicle.state();
      EXPECT_EQ(s.time_s, t);
      EXPECT_NEAR(s.p_world.x(), -sim::flight_distance(flight, t), 1e-9) << "dt " << dt << " t " << t;
      EXPECT_NEAR(s.p_world.y(), 0, 1e-15);
      EXPECT_NEAR(s.p_world.z(), 1.5, 1e-15);
      EXPECT_NEAR(s.v_world.x(), -sim::flight_speed(flight, t), 1e-9) << "dt " << dt << " t " << t;
      // Flying sideways (body x north, velocity west) the tilt is a bank: sim's bank_angle, the
      // constant atan(v_max / (g tau)) of kAccelerate.
      EXPECT_NEAR(tilt(s), sim::bank_angle(flight, t), 1e-12);
      // And the camera looking along body x is sim's camera, rolled by -bank (flying left).
      const Pose3 T = camera_pose(s, {});
      const Pose3 T_sim = sim::camera_pose_at(flight, t).T_world_cam;
      EXPECT_LT((T.R - T_sim.R).cwiseAbs().maxCoeff(), 1e-12) << "t " << t;
      EXPECT_LT((T.t - T_sim.t).cwiseAbs().maxCoeff(), 1e-9) << "t " << t;
    }
  }
  EXPECT_NEAR(std::atan(v_max / (kGravity * 2.0)), deg2rad(7.7), deg2rad(0.05));  // docs: 7.7 deg
}

TEST(sim_vehicle, ExactIntegrationHandComputed) {
  // One step of 1 s from hover toward 3 m/s east, tau 2: v = 3 (1 - e^-0.5), s = 3 (1 - 2 (1 - e^-0.5)).
  SimVehicle vehicle({.dt_s = 1.0, .initial_position = Vec3(0, 0, 5)});
  ASSERT_TRUE(vehicle.set_velocity({.v_world = Vec3(3, 0, 0)}).ok());
  vehicle.wait_until(1.0);
  EXPECT_NEAR(vehicle.state().v_world.x(), 3 * (1 - std::exp(-0.5)), 1e-15);
  EXPECT_NEAR(vehicle.state().p_world.x(), 3 * (1 - 2 * (1 - std::exp(-0.5))), 1e-15);
  // From that state toward 0: v = v1 e^-0.5 after another second, and it travels v1 tau (1 - e^-0.5).
  const double v1 = vehicle.state().v_world.x(), x1 = vehicle.state().p_world.x();
  ASSERT_TRUE(vehicle.hold().ok());
  vehicle.wait_until(2.0);
  EXPECT_NEAR(vehicle.state().v_world.x(), v1 * std::exp(-0.5), 1e-15);
  EXPECT_NEAR(vehicle.state().p_world.x(), x1 + v1 * 2 * (1 - std::exp(-0.5)), 1e-15);
  // Vertical setpoints respond the same way (and do not tilt the body, as sim's climb).
  SimVehicle climb({.initial_position = Vec3(0, 0, 5)});
  ASSERT_TRUE(climb.set_velocity({.v_world = Vec3(0, 0, 1)}).ok());
  climb.wait_until(2.0);
  EXPECT_NEAR(climb.state().v_world.z(), 1 - std::exp(-1.0), 1e-14);
  EXPECT_NEAR(climb.state().p_world.z(), 5 + 2 - 2 * (1 - std::exp(-1.0)), 1e-14);
  EXPECT_NEAR(tilt(climb.state()), 0, 1e-15);
}

TEST(sim_vehicle, WindDriftIsTheWindFields) {
  const sim::WindOptions wind{
      .steady_mps = Vec3(0.7, -0.3, 0.5), .gust_sigma_mps = 0.5, .gust_time_s = 2.0, .seed = 7};
  const sim::WindField field(wind);
  SimVehicleOptions o = paper_start(0.01);
  o.wind = wind;
  {  // hovering: the wind carries it (z ignored, as in sim)
    SimVehicle vehicle(o);
    for (double t : {0.5, 2.0, 7.8}) {
      vehicle.wait_until(t);
      EXPECT_LT((vehicle.state().p_world - (o.initial_position + field.drift(t))).norm(), 1e-12);
      EXPECT_LT((vehicle.state().v_world - field.velocity(t)).norm(), 1e-12);
      EXPECT_NEAR(tilt(vehicle.state()), 0, 1e-15);  // the attitude follows the air-relative flight
    }
  }
  {  // the paper's pattern in this wind is sim's flight in it
    sim::FlightOptions flight;
    flight.wind = wind;
    SimVehicle vehicle(o);
    ASSERT_TRUE(vehicle.set_velocity({.v_world = Vec3(-flight.max_speed_mps, 0, 0)}).ok());
    for (double t : {1.0, 4.0, 7.8}) {
      vehicle.wait_until(t);
      const Pose3 T_sim = sim::camera_pose_at(flight, t).T_world_cam;
      EXPECT_LT((camera_pose(vehicle.state(), {}).t - T_sim.t).norm(), 1e-9) << t;
      EXPECT_LT((camera_pose(vehicle.state(), {}).R - T_sim.R).norm(), 1e-12) << t;
    }
  }
  {  // on the ground nothing drifts; the drift starts at take-off
    SimVehicleOptions g;
    g.wind = {.steady_mps = Vec3(1, 0, 0)};
    SimVehicle vehicle(g);
    vehicle.wait_until(3.0);
    EXPECT_EQ(vehicle.state().p_world, Vec3::Zero());
    EXPECT_EQ(vehicle.state().v_world, Vec3::Zero());
    ASSERT_TRUE(vehicle.arm().ok());
    ASSERT_TRUE(vehicle.takeoff(10.0).ok());
    vehicle.wait_until(5.0);  // 1 m/s east for 2 s; climbing at 1.5 m/s
    EXPECT_NEAR(vehicle.state().p_world.x(), 2.0, 1e-12);
    EXPECT_NEAR(vehicle.state().p_world.z(), 3.0, 1e-12);
  }
}

TEST(sim_vehicle, SpeedLimitsClampTheSetpoint) {
  SimVehicle vehicle({.max_horizontal_speed_mps = 5, .max_vertical_speed_mps = 2,
                      .initial_position = Vec3(0, 0, 50)});
  const CommandResult r = vehicle.set_velocity({.v_world = Vec3(30, 40, 10)});
  ASSERT_TRUE(r.ok());
  EXPECT_NE(r.message.find("max_horizontal_speed_mps"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("max_vertical_speed_mps"), std::string::npos) << r.message;
  double last_speed = 0;
  for (int k = 1; k <= 200; ++k) {
    vehicle.wait_until(0.1 * k);
    const Vec3 v = vehicle.state().v_world;
    EXPECT_LE(v.head<2>().norm(), 5 + 1e-12);
    EXPECT_LE(v.z(), 2 + 1e-12);
    EXPECT_NEAR(v.x() * 4, v.y() * 3, 1e-12);  // the direction is kept
    EXPECT_GT(v.head<2>().norm(), last_speed);
    last_speed = v.head<2>().norm();
  }
  EXPECT_NEAR(last_speed, 5 * (1 - std::exp(-10.0)), 1e-12);
  // Within the limits nothing is clamped.
  EXPECT_EQ(vehicle.set_velocity({.v_world = Vec3(3, 4, -2)}).message, "velocity setpoint accepted");
}

TEST(sim_vehicle, TiltLimitCapsTheHorizontalSetpoint) {
  // tilt = atan(|v_sp| / (g tau)): at 10 deg the cap is g tau tan(10 deg) = 3.458 m/s.
  const double cap = kGravity * 2.0 * std::tan(deg2rad(10.0));
  EXPECT_NEAR(cap, 3.4584, 1e-4);
  SimVehicle vehicle({.max_tilt_deg = 10, .initial_position = Vec3(0, 0, 20), .initial_yaw_rad = 1.0});
  const CommandResult r = vehicle.set_velocity({.v_world = Vec3(0, -8, 0)});
  EXPECT_NE(r.message.find("max_tilt_deg"), std::string::npos) << r.message;
  for (int k = 1; k <= 50; ++k) {
    vehicle.wait_until(0.2 * k);
    EXPECT_NEAR(tilt(vehicle.state()), deg2rad(10), 1e-12);  // the step tilts at once, then holds
    EXPECT_LE(vehicle.state().v_world.norm(), cap + 1e-12);
  }
  // Below the cap, the tilt is the flight model's atan(v_sp / (g tau)).
  ASSERT_TRUE(vehicle.set_velocity({.v_world = Vec3(2, 0, 0)}).ok());
  EXPECT_NEAR(tilt(vehicle.state()), std::atan(2 / (kGravity * 2)), 1e-12);
}

TEST(sim_vehicle, TakeoffClimbsToTheAltitudeAndHovers) {
  for (double dt : {0.01, 0.3}) {
    SimVehicle vehicle({.dt_s = dt, .initial_yaw_rad = 0.4});
    EXPECT_FALSE(vehicle.state().in_air);
    EXPECT_FALSE(vehicle.state().armed);
    ASSERT_TRUE(vehicle.arm().ok());
    EXPECT_TRUE(vehicle.state().armed);
    const CommandResult r = vehicle.takeoff(10.0);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_TRUE(vehicle.state().in_air);
    vehicle.wait_until(2.0);  // 1.5 m/s
    EXPECT_NEAR(vehicle.state().p_world.z(), 3.0, 1e-12);
    EXPECT_NEAR(vehicle.state().v_world.z(), 1.5, 1e-15);
    vehicle.wait_until(10.0 / 1.5 + 1e-9);  // the altitude, reached at its exact time
    EXPECT_EQ(vehicle.state().p_world.z(), 10.0);
    vehicle.wait_until(30.0);
    const VehicleState s = vehicle.state();
    EXPECT_EQ(s.p_world, Vec3(0, 0, 10));
    EXPECT_EQ(s.v_world, Vec3::Zero());
    EXPECT_TRUE(s.in_air && s.armed && s.valid);
    EXPECT_NEAR(tilt(s), 0, 1e-15);
    EXPECT_NEAR(heading_rad(s.q_world_body), 0.4, 1e-15);
  }
}

TEST(sim_vehicle, LandDescendsTouchesDownAndDisarms) {
  for (double dt : {0.01, 0.3}) {
    SimVehicle vehicle({.dt_s = dt, .initial_position = Vec3(2, 1, 3.5)});
    ASSERT_TRUE(vehicle.set_velocity({.v_world = Vec3(1, 0, 0)}).ok());
    vehicle.wait_until(1.0);
    const double v1 = vehicle.state().v_world.x();
    const double x1 = vehicle.state().p_world.x();
    ASSERT_TRUE(vehicle.land().ok());
    EXPECT_EQ(vehicle.land().message, "land: already landing");
    vehicle.wait_until(5.0);  // 0.7 m/s for 4 s; the horizontal velocity decays toward 0
    EXPECT_NEAR(vehicle.state().p_world.z(), 3.5 - 0.7 * 4, 1e-12);
    EXPECT_NEAR(vehicle.state().v_world.z(), -0.7, 1e-15);
    EXPECT_NEAR(vehicle.state().v_world.x(), v1 * std::exp(-2.0), 1e-12);
    EXPECT_TRUE(vehicle.state().in_air);
    vehicle.wait_until(7.0);  // touch-down at t = 6
    const VehicleState s = vehicle.state();
    EXPECT_EQ(s.p_world.z(), 0.0);
    EXPECT_NEAR(s.p_world.x(), x1 + v1 * 2 * (1 - std::exp(-2.5)), 1e-12);  // stopped at t = 6
    EXPECT_EQ(s.v_world, Vec3::Zero());
    EXPECT_FALSE(s.in_air);
    EXPECT_FALSE(s.armed);
    EXPECT_EQ(vehicle.land().message, "land: already on the ground");
    // It can fly again.
    ASSERT_TRUE(vehicle.arm().ok());
    ASSERT_TRUE(vehicle.takeoff(1.0).ok());
    vehicle.wait_until(9.0);
    EXPECT_EQ(vehicle.state().p_world.z(), 1.0);
  }
}

TEST(sim_vehicle, ADescendingSetpointTouchesDownWithinAStep) {
  SimVehicle vehicle({.max_vertical_speed_mps = 3, .initial_position = Vec3(0, 0, 1)});
  ASSERT_TRUE(vehicle.set_velocity({.v_world = Vec3(0, 0, -2)}).ok());
  // z(t) = 1 - 2 (t - 2 (1 - e^{-t/2})) reaches 0 at t = 1.6026
  vehicle.wait_until(1.6);
  EXPECT_TRUE(vehicle.state().in_air);
  vehicle.wait_until(1.62);
  EXPECT_FALSE(vehicle.state().in_air);
  EXPECT_FALSE(vehicle.state().armed);
  EXPECT_EQ(vehicle.state().p_world.z(), 0.0);
}

TEST(sim_vehicle, CommandsInTheWrongStateAreRejected) {
  SimVehicle vehicle;
  const auto rejected_with = [](const CommandResult& r, const std::string& words) {
    EXPECT_EQ(r.status, CommandStatus::kRejected) << r.message;
    EXPECT_NE(r.message.find(words), std::string::npos) << r.message;
  };
  rejected_with(vehicle.takeoff(5), "not armed");
  rejected_with(vehicle.set_velocity({.v_world = Vec3(1, 0, 0)}), "on the ground");
  rejected_with(vehicle.hold(), "on the ground");
  EXPECT_TRUE(vehicle.land().ok());                  // already there
  EXPECT_TRUE(vehicle.stop(Failsafe::kHold).ok());   // nothing to stop
  EXPECT_TRUE(vehicle.arm().ok());
  EXPECT_EQ(vehicle.arm().message, "arm: already armed");
  rejected_with(vehicle.takeoff(0), "altitude_m");
  rejected_with(vehicle.takeoff(std::numeric_limits<double>::quiet_NaN()), "altitude_m");
  rejected_with(vehicle.set_velocity({.v_world = Vec3(1, 0, 0)}), "on the ground");
  EXPECT_FALSE(vehicle.state().in_air);
  ASSERT_TRUE(vehicle.takeoff(5).ok());
  EXPECT_TRUE(vehicle.takeoff(4).ok());  // a repeated take-off (a retry) sets the altitude again
  EXPECT_TRUE(vehicle.arm().ok());       // in the air: already armed
  vehicle.wait_until(10);
  EXPECT_EQ(vehicle.state().p_world.z(), 4.0);
  rejected_with(vehicle.takeoff(8), "already in the air");
  const VehicleState before = vehicle.state();
  rejected_with(vehicle.set_velocity({.v_world = Vec3(std::numeric_limits<double>::infinity(), 0, 0)}),
                "finite");
  rejected_with(vehicle.set_velocity({.yaw_rad = std::numeric_limits<double>::quiet_NaN()}), "finite");
  vehicle.wait_until(12);
  EXPECT_EQ(vehicle.state().p_world, before.p_world);  // the rejected setpoints changed nothing
}

TEST(sim_vehicle, StopHoldsOrLands) {
  SimVehicle vehicle({.initial_position = Vec3(0, 0, 2)});
  ASSERT_TRUE(vehicle.set_velocity({.v_world = Vec3(0, 2, 0)}).ok());
  vehicle.wait_until(4);
  const double v4 = vehicle.state().v_world.y();
  ASSERT_TRUE(vehicle.stop(Failsafe::kHold).ok());
  vehicle.wait_until(6);  // zero setpoint: the velocity decays with tau
  EXPECT_NEAR(vehicle.state().v_world.y(), v4 * std::exp(-1.0), 1e-12);
  EXPECT_TRUE(vehicle.state().in_air);
  ASSERT_TRUE(vehicle.stop(Failsafe::kLand).ok());
  vehicle.wait_until(6 + 2 / 0.7 + 0.01);
  EXPECT_FALSE(vehicle.state().in_air);
  EXPECT_FALSE(vehicle.state().armed);
}

TEST(sim_vehicle, YawTurnsTowardItsSetpointAtTheRateLimit) {
  SimVehicle vehicle({.max_yaw_rate_deg_s = 90, .initial_position = Vec3(0, 0, 5)});
  const auto yaw = [&] { return heading_rad(vehicle.state().q_world_body); };
  ASSERT_TRUE(vehicle.set_velocity({.yaw_rad = kPi / 2}).ok());
  vehicle.wait_until(0.5);
  EXPECT_NEAR(yaw(), kPi / 4, 1e-12);
  vehicle.wait_until(1.0);
  EXPECT_NEAR(yaw(), kPi / 2, 1e-12);
  vehicle.wait_until(3.0);
  EXPECT_NEAR(yaw(), kPi / 2, 1e-12);
  // The short way round: from 90 deg to -170 deg is 100 deg through 180.
  ASSERT_TRUE(vehicle.set_velocity({.yaw_rad = deg2rad(-170)}).ok());
  vehicle.wait_until(3.5);  // 45 deg on: 135
  EXPECT_NEAR(yaw(), deg2rad(135), 1e-12);
  vehicle.wait_until(4.0);  // 180
  EXPECT_NEAR(std::abs(yaw()), kPi, 1e-12);
  vehicle.wait_until(5.0);
  EXPECT_NEAR(yaw(), deg2rad(-170), 1e-12);
  // A setpoint without yaw keeps the heading it has; a tilted body keeps its heading exactly.
  ASSERT_TRUE(vehicle.set_velocity({.yaw_rad = 0.0}).ok());
  vehicle.wait_until(5.5);
  const double held = yaw();
  ASSERT_TRUE(vehicle.set_velocity({.v_world = Vec3(3, -2, 0)}).ok());
  vehicle.wait_until(8.0);
  EXPECT_NEAR(yaw(), held, 1e-12);
  EXPECT_GT(tilt(vehicle.state()), 0.1);
}

TEST(sim_vehicle, WaitUntilThePastDoesNothing) {
  SimVehicle vehicle({.initial_position = Vec3(0, 0, 5)});
  ASSERT_TRUE(vehicle.set_velocity({.v_world = Vec3(1, 0, 0)}).ok());
  EXPECT_TRUE(vehicle.wait_until(2.0));
  const VehicleState s = vehicle.state();
  EXPECT_TRUE(vehicle.wait_until(1.0));
  EXPECT_EQ(vehicle.now(), 2.0);
  EXPECT_EQ(vehicle.state().p_world, s.p_world);
}

TEST(sim_vehicle, StateReportsHomeAndIsValid) {
  SimVehicle vehicle({.home = Geodetic{47.4, 8.5, 420}});
  const VehicleState s = vehicle.state();
  EXPECT_TRUE(s.valid);
  ASSERT_TRUE(s.home);
  EXPECT_EQ(s.home->lat_deg, 47.4);
  EXPECT_EQ(s.time_s, 0.0);
  EXPECT_NEAR(s.q_world_body.norm(), 1.0, 1e-15);
  EXPECT_FALSE(SimVehicle().state().home);
}

TEST(sim_vehicle, CutLinkLosesTheLinkAndAppliesTheFailsafe) {
  SimVehicle vehicle({.initial_position = Vec3(0, 0, 1.4)});  // link_loss_failsafe: kLand
  ASSERT_TRUE(vehicle.set_velocity({.v_world = Vec3(2, 0, 0)}).ok());
  EXPECT_TRUE(vehicle.link_ok());
  EXPECT_TRUE(vehicle.wait_until(1.0));
  vehicle.cut_link();
  EXPECT_FALSE(vehicle.link_ok());
  EXPECT_FALSE(vehicle.wait_until(2.0));
  for (const CommandResult& r : {vehicle.arm(), vehicle.takeoff(3), vehicle.set_velocity({}),
                                 vehicle.hold(), vehicle.land(), vehicle.stop(Failsafe::kHold)}) {
    EXPECT_EQ(r.status, CommandStatus::kLinkLost) << r.message;
  }
  EXPECT_FALSE(vehicle.wait_until(3.0 + 0.01));  // 1.4 m at 0.7 m/s: down at t = 3
  EXPECT_FALSE(vehicle.state().in_air);
  EXPECT_EQ(vehicle.now(), 3.01);  // the clock runs on

  SimVehicle holding({.initial_position = Vec3(0, 0, 5), .link_loss_failsafe = Failsafe::kHold});
  ASSERT_TRUE(holding.set_velocity({.v_world = Vec3(2, 0, 0)}).ok());
  holding.wait_until(1.0);
  const double v1 = holding.state().v_world.x();
  holding.cut_link();
  holding.wait_until(3.0);
  EXPECT_TRUE(holding.state().in_air);
  EXPECT_NEAR(holding.state().v_world.x(), v1 * std::exp(-1.0), 1e-12);
}

TEST(sim_vehicle, ValidateNamesTheField) {
  const auto message = [](SimVehicleOptions o) { return o.validate(); };
  EXPECT_EQ(SimVehicleOptions{}.validate(), "");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(message({.dt_s = 0}), "dt_s must be a positive number");
  EXPECT_EQ(message({.tau_s = nan}), "tau_s must be a positive number");
  EXPECT_EQ(message({.max_horizontal_speed_mps = -1}), "max_horizontal_speed_mps must be a positive number");
  EXPECT_EQ(message({.max_vertical_speed_mps = 0}), "max_vertical_speed_mps must be a positive number");
  EXPECT_EQ(message({.max_tilt_deg = 90}), "max_tilt_deg must be in (0, 90)");
  EXPECT_EQ(message({.max_tilt_deg = nan}), "max_tilt_deg must be in (0, 90)");
  EXPECT_EQ(message({.max_yaw_rate_deg_s = 0}), "max_yaw_rate_deg_s must be a positive number");
  EXPECT_EQ(message({.takeoff_climb_rate_mps = 0}), "takeoff_climb_rate_mps must be a positive number");
  EXPECT_EQ(message({.landing_descent_rate_mps = nan}), "landing_descent_rate_mps must be a positive number");
  EXPECT_EQ(message({.wind = {.gust_time_s = 0}}), "wind.gust_time_s must be a positive number");
  EXPECT_EQ(message({.initial_position = Vec3(0, nan, 1)}), "initial_position must be finite");
  EXPECT_EQ(message({.initial_position = Vec3(0, 0, -2)}),
            "initial_position must have z >= 0 (the ground is z = 0), not -2 m");
  EXPECT_EQ(message({.initial_yaw_rad = nan}), "initial_yaw_rad must be finite");
  EXPECT_EQ(message({.home = Geodetic{91, 0, 0}}), "home.lat_deg latitude 91 deg is outside [-90, 90]");
}

// wind_compensation: an autopilot's velocity loop on the ground velocity and a loiter.
TEST(sim_vehicle, CompensatingTheWindFliesGroundRelativeSetpointsAndHolds) {
  const Vec3 w(3, -1, 0);  // steady wind, m/s
  SimVehicleOptions o = paper_start(0.01);
  o.wind = {.steady_mps = w};
  o.wind_compensation = true;
  {  // in calm air a step setpoint flies the flight model's pattern exactly
    SimVehicleOptions calm = paper_start(0.01);
    SimVehicleOptions comp = calm;
    comp.wind_compensation = true;
    SimVehicle a(calm), b(comp);
    ASSERT_TRUE(a.set_velocity({.v_world = Vec3(-2, 1, 0.5)}).ok());
    ASSERT_TRUE(b.set_velocity({.v_world = Vec3(-2, 1, 0.5)}).ok());
    a.wait_until(5.0);
    b.wait_until(5.0);
    EXPECT_EQ(a.state().p_world, b.state().p_world);
    EXPECT_EQ(a.state().v_world, b.state().v_world);
    EXPECT_EQ(a.state().q_world_body.coeffs(), b.state().q_world_body.coeffs());
  }
  {  // hovering in steady wind: at rest over its point, leaning into the wind (thrust (-w / tau, g))
    SimVehicle vehicle(o);
    vehicle.wait_until(60.0);
    const VehicleState s = vehicle.state();
    EXPECT_LT((s.p_world - o.initial_position).norm(), 1e-9);
    EXPECT_LT(s.v_world.norm(), 1e-12);
    EXPECT_NEAR(tilt(s), std::atan(w.norm() / (kGravity * o.tau_s)), 1e-12);
    EXPECT_GT((s.q_world_body * Vec3::UnitZ()).dot(-w), 0);
    SimVehicleOptions drifting = o;
    drifting.wind_compensation = false;
    SimVehicle model(drifting);
    model.wait_until(60.0);
    EXPECT_NEAR((model.state().p_world - o.initial_position).norm(), 60 * w.norm(), 1e-9);
  }
  {  // a ground-relative setpoint gives that ground velocity; hold then comes back to its point
    SimVehicle vehicle(o);
    vehicle.wait_until(60.0);
    ASSERT_TRUE(vehicle.set_velocity({.v_world = Vec3(0, 2, 0)}).ok());
    vehicle.wait_until(60.0 + 10 * o.tau_s);
    EXPECT_LT((vehicle.state().v_world - Vec3(0, 2, 0)).norm(), 1e-3);  // e^-10 of the 2 m/s step
    const Vec3 held = vehicle.state().p_world;
    ASSERT_TRUE(vehicle.hold().ok());
    vehicle.wait_until(160.0);
    EXPECT_LT((vehicle.state().p_world - held).norm(), 1e-3);
  }
  {  // take-off and landing stay over their start point
    SimVehicleOptions g = o;
    g.initial_position = Vec3::Zero();
    SimVehicle vehicle(g);
    ASSERT_TRUE(vehicle.arm().ok());
    ASSERT_TRUE(vehicle.takeoff(10.0).ok());
    vehicle.wait_until(60.0);
    EXPECT_LT(vehicle.state().p_world.head<2>().norm(), 1e-9);
    EXPECT_NEAR(vehicle.state().p_world.z(), 10.0, 1e-9);
    ASSERT_TRUE(vehicle.land().ok());
    vehicle.wait_until(90.0);
    EXPECT_FALSE(vehicle.state().in_air);
    EXPECT_LT(vehicle.state().p_world.head<2>().norm(), 1e-9);
  }
}

TEST(sim_vehicle, CompensatingHoldFollowsItsLoopInGusts) {
  // The loop feeds the wind forward, so only the air velocity's lag moves the vehicle: per axis
  // the offset x from the hold point obeys tau x'' + x' + x / (4 tau) = tau w' (docs/simulator.md).
  // Integrated here by RK4 at 2 ms against the vehicle's 100 Hz updates: the same path to 2 %.
  SimVehicleOptions o = paper_start(0.01);
  o.wind = {.steady_mps = Vec3(4, 0, 0), .gust_sigma_mps = 1.5, .gust_time_s = 4.0, .seed = 3};
  o.wind_compensation = true;
  const sim::WindField field(o.wind);
  const double tau = o.tau_s, k = 1 / (4 * tau);
  const auto w_rate = [&](double t) {
    const Vec3 ahead = field.velocity(t + 1e-5), behind = field.velocity(t - 1e-5);
    return Vec3((ahead - behind) / 2e-5);
  };
  const auto f = [&](double t, const Eigen::Vector4d& y) {  // y = (x, y, x', y')
    const Vec3 dw = w_rate(t);
    Eigen::Vector4d d;
    d << y[2], y[3], (-k * y[0] - y[2] + tau * dw.x()) / tau, (-k * y[1] - y[3] + tau * dw.y()) / tau;
    return d;
  };
  SimVehicle vehicle(o);
  Eigen::Vector4d y = Eigen::Vector4d::Zero();
  const double h = 0.002;
  double t = 0, worst_gap = 0, largest = 0;
  for (int second = 1; second <= 100; ++second) {
    for (int i = 0; i < 500; ++i, t += h) {
      const Eigen::Vector4d k1 = f(t, y), k2 = f(t + h / 2, y + h / 2 * k1), k3 = f(t + h / 2, y + h / 2 * k2),
                            k4 = f(t + h, y + h * k3);
      y += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    vehicle.wait_until(second);
    const Vec3 offset = vehicle.state().p_world - o.initial_position;
    worst_gap = std::max(worst_gap, (offset.head<2>() - y.head<2>()).norm());
    largest = std::max(largest, y.head<2>().norm());
    EXPECT_LT(std::abs(offset.z()), 1e-9);
  }
  EXPECT_GT(largest, 1.0);  // the gusts do move it
  EXPECT_LT(worst_gap, 0.02 * largest);
}

}  // namespace
}  // namespace flyloc::vehicle
