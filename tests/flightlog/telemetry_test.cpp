#include "flyloc/flightlog/telemetry.hpp"

#include <gtest/gtest.h>

#include "flyloc/core/error.hpp"
#include "flyloc/vehicle/ned_enu.hpp"

namespace flyloc::flightlog {
namespace {

constexpr double kDeg = kPi / 180.0;

// The camera's axes in the world (columns of R_world_cam).
Mat3 axes(const Quat& q) { return q.toRotationMatrix(); }

void expect_near(const Vec3& a, const Vec3& b) { EXPECT_LT((a - b).norm(), 1e-12) << a.transpose() << " vs " << b.transpose(); }

const Vec3 kEast(1, 0, 0), kNorth(0, 1, 0), kUp(0, 0, 1);

Quat ned_euler(double roll_deg, double pitch_deg, double yaw_deg) {
  return vehicle::q_ned_frd_from_euler(roll_deg * kDeg, pitch_deg * kDeg, yaw_deg * kDeg);
}

TEST(CameraAttitude, ALevelBodyHeadingNorthWithAZeroMountLooksNorthWithItsXEast) {
  const Mat3 R = axes(camera_attitude_from_body(Quat::Identity(), {}));
  expect_near(R.col(2), kNorth);  // optical axis = body forward
  expect_near(R.col(0), kEast);   // image right = body right
  expect_near(R.col(1), -kUp);    // image down = down
}

TEST(CameraAttitude, TheBodyYawTurnsTheCameraClockwiseFromNorth) {
  // NED yaw 90 deg: heading east.
  const Mat3 R = axes(camera_attitude_from_body(ned_euler(0, 0, 90), {}));
  expect_near(R.col(2), kEast);
  expect_near(R.col(0), -kNorth);
}

TEST(CameraAttitude, AMountPitchedDownMatchesAGimbalPitchedDownInTheEarthFrame) {
  vehicle::CameraMount down{.pitch_rad = -90 * kDeg};
  const Mat3 from_mount = axes(camera_attitude_from_body(Quat::Identity(), down));
  expect_near(from_mount.col(2), -kUp);
  const LogGimbal g{.q = ned_euler(0, -90, 0), .reference = GimbalReference::kEarth};
  const Mat3 from_gimbal = axes(camera_attitude_from_gimbal(g, Quat::Identity()));
  EXPECT_LT((from_mount - from_gimbal).norm(), 1e-12);
}

TEST(CameraAttitude, AGimbalInTheEarthFrameIgnoresTheBody) {
  const LogGimbal g{.q = ned_euler(0, -30, 45), .reference = GimbalReference::kEarth};
  const Mat3 a = axes(camera_attitude_from_gimbal(g, Quat::Identity()));
  const Mat3 b = axes(camera_attitude_from_gimbal(g, ned_euler(10, 5, 120)));
  EXPECT_LT((a - b).norm(), 1e-12);
  // 30 deg below the horizon, toward north-east.
  EXPECT_NEAR(a.col(2).z(), -std::sin(30 * kDeg), 1e-12);
  EXPECT_NEAR(a.col(2).x(), a.col(2).y(), 1e-12);
}

TEST(CameraAttitude, AGimbalWithVehicleYawTakesOnlyTheBodysHeading) {
  // The body heads east, rolled and pitched; a level gimbal at relative yaw 0 looks east, level.
  const LogGimbal g{.q = Quat::Identity(), .reference = GimbalReference::kEarthVehicleYaw};
  const Mat3 R = axes(camera_attitude_from_gimbal(g, ned_euler(20, 10, 90)));
  expect_near(R.col(2), kEast);
  expect_near(R.col(1), -kUp);
}

TEST(CameraAttitude, AGimbalInTheBodyFrameTurnsWithTheBody) {
  // The body pitched 10 deg nose up, heading north; the gimbal 40 deg down relative to it.
  const LogGimbal g{.q = ned_euler(0, -40, 0), .reference = GimbalReference::kBody};
  const Mat3 R = axes(camera_attitude_from_gimbal(g, ned_euler(0, 10, 0)));
  expect_near(R.col(2), Vec3(0, std::cos(30 * kDeg), -std::sin(30 * kDeg)));
}

TEST(CameraAttitude, TheBodyPathAgreesWithTheSimulatedVehiclesCameraPose) {
  const Quat q_ned_frd = ned_euler(7, -4, 33);
  const vehicle::CameraMount mount{.yaw_rad = 0.3, .pitch_rad = -0.5, .roll_rad = 0.1};
  vehicle::VehicleState state;
  state.q_world_body = vehicle::q_enu_flu_from_ned_frd(q_ned_frd);
  const Mat3 expected = vehicle::camera_pose(state, mount).R;
  EXPECT_LT((axes(camera_attitude_from_body(q_ned_frd, mount)) - expected).norm(), 1e-12);
  vehicle::CameraMount stabilised = mount;
  stabilised.gimbal_stabilised = true;
  EXPECT_LT((axes(camera_attitude_from_body(q_ned_frd, stabilised)) - vehicle::camera_pose(state, stabilised).R).norm(),
            1e-12);
}

FlightLog two_second_log() {
  FlightLog log;
  log.source = "f.tlog";
  log.format = "tlog";
  log.positions = {{.time_s = 0, .geodetic = Geodetic{-35.0, 149.0, 600.0}},
                   {.time_s = 1, .geodetic = Geodetic{-35.0 + 1e-4, 149.0, 610.0}}};
  log.attitudes = {{.time_s = 0, .q_ned_frd = ned_euler(0, 0, 0)}, {.time_s = 1, .q_ned_frd = ned_euler(0, 0, 90)}};
  return log;
}

TEST(TelemetryFromLog, GeodeticPositionsBecomeEnuAboutTheFirstPosition) {
  LogPoseSummary summary;
  const TelemetryStreams s = telemetry_from_log(two_second_log(), {}, &summary);
  ASSERT_EQ(s.positions.size(), 2u);
  EXPECT_LT(s.positions[0].p_world.norm(), 1e-9);
  // 1e-4 deg of latitude is about 11.09 m north at -35 deg; 10 m up (less the Earth's curvature).
  EXPECT_NEAR(s.positions[1].p_world.y(), 11.09, 0.01);
  EXPECT_NEAR(s.positions[1].p_world.z(), 10.0, 0.01);
  ASSERT_TRUE(s.origin.has_value());
  EXPECT_EQ(s.origin->lat_deg, -35.0);
  EXPECT_EQ(summary.position_source, "geodetic");
  EXPECT_EQ(summary.attitude_source, "mount");
  expect_near(axes(s.attitudes[1].q_world_cam).col(2), kEast);
}

TEST(TelemetryFromLog, TheGimbalWinsWhenTheLogHasOneUnlessTheMountIsAskedFor) {
  FlightLog log = two_second_log();
  log.gimbal = {{.time_s = 0.25, .q = ned_euler(0, -90, 0), .reference = GimbalReference::kEarthVehicleYaw},
                {.time_s = 0.5, .q = ned_euler(0, -90, 0), .reference = GimbalReference::kEarthVehicleYaw},
                {.time_s = 2.0, .q = ned_euler(0, -90, 0), .reference = GimbalReference::kEarthVehicleYaw}};
  LogPoseSummary summary;
  const TelemetryStreams s = telemetry_from_log(log, {}, &summary);
  ASSERT_EQ(s.attitudes.size(), 2u);  // the sample at 2 s is past the vehicle's attitudes
  expect_near(axes(s.attitudes[0].q_world_cam).col(2), -kUp);
  EXPECT_EQ(summary.attitude_source, "gimbal (vehicle yaw)");
  const TelemetryStreams m = telemetry_from_log(log, {.attitude = CameraAttitudeSource::kMount});
  EXPECT_EQ(m.attitudes.size(), 2u);
  EXPECT_EQ(m.attitudes[0].time_s, 0.0);
}

TEST(TelemetryFromLog, LocalNedPositionsKeepTheLogsOrigin) {
  FlightLog log = two_second_log();
  log.positions = {{.time_s = 0, .local_ned = Vec3(1, 2, -3)}, {.time_s = 1, .local_ned = Vec3(4, 5, -6)}};
  log.local_origin = Geodetic{47.0, 8.0, 400.0};
  const TelemetryStreams s = telemetry_from_log(log, {});
  expect_near(s.positions[0].p_world, Vec3(2, 1, 3));
  ASSERT_TRUE(s.origin.has_value());
  EXPECT_EQ(s.origin->lat_deg, 47.0);
}

TEST(TelemetryFromLog, ALogThatCannotGivePosesSaysWhy) {
  FlightLog few = two_second_log();
  few.positions.pop_back();
  EXPECT_THROW((void)telemetry_from_log(few, {}), InputError);
  FlightLog no_attitude = two_second_log();
  no_attitude.attitudes.clear();
  try {
    (void)telemetry_from_log(no_attitude, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "f.tlog");
    EXPECT_NE(std::string(e.what()).find("no attitude"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)telemetry_from_log(two_second_log(), {.attitude = CameraAttitudeSource::kGimbal}), InputError);
}

}  // namespace
}  // namespace flyloc::flightlog
