// Telemetry at its own rates (docs/formats.md, "Telemetry streams"): the position and attitude
// stream files, one file with gaps, the frames file, their writers and every bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <string>

#include "flyloc/core/rotation.hpp"
#include "flyloc/geodesy/local_frame.hpp"
#include "flyloc/io/telemetry.hpp"
#include "flyloc/pipeline/telemetry_sync.hpp"
#include "io_test_util.hpp"

namespace flyloc::io {
namespace {

using flyloc::testing::expect_input_error;
using flyloc::testing::TempDir;

double angle(const Quat& a, const Quat& b) { return a.angularDistance(b); }

std::string full(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

TEST(TelemetryStreams, TwoFilesAtTheirOwnRates) {
  const TempDir dir;
  // Columns in any order, unknown ones ignored, spaces, \r\n; an attitude column in the GPS
  // file is ignored there (it is read from the attitude file only).
  const auto gps = dir.write("gps.csv",
                             "x_m, y_m, z_m, time_s, sats, qw\r\n"
                             "0, 0, 1.5, 0.0, 9, junk\r\n"
                             "-0.5, 0.25, 1.5, 0.1, 9, junk\r\n"
                             "-1, 0.5, 1.5, 0.2, 8, junk\r\n");
  const auto att = dir.write("att.csv",
                             "time_s,yaw_deg,pitch_deg,roll_deg\n"
                             "0,0,0,0\n0.02,10,-5,2\n0.04,20,-10,4\n0.06,30,-15,6\n");
  const TelemetryStreams s = read_telemetry_streams(gps, att);
  EXPECT_EQ(s.position_source, gps);
  EXPECT_EQ(s.attitude_source, att);
  EXPECT_FALSE(s.origin);
  ASSERT_EQ(s.positions.size(), 3u);
  ASSERT_EQ(s.attitudes.size(), 4u);
  EXPECT_EQ(s.positions[1].time_s, 0.1);
  EXPECT_EQ(s.positions[1].p_world, Vec3(-0.5, 0.25, 1.5));
  EXPECT_EQ(s.positions[1].source_line, 3);
  EXPECT_EQ(s.attitudes[3].time_s, 0.06);
  EXPECT_EQ(s.attitudes[3].source_line, 5);
  EXPECT_LT(angle(s.attitudes[2].q_world_cam,
                  Quat(R_world_cam_from_ypr(deg2rad(20), deg2rad(-10), deg2rad(4)))),
            1e-15);
}

TEST(TelemetryStreams, QuaternionWinsAndLatLonAtTheFirstPositionOrTheOrigin) {
  const TempDir dir;
  const Quat q(Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()));
  const auto att = dir.write("att.csv", "time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg\n0," +
                                            full(q.w()) + "," + full(q.x()) + "," + full(q.y()) +
                                            "," + full(q.z()) + ",0,0,0\n1,1.0005,0,0,0,50,0,0\n");
  const TelemetryStreams a = read_telemetry_streams(att, StreamContent::kAttitude);
  EXPECT_TRUE(a.positions.empty());
  EXPECT_LT(angle(a.attitudes[0].q_world_cam, q), 1e-15);
  EXPECT_LT(angle(a.attitudes[1].q_world_cam, Quat::Identity()), 1e-15);  // normalized

  const auto gps = dir.write("gps.csv",
                             "time_s,lat_deg,lon_deg,alt_m\n0,45,7,300\n1,45.0001,7,301\n");
  const TelemetryStreams p = read_telemetry_streams(gps, StreamContent::kPosition);
  ASSERT_TRUE(p.origin);
  EXPECT_EQ(p.origin->lat_deg, 45);
  EXPECT_LT(p.positions[0].p_world.norm(), 1e-9);
  const Vec3 north = LocalFrame({45, 7, 300}).to_enu({45.0001, 7, 301});
  EXPECT_LT((p.positions[1].p_world - north).norm(), 1e-9);
  EXPECT_GT(p.positions[1].p_world.y(), 11.0);  // 0.0001 deg of latitude is about 11.1 m
  const Geodetic origin{44.9999, 7, 290};
  const TelemetryStreams o = read_telemetry_streams(gps, StreamContent::kPosition, {.origin = origin});
  EXPECT_LT((o.positions[0].p_world - LocalFrame(origin).to_enu({45, 7, 300})).norm(), 1e-9);
  // x/y/z win over lat/lon when both are there.
  const auto both = dir.write("both.csv",
                              "time_s,lat_deg,lon_deg,alt_m,x_m,y_m,z_m\n0,45,7,300,1,2,3\n"
                              "1,45,7,300,4,5,6\n");
  const TelemetryStreams b = read_telemetry_streams(both, StreamContent::kPosition);
  EXPECT_FALSE(b.origin);
  EXPECT_EQ(b.positions[1].p_world, Vec3(4, 5, 6));
}

TEST(TelemetryStreams, OneFileWithGaps) {
  const TempDir dir;
  // GPS every 0.1 s, attitude every 0.05 s, in one log; a frame column (ignored), a row with both.
  const auto path = dir.write("log.csv",
                              "frame,time_s,x_m,y_m,z_m,qw,qx,qy,qz\n"
                              "1,0.00,0,0,1.5,1,0,0,0\n"
                              ",0.05,,,,0.9950041652780258,0.09983341664682815,0,0\n"
                              ",0.10,-0.1,0,1.5,,,,\n"
                              ",0.10,,,,0.9800665778412416,0.19866933079506122,0,0\n"
                              ",0.20,-0.4,0,1.5,,,,\n");
  const TelemetryStreams s = read_telemetry_streams(path, StreamContent::kBoth);
  ASSERT_EQ(s.positions.size(), 3u);
  ASSERT_EQ(s.attitudes.size(), 3u);
  EXPECT_EQ(s.positions[1].time_s, 0.1);
  EXPECT_EQ(s.positions[1].source_line, 4);
  EXPECT_EQ(s.positions[2].p_world, Vec3(-0.4, 0, 1.5));
  EXPECT_EQ(s.attitudes[2].time_s, 0.1);
  EXPECT_EQ(s.attitudes[2].source_line, 5);
  EXPECT_NEAR(angle(s.attitudes[2].q_world_cam, Quat::Identity()), 0.4, 1e-12);
  // The same file is not a per-frame telemetry.csv: the message says why.
  const std::string what =
      expect_input_error([&] { (void)read_telemetry(path); }, path, 3, "frame");
  EXPECT_NE(what.find("empty field"), std::string::npos) << what;
  EXPECT_NE(what.find("Telemetry streams"), std::string::npos) << what;
}

TEST(TelemetryStreams, WritersRoundTrip) {
  const TempDir dir;
  TelemetryStreams s;
  for (int k = 0; k < 5; ++k) {
    s.positions.push_back({0.1 * k, Vec3(-0.37 * k * k, 0.1 * k, 1.5 + 1e-3 * k), 0});
  }
  for (int k = 0; k < 13; ++k) {
    // Negative w on purpose: the writer turns it positive (the same rotation).
    s.attitudes.push_back(
        {0.0333 * k, Quat(Eigen::AngleAxisd(0.1 * k - 0.5, Vec3(0.3, -1, 0.2).normalized())), 0});
    s.attitudes.back().q_world_cam.coeffs() *= -1;
  }
  const auto check = [&](const TelemetryStreams& r, bool with_positions, bool with_attitudes) {
    if (with_positions) {
      ASSERT_EQ(r.positions.size(), s.positions.size());
      for (std::size_t i = 0; i < s.positions.size(); ++i) {
        EXPECT_EQ(r.positions[i].time_s, s.positions[i].time_s);
        EXPECT_EQ(r.positions[i].p_world, s.positions[i].p_world);
      }
    }
    if (with_attitudes) {
      ASSERT_EQ(r.attitudes.size(), s.attitudes.size());
      for (std::size_t i = 0; i < s.attitudes.size(); ++i) {
        EXPECT_EQ(r.attitudes[i].time_s, s.attitudes[i].time_s);
        EXPECT_LT(angle(r.attitudes[i].q_world_cam, s.attitudes[i].q_world_cam), 1e-15);
      }
    }
  };
  const auto gps = dir.write("gps.csv", position_stream_to_csv(s));
  const auto att = dir.write("att.csv", attitude_stream_to_csv(s));
  EXPECT_EQ(dir.read("gps.csv").substr(0, 20), "time_s,x_m,y_m,z_m\n0");
  {
    std::istringstream lines(dir.read("att.csv"));
    std::string line;
    std::getline(lines, line);
    EXPECT_EQ(line, "time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg");
    while (std::getline(lines, line)) {
      const std::string qw = line.substr(line.find(',') + 1, line.find(',', line.find(',') + 1) - line.find(',') - 1);
      EXPECT_GE(std::stod(qw), 0) << line;  // one sign for one rotation
      EXPECT_EQ((line + ",").find("-0,"), std::string::npos) << line;  // no negative zero
    }
  }
  check(read_telemetry_streams(gps, att), true, true);
  const auto log = dir.write("log.csv", telemetry_streams_to_csv(s));
  check(read_telemetry_streams(log, StreamContent::kBoth), true, true);
  // The one shared time, 0, shares a row.
  const std::string text = dir.read("log.csv");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1 + 5 + 13 - 1) << text;
  // With an origin the position files carry lat/lon/alt too, and x/y/z still win on reading.
  s.origin = Geodetic{45, 7, 300};
  const auto geo = dir.write("geo.csv", position_stream_to_csv(s));
  EXPECT_EQ(dir.read("geo.csv").substr(0, 42), "time_s,x_m,y_m,z_m,lat_deg,lon_deg,alt_m\n0");
  check(read_telemetry_streams(geo, StreamContent::kPosition), true, false);
  const auto geo_log = dir.write("geo_log.csv", telemetry_streams_to_csv(s));
  check(read_telemetry_streams(geo_log, StreamContent::kBoth), true, true);
}

// agl_m belongs to the position stream: read with it, interpolated linearly at frame times.
TEST(TelemetryStreams, AglWithThePositions) {
  const TempDir dir;
  const auto gps = dir.write("gps.csv", "time_s,x_m,y_m,z_m,agl_m\n0,0,0,10,10\n1,1,0,20,30\n");
  const auto att = dir.write("att.csv", "time_s,qw,qx,qy,qz,agl_m\n0,1,0,0,0,n/a\n1,1,0,0,0,\n");
  const TelemetryStreams s = read_telemetry_streams(gps, att);  // the attitude's agl_m is unused
  ASSERT_EQ(s.positions.size(), 2u);
  EXPECT_EQ(s.positions[0].agl_m, 10.0);
  EXPECT_EQ(s.positions[1].agl_m, 30.0);
  const std::vector<FrameTime> frames{{1, 0.25, 0}, {2, 1.0, 0}};
  const Telemetry t = sync_telemetry(s, frames, 0.0);
  ASSERT_EQ(t.samples.size(), 2u);
  ASSERT_TRUE(t.samples[0].agl_m);
  EXPECT_DOUBLE_EQ(*t.samples[0].agl_m, 15.0);
  EXPECT_EQ(t.samples[1].agl_m, 30.0);
  // Without the column the frames have no height.
  const auto plain = dir.write("plain.csv", "time_s,x_m,y_m,z_m\n0,0,0,10\n1,1,0,20\n");
  EXPECT_FALSE(sync_telemetry(read_telemetry_streams(plain, att), frames, 0.0).samples[0].agl_m);
  // The writers keep it, in one file with gaps too; gaps leave it empty.
  TelemetryStreams w = s;
  w.attitudes = {{0, Quat::Identity(), 0}, {0.5, Quat::Identity(), 0}, {1, Quat::Identity(), 0}};
  const std::string text = position_stream_to_csv(w);
  EXPECT_EQ(text.substr(0, text.find('\n')), "time_s,x_m,y_m,z_m,agl_m");
  EXPECT_EQ(read_telemetry_streams(dir.write("w.csv", text), StreamContent::kPosition).positions[1].agl_m, 30.0);
  const auto log = dir.write("log.csv", telemetry_streams_to_csv(w));
  const TelemetryStreams r = read_telemetry_streams(log, StreamContent::kBoth);
  ASSERT_EQ(r.positions.size(), 2u);
  EXPECT_EQ(r.positions[1].agl_m, 30.0);
  EXPECT_EQ(r.attitudes.size(), 3u);
}

TEST(TelemetryStreams, AglErrors) {
  const TempDir dir;
  const auto fails = [&](const std::string& name, const std::string& content, StreamContent what, int line,
                         const std::string& field) {
    const auto path = dir.write(name, content);
    return expect_input_error([&] { (void)read_telemetry_streams(path, what, {}); }, path, line, field);
  };
  const std::string gps = "time_s,x_m,y_m,z_m,agl_m\n0,0,0,0,5\n";
  EXPECT_NE(fails("neg.csv", gps + "1,0,0,0,-1\n", StreamContent::kPosition, 3, "agl_m").find("not a height"),
            std::string::npos);
  fails("nan.csv", gps + "1,0,0,0,nan\n", StreamContent::kPosition, 3, "agl_m");
  fails("huge.csv", gps + "1,0,0,0,1e6\n", StreamContent::kPosition, 3, "agl_m");
  EXPECT_NE(fails("empty.csv", gps + "1,0,0,0,\n", StreamContent::kPosition, 3, "agl_m").find("empty field"),
            std::string::npos);
  // In one file with gaps it goes with the position: both given, or both left empty.
  const std::string both = "time_s,x_m,y_m,z_m,agl_m,qw,qx,qy,qz\n0,0,0,0,5,1,0,0,0\n";
  EXPECT_NE(fails("gap.csv", both + "0.5,0,0,0,,1,0,0,0\n1,0,0,0,5,1,0,0,0\n", StreamContent::kBoth, 3, "agl_m")
                .find("give all of x_m,y_m,z_m,agl_m or leave them all empty"),
            std::string::npos);
  fails("gap2.csv", both + "0.5,,,,5,1,0,0,0\n1,0,0,0,5,1,0,0,0\n", StreamContent::kBoth, 3, "x_m");
  EXPECT_NO_THROW((void)read_telemetry_streams(
      dir.write("ok.csv", both + "0.5,,,,,1,0,0,0\n1,0,0,0,5,1,0,0,0\n"), StreamContent::kBoth));
}

TEST(FrameTimes, ReadAndRoundTrip) {
  const TempDir dir;
  const auto path = dir.write("frames.csv", "time_s,frame\r\n100.5,1\r\n100.7,2\r\n101.1,4\r\n");
  const auto f = read_frame_times(path);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[2].frame, 4);
  EXPECT_EQ(f[2].time_s, 101.1);
  EXPECT_EQ(f[2].source_line, 4);
  const auto again = dir.write("again.csv", frame_times_to_csv(f));
  EXPECT_EQ(dir.read("again.csv"), "frame,time_s\n1,100.5\n2,100.7\n4,101.1\n");
  const auto g = read_frame_times(again);
  ASSERT_EQ(g.size(), 3u);
  EXPECT_EQ(g[1].time_s, 100.7);
}

TEST(TelemetryStreams, Errors) {
  const TempDir dir;
  const auto fails = [&](const std::string& name, const std::string& content, StreamContent what,
                         int line, const std::string& field) {
    const auto path = dir.write(name, content);
    return expect_input_error([&] { (void)read_telemetry_streams(path, what, {}); }, path, line, field);
  };
  constexpr auto kPos = StreamContent::kPosition;
  constexpr auto kAtt = StreamContent::kAttitude;
  constexpr auto kBoth = StreamContent::kBoth;
  const std::string gps = "time_s,x_m,y_m,z_m\n";
  const std::string att = "time_s,qw,qx,qy,qz\n";
  const std::string both = "time_s,x_m,y_m,z_m,qw,qx,qy,qz\n";
  // Files and columns.
  expect_input_error([&] { (void)read_telemetry_streams(dir.path("none.csv"), kPos); },
                     dir.path("none.csv"), 0, "");
  fails("empty.csv", "", kPos, 0, "");
  fails("header_only.csv", gps, kPos, 0, "");
  EXPECT_NE(fails("notime.csv", "x_m,y_m,z_m\n0,0,0\n1,1,1\n", kPos, 1, "time_s")
                .find("a position stream needs time_s"),
            std::string::npos);
  EXPECT_NE(fails("nopos.csv", att + "0,1,0,0,0\n1,1,0,0,0\n", kPos, 1, "x_m")
                .find("x_m,y_m,z_m or lat_deg,lon_deg,alt_m"),
            std::string::npos);
  fails("partial_lla.csv", "time_s,lat_deg,lon_deg\n0,1,2\n1,1,2\n", kPos, 1, "alt_m");
  EXPECT_NE(fails("noatt.csv", gps + "0,0,0,0\n1,0,0,0\n", kAtt, 1, "qw").find("an attitude stream"),
            std::string::npos);
  fails("partial_ypr.csv", "time_s,yaw_deg,pitch_deg\n0,1,2\n1,1,2\n", kAtt, 1, "roll_deg");
  fails("both_noatt.csv", gps + "0,0,0,0\n1,0,0,0\n", kBoth, 1, "qw");
  fails("both_nopos.csv", att + "0,1,0,0,0\n1,1,0,0,0\n", kBoth, 1, "x_m");
  fails("fields.csv", gps + "0,0,0,0\n1,0,0\n", kPos, 3, "");
  // Values.
  fails("text.csv", gps + "0,0,0,0\n1,abc,0,0\n", kPos, 3, "x_m");
  fails("nan.csv", gps + "0,0,0,0\n1,0,nan,0\n", kPos, 3, "y_m");
  fails("inf_time.csv", gps + "0,0,0,0\ninf,0,0,0\n", kPos, 3, "time_s");
  fails("nan_att.csv", att + "0,1,0,0,0\n1,nan,0,0,0\n", kAtt, 3, "qw");
  fails("qnorm.csv", att + "0,1,0,0,0\n1,0.9,0,0,0\n", kAtt, 3, "qw");
  fails("no_time_value.csv", gps + "0,0,0,0\n,0,0,0\n", kPos, 3, "time_s");
  // Order and length.
  EXPECT_NE(fails("repeat.csv", gps + "0,0,0,0\n0,1,0,0\n", kPos, 3, "time_s")
                .find("time must increase within the position stream: 0 after 0 (line 2)"),
            std::string::npos);
  fails("back.csv", att + "0,1,0,0,0\n1,1,0,0,0\n0.5,1,0,0,0\n", kAtt, 4, "time_s");
  EXPECT_NE(fails("one.csv", gps + "0,0,0,0\n", kPos, 0, "time_s").find("the position stream has 1 sample;"),
            std::string::npos);
  // Gaps: not in a file of one stream; all of a quantity's fields or none; not a row of nothing.
  EXPECT_NE(fails("gap_in_gps.csv", gps + "0,0,0,0\n1,,,\n2,0,0,0\n", kPos, 3, "x_m").find("empty field"),
            std::string::npos);
  fails("gap_in_att.csv", att + "0,1,0,0,0\n1,,,,\n2,1,0,0,0\n", kAtt, 3, "qw");
  EXPECT_NE(fails("partial.csv", both + "0,0,0,0,1,0,0,0\n1,1,,1,1,0,0,0\n2,0,0,0,1,0,0,0\n", kBoth, 3, "y_m")
                .find("give all of x_m,y_m,z_m or leave them all empty"),
            std::string::npos);
  fails("partial_att.csv", both + "0,0,0,0,1,0,0,0\n1,1,1,1,1,0,,0\n2,0,0,0,1,0,0,0\n", kBoth, 3, "qy");
  EXPECT_NE(fails("nothing.csv", both + "0,0,0,0,1,0,0,0\n1,,,,,,,\n2,0,0,0,1,0,0,0\n", kBoth, 3, "x_m")
                .find("neither a position nor an attitude"),
            std::string::npos);
  // Gaps may leave a stream with one sample, and times must increase within each stream.
  EXPECT_NE(fails("short_att.csv", both + "0,0,0,0,1,0,0,0\n1,1,1,1,,,,\n", kBoth, 0, "time_s")
                .find("the attitude stream has 1 sample;"),
            std::string::npos);
  fails("gap_order.csv", both + "0,0,0,0,,,,\n1,,,,1,0,0,0\n0.5,1,1,1,,,,\n0.2,,,,1,0,0,0\n", kBoth, 5,
        "time_s");
  // A used column that is empty throughout is a gap only where the other quantity is given.
  EXPECT_NO_THROW((void)read_telemetry_streams(
      dir.write("ok.csv", both + "0,0,0,0,,,,\n0.5,,,,1,0,0,0\n1,1,1,1,,,,\n1.5,,,,1,0,0,0\n"), kBoth));
  // An unused column may hold anything, empty included.
  EXPECT_NO_THROW((void)read_telemetry_streams(
      dir.write("unused.csv", "time_s,x_m,y_m,z_m,yaw_deg\n0,0,0,0,n/a\n1,0,0,0,\n"), kPos));
}

TEST(FrameTimes, Errors) {
  const TempDir dir;
  const auto fails = [&](const std::string& name, const std::string& content, int line,
                         const std::string& field) {
    const auto path = dir.write(name, content);
    return expect_input_error([&] { (void)read_frame_times(path); }, path, line, field);
  };
  fails("empty.csv", "", 0, "");
  fails("header_only.csv", "frame,time_s\n", 0, "");
  EXPECT_NE(fails("noframe.csv", "time_s\n0\n", 1, "frame").find("a frames file needs frame, time_s"),
            std::string::npos);
  fails("notime.csv", "frame\n1\n", 1, "time_s");
  fails("float.csv", "frame,time_s\n1.5,0\n", 2, "frame");
  fails("nan.csv", "frame,time_s\n1,0\n2,nan\n", 3, "time_s");
  fails("text.csv", "frame,time_s\n1,zero\n", 2, "time_s");
  EXPECT_NE(fails("dup.csv", "frame,time_s\n1,0\n1,0.2\n", 3, "frame").find("duplicate frame 1"),
            std::string::npos);
  fails("order.csv", "frame,time_s\n2,0\n1,0.2\n", 3, "frame");
  EXPECT_NE(fails("time.csv", "frame,time_s\n1,0.2\n2,0.2\n", 3, "time_s").find("time must increase"),
            std::string::npos);
}

}  // namespace
}  // namespace flyloc::io
