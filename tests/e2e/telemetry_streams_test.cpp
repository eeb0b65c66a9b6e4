// End-to-end: telemetry at its own rates. `flyloc simulate --gps-hz --attitude-hz` writes the
// streams and frames.csv; `flyloc localize` with them (or with one file with gaps, or --fps)
// must give the estimate of the per-frame telemetry.csv to within what the interpolation error
// can move it; a frame outside the streams' span is exit 2, naming it, with nothing written.
// Formats: docs/formats.md, "Telemetry streams"; bounds: docs/method.md, "Telemetry streams".
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>
#include <vector>

#include "e2e/e2e_util.hpp"
#include "flyloc/core/types.hpp"
#include "flyloc/geometry/camera.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::e2e {
namespace {

// Rates that do not divide the 5 Hz frame rate, so most frames fall between samples (every
// 5th frame, at whole seconds, coincides with a sample of both).
constexpr double kGpsHz = 7.0;
constexpr double kAttitudeHz = 47.0;
constexpr double kPixelSigma = 3.0;  // localize's default, which the covariance assumes

std::vector<std::string> simulate_streams(const Sandbox& sb, const std::string& folder,
                                          double clock_offset_s = 0) {
  return {"simulate", "--preset", "paper", "--seed", "3", "--out", sb.path(folder), "--quiet",
          "--gps-hz", "7", "--attitude-hz", "47", "--clock-offset-s", std::to_string(clock_offset_s)};
}

struct Result {
  Outcome run;
  Json target;
};

Result localize(const Sandbox& sb, const std::string& sim, const std::vector<std::string>& poses,
                const std::string& out = "result.json") {
  std::vector<std::string> args{"localize", "--camera", sim + "/camera.yaml", "--detections",
                                sim + "/detections.txt", "--out", sb.path(out), "--quiet"};
  args.insert(args.end(), poses.begin(), poses.end());
  Result r;
  r.run = sb.run(args);
  if (r.run.code == 0) r.target = Json::parse(read_text(sb.path(out)))["targets"][0];
  return r;
}

Vec3 vec3(const Json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }
Mat3 mat3(const Json& j) {
  Mat3 m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = j.at(r).at(c).get<double>();
  }
  return m;
}

// The largest whitened shift the interpolation can cause (docs/method.md): each observation's
// bearing moves by at most e_i = dp / r_i + dphi (dp, dphi: the position and attitude
// interpolation bounds, r_i the range), and to first order a weighted least-squares estimate
// moves by Dtheta with Dtheta^T C^-1 Dtheta <= sum_i e_i^2 / s_i^2, s_i^2 the smallest
// non-zero eigenvalue of the bearing covariance (its best-measured direction); the position
// block obeys the same bound. Returns the square root (a Mahalanobis distance).
double whitened_shift_bound(const std::string& sim) {
  const sim::Scenario sc = *sim::preset("paper");
  const sim::FlightOptions& f = sc.flight;
  // p'' = (v_max / tau) exp(-t / tau) along the flight line: largest at t = 0.
  const double a_max = f.max_speed_mps / f.time_constant_s;
  const double h_p = 1 / kGpsHz, h_a = 1 / kAttitudeHz;
  const double dp = h_p * h_p / 8 * a_max;
  // The roll is the bank atan((a + v / tau) / g), constant for this pattern (a + v / tau =
  // v_max / tau); bound its second derivative numerically anyway.
  double phi_dd = 0;
  for (double t = 1e-3; t < 8; t += 1e-2) {
    const double e = 1e-3;
    phi_dd = std::max(phi_dd, std::abs(sim::bank_angle(f, t + e) - 2 * sim::bank_angle(f, t) +
                                       sim::bank_angle(f, t - e)) / (e * e));
  }
  const double dphi = h_a * h_a / 8 * 1.01 * phi_dd;
  const Table tel = Table::read(sim + "/telemetry.csv");
  const Table truth = Table::read(sim + "/truth.csv");
  double sum = 0;
  for (const auto& line : read_lines(sim + "/detections.txt")) {
    const auto d = split(line);
    const int frame = std::stoi(d[0]);
    const Vec2 px(std::stod(d[2]) + std::stod(d[4]) / 2, std::stod(d[3]) + std::stod(d[5]) / 2);
    const std::size_t row = static_cast<std::size_t>(frame - 1);
    const Vec3 c(tel.number(row, "x_m"), tel.number(row, "y_m"), tel.number(row, "z_m"));
    const Vec3 p(truth.number(row, "x_m"), truth.number(row, "y_m"), truth.number(row, "z_m"));
    EXPECT_EQ(static_cast<int>(tel.number(row, "frame")), frame);
    EXPECT_EQ(static_cast<int>(truth.number(row, "frame")), frame);
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(sc.camera.bearing_covariance(px, kPixelSigma));
    const double s2 = eig.eigenvalues()(1);  // (0) is the zero along the bearing
    const double e = dp / (p - c).norm() + dphi;
    sum += e * e / s2;
  }
  return std::sqrt(sum);
}

double mahalanobis(const Vec3& d, const Mat3& C) { return std::sqrt(d.dot(C.ldlt().solve(d))); }

TEST(TelemetryStreams, SimulateWritesTheStreamsAtTheirRates) {
  Sandbox sb;
  const Outcome r = sb.run(simulate_streams(sb, "sim", 0.5));
  ASSERT_EQ(r.code, 0) << r;
  for (const char* name : {"gps.csv", "attitude.csv", "frames.csv", "telemetry.csv"}) {
    EXPECT_TRUE(fs::exists(sb.path("sim/") + name)) << name;
  }
  const Table gps = Table::read(sb.path("sim/gps.csv"));
  const Table att = Table::read(sb.path("sim/attitude.csv"));
  const Table frames = Table::read(sb.path("sim/frames.csv"));
  EXPECT_EQ(gps.header, (std::vector<std::string>{"time_s", "x_m", "y_m", "z_m"}));
  EXPECT_EQ(frames.header, (std::vector<std::string>{"frame", "time_s"}));
  ASSERT_EQ(frames.rows.size(), 40u);
  // Streams from 0 to the first sample at or after the last frame (7.8 s): 7.8 * 7 -> 55 + 1.
  ASSERT_EQ(gps.rows.size(), 56u);
  EXPECT_EQ(att.rows.size(), 368u);  // ceil(7.8 * 47) = 367, + 1
  EXPECT_NEAR(gps.number(1, "time_s"), 1.0 / 7, 1e-15);
  EXPECT_GE(gps.number(55, "time_s"), 7.8);
  // frames.csv is on the camera clock: truth time + the offset.
  EXPECT_NEAR(frames.number(0, "time_s"), 0.5, 1e-12);
  EXPECT_NEAR(frames.number(39, "time_s"), 8.3, 1e-12);
  // The same stream files without the offset; no stream flags, no stream files.
  const Outcome one = sb.run({"simulate", "--preset", "paper", "--out", sb.path("plain"), "--quiet"});
  ASSERT_EQ(one.code, 0) << one;
  EXPECT_FALSE(fs::exists(sb.path("plain/gps.csv")));
  const Outcome half = sb.run({"simulate", "--preset", "paper", "--out", sb.path("half"), "--gps-hz", "10"});
  EXPECT_EQ(half.code, 2) << half;
  EXPECT_TRUE(contains(half.err, "--attitude-hz")) << half;
  EXPECT_FALSE(fs::exists(sb.path("half")));
  const Outcome zero = sb.run({"simulate", "--preset", "paper", "--out", sb.path("zero"), "--gps-hz", "0",
                               "--attitude-hz", "50"});
  EXPECT_EQ(zero.code, 2) << zero;
}

TEST(TelemetryStreams, LocalizeFromStreamsMatchesPerFrameTelemetry) {
  Sandbox sb;
  ASSERT_EQ(sb.run(simulate_streams(sb, "sim")).code, 0);
  const std::string sim = sb.path("sim");
  const Result per_frame = localize(sb, sim, {"--telemetry", sim + "/telemetry.csv"}, "a.json");
  const Result streams = localize(sb, sim, {"--gps", sim + "/gps.csv", "--attitude", sim + "/attitude.csv",
                                            "--frame-times", sim + "/frames.csv"}, "b.json");
  ASSERT_EQ(per_frame.run.code, 0) << per_frame.run;
  ASSERT_EQ(streams.run.code, 0) << streams.run;
  ASSERT_EQ(per_frame.target["status"], "ok");
  ASSERT_EQ(streams.target["status"], "ok");
  EXPECT_EQ(streams.target["frame"], per_frame.target["frame"]);
  EXPECT_NEAR(streams.target["time_s"].get<double>(), per_frame.target["time_s"].get<double>(), 1e-12);
  const Vec3 d = vec3(streams.target["position_m"]) - vec3(per_frame.target["position_m"]);
  const Mat3 C = mat3(per_frame.target["position_cov_m2"]);
  const double bound = whitened_shift_bound(sim);
  EXPECT_LT(bound, 1.0) << "the bound must be informative: below one standard deviation";
  EXPECT_LE(mahalanobis(d, C), bound) << "shift " << d.transpose();
  RecordProperty("shift_m", std::to_string(d.norm()));
  RecordProperty("shift_sigmas", std::to_string(mahalanobis(d, C)));
  RecordProperty("bound_sigmas", std::to_string(bound));
  EXPECT_GT(d.norm(), 1e-9) << "the poses came from the streams, not from telemetry.csv";

  // One file with gaps (the two streams interleaved, each row leaving the other's fields empty)
  // holds the same samples: the same estimate.
  std::vector<std::string> log{"time_s,x_m,y_m,z_m,qw,qx,qy,qz"};
  const Table gps = Table::read(sim + "/gps.csv");
  const Table att = Table::read(sim + "/attitude.csv");
  for (const auto& row : gps.rows) log.push_back(join(row) + ",,,,");
  for (const auto& row : att.rows) {
    log.push_back(row[0] + ",,,," + row[1] + "," + row[2] + "," + row[3] + "," + row[4]);
  }
  write_lines(sb.path("log.csv"), log);
  const Result gaps = localize(sb, sim, {"--telemetry", sb.path("log.csv"), "--frame-times", sim + "/frames.csv"},
                               "c.json");
  ASSERT_EQ(gaps.run.code, 0) << gaps.run;
  EXPECT_EQ(gaps.target["position_m"], streams.target["position_m"]);
  // --fps 5: frame n at (n - 1) / 5 s, the simulator's frame times to rounding.
  const Result fps = localize(sb, sim, {"--gps", sim + "/gps.csv", "--attitude", sim + "/attitude.csv",
                                        "--fps", "5"}, "d.json");
  ASSERT_EQ(fps.run.code, 0) << fps.run;
  EXPECT_LT((vec3(fps.target["position_m"]) - vec3(streams.target["position_m"])).norm(), 1e-6);
}

TEST(TelemetryStreams, TimeOffsetBetweenTheClocks) {
  Sandbox sb;
  const double offset = 2.5;  // camera clock minus telemetry clock
  ASSERT_EQ(sb.run(simulate_streams(sb, "sim", offset)).code, 0);
  ASSERT_EQ(sb.run(simulate_streams(sb, "ref", 0)).code, 0);
  const std::string sim = sb.path("sim");
  const std::vector<std::string> streams{"--gps", sim + "/gps.csv", "--attitude", sim + "/attitude.csv",
                                         "--frame-times", sim + "/frames.csv"};
  auto with_offset = streams;
  with_offset.insert(with_offset.end(), {"--time-offset-s", "2.5"});
  const Result shifted = localize(sb, sim, with_offset, "a.json");
  ASSERT_EQ(shifted.run.code, 0) << shifted.run;
  const std::string ref = sb.path("ref");
  const Result aligned = localize(sb, ref, {"--gps", ref + "/gps.csv", "--attitude", ref + "/attitude.csv",
                                            "--frame-times", ref + "/frames.csv"}, "b.json");
  ASSERT_EQ(aligned.run.code, 0) << aligned.run;
  // The same instants on the telemetry clock, to the rounding of t + 2.5 - 2.5 (1e-15 s): the same
  // estimate up to where the solver stops (steps below 1e-10 of the state: nanometres here), and
  // reported at the telemetry clock's time (truth's).
  EXPECT_LT((vec3(shifted.target["position_m"]) - vec3(aligned.target["position_m"])).norm(), 1e-6);
  EXPECT_NEAR(shifted.target["time_s"].get<double>(), 7.8, 1e-12);
  // Without the offset the last frames (camera 8.3 s) fall past the streams' end (7.857 s): exit 2.
  const Result none = localize(sb, sim, streams, "c.json");
  EXPECT_EQ(none.run.code, 2) << none.run;
  EXPECT_TRUE(contains(none.run.err, "outside the position stream's span")) << none.run;
  // The opposite sign moves the frames 5 s later on the telemetry clock: frame 16 (camera 5.5 s)
  // is the first past the end.
  auto wrong = streams;
  wrong.insert(wrong.end(), {"--time-offset-s=-2.5"});
  const Result w = localize(sb, sim, wrong, "d.json");
  EXPECT_EQ(w.run.code, 2) << w.run;
  EXPECT_TRUE(contains(w.run.err, "frame 16 at camera time 5.500 s, telemetry time 8.000 s (time offset -2.5 s)")) << w.run;
  EXPECT_FALSE(fs::exists(sb.path("c.json")));
  EXPECT_FALSE(fs::exists(sb.path("d.json")));
}

TEST(TelemetryStreams, FrameOutsideTheSpanIsExit2NamingIt) {
  Sandbox sb;
  ASSERT_EQ(sb.run(simulate_streams(sb, "sim")).code, 0);
  const std::string sim = sb.path("sim");
  // Keep the GPS up to 6.9 s: its last sample is 48 / 7 = 6.857 s; frame 35 (6.8 s) is inside,
  // frame 36 (7.0 s) is not.
  auto lines = read_lines(sim + "/gps.csv");
  std::vector<std::string> kept{lines[0]};
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (std::stod(split(lines[i])[0]) <= 6.9) kept.push_back(lines[i]);
  }
  write_lines(sb.path("short_gps.csv"), kept);
  const Result r = localize(sb, sim, {"--gps", sb.path("short_gps.csv"), "--attitude", sim + "/attitude.csv",
                                      "--frame-times", sim + "/frames.csv", "--geojson", sb.path("r.geojson"),
                                      "--origin", "45,7,300"});
  EXPECT_EQ(r.run.code, 2) << r.run;
  for (const char* part : {"short_gps.csv", "'time_s'", "frame 36 at time 7.000 s",
                           "outside the position stream's span 0.000 to 6.857 s"}) {
    EXPECT_TRUE(contains(r.run.err, part)) << part << "\n" << r.run;
  }
  EXPECT_FALSE(fs::exists(sb.path("result.json")));
  EXPECT_FALSE(fs::exists(sb.path("r.geojson")));
}

TEST(TelemetryStreams, FlagErrorsAreExit2) {
  Sandbox sb;
  ASSERT_EQ(sb.run(simulate_streams(sb, "sim")).code, 0);
  const std::string sim = sb.path("sim");
  const std::string gps = sim + "/gps.csv", att = sim + "/attitude.csv", frames = sim + "/frames.csv";
  // A frames file without one of the detections' frames names the detection's line.
  auto lines = read_lines(frames);
  lines.erase(lines.begin() + 21);  // frame 21
  write_lines(sb.path("frames_gap.csv"), lines);
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--gps", gps}, "--gps (positions) and --attitude (orientations) go together"},
      {{"--attitude", att}, "go together"},
      {{"--gps", gps, "--attitude", att}, "give --frame-times FILE or --fps F"},
      {{"--gps", gps, "--attitude", att, "--frame-times", frames, "--fps", "5"}, "not both"},
      {{"--gps", gps, "--attitude", att, "--telemetry", sim + "/telemetry.csv", "--fps", "5"}, "one source"},
      {{"--gps", gps, "--attitude", att, "--frame-times", frames, "--sync", "frame"}, "drop --sync frame"},
      {{"--gps", gps, "--attitude", att, "--fps", "0"}, "--fps"},
      {{"--gps", gps, "--attitude", att, "--first-frame-time-s", "1", "--frame-times", frames}, "goes with --fps"},
      {{"--baselines", sim + "/baselines.csv", "--frame-times", frames}, "baselines are per frame"},
      {{"--telemetry", sim + "/telemetry.csv", "--fps", "5"}, "add --sync time"},
      {{"--telemetry", sim + "/telemetry.csv", "--time-offset-s", "1"}, "add --sync time"},
      {{"--telemetry", sim + "/telemetry.csv", "--sync", "time"}, "give --frame-times FILE or --fps F"},
      {{"--gps", gps, "--attitude", att, "--frame-times", sb.path("frames_gap.csv")}, "frame 21 has no time in"},
      {{"--gps", gps, "--attitude", frames, "--frame-times", frames}, "'qw'"},
  };
  for (const auto& [flags, message] : cases) {
    const Result r = localize(sb, sim, flags);
    EXPECT_EQ(r.run.code, 2) << join(flags, ' ') << "\n" << r.run;
    EXPECT_TRUE(contains(r.run.err, message)) << join(flags, ' ') << ": " << message << "\n" << r.run;
    EXPECT_FALSE(fs::exists(sb.path("result.json"))) << join(flags, ' ');
  }
  // The per-frame telemetry with --sync time and frame times is read as streams: the same result.
  const Result t = localize(sb, sim, {"--telemetry", sim + "/telemetry.csv", "--sync", "time", "--fps", "5"});
  EXPECT_EQ(t.run.code, 0) << t.run;
}

}  // namespace
}  // namespace flyloc::e2e
