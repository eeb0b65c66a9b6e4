#include <gtest/gtest.h>

#include "flyloc/core/rotation.hpp"
#include "flyloc/pipeline/frames.hpp"

namespace flyloc {
namespace {

TEST(PoseAtTime, LinearPositionSlerpOrientationAndSpan) {
  Telemetry t;
  t.samples.push_back({1, 0.0, {R_world_cam_from_ypr(0, 0, 0), Vec3(0, 0, 0)}});
  t.samples.push_back({2, 1.0, {R_world_cam_from_ypr(deg2rad(20), 0, 0), Vec3(2, 4, 6)}});
  const auto mid = pose_at_time(t, 0.25);
  ASSERT_TRUE(mid);
  EXPECT_LT((mid->t - Vec3(0.5, 1, 1.5)).norm(), 1e-12);
  // Slerp of a pure yaw change: a quarter of the way is yaw 5 deg.
  EXPECT_LT((mid->R - R_world_cam_from_ypr(deg2rad(5), 0, 0)).norm(), 1e-12);
  EXPECT_TRUE(pose_at_time(t, 0.0));
  EXPECT_TRUE(pose_at_time(t, 1.0));
  EXPECT_FALSE(pose_at_time(t, -0.01));
  EXPECT_FALSE(pose_at_time(t, 1.01));
  EXPECT_FALSE(pose_at_time(Telemetry{}, 0.0));
}

}  // namespace
}  // namespace flyloc
