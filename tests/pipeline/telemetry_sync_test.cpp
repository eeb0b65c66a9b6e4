// Telemetry streams at their own rates interpolated to frame times (pipeline/telemetry_sync.hpp),
// checked against the simulator's true flight (sim::camera_pose_at) with the interpolation error
// bounds of docs/method.md, "Telemetry streams":
//   linear, per axis and in norm: |p(t) - L(t)| <= tau (h - tau) / 2 * max |p''| over the bracket
//   slerp of a rotation about one fixed axis (the camera rolls about its optical axis, yaw and
//   pitch constant): the angle error is the linear error of the roll angle, the same bound with
//   max |phi''|; no small-angle terms, since the axis does not move.
// tau = t - t_k is the time since the sample before, h the sample interval.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include "flyloc/core/error.hpp"
#include "flyloc/core/rotation.hpp"
#include "flyloc/pipeline/telemetry_sync.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc {
namespace {

constexpr double kGpsInterval = 0.1;        // 10 Hz positions
constexpr double kAttitudeInterval = 0.02;  // 50 Hz attitude
constexpr double kClockOffset = 0.35;       // camera clock minus telemetry clock, s

TelemetryStreams sample(const sim::FlightOptions& f, double t_end) {
  TelemetryStreams s;
  for (int k = 0; k * kGpsInterval <= t_end + 1e-9; ++k) {
    const double t = k * kGpsInterval;
    s.positions.push_back({t, sim::camera_pose_at(f, t).T_world_cam.t, 0});
  }
  for (int k = 0; k * kAttitudeInterval <= t_end + 1e-9; ++k) {
    const double t = k * kAttitudeInterval;
    s.attitudes.push_back({t, Quat(sim::camera_pose_at(f, t).T_world_cam.R), 0});
  }
  return s;
}

// max |x''| over [a, b] for x(t) given as a function, from central second differences with step
// e on a grid of 40 intervals, plus 1 % for what falls between grid points (x'' is smooth on the
// scale of the grid: 1/40 of the sample interval). Points closer than e to t = 0 move to e: the
// flight starts at 0.
template <typename F>
double max_second_derivative(F&& x, double a, double b) {
  constexpr double e = 1e-4;
  double m = 0;
  for (int j = 0; j <= 40; ++j) {
    const double t = std::max(a + (b - a) * j / 40.0, e);
    m = std::max(m, std::abs(x(t + e) - 2 * x(t) + x(t - e)) / (e * e));
  }
  return 1.01 * m;
}

std::string sci(double v) {
  std::ostringstream s;
  s << std::scientific << std::setprecision(3) << v;
  return s.str();
}

// The bracket of t in a uniform stream of interval h starting at 0.
struct Bracket {
  double t0, tau;
};
Bracket bracket(double t, double h) {
  const double k = std::floor(t / h + 1e-9);
  return {k * h, std::max(t - k * h, 0.0)};
}

struct Errors {
  double position_max = 0, position_bound_max = 0, position_nearest_max = 0;
  double angle_max = 0, angle_bound_max = 0, angle_nearest_max = 0;
};

// Frames at 5 Hz whose telemetry times sit half way between samples of both streams (0.05 s
// past a multiple of 0.1 s, and of 0.02 s): there the linear error reaches its bound when p'' is
// constant, so the measured error must come close to the bound, not just under it.
std::vector<FrameTime> frames_for(int n) {
  std::vector<FrameTime> frames;
  for (int f = 1; f <= n; ++f) frames.push_back({f, 0.05 + 0.2 * (f - 1) + kClockOffset, 0});
  return frames;
}

Errors check_flight(const sim::FlightOptions& flight) {
  const std::vector<FrameTime> frames = frames_for(39);
  const double t_end = 7.8;
  const TelemetryStreams streams = sample(flight, t_end);
  const Telemetry tel = sync_telemetry(streams, frames, kClockOffset);
  EXPECT_EQ(tel.samples.size(), frames.size());
  const Vec3 dir = sim::flight_direction(flight);
  const double sign = flight.direction == sim::Side::kLeft ? -1.0 : 1.0;
  const auto along = [&](double t) { return sim::camera_pose_at(flight, t).T_world_cam.t.dot(dir); };
  const auto roll = [&](double t) { return flight.stabilised ? 0.0 : sign * sim::bank_angle(flight, t); };
  Errors e;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const CameraSample& s = tel.samples[i];
    const double t = frames[i].time_s - kClockOffset;  // telemetry clock
    EXPECT_EQ(s.frame, frames[i].frame);
    EXPECT_NEAR(s.time_s, t, 1e-12) << "the samples carry the telemetry clock";
    const CameraSample truth = sim::camera_pose_at(flight, t);

    // Position: the flight is along one fixed direction (calm air), so p'' = s'' dir.
    const Bracket bp = bracket(t, kGpsInterval);
    const double a_max = max_second_derivative(along, bp.t0, bp.t0 + kGpsInterval);
    const double p_bound = bp.tau * (kGpsInterval - bp.tau) / 2 * a_max;
    const double p_err = (s.T_world_cam.t - truth.T_world_cam.t).norm();
    EXPECT_LE(p_err, p_bound + 1e-12) << "frame " << s.frame << " t " << t;
    e.position_max = std::max(e.position_max, p_err);
    e.position_bound_max = std::max(e.position_bound_max, p_bound);
    // What nearest-neighbour would give: the closer sample's position.
    const double t_near = bp.tau < kGpsInterval / 2 - 1e-9 ? bp.t0 : bp.t0 + kGpsInterval;
    e.position_nearest_max = std::max(
        e.position_nearest_max, (sim::camera_pose_at(flight, t_near).T_world_cam.t - truth.T_world_cam.t).norm());

    // Orientation: roll about the optical axis only.
    const Bracket ba = bracket(t, kAttitudeInterval);
    const double r_max = max_second_derivative(roll, ba.t0, ba.t0 + kAttitudeInterval);
    const double a_bound = ba.tau * (kAttitudeInterval - ba.tau) / 2 * r_max;
    const double a_err = Quat(s.T_world_cam.R).angularDistance(Quat(truth.T_world_cam.R));
    EXPECT_LE(a_err, a_bound + 1e-12) << "frame " << s.frame << " t " << t;
    e.angle_max = std::max(e.angle_max, a_err);
    e.angle_bound_max = std::max(e.angle_bound_max, a_bound);
    const double t_near_a = ba.tau < kAttitudeInterval / 2 - 1e-9 ? ba.t0 : ba.t0 + kAttitudeInterval;
    e.angle_nearest_max = std::max(e.angle_nearest_max,
                                   Quat(sim::camera_pose_at(flight, t_near_a).T_world_cam.R)
                                       .angularDistance(Quat(truth.T_world_cam.R)));
  }
  // Quiet on success; `--gtest_output=xml` shows the numbers.
  ::testing::Test::RecordProperty("position_err_max_m", sci(e.position_max));
  ::testing::Test::RecordProperty("position_bound_max_m", sci(e.position_bound_max));
  ::testing::Test::RecordProperty("position_nearest_max_m", sci(e.position_nearest_max));
  ::testing::Test::RecordProperty("angle_err_max_rad", sci(e.angle_max));
  ::testing::Test::RecordProperty("angle_bound_max_rad", sci(e.angle_bound_max));
  ::testing::Test::RecordProperty("angle_nearest_max_rad", sci(e.angle_nearest_max));
  return e;
}

// The paper's flight (accelerating from hover, camera rolling with the airframe): positions at
// 10 Hz, attitude at 50 Hz. p'' = (v_max / tau) exp(-t / tau) <= 1.33 m/s^2, so the bound is
// h^2 / 8 * 1.33 = 1.66 mm; nearest-neighbour is off by about v h / 2 (dozens of mm).
TEST(TelemetrySync, PaperFlightWithinTheLinearInterpolationBound) {
  const sim::Scenario sc = sim::paper_scenario({});
  ASSERT_EQ(sc.flight.pattern, sim::FlightPattern::kAccelerate);
  ASSERT_FALSE(sc.flight.stabilised);
  const Errors e = check_flight(sc.flight);
  // Half way between samples the linear error is h^2/8 p''(xi): the largest is within a few per
  // cent of the bound (p'' falls by exp(-0.1/2) across the first bracket).
  EXPECT_LE(e.position_max, e.position_bound_max);
  EXPECT_GE(e.position_max, 0.8 * e.position_bound_max);
  EXPECT_NEAR(e.position_bound_max, 0.1 * 0.1 / 8 * sc.flight.max_speed_mps / sc.flight.time_constant_s,
              0.02 * e.position_bound_max);
  // The bound discriminates: nearest-neighbour would exceed every frame's bound by 10x or more
  // at its worst frame, so the per-frame checks above would fail for it.
  EXPECT_GT(e.position_nearest_max, 10 * e.position_bound_max);
  // This pattern banks at a constant angle (a + v / tau = v_max / tau): the roll is constant and
  // slerp is exact up to rounding; the bound is ~0 here, so the sine flight below tests slerp.
  EXPECT_LT(e.angle_max, 1e-12);
  EXPECT_GT(sim::bank_angle(sc.flight, 1.0), 0.1) << "the camera does roll";
}

// A flight that always accelerates (sine speed profile): the bank, hence the roll, changes, so
// slerp's error is measurable and must lie within h^2/8 max |phi''| (and near it).
TEST(TelemetrySync, SineFlightWithinTheSlerpBound) {
  sim::Scenario sc = sim::paper_scenario({});
  sc.flight.pattern = sim::FlightPattern::kSine;
  const Errors e = check_flight(sc.flight);
  EXPECT_LE(e.angle_max, e.angle_bound_max);
  EXPECT_GE(e.angle_max, 0.8 * e.angle_bound_max);
  EXPECT_GT(e.angle_bound_max, 1e-6) << "the roll must change for this test to mean anything";
  EXPECT_GT(e.angle_nearest_max, 10 * e.angle_bound_max);
  EXPECT_LE(e.position_max, e.position_bound_max);
  EXPECT_GE(e.position_max, 0.8 * e.position_bound_max);
}

// Hand-computed: two samples per stream, a frame 1/4 of the way; the offset's sign.
TEST(TelemetrySync, HandComputedAndOffsetSign) {
  TelemetryStreams s;
  s.positions = {{10.0, Vec3(0, 0, 0), 0}, {12.0, Vec3(2, 4, 6), 0}};
  s.attitudes = {{10.0, Quat(R_world_cam_from_ypr(0, 0, 0)), 0},
                 {11.0, Quat(R_world_cam_from_ypr(deg2rad(20), 0, 0)), 0}};
  s.origin = Geodetic{45, 7, 300};
  // Camera time 3.25 with the camera clock 7 s behind the telemetry's: offset -7, t = 10.25.
  const std::vector<FrameTime> frames{{5, 3.25, 0}, {6, 4.0, 0}};
  const Telemetry t = sync_telemetry(s, frames, -7.0);
  ASSERT_EQ(t.samples.size(), 2u);
  ASSERT_TRUE(t.origin);
  EXPECT_EQ(t.origin->alt_m, 300);
  EXPECT_EQ(t.samples[0].frame, 5);
  EXPECT_DOUBLE_EQ(t.samples[0].time_s, 10.25);
  EXPECT_LT((t.samples[0].T_world_cam.t - Vec3(0.25, 0.5, 0.75)).norm(), 1e-12);
  EXPECT_LT((t.samples[0].T_world_cam.R - R_world_cam_from_ypr(deg2rad(5), 0, 0)).norm(), 1e-12);
  // At a sample's own time the sample comes back.
  EXPECT_LT((t.samples[1].T_world_cam.R - R_world_cam_from_ypr(deg2rad(20), 0, 0)).norm(), 1e-12);
  EXPECT_LT((t.samples[1].T_world_cam.t - Vec3(1, 2, 3)).norm(), 1e-12);  // t = 11: half way
  // The same frames with the opposite sign map to t = -3.75: outside.
  EXPECT_THROW((void)sync_telemetry(s, frames, 7.0), InputError);
  // Ends of the span are inside (both streams cover [10, 11]).
  EXPECT_NO_THROW((void)sync_telemetry(s, std::vector<FrameTime>{{1, 10.0, 0}, {2, 11.0, 0}}, 0.0));
  // Opposite quaternion signs are the same rotation: slerp takes the short way.
  TelemetryStreams flipped = s;
  flipped.attitudes[1].q_world_cam.coeffs() *= -1;
  const Telemetry f = sync_telemetry(flipped, frames, -7.0);
  EXPECT_LT((f.samples[0].T_world_cam.R - t.samples[0].T_world_cam.R).norm(), 1e-12);
}

std::string error_of(const TelemetryStreams& s, const std::vector<FrameTime>& frames, double offset,
                     InputError* out = nullptr) {
  try {
    (void)sync_telemetry(s, frames, offset, "frames.csv");
  } catch (const InputError& e) {
    if (out) *out = e;
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return {};
}

TEST(TelemetrySync, OutOfSpanFrameIsAnErrorNamingFrameTimeAndSpan) {
  const sim::Scenario sc = sim::paper_scenario({});
  TelemetryStreams s = sample(sc.flight, 7.8);
  s.position_source = "gps.csv";
  s.attitude_source = "attitude.csv";
  s.attitudes.resize(s.attitudes.size() - 50);  // attitude ends at 6.8 s, positions at 7.8 s
  std::vector<FrameTime> frames = frames_for(39);
  frames.push_back({40, 7.9 + kClockOffset, 41});
  InputError e("");
  std::string what = error_of(s, frames, kClockOffset, &e);
  // The first frame past 6.8 s on the telemetry clock: frame 35 at 6.85 s.
  EXPECT_EQ(e.source(), "attitude.csv") << what;
  EXPECT_EQ(e.field(), "time_s") << what;
  for (const char* part :
       {"frame 35", "7.200 s", "6.850 s", "0.35 s", "attitude stream's span 0.000 to 6.800 s"}) {
    EXPECT_NE(what.find(part), std::string::npos) << part << " in: " << what;
  }
  // Both streams long enough: the last frame at 7.9 s is past the positions' 7.8 s.
  s = sample(sc.flight, 7.8);
  s.position_source = "gps.csv";
  what = error_of(s, frames, kClockOffset, &e);
  EXPECT_EQ(e.source(), "gps.csv");
  EXPECT_NE(what.find("frame 40"), std::string::npos) << what;
  EXPECT_NE(what.find("span 0.000 to 7.800 s"), std::string::npos) << what;
  // Before the start, with no offset: the message gives the one time.
  what = error_of(s, {{1, -0.01, 0}}, 0.0, &e);
  EXPECT_NE(what.find("frame 1 at time -0.010 s"), std::string::npos) << what;
}

TEST(TelemetrySync, BadStreamsAndFrames) {
  TelemetryStreams s;
  s.positions = {{0.0, Vec3::Zero(), 2}, {1.0, Vec3::Ones(), 3}};
  s.attitudes = {{0.0, Quat::Identity(), 2}};
  s.attitude_source = "att.csv";
  InputError e("");
  std::string what = error_of(s, {{1, 0.5, 0}}, 0.0, &e);
  EXPECT_EQ(e.source(), "att.csv");
  EXPECT_NE(what.find("1 sample;"), std::string::npos) << what;
  s.attitudes.push_back({0.0, Quat::Identity(), 7});
  what = error_of(s, {{1, 0.5, 0}}, 0.0, &e);
  EXPECT_EQ(e.line(), 7) << what;
  s.attitudes.back().time_s = 1.0;
  // Frames that do not increase, or whose times do not.
  what = error_of(s, {{1, 0.5, 4}, {1, 0.6, 5}}, 0.0, &e);
  EXPECT_EQ(e.source(), "frames.csv");
  EXPECT_EQ(e.line(), 5);
  EXPECT_EQ(e.field(), "frame");
  what = error_of(s, {{1, 0.5, 4}, {2, 0.5, 5}}, 0.0, &e);
  EXPECT_EQ(e.field(), "time_s") << what;
  EXPECT_NO_THROW((void)sync_telemetry(s, std::vector<FrameTime>{}, 0.0));
}

TEST(TelemetrySync, FrameTimesFromRate) {
  const std::vector<int> frames{1, 2, 11};
  const auto t = frame_times_from_rate(frames, 5.0, 100.0);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0].frame, 1);
  EXPECT_DOUBLE_EQ(t[0].time_s, 100.0);
  EXPECT_DOUBLE_EQ(t[1].time_s, 100.2);
  EXPECT_DOUBLE_EQ(t[2].time_s, 102.0);
}

}  // namespace
}  // namespace flyloc
