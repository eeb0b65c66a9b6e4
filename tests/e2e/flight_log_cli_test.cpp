// End-to-end: flight logs as the pose source (docs/formats.md, "Flight logs").
// - A simulated flight written as a MAVLink tlog (GLOBAL_POSITION_INT at 10 Hz, ATTITUDE_QUATERNION
//   at 50 Hz of the body, the camera on a known mount) must localize as the same flight's CSV
//   streams do, to within what the tlog's integer degE7/mm fields can move it, on both clocks.
// - The real CanberraUAV flight (examples/cuav_cmac/run.sh on ../shared/data/flightlogs/datasets/
//   cuav_cmac_2016-11-12/, through --images with the frames' times): a runway marking picked by
//   hand in its three frames, posed from the flight's tlog with the ground cue from the log's
//   height above home, must come out as one point on the ground: the three frames' rays meet the
//   ground within a metre of each other, which they do only if the log's poses, the clock and the
//   camera's mounting are right.
// - Flags that cannot take effect, and logs that cannot give poses, are exit 2.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "e2e/e2e_util.hpp"
#include "flyloc/core/types.hpp"
#include "flyloc/flightlog/read.hpp"
#include "flyloc/flightlog/telemetry.hpp"
#include "flyloc/flightlog/tlog.hpp"
#include "flyloc/geometry/camera.hpp"
#include "flyloc/io/camera_file.hpp"
#include "flyloc/mavlink/messages.hpp"
#include "flyloc/pipeline/telemetry_sync.hpp"
#include "flyloc/vehicle/mount.hpp"
#include "flyloc/vehicle/ned_enu.hpp"

#ifndef FLYLOC_FLIGHTLOGS_DIR
#error "FLYLOC_FLIGHTLOGS_DIR must name ../shared/data/flightlogs (tests/CMakeLists.txt)"
#endif

namespace flyloc::e2e {
namespace {

const fs::path kLogs = FLYLOC_FLIGHTLOGS_DIR;
const fs::path kCuav = kLogs / "datasets" / "cuav_cmac_2016-11-12";

void append_record(std::string& tlog, std::uint64_t stamp_us, const std::vector<std::uint8_t>& frame) {
  for (int b = 7; b >= 0; --b) tlog.push_back(static_cast<char>((stamp_us >> (8 * b)) & 0xff));
  tlog.append(frame.begin(), frame.end());
}

struct SimPosition {
  double t;
  double lat_deg, lon_deg, alt_m, relative_alt_m;
};
struct SimAttitude {
  double t;
  Quat q_world_cam;
};

// A simulated flight as a tlog of the body, whose camera sits on `mount`: q_world_body =
// q_world_cam R_body_cam⁻¹. Times on the boot clock are the simulation's (ms); the receive stamps
// 1.5e9 s later.
std::string tlog_of(const std::vector<SimPosition>& positions, const std::vector<SimAttitude>& attitudes,
                    const vehicle::CameraMount& mount) {
  std::string tlog;
  const Quat q_cam_body(vehicle::R_body_cam(mount).transpose());
  std::uint8_t seq = 0;
  const auto stamp = [](double t) { return static_cast<std::uint64_t>(std::llround((1.5e9 + t) * 1e6)); };
  const auto ms = [](double t) { return static_cast<std::uint32_t>(std::llround(t * 1000)); };
  std::size_t g = 0, a = 0;
  while (g < positions.size() || a < attitudes.size()) {
    const bool take_position = a == attitudes.size() || (g < positions.size() && positions[g].t <= attitudes[a].t);
    const mavlink::Header h{.seq = seq++, .sysid = 1, .compid = 1};
    if (take_position) {
      const SimPosition& p = positions[g++];
      mavlink::GlobalPositionInt m;
      m.time_boot_ms = ms(p.t);
      m.lat = static_cast<std::int32_t>(std::llround(p.lat_deg * 1e7));
      m.lon = static_cast<std::int32_t>(std::llround(p.lon_deg * 1e7));
      m.alt = static_cast<std::int32_t>(std::llround(p.alt_m * 1000));
      m.relative_alt = static_cast<std::int32_t>(std::llround(p.relative_alt_m * 1000));
      append_record(tlog, stamp(p.t), mavlink::encode(m, h));
    } else {
      const SimAttitude& at = attitudes[a++];
      const Quat q = vehicle::q_ned_frd_from_enu_flu(at.q_world_cam * q_cam_body);
      mavlink::AttitudeQuaternion m;
      m.time_boot_ms = ms(at.t);
      m.q1 = static_cast<float>(q.w());
      m.q2 = static_cast<float>(q.x());
      m.q3 = static_cast<float>(q.y());
      m.q4 = static_cast<float>(q.z());
      append_record(tlog, stamp(at.t), mavlink::encode(m, h));
    }
  }
  return tlog;
}

// simulate --gps-hz --attitude-hz --origin's streams as a tlog.
std::string tlog_of_streams(const std::string& sim, const vehicle::CameraMount& mount) {
  const Table gps = Table::read(sim + "/gps.csv"), att = Table::read(sim + "/attitude.csv");
  std::vector<SimPosition> p;
  std::vector<SimAttitude> a;
  for (std::size_t r = 0; r < gps.rows.size(); ++r) {
    p.push_back({gps.number(r, "time_s"), gps.number(r, "lat_deg"), gps.number(r, "lon_deg"), gps.number(r, "alt_m"),
                 gps.number(r, "z_m")});
  }
  for (std::size_t r = 0; r < att.rows.size(); ++r) {
    a.push_back({att.number(r, "time_s"),
                 Quat(att.number(r, "qw"), att.number(r, "qx"), att.number(r, "qy"), att.number(r, "qz"))});
  }
  return tlog_of(p, a, mount);
}

Vec position_of(const fs::path& result) {
  return vec(Json::parse(read_text(result))["targets"][0]["position_m"]);
}

// The paper's camera looks horizontally to the side of its flight (docs/simulator.md); as a
// camera on an airframe flying along -x (west), the body's nose points along the flight and the
// camera looks to its right wing: yaw 90 deg clockwise, level.
constexpr const char* kPaperMount = "90,0,0";

TEST(FlightLogCli, ASimulatedTlogLocalizesAsItsCsvStreamsDo) {
  Sandbox sb;
  const std::string sim = sb.path("sim");
  ASSERT_EQ(sb.run({"simulate", "--preset", "paper", "--seed", "5", "--out", sim, "--quiet", "--gps-hz", "10",
                    "--attitude-hz", "50", "--origin", "45,7,300"})
                .code,
            0);
  const vehicle::CameraMount mount{.yaw_rad = -kPi / 2};  // the flag's 90 deg clockwise
  write_text(sb.path("sim.tlog"), tlog_of_streams(sim, mount));
  const std::vector<std::string> common{"localize", "--camera", sim + "/camera.yaml", "--detections",
                                        sim + "/detections.txt", "--frame-times", sim + "/frames.csv",
                                        "--quiet", "--origin", "45,7,300"};
  auto csv = common, log = common;
  csv.insert(csv.end(), {"--gps", sim + "/gps.csv", "--attitude", sim + "/attitude.csv", "--out", sb.path("csv.json")});
  log.insert(log.end(), {"--tlog", sb.path("sim.tlog"), "--tlog-clock", "boot", "--camera-mount", kPaperMount,
                         "--out", sb.path("log.json")});
  const Outcome c = sb.run(csv), l = sb.run(log);
  ASSERT_EQ(c.code, 0) << c;
  ASSERT_EQ(l.code, 0) << l;
  // degE7 and mm quantize the camera's position by <= 0.6 cm, float quaternions its attitude by
  // ~1e-7 rad (2 um at 20 m): the estimate moves by about as much as the camera does.
  EXPECT_LT(distance(position_of(sb.path("csv.json")), position_of(sb.path("log.json"))), 0.02);
  const Json result = Json::parse(read_text(sb.path("log.json")));
  const Json& notes = result["assumptions"]["pose_notes"];
  ASSERT_TRUE(notes.is_array());
  EXPECT_EQ(notes[0], "camera attitude: mount 90,0,0 (yaw,pitch,roll deg)");
  EXPECT_EQ(result["assumptions"]["pose_sync"], "time");

  // The receive clock is the same flight 1.5e9 s later: the offset maps the frames onto it.
  auto receive = common;
  receive.insert(receive.end(), {"--tlog", sb.path("sim.tlog"), "--camera-mount", kPaperMount, "--time-offset-s",
                                 "-1500000000", "--out", sb.path("receive.json")});
  const Outcome r = sb.run(receive);
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_LT(distance(position_of(sb.path("receive.json")), position_of(sb.path("log.json"))), 1e-3);
}

// examples/cuav_cmac/run.sh's frames: capture times (frames.csv) and the picked point (the centre
// of each picked.txt box).
struct CuavFrame {
  double unix_s;
  double u, v;
};

std::vector<CuavFrame> cuav_frames(const fs::path& run) {
  const Table times = Table::read(run / "frames.csv");
  std::vector<CuavFrame> frames;
  const auto boxes = read_lines(run / "picked.txt");
  EXPECT_EQ(boxes.size(), times.rows.size());
  for (std::size_t i = 0; i < boxes.size() && i < times.rows.size(); ++i) {
    const auto f = split(boxes[i]);
    frames.push_back({times.number(i, "time_s"), std::stod(f[2]) + std::stod(f[4]) / 2,
                      std::stod(f[3]) + std::stod(f[5]) / 2});
  }
  return frames;
}

// Where each frame's ray through the picked point meets flat ground at the home's height, posed
// from the tlog with the given mount (the library's own conversion, frame by frame).
std::vector<Vec3> ground_points(const CameraModel& camera, const std::vector<CuavFrame>& frames,
                                const vehicle::CameraMount& mount) {
  const FlightLog log = flightlog::read_tlog(kCuav / "flight.tlog");
  flightlog::LogPoseOptions o;
  o.mount = mount;
  o.agl_from_relative_alt = true;
  const TelemetryStreams s = flightlog::telemetry_from_log(log, o);
  std::vector<FrameTime> times;
  for (std::size_t i = 0; i < frames.size(); ++i) times.push_back({static_cast<int>(i) + 1, frames[i].unix_s, 0});
  const Telemetry poses = sync_telemetry(s, times, 0.0);
  std::vector<Vec3> points;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const CameraSample& c = poses.samples[i];
    const Vec3 ray = c.T_world_cam.R * camera.bearing(Vec2(frames[i].u, frames[i].v)).value();
    const double depth = c.agl_m.value() / -ray.z();  // down to z = z_cam - agl
    points.push_back(c.T_world_cam.t + depth * ray);
  }
  return points;
}

double spread(const std::vector<Vec3>& p) {
  double m = 0;
  for (const Vec3& a : p) for (const Vec3& b : p) m = std::max(m, (a - b).head<2>().norm());
  return m;
}

TEST(FlightLogCli, ARunwayMarkingInTheRealCuavFramesIsOnePointOnTheGround) {
  // The README's example, as a user runs it: frames, picked points, the tlog, --images with the
  // frames' times, the detector replaying the picks, the report.
  Sandbox sb;
  const std::string run = sb.path("cuav");
  const Outcome o = sb.run_shell("FLYLOC=" + shell_quote(FLYLOC_BINARY) + " " +
                                 shell_quote(std::string(FLYLOC_SOURCE_DIR) + "/examples/cuav_cmac/run.sh") + " " +
                                 shell_quote(kCuav.string()) + " " + shell_quote(run) + " --quiet");
  ASSERT_EQ(o.code, 0) << o;
  // The report carries the frames (embedded images) for a person to check the picks on.
  EXPECT_TRUE(contains(read_text(run + "/report.html"), "data:image/")) << "no frames in the report";
  const std::vector<CuavFrame> frames = cuav_frames(run);
  ASSERT_EQ(frames.size(), 3u);
  const CameraModel camera = io::read_camera_file(run + "/camera.yaml");

  // Looking straight down with the image's top toward the nose (mount 0,-90,0), the three rays
  // meet the ground within about a metre: the log's attitude is good to about 1 deg (0.33 m at
  // 19 m, per frame), the frames' times (hundredths of a second in their names, no trigger latency
  // recorded) to a few hundredths of a second at 8 m/s, the picking to +-2 px (4 cm). Turned by
  // 90 or 180 deg — cuav's own "rotated 90 deg" read as flyloc's mount — the aircraft's 7 m of
  // travel and its 8 deg turn show up as 10 m or more: the check tells a right mount from a wrong
  // one.
  const std::vector<Vec3> right = ground_points(camera, frames, vehicle::CameraMount{.pitch_rad = -kPi / 2});
  EXPECT_LT(spread(right), 1.5) << right[0].transpose() << " / " << right[1].transpose() << " / " << right[2].transpose();
  for (const double yaw : {kPi / 2, kPi, -kPi / 2}) {
    EXPECT_GT(spread(ground_points(camera, frames, vehicle::CameraMount{.yaw_rad = yaw, .pitch_rad = -kPi / 2})), 5.0)
        << yaw;
  }

  // With the pixel noise the log's attitude implies (1 deg at f = 1050 px: 18 px), auto keeps the
  // static model and puts the marking where the rays meet the ground.
  const Json r = Json::parse(read_text(run + "/result.json"));
  const Json& t = r["targets"][0];
  ASSERT_EQ(t["status"], "ok") << t.dump(1);
  EXPECT_EQ(t["model"], "static") << t.dump(1);
  EXPECT_GT(t["fit"]["p_value"].get<double>(), 0.01) << t.dump(1);
  const Vec p = vec(t["position_m"]);
  Vec3 mean = Vec3::Zero();
  for (const Vec3& q : right) mean += q / 3.0;
  EXPECT_LT(std::hypot(p[0] - mean.x(), p[1] - mean.y()), 1.0) << t.dump(1);
  EXPECT_LT(std::abs(p[2] - mean.z()), 0.5) << t.dump(1);
  ASSERT_TRUE(r["origin"].is_object());  // the tlog's first position: geodetic output works
  EXPECT_NEAR(r["origin"]["lat_deg"].get<double>(), -35.36, 0.01);

  // The log gives the camera's height above the ground (--agl-from-log): a second one is exit 2
  // before any frame is read.
  const Outcome twice = sb.run_shell("FLYLOC=" + shell_quote(FLYLOC_BINARY) + " " +
                                     shell_quote(std::string(FLYLOC_SOURCE_DIR) + "/examples/cuav_cmac/run.sh") + " " +
                                     shell_quote(kCuav.string()) + " " + shell_quote(sb.path("twice")) + " --agl-m 10");
  EXPECT_EQ(twice.code, 2) << twice;
  EXPECT_TRUE(contains(twice.err, "--agl-m")) << twice.err;
  EXPECT_FALSE(fs::exists(sb.path("twice") + "/result.json"));
}

// A fixed point seen from a real log's poses: the log read by the library, its camera poses at 20
// frame times in the middle of its span (the library's own conversion), the point projected
// exactly into each frame as a small box; `localize` with the log flag must put it back where it
// was. Both sides share the reader and the conversion, so this checks the CLI's wiring on real
// files (the flag's reader, the mount, the frame times, the interpolation), not the readers'
// frames: those are checked against the README's records (tests/flightlog/), the conversion in
// tests/flightlog/telemetry_test.cpp and on real frames by the cuav test above.
struct LogCase {
  const char* flag;
  fs::path file;
  flightlog::LogFormat format;
  const char* mount;  // the --camera-mount, when the log has no gimbal
  vehicle::CameraMount mount_rad;
  double window_s;    // the frames' span: the point must stay in view
};

TEST(FlightLogCli, APointSeenFromARealLogsPosesComesBackWhereItWas) {
  const std::vector<LogCase> cases = {
      {"--dji-srt", kLogs / "dji_srt" / "juanirache" / "p4_rtk.SRT", flightlog::LogFormat::kDjiSrt, "", {}, 4.0},
      {"--dataflash", kLogs / "dataflash" / "erlerobot_pxf_plane_4-12-2014_329.BIN", flightlog::LogFormat::kDataflash,
       "0,-90,0", {.pitch_rad = -kPi / 2}, 0.8},  // a plane at ~20 m/s
      {"--ulog", kLogs / "ulog" / "pyulog_sample_px4_events.ulg", flightlog::LogFormat::kUlog, "0,-20,0",
       {.pitch_rad = -kPi / 9}, 10.0},  // a SITL hop, mostly vertical: the camera looks ahead
  };
  for (const LogCase& c : cases) {
    SCOPED_TRACE(c.file.string());
    Sandbox sb;
    const std::string sim = sb.simulate("paper", 1, "sim");  // for its camera file
    const CameraModel camera = io::read_camera_file(sim + "/camera.yaml");
    const FlightLog log = flightlog::read_flight_log(c.format, c.file);
    const TelemetryStreams s = flightlog::telemetry_from_log(log, {.mount = c.mount_rad});
    const double t0 = std::max(s.positions.front().time_s, s.attitudes.front().time_s);
    const double t1 = std::min(s.positions.back().time_s, s.attitudes.back().time_s);
    std::vector<FrameTime> times;
    // 20 frames in the middle of the log, over a span in which the vehicle moves a few metres.
    const double tm = (t0 + t1) / 2, span = std::min(c.window_s, 0.4 * (t1 - t0));
    for (int k = 0; k < 20; ++k) times.push_back({k + 1, tm + span * (k / 19.0 - 0.5), 0});
    const Telemetry poses = sync_telemetry(s, times, 0.0);
    // The point 20 m along the middle frame's optical axis.
    const CameraSample& mid = poses.samples[10];
    const Vec3 point = mid.T_world_cam.t + 20.0 * mid.T_world_cam.R.col(2);
    std::string frames = "frame,time_s\n", det;
    int seen = 0;
    for (const CameraSample& p : poses.samples) {
      const auto px = camera.project(p.T_world_cam.inverse() * point);
      if (!px || !camera.in_image(*px)) continue;
      ++seen;
      frames += std::to_string(p.frame) + "," + std::to_string(times[static_cast<std::size_t>(p.frame - 1)].time_s) + "\n";
      det += std::to_string(p.frame) + ",1," + std::to_string(px->x() - 2) + "," + std::to_string(px->y() - 2) +
             ",4,4,1,-1,-1,-1\n";
    }
    ASSERT_GE(seen, 10) << "the point leaves the view";
    write_text(sb.path("frames.csv"), frames);
    write_text(sb.path("det.txt"), det);
    std::vector<std::string> args{"localize", "--camera", sim + "/camera.yaml", c.flag, c.file.string(),
                                  "--frame-times", sb.path("frames.csv"), "--detections", sb.path("det.txt"),
                                  "--method", "static", "--out", sb.path("r.json"), "--quiet"};
    if (*c.mount) args.insert(args.end(), {"--camera-mount", c.mount});
    const Outcome o = sb.run(args);
    ASSERT_EQ(o.code, 0) << o;
    const Json t = Json::parse(read_text(sb.path("r.json")))["targets"][0];
    ASSERT_EQ(t["status"], "ok") << t.dump(1);
    // Exact projections, rounded to 1e-6 px in the file: the answer is the point to well under a
    // centimetre (a wrong time axis or frame would put it metres off).
    EXPECT_LT(distance(vec(t["position_m"]), Vec{point.x(), point.y(), point.z()}), 0.01) << t.dump(1);
  }
}

TEST(FlightLogCli, FlagsThatCannotTakeEffectAreExit2) {
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 1, "sim");
  const std::vector<std::string> base{"localize", "--camera", sim + "/camera.yaml", "--detections",
                                      sim + "/detections.txt"};
  const auto run = [&](std::vector<std::string> extra) {
    auto args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    return sb.run(args);
  };
  const std::string tlog = (kCuav / "flight.tlog").string();
  // A mount without a log, two pose sources, a tlog clock for another format, a bad mount.
  Outcome o = run({"--telemetry", sim + "/telemetry.csv", "--camera-mount", "0,-90,0"});
  EXPECT_EQ(o.code, 2) << o;
  EXPECT_TRUE(contains(o.err, "--camera-mount")) << o.err;
  o = run({"--telemetry", sim + "/telemetry.csv", "--tlog", tlog});
  EXPECT_EQ(o.code, 2) << o;
  EXPECT_TRUE(contains(o.err, "one source of camera poses")) << o.err;
  o = run({"--ulog", tlog, "--tlog-clock", "boot", "--fps", "5"});
  EXPECT_EQ(o.code, 2) << o;
  EXPECT_TRUE(contains(o.err, "--tlog-clock")) << o.err;
  o = run({"--tlog", tlog, "--fps", "5", "--camera-mount", "0,-100,0"});
  EXPECT_EQ(o.code, 2) << o;
  EXPECT_TRUE(contains(o.err, "--camera-mount")) << o.err;
  o = run({"--tlog", tlog, "--fps", "5", "--camera-attitude", "sideways"});
  EXPECT_EQ(o.code, 2) << o;
  EXPECT_TRUE(contains(o.err, "--camera-attitude")) << o.err;
  // Interpolated poses need the frames' times.
  o = run({"--tlog", tlog});
  EXPECT_EQ(o.code, 2) << o;
  EXPECT_TRUE(contains(o.err, "--frame-times")) << o.err;
  // A ULog with attitudes but no position (pyulog_sample.ulg has no GPS) cannot give poses.
  o = run({"--ulog", (kLogs / "ulog" / "pyulog_sample.ulg").string(), "--fps", "5"});
  EXPECT_EQ(o.code, 2) << o;
  EXPECT_TRUE(contains(o.err, "position")) << o.err;
  // A DJI file with positions but no attitude at all.
  o = run({"--dji-srt", (kLogs / "dji_srt" / "juanirache" / "mavic_pro.SRT").string(), "--fps", "5"});
  EXPECT_EQ(o.code, 2) << o;
  EXPECT_TRUE(contains(o.err, "attitude")) << o.err;
}

}  // namespace
}  // namespace flyloc::e2e
