// Camera pose from the body pose and the mount (include/flyloc/vehicle/mount.hpp).
#include "flyloc/vehicle/mount.hpp"

#include <gtest/gtest.h>

#include "flyloc/core/random.hpp"
#include "flyloc/core/rotation.hpp"

namespace flyloc::vehicle {
namespace {

VehicleState level_body(double heading, const Vec3& p = Vec3::Zero()) {
  VehicleState s;
  s.p_world = p;
  s.q_world_body = Quat(Eigen::AngleAxisd(heading, Vec3::UnitZ()));
  s.valid = true;
  return s;
}

double max_abs(const Mat3& A) { return A.cwiseAbs().maxCoeff(); }

TEST(vehicle_mount, LevelBodyWithZeroMountIsSimsCameraAtYawAndPitchZero) {
  // Heading north (ENU yaw 90 deg): the camera looks along body x = north, as sim's camera at
  // camera_yaw_deg 0, pitch 0, roll 0: x east (right), y down, z north.
  const Pose3 T = camera_pose(level_body(kPi / 2, Vec3(1, 2, 3)), {});
  EXPECT_LT(max_abs(T.R - R_world_cam_from_ypr(0, 0, 0)), 1e-15);
  Mat3 expected;
  expected << 1, 0, 0,
              0, 0, 1,
              0, -1, 0;
  EXPECT_LT(max_abs(T.R - expected), 1e-15);
  EXPECT_EQ(T.t, Vec3(1, 2, 3));  // no lever arm
  // Heading east: looking east, right is south.
  const Pose3 E = camera_pose(level_body(0), {});
  EXPECT_LT((E.R.col(2) - Vec3(1, 0, 0)).norm(), 1e-15);
  EXPECT_LT((E.R.col(0) - Vec3(0, -1, 0)).norm(), 1e-15);
  EXPECT_LT((E.R.col(1) - Vec3(0, 0, -1)).norm(), 1e-15);
}

TEST(vehicle_mount, MountAnglesHaveTheTelemetrysMeaning) {
  // On a level body, heading h plus mount yaw y (counter-clockwise) is sim's yaw pi/2 - h - y
  // (clockwise from north); pitch and roll are the telemetry's. Seeded loop plus edge cases.
  SeededRandom rng(11);
  struct Case {
    double heading, yaw, pitch, roll;
  };
  std::vector<Case> cases = {{0, 0, -kPi / 2, 0}, {kPi, 0, kPi / 2 - 1e-9, 0.3},
                             {-kPi, kPi, 0, -kPi}, {1.0, -0.5, -deg2rad(30), 0}};
  for (int k = 0; k < 200; ++k) {
    cases.push_back({2 * kPi * (rng.uniform() - 0.5), 2 * kPi * (rng.uniform() - 0.5),
                     kPi * (rng.uniform() - 0.5), 2 * kPi * (rng.uniform() - 0.5)});
  }
  for (const Case& c : cases) {
    const CameraMount mount{.yaw_rad = c.yaw, .pitch_rad = c.pitch, .roll_rad = c.roll};
    const Mat3 R = camera_pose(level_body(c.heading), mount).R;
    EXPECT_LT(max_abs(R - R_world_cam_from_ypr(kPi / 2 - c.heading - c.yaw, c.pitch, c.roll)), 1e-12)
        << c.heading << " " << c.yaw << " " << c.pitch << " " << c.roll;
    EXPECT_LT(max_abs(R.transpose() * R - Mat3::Identity()), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
  }
  // Pitch -90 deg looks straight down, camera y (down in the image) toward body -x.
  const Mat3 down = R_body_cam({.pitch_rad = -kPi / 2});
  EXPECT_LT((down.col(2) - Vec3(0, 0, -1)).norm(), 1e-15);
  EXPECT_LT((down.col(1) - Vec3(-1, 0, 0)).norm(), 1e-15);
  // Positive roll turns camera x downward.
  EXPECT_LT(R_body_cam({.roll_rad = 0.2}).col(0).z(), 0);
}

TEST(vehicle_mount, GimbalKeepsOnlyTheHeading) {
  // A body banked 20 deg about its x axis and pitched 10 deg nose down, heading 30 deg.
  const double heading = deg2rad(30);
  VehicleState tilted = level_body(heading, Vec3(4, 5, 6));
  tilted.q_world_body = tilted.q_world_body * Quat(Eigen::AngleAxisd(deg2rad(10), Vec3::UnitY())) *
                        Quat(Eigen::AngleAxisd(deg2rad(20), Vec3::UnitX()));
  EXPECT_NEAR(heading_rad(tilted.q_world_body), heading, 1e-15);
  const CameraMount mount{.yaw_rad = 0.1, .pitch_rad = -0.4, .roll_rad = 0.05};
  CameraMount gimbal = mount;
  gimbal.gimbal_stabilised = true;
  const Pose3 stabilised = camera_pose(tilted, gimbal);
  EXPECT_LT(max_abs(stabilised.R - camera_pose(level_body(heading), mount).R), 1e-15);
  EXPECT_EQ(stabilised.t, tilted.p_world);
  // Without the gimbal the body's attitude turns the camera: R_world_body R_body_cam.
  const Pose3 rigid = camera_pose(tilted, mount);
  EXPECT_LT(max_abs(rigid.R - tilted.q_world_body.toRotationMatrix() * R_body_cam(mount)), 1e-15);
  EXPECT_GT(max_abs(rigid.R - stabilised.R), 0.1);
}

TEST(vehicle_mount, HeadingOfAVerticalBodyIsZero) {
  const Quat nose_up(Eigen::AngleAxisd(-kPi / 2, Vec3::UnitY()));  // body x straight up
  EXPECT_NEAR((nose_up * Vec3::UnitX()).z(), 1.0, 1e-15);
  EXPECT_NEAR(heading_rad(nose_up), 0.0, 1e-12);
}

}  // namespace
}  // namespace flyloc::vehicle
