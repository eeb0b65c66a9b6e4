#include <gtest/gtest.h>

#include <random>

#include "flyloc/core/error.hpp"
#include "flyloc/core/records.hpp"
#include "flyloc/core/rotation.hpp"

namespace flyloc {
namespace {

TEST(Rotation, HandComputedCases) {
  // Level, looking north: camera x east, y down, z north.
  Mat3 R = R_world_cam_from_ypr(0, 0, 0);
  EXPECT_LT((R.col(0) - Vec3(1, 0, 0)).norm(), 1e-15);
  EXPECT_LT((R.col(1) - Vec3(0, 0, -1)).norm(), 1e-15);
  EXPECT_LT((R.col(2) - Vec3(0, 1, 0)).norm(), 1e-15);
  // Yaw 90 deg: looking east, camera x points south.
  R = R_world_cam_from_ypr(deg2rad(90), 0, 0);
  EXPECT_LT((R.col(2) - Vec3(1, 0, 0)).norm(), 1e-15);
  EXPECT_LT((R.col(0) - Vec3(0, -1, 0)).norm(), 1e-15);
  // Pitch +30 deg: the optical axis rises.
  R = R_world_cam_from_ypr(0, deg2rad(30), 0);
  EXPECT_NEAR(R(2, 2), 0.5, 1e-15);
  // Roll +10 deg turns the camera's x axis downward.
  R = R_world_cam_from_ypr(0, 0, deg2rad(10));
  EXPECT_NEAR(R(2, 0), -std::sin(deg2rad(10)), 1e-15);
}

TEST(Rotation, IsARotationAndRoundTrips) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> yaw(-kPi, kPi), pitch(-1.5, 1.5), roll(-kPi, kPi);
  for (int i = 0; i < 1000; ++i) {
    const double y = yaw(rng), p = pitch(rng), r = roll(rng);
    const Mat3 R = R_world_cam_from_ypr(y, p, r);
    EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
    const auto back = ypr_from_R_world_cam(R);
    EXPECT_LT((R_world_cam_from_ypr(back.yaw_rad, back.pitch_rad, back.roll_rad) - R).norm(), 1e-12);
  }
  // Straight down: yaw is undefined but the rotation still round-trips.
  const Mat3 down = R_world_cam_from_ypr(0.7, -kPi / 2, 0.2);
  const auto b = ypr_from_R_world_cam(down);
  EXPECT_LT((R_world_cam_from_ypr(b.yaw_rad, b.pitch_rad, b.roll_rad) - down).norm(), 1e-9);
}

TEST(Pose3, InverseAndMapping) {
  Pose3 T;
  T.R = R_world_cam_from_ypr(0.3, -0.2, 0.1);
  T.t = Vec3(1, 2, 3);
  const Vec3 p(4, -5, 6);
  EXPECT_LT((T.inverse() * (T * p) - p).norm(), 1e-14);
}

TEST(InputError, NamesFileLineAndField) {
  const InputError e("telemetry.csv", 12, "x_m", "not a number: 'abc'");
  EXPECT_STREQ(e.what(), "telemetry.csv:12: 'x_m': not a number: 'abc'");
  EXPECT_EQ(e.line(), 12);
  EXPECT_EQ(e.field(), "x_m");
  EXPECT_STREQ(InputError("--frames", 0, "", "bad").what(), "--frames: bad");
}

TEST(Telemetry, FindByFrame) {
  Telemetry t;
  for (int f : {1, 2, 5}) t.samples.push_back({f, f * 0.2, {}});
  EXPECT_EQ(t.find(5)->frame, 5);
  EXPECT_EQ(t.find(3), nullptr);
  EXPECT_EQ(t.find(0), nullptr);
}

}  // namespace
}  // namespace flyloc
