#include "flyloc/io/telemetry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "flyloc/core/rotation.hpp"
#include "flyloc/geodesy/local_frame.hpp"
#include "io_test_util.hpp"

namespace flyloc::io {
namespace {

using flyloc::testing::expect_input_error;
using flyloc::testing::TempDir;

// A level camera looking north: x_cam = east, y_cam = down, z_cam = north, i.e. a rotation of
// -90 deg about east: q = (cos 45, -sin 45, 0, 0).
const Mat3 kNorthLevel = R_world_cam_from_ypr(0, 0, 0);

std::string full(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

TEST(Telemetry, XyzAndQuaternion) {
  const TempDir dir;
  const Quat q(Eigen::AngleAxisd(0.7, Vec3(1, -2, 3).normalized()));
  // Columns in an unusual order, an unknown column, spaces, \r\n, a trailing blank line.
  const auto path =
      dir.write("t.csv",
                "time_s, frame, qw,qx,qy,qz, battery, x_m,y_m,z_m\r\n"
                "0.0, 1, 0.70710678118654757, -0.70710678118654757, 0, 0, 97, 0, 0, 1.5\r\n"
                "0.4, 3, " +
                    full(q.w()) + "," + full(q.x()) + "," + full(q.y()) + "," + full(q.z()) +
                    ", 96, -1.5, 0.25, 2\r\n\r\n");
  const Telemetry t = read_telemetry(path);
  ASSERT_EQ(t.samples.size(), 2U);
  EXPECT_FALSE(t.origin);
  EXPECT_EQ(t.samples[0].frame, 1);
  EXPECT_EQ(t.samples[1].frame, 3);
  EXPECT_EQ(t.samples[1].time_s, 0.4);
  EXPECT_EQ(t.samples[0].T_world_cam.t, Vec3(0, 0, 1.5));
  EXPECT_EQ(t.samples[1].T_world_cam.t, Vec3(-1.5, 0.25, 2.0));
  EXPECT_LT((t.samples[0].T_world_cam.R - kNorthLevel).norm(), 1e-15);
  EXPECT_LT((t.samples[1].T_world_cam.R - q.toRotationMatrix()).norm(), 1e-15);
}

TEST(Telemetry, QuaternionIsNormalised) {
  const TempDir dir;
  const auto path =
      dir.write("t.csv", "frame,time_s,x_m,y_m,z_m,qw,qx,qy,qz\n1,0,0,0,0,1.0009,0,0,0\n");
  EXPECT_LT((read_telemetry(path).samples[0].T_world_cam.R - Mat3::Identity()).norm(), 1e-15);
}

TEST(Telemetry, YawPitchRollDegrees) {
  const TempDir dir;
  const auto path = dir.write("t.csv",
                              "frame,time_s,x_m,y_m,z_m,yaw_deg,pitch_deg,roll_deg\n"
                              "1,0,0,0,0,30,-10,5\n2,0.2,1,0,0,-120,45,-3\n");
  const Telemetry t = read_telemetry(path);
  EXPECT_LT(
      (t.samples[0].T_world_cam.R - R_world_cam_from_ypr(deg2rad(30), deg2rad(-10), deg2rad(5)))
          .norm(),
      1e-15);
  EXPECT_LT(
      (t.samples[1].T_world_cam.R - R_world_cam_from_ypr(deg2rad(-120), deg2rad(45), deg2rad(-3)))
          .norm(),
      1e-15);
  // yaw 30: the optical axis points 30 deg east of north, level-ish.
  EXPECT_GT(t.samples[0].T_world_cam.R(0, 2), 0);
}

TEST(Telemetry, QuaternionWinsOverYawPitchRoll) {
  const TempDir dir;
  const auto path = dir.write("t.csv",
                              "frame,time_s,x_m,y_m,z_m,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg\n"
                              "1,0,0,0,0,1,0,0,0,90,0,0\n");
  EXPECT_LT((read_telemetry(path).samples[0].T_world_cam.R - Mat3::Identity()).norm(), 1e-15);
}

TEST(Telemetry, LatLonAtFirstRow) {
  const TempDir dir;
  const auto path = dir.write("t.csv",
                              "frame,time_s,lat_deg,lon_deg,alt_m,yaw_deg,pitch_deg,roll_deg\n"
                              "1,0,45,7,300,0,0,0\n2,0.2,45.001,7,310,0,0,0\n");
  const Telemetry t = read_telemetry(path);
  ASSERT_TRUE(t.origin);
  EXPECT_EQ(t.origin->lat_deg, 45.0);
  EXPECT_EQ(t.origin->lon_deg, 7.0);
  EXPECT_EQ(t.origin->alt_m, 300.0);
  EXPECT_LT(t.samples[0].T_world_cam.t.norm(), 1e-9);
  // 0.001 deg of latitude at 45 deg is 111.13 m north (see geodesy tests); 10 m up.
  EXPECT_NEAR(t.samples[1].T_world_cam.t.y(), 111.132, 0.01);
  EXPECT_NEAR(t.samples[1].T_world_cam.t.z(), 10.0, 0.01);
}

TEST(Telemetry, LatLonAtGivenOrigin) {
  const TempDir dir;
  const auto path = dir.write("t.csv",
                              "frame,time_s,lat_deg,lon_deg,alt_m,yaw_deg,pitch_deg,roll_deg\n"
                              "1,0,45.001,7.001,300,0,0,0\n");
  const Geodetic origin{45, 7, 290};
  const Telemetry t = read_telemetry(path, {.origin = origin});
  ASSERT_TRUE(t.origin);
  EXPECT_EQ(t.origin->alt_m, 290.0);
  const Vec3 expected = LocalFrame(origin).to_enu({45.001, 7.001, 300});
  EXPECT_LT((t.samples[0].T_world_cam.t - expected).norm(), 1e-9);
  EXPECT_GT(expected.x(), 78.0);  // east, north and up of the given origin
  EXPECT_GT(expected.y(), 111.0);
}

TEST(Telemetry, XyzWinsOverLatLon) {
  const TempDir dir;
  const auto path =
      dir.write("t.csv",
                "frame,time_s,x_m,y_m,z_m,lat_deg,lon_deg,alt_m,yaw_deg,pitch_deg,roll_deg\n"
                "1,0,5,6,7,45,7,300,0,0,0\n");
  const Telemetry plain = read_telemetry(path);
  EXPECT_EQ(plain.samples[0].T_world_cam.t, Vec3(5, 6, 7));
  EXPECT_FALSE(plain.origin);
  const Telemetry tied = read_telemetry(path, {.origin = Geodetic{1, 2, 3}});
  EXPECT_EQ(tied.samples[0].T_world_cam.t, Vec3(5, 6, 7));
  ASSERT_TRUE(tied.origin);
  EXPECT_EQ(tied.origin->lat_deg, 1.0);
}

Telemetry sample_telemetry() {
  Telemetry t;
  for (int i = 0; i < 5; ++i) {
    const double a = 0.37 * i + 0.1;
    t.samples.push_back(
        {10 + i,
         0.1 * i,
         {R_world_cam_from_ypr(a, -0.3 * a, 0.2 - a), Vec3(a, -a / 3, 1.5 + a * a)}});
  }
  return t;
}

void expect_same_samples(const Telemetry& a, const Telemetry& b, double position_tol) {
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    EXPECT_EQ(a.samples[i].frame, b.samples[i].frame);
    EXPECT_EQ(a.samples[i].time_s, b.samples[i].time_s);
    EXPECT_LE((a.samples[i].T_world_cam.t - b.samples[i].T_world_cam.t).norm(), position_tol);
    EXPECT_LT((a.samples[i].T_world_cam.R - b.samples[i].T_world_cam.R).norm(), 1e-15);
  }
}

TEST(Telemetry, RoundTrip) {
  const TempDir dir;
  const Telemetry t = sample_telemetry();
  write_telemetry(dir.path("t.csv"), t);
  EXPECT_EQ(dir.read("t.csv"), telemetry_to_csv(t));
  EXPECT_EQ(dir.read("t.csv").substr(0, dir.read("t.csv").find('\n')),
            "frame,time_s,x_m,y_m,z_m,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg");
  const Telemetry back = read_telemetry(dir.path("t.csv"));
  EXPECT_FALSE(back.origin);
  expect_same_samples(back, t, 0.0);  // positions exact: shortest round-trip digits
}

TEST(Telemetry, RoundTripWithOrigin) {
  const TempDir dir;
  Telemetry t = sample_telemetry();
  t.origin = Geodetic{45.5, -73.6, 50};
  write_telemetry(dir.path("t.csv"), t);
  // x/y/z win over lat/lon, and the origin is not in the file: the reader is given it again.
  const Telemetry back = read_telemetry(dir.path("t.csv"), {.origin = t.origin});
  ASSERT_TRUE(back.origin);
  EXPECT_EQ(back.origin->lon_deg, -73.6);
  expect_same_samples(back, t, 0.0);
  // The lat/lon columns alone give the same positions: hide x/y/z by renaming them.
  std::string text = dir.read("t.csv");
  text.replace(text.find("x_m,y_m,z_m"), 11, "e_m,n_m,u_m");
  const auto lla_only = dir.write("lla.csv", text);
  expect_same_samples(read_telemetry(lla_only, {.origin = t.origin}), t, 1e-6);
}

// One test per error of docs/formats.md: file, line and column are named.
TEST(Telemetry, Errors) {
  const TempDir dir;
  const std::string header = "frame,time_s,x_m,y_m,z_m,qw,qx,qy,qz\n";
  const std::string row1 = "1,0,0,0,0,1,0,0,0\n";
  const auto fails = [&](const std::string& name, const std::string& content, int line,
                         const std::string& field) {
    const auto path = dir.write(name, content);
    return expect_input_error([&] { (void)read_telemetry(path); }, path, line, field);
  };
  expect_input_error([&] { (void)read_telemetry(dir.path("none.csv")); }, dir.path("none.csv"), 0,
                     "");
  fails("empty.csv", "", 0, "");
  EXPECT_NE(fails("noheader.csv", row1 + "2,0.2,0,0,0,1,0,0,0\n", 1, "").find("no header"),
            std::string::npos);
  EXPECT_NE(fails("noframe.csv", "time_s,x_m,y_m,z_m,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n", 1, "frame")
                .find("telemetry needs frame, time_s;"),
            std::string::npos);
  fails("notime.csv", "frame,x_m,y_m,z_m,qw,qx,qy,qz\n1,0,0,0,1,0,0,0\n", 1, "time_s");
  const std::string what = fails("nopos.csv", "frame,time_s,qw,qx,qy,qz\n1,0,1,0,0,0\n", 1, "x_m");
  EXPECT_NE(what.find("x_m,y_m,z_m or lat_deg,lon_deg,alt_m"), std::string::npos) << what;
  fails("partial_lla.csv", "frame,time_s,lat_deg,lon_deg,qw,qx,qy,qz\n1,0,1,2,1,0,0,0\n", 1,
        "alt_m");
  fails("norot.csv", "frame,time_s,x_m,y_m,z_m,yaw_deg\n1,0,0,0,0,0\n", 1, "pitch_deg");
  fails("fields.csv", header + row1 + "2,0.2,0,0,0,1,0,0\n", 3, "");
  fails("nan.csv", header + "1,0,nan,0,0,1,0,0,0\n", 2, "x_m");
  fails("inf.csv", header + "1,0,0,0,inf,1,0,0,0\n", 2, "z_m");
  fails("text.csv", header + row1 + "2,soon,0,0,0,1,0,0,0\n", 3, "time_s");
  fails("frame_float.csv", header + "1.5,0,0,0,0,1,0,0,0\n", 2, "frame");
  fails("qnorm.csv", header + "1,0,0,0,0,0.9,0,0,0\n", 2, "qw");
  EXPECT_NE(fails("dup.csv", header + row1 + "1,0.2,0,0,0,1,0,0,0\n", 3, "frame").find("duplicate"),
            std::string::npos);
  fails("order.csv", header + "2,0,0,0,0,1,0,0,0\n1,0.2,0,0,0,1,0,0,0\n", 3, "frame");
  fails("time.csv", header + row1 + "2,0,0,0,0,1,0,0,0\n", 3, "time_s");
  // An unused column may hold anything.
  EXPECT_NO_THROW((void)read_telemetry(dir.write("unused.csv",
                                                 "frame,time_s,x_m,y_m,z_m,qw,qx,qy,qz,yaw_deg\n"
                                                 "1,0,0,0,0,1,0,0,0,n/a\n")));
}

// The optional agl_m column: the camera's height above the ground below it (the ground cue).
TEST(Telemetry, AglColumn) {
  const TempDir dir;
  const std::string header = "frame,time_s,x_m,y_m,z_m,qw,qx,qy,qz";
  // Without the column no sample has a height.
  const Telemetry none = read_telemetry(dir.write("none.csv", header + "\n1,0,0,0,0,1,0,0,0\n"));
  EXPECT_FALSE(none.samples[0].agl_m);
  const std::string plain = telemetry_to_csv(none);
  EXPECT_EQ(plain.substr(0, plain.find('\n')), "frame,time_s,x_m,y_m,z_m,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg");
  // In any position among the columns; 0 (on the ground) and 100 km are heights.
  const Telemetry t = read_telemetry(dir.write("agl.csv", "agl_m," + header +
                                                            "\n1.65,1,0,0,0,0,1,0,0,0\n"
                                                            "0,2,0.1,0,0,0,1,0,0,0\n"
                                                            "100000,3,0.2,0,0,0,1,0,0,0\n"));
  ASSERT_EQ(t.samples.size(), 3u);
  EXPECT_EQ(t.samples[0].agl_m, 1.65);
  EXPECT_EQ(t.samples[1].agl_m, 0.0);
  EXPECT_EQ(t.samples[2].agl_m, 100000.0);
  // The writer keeps it when every sample has one, and it reads back exactly.
  const std::string text = telemetry_to_csv(t);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "frame,time_s,x_m,y_m,z_m,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg,agl_m");
  const Telemetry back = read_telemetry(dir.write("back.csv", text));
  for (std::size_t i = 0; i < t.samples.size(); ++i) EXPECT_EQ(back.samples[i].agl_m, t.samples[i].agl_m);
  // ... and drops it when some sample has none (a reader needs it in every row).
  Telemetry partial = t;
  partial.samples[1].agl_m.reset();
  const std::string p = telemetry_to_csv(partial);
  EXPECT_EQ(p.substr(0, p.find('\n')).find("agl_m"), std::string::npos);
}

TEST(Telemetry, AglErrors) {
  const TempDir dir;
  const std::string header = "frame,time_s,x_m,y_m,z_m,qw,qx,qy,qz,agl_m\n";
  const std::string row1 = "1,0,0,0,0,1,0,0,0,10\n";
  const auto fails = [&](const std::string& name, const std::string& bad) {
    const auto path = dir.write(name, header + row1 + "2,0.2,0,0,0,1,0,0,0," + bad + "\n");
    return expect_input_error([&] { (void)read_telemetry(path); }, path, 3, "agl_m");
  };
  EXPECT_NE(fails("nan.csv", "nan").find("must be finite"), std::string::npos);
  EXPECT_NE(fails("inf.csv", "inf").find("must be finite"), std::string::npos);
  EXPECT_NE(fails("text.csv", "high").find("not a number"), std::string::npos);
  EXPECT_NE(fails("negative.csv", "-0.5").find("not a height above the ground"), std::string::npos);
  EXPECT_NE(fails("huge.csv", "100000.5").find("0 to 100000 m"), std::string::npos);
  EXPECT_NE(fails("empty.csv", "").find("empty field"), std::string::npos);
}

TEST(Baselines, LeftAndRight) {
  const TempDir dir;
  const auto path = dir.write("b.csv", "frame,time_s,baseline_m\n1,0,0\n2,0.2,0.05\n3,0.4,0.25\n");
  const Telemetry left = read_baselines(path, FlightSide::kLeft);
  const Telemetry right = read_baselines(path, FlightSide::kRight);
  ASSERT_EQ(left.samples.size(), 3U);
  EXPECT_FALSE(left.origin);
  EXPECT_EQ(left.samples[2].frame, 3);
  EXPECT_EQ(left.samples[2].time_s, 0.4);
  EXPECT_EQ(left.samples[2].T_world_cam.t, Vec3(-0.25, 0, 0));  // west
  EXPECT_EQ(right.samples[2].T_world_cam.t, Vec3(0.25, 0, 0));  // east
  EXPECT_LT((left.samples[1].T_world_cam.R - kNorthLevel).norm(), 1e-15);
  EXPECT_EQ(left.samples[1].T_world_cam.R.col(2), Vec3(0, 1, 0));  // looking north
}

TEST(Baselines, RoundTripWritesPathLength) {
  const TempDir dir;
  Telemetry t;
  t.samples.push_back({1, 0.0, {Mat3::Identity(), Vec3(1, 1, 1)}});
  t.samples.push_back({2, 0.2, {Mat3::Identity(), Vec3(4, 5, 1)}});  // 5 m
  t.samples.push_back({3, 0.4, {Mat3::Identity(), Vec3(4, 5, 3)}});  // 2 m
  write_baselines(dir.path("b.csv"), t);
  EXPECT_EQ(dir.read("b.csv"), baselines_to_csv(t));
  EXPECT_EQ(dir.read("b.csv"), "frame,time_s,baseline_m\n1,0,0\n2,0.2,5\n3,0.4,7\n");
  const Telemetry back = read_baselines(dir.path("b.csv"), FlightSide::kRight);
  EXPECT_EQ(back.samples[2].T_world_cam.t, Vec3(7, 0, 0));
}

// roll_deg (optional): the camera's roll with the airframe, measured by the baseline
// calibration; written only when some roll is not zero, so a level flight's file is unchanged.
TEST(Baselines, OptionalRollColumn) {
  const TempDir dir;
  const auto path = dir.write("r.csv", "frame,time_s,baseline_m,roll_deg\n1,0,0,-7.7\n2,0.2,0.05,-7.5\n");
  const Telemetry t = read_baselines(path, FlightSide::kLeft);
  ASSERT_EQ(t.samples.size(), 2U);
  EXPECT_LT((t.samples[1].T_world_cam.R - R_world_cam_from_ypr(0, 0, deg2rad(-7.5))).norm(), 1e-15);
  EXPECT_EQ(t.samples[1].T_world_cam.t, Vec3(-0.05, 0, 0));
  const std::string text = baselines_to_csv(t);
  EXPECT_EQ(text.substr(0, text.find('\n')), "frame,time_s,baseline_m,roll_deg");
  const Telemetry back = read_baselines(dir.write("back.csv", text), FlightSide::kLeft);
  EXPECT_LT((back.samples[1].T_world_cam.R - t.samples[1].T_world_cam.R).norm(), 1e-12);
  EXPECT_NEAR(back.samples[1].T_world_cam.t.x(), -0.05, 1e-15);
  expect_input_error([&] { (void)read_baselines(dir.write("bad.csv", "frame,time_s,baseline_m,roll_deg\n1,0,0,x\n"),
                                               FlightSide::kLeft); },
                     dir.path("bad.csv"), 2, "roll_deg");
  expect_input_error([&] { (void)read_baselines(dir.write("big.csv", "frame,time_s,baseline_m,roll_deg\n1,0,0,95\n"),
                                               FlightSide::kLeft); },
                     dir.path("big.csv"), 2, "roll_deg");
}

TEST(Baselines, Errors) {
  const TempDir dir;
  const auto fails = [&](const std::string& name, const std::string& content, int line,
                         const std::string& field) {
    const auto path = dir.write(name, content);
    return expect_input_error([&] { (void)read_baselines(path, FlightSide::kLeft); }, path, line,
                              field);
  };
  fails("nob.csv", "frame,time_s\n1,0\n", 1, "baseline_m");
  fails("dec.csv", "frame,time_s,baseline_m\n1,0,1\n2,0.2,0.5\n", 3, "baseline_m");
  fails("nan.csv", "frame,time_s,baseline_m\n1,0,nan\n", 2, "baseline_m");
  fails("dup.csv", "frame,time_s,baseline_m\n1,0,0\n1,0.2,1\n", 3, "frame");
  fails("time.csv", "frame,time_s,baseline_m\n1,0,0\n2,0,1\n", 3, "time_s");
}

}  // namespace
}  // namespace flyloc::io
