// Flight model (docs/simulator.md sec. 2): distances, speeds, bank and direction.
#include <gtest/gtest.h>

#include <cmath>

#include "flyloc/core/rotation.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::sim {
namespace {

double roll_of(const CameraSample& s) { return ypr_from_R_world_cam(s.T_world_cam.R).roll_rad; }

TEST(sim_flight, PaperProfileCovers15_5mAtFrame40) {
  const FlightOptions f;  // the defaults are the paper's profile
  EXPECT_NEAR(flight_distance(f, frame_time(f, 40)), 15.5, 0.01);
  const auto poses = simulate_flight(f);
  ASSERT_EQ(poses.size(), 40u);
  EXPECT_NEAR((poses.back().T_world_cam.t - poses.front().T_world_cam.t).norm(), 15.5, 0.01);
}

TEST(sim_flight, BriefProfileCovers64_9mAtFrame40) {
  const FlightOptions f{.max_speed_mps = 11.11};
  EXPECT_NEAR(flight_distance(f, frame_time(f, 40)), 64.9, 0.05);  // docs/math.md §1
  EXPECT_NEAR(flight_speed(f, frame_time(f, 40)), 10.9, 0.05);
}

TEST(sim_flight, HandComputedDistances) {
  const FlightOptions c{.pattern = FlightPattern::kConstant, .max_speed_mps = 2.0};
  EXPECT_DOUBLE_EQ(flight_distance(c, 3.0), 6.0);
  const FlightOptions s{
      .pattern = FlightPattern::kSine, .max_speed_mps = 2.0, .sine_period_s = 4.0};
  EXPECT_NEAR(flight_distance(s, 4.0), 4.0, 1e-12);  // a whole period at mean speed v_max / 2
  EXPECT_NEAR(flight_speed(s, 2.0), 2.0, 1e-12);     // top speed at half a period
  EXPECT_NEAR(flight_speed(s, 4.0), 0.0, 1e-12);
  const FlightOptions a{.max_speed_mps = 3.0, .time_constant_s = 2.0};
  EXPECT_NEAR(flight_distance(a, 2.0), 3.0 * (2.0 - 2.0 * (1 - std::exp(-1.0))), 1e-12);
  EXPECT_DOUBLE_EQ(flight_distance(a, 0.0), 0.0);
  const FlightOptions h{.pattern = FlightPattern::kHover};
  EXPECT_EQ(flight_distance(h, 5.0), 0.0);
  EXPECT_EQ(flight_speed(h, 5.0), 0.0);
}

TEST(sim_flight, SpeedIsTheDerivativeOfDistance) {
  for (auto pattern : {FlightPattern::kAccelerate, FlightPattern::kConstant, FlightPattern::kSine,
                       FlightPattern::kHover}) {
    const FlightOptions f{.pattern = pattern, .max_speed_mps = 3.0, .sine_period_s = 3.0};
    for (double t : {0.1, 0.7, 1.5, 2.9, 6.0}) {
      const double h = 1e-5;
      const double numeric = (flight_distance(f, t + h) - flight_distance(f, t - h)) / (2 * h);
      EXPECT_NEAR(flight_speed(f, t), numeric, 1e-7) << static_cast<int>(pattern) << " t=" << t;
    }
  }
}

TEST(sim_flight, AccelerateBanksAtAConstantAngle) {
  FlightOptions f;
  const double bank = std::atan(f.max_speed_mps / (kGravity * f.time_constant_s));
  for (const auto& s : simulate_flight(f)) EXPECT_NEAR(roll_of(s), -bank, 1e-12) << s.frame;
  f.direction = Side::kRight;
  for (const auto& s : simulate_flight(f)) EXPECT_NEAR(roll_of(s), bank, 1e-12) << s.frame;
}

TEST(sim_flight, LeftBankRaisesTheCameraRightSide) {
  const auto poses = simulate_flight(FlightOptions{});
  EXPECT_GT(poses[5].T_world_cam.R.col(0).z(), 0.01);  // camera x axis points up: right side high
}

TEST(sim_flight, BankFollowsAccelerationPlusDrag) {
  const FlightOptions f{.pattern = FlightPattern::kSine, .max_speed_mps = 3.9, .sine_period_s = 4};
  for (double t : {0.3, 1.0, 2.5, 3.4}) {
    const double h = 1e-5;
    const double a = (flight_speed(f, t + h) - flight_speed(f, t - h)) / (2 * h);
    const double expected = std::atan((a + flight_speed(f, t) / f.time_constant_s) / kGravity);
    EXPECT_NEAR(bank_angle(f, t), expected, 1e-8) << t;
  }
  EXPECT_LT(bank_angle(f, 3.4), 0.0);  // braking hard enough to bank the other way
}

TEST(sim_flight, StabilisedAndHoverDoNotRoll) {
  for (const auto& s : simulate_flight({.stabilised = true})) EXPECT_NEAR(roll_of(s), 0.0, 1e-15);
  for (const auto& s : simulate_flight({.pattern = FlightPattern::kHover})) {
    EXPECT_NEAR(roll_of(s), 0.0, 1e-15);
  }
}

TEST(sim_flight, LookingNorthFlyingLeftMovesWest) {
  FlightOptions f;
  const auto left = simulate_flight(f);
  f.direction = Side::kRight;
  const auto right = simulate_flight(f);
  for (std::size_t i = 0; i < left.size(); ++i) {
    const double s = flight_distance(f, left[i].time_s);
    EXPECT_LT((left[i].T_world_cam.t - (f.start_position + Vec3(-s, 0, 0))).norm(), 1e-12);
    EXPECT_LT((right[i].T_world_cam.t - (f.start_position + Vec3(s, 0, 0))).norm(), 1e-12);
    EXPECT_LT((left[i].T_world_cam.R.col(2) - Vec3(0, 1, 0)).norm(), 1e-12);  // looks north
  }
}

TEST(sim_flight, LookingEastFlyingLeftMovesNorth) {
  const FlightOptions f{.start_position = Vec3(5, -3, 10), .camera_yaw_deg = 90,
                        .camera_pitch_deg = -20};
  EXPECT_LT((flight_direction(f) - Vec3(0, 1, 0)).norm(), 1e-12);
  const auto poses = simulate_flight(f);
  const Vec3 forward = poses[10].T_world_cam.R.col(2);
  EXPECT_NEAR(forward.x(), std::cos(deg2rad(20)), 1e-12);  // east, tilted down by 20 deg
  EXPECT_NEAR(forward.z(), -std::sin(deg2rad(20)), 1e-12);
  const Vec3 moved = poses[10].T_world_cam.t - f.start_position;
  EXPECT_LT((moved - flight_distance(f, poses[10].time_s) * Vec3(0, 1, 0)).norm(), 1e-12);
  // The flight stays perpendicular to the optical axis in the horizontal plane.
  EXPECT_NEAR(moved.dot(forward), 0.0, 1e-12);
}

TEST(sim_flight, ForwardFliesAlongTheHorizontalProjectionOfTheOpticalAxis) {
  for (double pitch : {0.0, -20.0, -45.0, 30.0}) {
    FlightOptions f{.direction = Side::kForward, .start_position = Vec3(5, -3, 10),
                    .camera_yaw_deg = 33, .camera_pitch_deg = pitch};
    const auto forward = simulate_flight(f);
    f.direction = Side::kBackward;
    const auto backward = simulate_flight(f);
    for (std::size_t i = 1; i < forward.size(); ++i) {
      const Vec3 axis = forward[i].T_world_cam.R.col(2);
      const Vec3 heading = Vec3(axis.x(), axis.y(), 0).normalized();
      const double s = flight_distance(f, forward[i].time_s);
      EXPECT_LT((forward[i].T_world_cam.t - (f.start_position + s * heading)).norm(), 1e-12) << i;
      EXPECT_LT((backward[i].T_world_cam.t - (f.start_position - s * heading)).norm(), 1e-12) << i;
    }
    EXPECT_LT((flight_direction(f) + Vec3(std::sin(deg2rad(33)), std::cos(deg2rad(33)), 0)).norm(),
              1e-15);
  }
  // Looking north, forward is north; looking east, forward is east.
  EXPECT_LT((flight_direction({.direction = Side::kForward}) - Vec3(0, 1, 0)).norm(), 1e-15);
  EXPECT_LT((flight_direction({.direction = Side::kForward, .camera_yaw_deg = 90}) - Vec3(1, 0, 0))
                .norm(), 1e-15);
}

TEST(sim_flight, ForwardAndBackwardDoNotRollOrChangeThePitch) {
  // The airframe pitches by the bank angle (7.7 deg for the paper profile); the gimbal takes it up.
  for (Side side : {Side::kForward, Side::kBackward}) {
    for (auto pattern : {FlightPattern::kAccelerate, FlightPattern::kSine}) {
      const FlightOptions f{.pattern = pattern, .direction = side, .camera_yaw_deg = 120,
                            .camera_pitch_deg = -10};
      for (const auto& s : simulate_flight(f)) {
        const auto a = ypr_from_R_world_cam(s.T_world_cam.R);
        EXPECT_NEAR(a.roll_rad, 0.0, 1e-12) << s.frame;
        EXPECT_NEAR(a.pitch_rad, deg2rad(-10), 1e-12) << s.frame;
        EXPECT_NEAR(a.yaw_rad, deg2rad(120), 1e-12) << s.frame;
      }
      EXPECT_GT(std::abs(bank_angle(f, 1.0)), 0.01);  // the airframe does tilt
    }
  }
}

TEST(sim_flight, ClimbRateChangesHeightLinearly) {
  const FlightOptions level{.start_position = Vec3(1, 2, 20), .camera_pitch_deg = -30,
                            .wind = {.steady_mps = Vec3(0.3, -0.2, 4), .gust_sigma_mps = 0.5}};
  for (double rate : {-1.5, 0.75}) {
    FlightOptions f = level;
    f.climb_rate_mps = rate;
    const auto flat = simulate_flight(level);
    const auto poses = simulate_flight(f);
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const double t = poses[i].time_s;
      EXPECT_NEAR(poses[i].T_world_cam.t.z(), 20 + rate * t, 1e-12) << i;
      // Horizontal motion (flight and wind) and attitude as in the level flight.
      EXPECT_EQ(poses[i].T_world_cam.t.head<2>(), flat[i].T_world_cam.t.head<2>()) << i;
      EXPECT_EQ(poses[i].T_world_cam.R, flat[i].T_world_cam.R) << i;
      EXPECT_NEAR(camera_pose_at(f, t + 0.05).T_world_cam.t.z(), 20 + rate * (t + 0.05), 1e-12);
    }
  }
}

TEST(sim_flight, FramesAndTimes) {
  const auto poses = simulate_flight({.num_frames = 3, .first_frame = 7, .frame_interval_s = 0.5});
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_EQ(poses[0].frame, 7);
  EXPECT_EQ(poses[2].frame, 9);
  EXPECT_DOUBLE_EQ(poses[0].time_s, 0.0);
  EXPECT_DOUBLE_EQ(poses[2].time_s, 1.0);
  EXPECT_LT((poses[0].T_world_cam.t - Vec3(0, 0, 1.5)).norm(), 1e-15);  // first image at start
}

}  // namespace
}  // namespace flyloc::sim
