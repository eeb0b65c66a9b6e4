// The MAVLink offboard vehicle against an in-process fake autopilot on 127.0.0.1
// (fake_autopilot.hpp), and its frame conversions against hand-computed cases (docs/mavlink.md,
// "The offboard vehicle", "Frames"). Timing assertions are only the protocol's: heartbeat and
// setpoint rates, and the failsafe within 1 s of the last heartbeat; every wait is bounded.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "flyloc/core/rotation.hpp"
#include "flyloc/vehicle/mavlink_vehicle.hpp"
#include "flyloc/vehicle/ned_enu.hpp"
#include "vehicle/fake_autopilot.hpp"

namespace flyloc::vehicle {
namespace {

using testing::FakeAutopilot;
using testing::FakeAutopilotOptions;
using testing::steady_s;

constexpr double kSqrtHalf = 0.70710678118654752440;

VelocitySetpoint velocity(const Vec3& v_world, std::optional<double> yaw_rad = std::nullopt) {
  VelocitySetpoint s;
  s.v_world = v_world;
  s.yaw_rad = yaw_rad;
  return s;
}

// --- frames ----------------------------------------------------------------------------------------

void expect_vec_near(const Vec3& a, const Vec3& b, double tol = 1e-12) {
  EXPECT_LT((a - b).norm(), tol) << a.transpose() << " vs " << b.transpose();
}

TEST(NedEnu, VectorsSwapNorthAndEastAndFlipDown) {
  expect_vec_near(enu_from_ned({1, 0, 0}), {0, 1, 0});   // north is ENU y
  expect_vec_near(enu_from_ned({0, 1, 0}), {1, 0, 0});   // east is ENU x
  expect_vec_near(enu_from_ned({0, 0, 1}), {0, 0, -1});  // down is -up
  expect_vec_near(enu_from_ned({3, -4, -10}), {-4, 3, 10});
  expect_vec_near(ned_from_enu({-4, 3, 10}), {3, -4, -10});
  expect_vec_near(R_enu_ned() * Vec3(3, -4, -10), {-4, 3, 10});
  EXPECT_TRUE((R_enu_ned() * R_enu_ned()).isIdentity(0));
  EXPECT_DOUBLE_EQ(R_enu_ned().determinant(), 1.0);  // a rotation: both frames are right-handed
}

TEST(NedEnu, AttitudeHandCases) {
  // Level, nose north (q_ned_frd = identity): body forward is ENU north, body left is west, up up.
  Quat q = q_enu_flu_from_ned_frd(Quat::Identity());
  expect_vec_near(q * Vec3::UnitX(), {0, 1, 0});
  expect_vec_near(q * Vec3::UnitY(), {-1, 0, 0});
  expect_vec_near(q * Vec3::UnitZ(), {0, 0, 1});
  EXPECT_NEAR(std::abs(q.w()), kSqrtHalf, 1e-15);  // (1, 0, 0, 1)/√2: a quarter turn about up
  EXPECT_NEAR(std::abs(q.z()), kSqrtHalf, 1e-15);

  // Nose east (NED yaw +90°): the ENU identity.
  q = q_enu_flu_from_ned_frd(Quat(kSqrtHalf, 0, 0, kSqrtHalf));
  EXPECT_NEAR(std::abs(q.w()), 1.0, 1e-15);
  expect_vec_near(q * Vec3::UnitX(), {1, 0, 0}, 1e-15);

  // Nose north pitched up 30°: forward is north and up.
  const double p = deg2rad(30);
  q = q_enu_flu_from_ned_frd(q_ned_frd_from_euler(0, p, 0));
  expect_vec_near(q * Vec3::UnitX(), {0, std::cos(p), std::sin(p)}, 1e-15);

  // Nose north rolled 90° right wing down: body left points up.
  q = q_enu_flu_from_ned_frd(q_ned_frd_from_euler(deg2rad(90), 0, 0));
  expect_vec_near(q * Vec3::UnitY(), {0, 0, 1}, 1e-15);
  expect_vec_near(q * Vec3::UnitX(), {0, 1, 0}, 1e-15);

  // Euler yaw 90° is the quaternion above.
  const Quat yaw90 = q_ned_frd_from_euler(0, 0, deg2rad(90));
  EXPECT_NEAR(yaw90.w(), kSqrtHalf, 1e-15);
  EXPECT_NEAR(yaw90.z(), kSqrtHalf, 1e-15);
}

TEST(NedEnu, QuaternionFormulaIsTheMatrixProduct) {
  // Seeded: R_enu_flu = R_enu_ned R_ned_frd R_frd_flu for random attitudes and the degenerate ones.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0, 1);
  std::vector<Quat> cases = {Quat::Identity(), Quat(0, 1, 0, 0), Quat(0, 0, 1, 0), Quat(0, 0, 0, 1),
                             Quat(kSqrtHalf, kSqrtHalf, 0, 0), Quat(0, kSqrtHalf, kSqrtHalf, 0)};
  for (int i = 0; i < 200; ++i) cases.push_back(Quat(n(rng), n(rng), n(rng), n(rng)).normalized());
  for (const Quat& q_ned_frd : cases) {
    const Quat q_enu_flu = q_enu_flu_from_ned_frd(q_ned_frd);
    const Mat3 expected = R_enu_ned() * q_ned_frd.toRotationMatrix() * R_frd_flu();
    EXPECT_LT((q_enu_flu.toRotationMatrix() - expected).norm(), 1e-12);
    EXPECT_NEAR(q_enu_flu.norm(), 1.0, 1e-15);
    const Quat back = q_ned_frd_from_enu_flu(q_enu_flu);
    EXPECT_LT((back.toRotationMatrix() - q_ned_frd.toRotationMatrix()).norm(), 1e-12);
  }
}

TEST(NedEnu, YawReflects) {
  EXPECT_NEAR(yaw_ned_from_enu(0), kPi / 2, 1e-15);          // east
  EXPECT_NEAR(yaw_ned_from_enu(kPi / 2), 0, 1e-15);          // north
  EXPECT_NEAR(yaw_ned_from_enu(kPi), -kPi / 2, 1e-15);       // west
  EXPECT_NEAR(yaw_ned_from_enu(-kPi / 2), kPi, 1e-15);       // south: +π, not −π
  EXPECT_NEAR(yaw_ned_from_enu(kPi / 2 + 4 * kPi), 0, 1e-12);
  EXPECT_NEAR(yaw_enu_from_ned(kPi / 2), 0, 1e-15);
  for (double y = -3; y <= 3; y += 0.25) {
    EXPECT_NEAR(yaw_enu_from_ned(yaw_ned_from_enu(y)), y, 1e-12);
    // The ENU heading's forward vector equals the NED heading's forward vector, mapped.
    const Vec3 f_enu(std::cos(y), std::sin(y), 0);
    const double yn = yaw_ned_from_enu(y);
    expect_vec_near(enu_from_ned({std::cos(yn), std::sin(yn), 0}), f_enu, 1e-12);
  }
}

// --- messages and options ----------------------------------------------------------------------

TEST(MavlinkVehicleMessages, TrackingStatusHandComputed) {
  TrackedTarget t;
  t.position = {47.1234567, -8.7654321, 512.25};
  t.P_world << 4, 1, 0, 1, 2, 0, 0, 0, 9;  // horizontal block: eigenvalues 3 ± √2
  t.v_world = {1, 2, 3};
  t.P_v_world = Vec3(0.04, 0.09, 0.01).asDiagonal();
  t.distance_m = 120;
  const mavlink::CameraTrackingGeoStatus m = tracking_geo_status(t);
  EXPECT_EQ(m.tracking_status, 1);  // CAMERA_TRACKING_STATUS_FLAGS_ACTIVE
  EXPECT_EQ(m.lat, 471234567);
  EXPECT_EQ(m.lon, -87654321);
  EXPECT_FLOAT_EQ(m.alt, 512.25f);
  EXPECT_FLOAT_EQ(m.h_acc, static_cast<float>(std::sqrt(3 + std::sqrt(2.0))));
  EXPECT_FLOAT_EQ(m.v_acc, 3.0f);
  EXPECT_FLOAT_EQ(m.vel_n, 2.0f);
  EXPECT_FLOAT_EQ(m.vel_e, 1.0f);
  EXPECT_FLOAT_EQ(m.vel_d, -3.0f);
  EXPECT_FLOAT_EQ(m.vel_acc, 0.3f);
  EXPECT_FLOAT_EQ(m.dist, 120.0f);
  EXPECT_TRUE(std::isnan(m.hdg));
  EXPECT_TRUE(std::isnan(m.hdg_acc));
  // Isotropic horizontal: h_acc is σ itself; a rotated ellipse keeps its major axis.
  t.P_world = Vec3(0.25, 0.25, 1).asDiagonal();
  EXPECT_FLOAT_EQ(tracking_geo_status(t).h_acc, 0.5f);
  const double c = std::cos(0.3), s = std::sin(0.3);
  Mat3 R = Mat3::Identity();
  R.topLeftCorner<2, 2>() << c, -s, s, c;
  t.P_world = R * Vec3(16, 1, 1).asDiagonal() * R.transpose();
  EXPECT_NEAR(tracking_geo_status(t).h_acc, 4.0f, 1e-5);
  EXPECT_TRUE(std::isnan(tracking_geo_status(TrackedTarget{}).dist));
}

TEST(MavlinkVehicleMessages, ModeNumbersPerAutopilot) {
  using enum FlightMode;
  const auto px4 = AutopilotFlavour::kPx4, ap = AutopilotFlavour::kArduPilot;
  const auto check = [](AutopilotFlavour f, FlightMode m, float main, float sub) {
    const mavlink::CommandLong c = set_mode_command(f, m);
    EXPECT_EQ(c.command, 176);
    EXPECT_EQ(c.param1, 1.0f);  // MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    EXPECT_EQ(c.param2, main);
    EXPECT_EQ(c.param3, sub);
  };
  check(px4, kVelocity, 6, 0);
  check(px4, kHold, 4, 3);
  check(px4, kLand, 4, 6);
  check(px4, kTakeoff, 4, 2);
  check(ap, kVelocity, 4, 0);
  check(ap, kHold, 5, 0);
  check(ap, kLand, 9, 0);
  EXPECT_EQ(custom_mode_of(px4, kVelocity), 0x00060000u);
  EXPECT_EQ(custom_mode_of(px4, kHold), 0x03040000u);
  EXPECT_EQ(custom_mode_of(ap, kHold), 5u);
  EXPECT_EQ(mode_name(px4, 0x00060000u), "OFFBOARD");
  EXPECT_EQ(mode_name(px4, 0x03040000u), "AUTO.LOITER");
  EXPECT_EQ(mode_name(px4, 0x06040000u), "AUTO.LAND");
  EXPECT_EQ(mode_name(px4, 0x00030000u), "POSCTL");
  EXPECT_EQ(mode_name(px4, 0x00630000u), "custom mode 6488064");
  EXPECT_EQ(mode_name(ap, 4), "GUIDED");
  EXPECT_EQ(mode_name(ap, 9), "LAND");
  EXPECT_EQ(mode_name(ap, 99), "custom mode 99");
  EXPECT_EQ(mav_result_name(2), "MAV_RESULT_DENIED (2)");
  EXPECT_EQ(mav_result_name(200), "MAV_RESULT_unknown (200)");
}

TEST(MavlinkVehicleOptions, ValidateNamesTheField) {
  EXPECT_EQ(MavlinkVehicleOptions{}.validate(), "");
  const struct {
    std::function<void(MavlinkVehicleOptions&)> change;
    const char* field;
  } cases[] = {
      {[](auto& o) { o.endpoint = "tcp://:1"; }, "endpoint: 'tcp://:1': "},
      {[](auto& o) { o.sysid = 0; }, "sysid must be from 1 to 255"},
      {[](auto& o) { o.compid = 256; }, "compid must be"},
      {[](auto& o) { o.target_sysid = -1; }, "target_sysid must be"},
      {[](auto& o) { o.target_compid = 300; }, "target_compid must be"},
      {[](auto& o) { o.heartbeat_rate_hz = 1; }, "heartbeat_rate_hz must be from 2 to 50"},
      {[](auto& o) { o.setpoint_rate_hz = 5; }, "setpoint_rate_hz must be from 10"},
      {[](auto& o) { o.setpoint_rate_hz = std::nan(""); }, "setpoint_rate_hz must be"},
      {[](auto& o) { o.telemetry_rate_hz = 0; }, "telemetry_rate_hz must be"},
      {[](auto& o) { o.autopilot_heartbeat_rate_hz = -1; }, "autopilot_heartbeat_rate_hz must be"},
      {[](auto& o) { o.link_timeout_s = 0; }, "link_timeout_s must be a positive"},
      {[](auto& o) { o.link_timeout_s = INFINITY; }, "link_timeout_s must be a positive"},
      {[](auto& o) { o.connect_timeout_s = -1; }, "connect_timeout_s must be"},
      {[](auto& o) { o.command_timeout_s = 0; }, "command_timeout_s must be"},
      {[](auto& o) { o.command_retries = 11; }, "command_retries must be from 0 to 10"},
      {[](auto& o) { o.offboard_warmup_s = -0.1; }, "offboard_warmup_s must be"},
  };
  for (const auto& c : cases) {
    MavlinkVehicleOptions o;
    c.change(o);
    EXPECT_EQ(o.validate().rfind(c.field, 0), 0u) << o.validate();
    const MavlinkVehicle::Opened opened = MavlinkVehicle::open(o);
    EXPECT_EQ(opened.vehicle, nullptr);
    EXPECT_EQ(opened.error, o.validate());
  }
}

// --- against the fake autopilot ----------------------------------------------------------------

// Options for loopback tests: the vehicle listens on a port the system picks.
MavlinkVehicleOptions test_options() {
  MavlinkVehicleOptions o;
  o.endpoint = "udp://127.0.0.1:0";
  o.connect_timeout_s = 5;
  o.command_timeout_s = 0.25;
  return o;
}

std::unique_ptr<MavlinkVehicle> open_vehicle(const MavlinkVehicleOptions& o) {
  MavlinkVehicle::Opened opened = MavlinkVehicle::open(o);
  if (!opened.vehicle) {
    std::fprintf(stderr, "%s\n", opened.error.c_str());
    std::abort();
  }
  return std::move(opened.vehicle);
}

std::string to_vehicle(const MavlinkVehicle& v) {
  return "udpout://127.0.0.1:" + std::to_string(v.link().udp().local_port());
}

// Waits (flying the vehicle) until `done` or `timeout_s`; whether it got there.
bool fly_until(MavlinkVehicle& v, const std::function<bool(const VehicleState&)>& done,
               double timeout_s) {
  const double end = v.now() + timeout_s;
  while (v.now() < end) {
    if (done(v.state())) return true;
    v.wait_until(std::min(end, v.now() + 0.05));
  }
  return done(v.state());
}

// Commands of one id the fake received, in order.
std::vector<std::pair<double, mavlink::CommandLong>> commands(const FakeAutopilot& fake,
                                                              std::uint16_t id) {
  std::vector<std::pair<double, mavlink::CommandLong>> out;
  for (const auto& c : fake.received_of<mavlink::CommandLong>()) {
    if (c.second.command == id) out.push_back(c);
  }
  return out;
}

// How many of `times` fall in [t0, t1].
template <class T>
int count_in(const std::vector<std::pair<double, T>>& items, double t0, double t1) {
  return static_cast<int>(std::count_if(items.begin(), items.end(), [&](const auto& i) {
    return i.first >= t0 && i.first <= t1;
  }));
}

TEST(MavlinkVehicle, ConnectsArmsTakesOffFliesVelocityAndLands) {
  const MavlinkVehicleOptions o = test_options();
  auto v = open_vehicle(o);
  FakeAutopilot fake({.endpoint = to_vehicle(*v)});

  const CommandResult connected = v->connect();
  ASSERT_TRUE(connected.ok()) << connected.message;
  EXPECT_NE(connected.message.find("PX4 system 1 component 1"), std::string::npos) << connected.message;
  EXPECT_TRUE(v->link_ok());
  VehicleState s = v->state();
  ASSERT_TRUE(s.valid);
  expect_vec_near(s.p_world, Vec3::Zero(), 1e-6);  // the origin is home, at local (1, 2, 0)
  ASSERT_TRUE(s.home.has_value());
  EXPECT_NEAR(s.home->lat_deg, 47.3977419, 1e-7);
  EXPECT_NEAR(s.home->alt_m, 488.0, 1e-3);
  EXPECT_FALSE(s.armed);
  // Level, nose north: body x is ENU north.
  expect_vec_near(s.q_world_body * Vec3::UnitX(), {0, 1, 0}, 1e-6);

  // It asked for its streams, the autopilot's heartbeat at 4 Hz among them.
  const auto intervals = commands(fake, 511);
  ASSERT_EQ(intervals.size(), 6u);
  EXPECT_EQ(intervals[5].second.param1, 245.0f);  // EXTENDED_SYS_STATE, for the landed state
  EXPECT_EQ(intervals[5].second.param2, 200000.0f);
  EXPECT_EQ(intervals[0].second.param1, 0.0f);
  EXPECT_EQ(intervals[0].second.param2, 250000.0f);
  EXPECT_EQ(intervals[1].second.param1, 32.0f);
  EXPECT_EQ(intervals[1].second.param2, 50000.0f);

  CommandResult r = v->arm();
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.message, "arm: accepted");
  ASSERT_TRUE(fly_until(*v, [](const VehicleState& st) { return st.armed; }, 2.0));

  r = v->takeoff(2.0);
  ASSERT_TRUE(r.ok()) << r.message;
  const auto takeoffs = commands(fake, 22);
  ASSERT_EQ(takeoffs.size(), 1u);
  EXPECT_FLOAT_EQ(takeoffs[0].second.param7, 490.0f);  // AMSL: home 488 m + 2 m
  EXPECT_TRUE(std::isnan(takeoffs[0].second.param5));
  // Up, and settled (the fake's 0.2 s lag overshoots its 3 m/s climb).
  ASSERT_TRUE(fly_until(*v, [](const VehicleState& st) {
    return st.p_world.z() > 1.9 && std::abs(st.v_world.z()) < 0.02;
  }, 5.0));
  EXPECT_TRUE(v->state().in_air);

  // Velocity east at 1 m/s; PX4 wants setpoints streaming before OFFBOARD.
  const Vec3 before = v->state().p_world;
  r = v->set_velocity(velocity({1, 0, 0}));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.message, "set_velocity: OFFBOARD: accepted");
  const auto modes = commands(fake, 176);
  ASSERT_EQ(modes.size(), 1u);
  EXPECT_EQ(modes[0].second.param2, 6.0f);
  const auto setpoints_then = fake.received_of<mavlink::SetPositionTargetLocalNed>();
  // Setpoints for the warm-up (0.5 s at 20 Hz; one period for the phase) before the switch.
  EXPECT_GE(count_in(setpoints_then, 0, modes[0].first), 10 - 1);

  const double t0 = steady_s();
  EXPECT_TRUE(v->wait_until(v->now() + 2.0));
  const double t1 = steady_s();
  const Vec3 moved = v->state().p_world - before;
  // 2 s of 1 m/s east (from the switch) through the fake's 0.2 s first-order lag.
  EXPECT_NEAR(moved.x(), 2.0 - 0.2, 0.3) << moved.transpose();
  EXPECT_NEAR(moved.y(), 0.0, 0.05);
  EXPECT_NEAR(moved.z(), 0.0, 0.05);

  // The setpoint on the wire: velocity only, NED, east = vy, heading held by a yaw rate of 0.
  const auto setpoints = fake.received_of<mavlink::SetPositionTargetLocalNed>();
  const mavlink::SetPositionTargetLocalNed& sp = setpoints.back().second;
  EXPECT_EQ(sp.coordinate_frame, 1);
  EXPECT_EQ(sp.type_mask, 1 | 2 | 4 | 64 | 128 | 256 | 1024);
  EXPECT_EQ(sp.vx, 0.0f);
  EXPECT_EQ(sp.vy, 1.0f);
  EXPECT_EQ(sp.vz, -0.0f);
  EXPECT_EQ(sp.yaw_rate, 0.0f);
  EXPECT_EQ(sp.target_system, 1);
  EXPECT_EQ(sp.target_component, 1);

  // Rates over the 2 s flown without commands, as the fake saw them. The schedule keeps its
  // average exactly; a count in a window of length T is at least floor(T r) - 1 when no message
  // is more than a period late, and at most ceil(T r) + 1 (none early). The floors are
  // 10 Hz for setpoints and 2 Hz for heartbeats.
  const double T = t1 - t0;
  const int n_sp = count_in(setpoints, t0, t1);
  EXPECT_GE(n_sp, static_cast<int>(std::floor(T * 10)) - 1) << T;
  EXPECT_LE(n_sp, static_cast<int>(std::ceil(T * o.setpoint_rate_hz)) + 1) << T;
  const int n_hb = count_in(fake.received_of<mavlink::Heartbeat>(), t0, t1);
  EXPECT_GE(n_hb, static_cast<int>(std::floor(T * 2)) - 1) << T;
  EXPECT_LE(n_hb, static_cast<int>(std::ceil(T * o.heartbeat_rate_hz)) + 1) << T;
  for (const auto& [t, hb] : fake.received_of<mavlink::Heartbeat>()) {
    EXPECT_EQ(hb.type, 18);  // MAV_TYPE_ONBOARD_CONTROLLER
    EXPECT_EQ(hb.autopilot, 8);
  }

  // A second setpoint with a heading: no new mode command, sent at once.
  r = v->set_velocity(velocity({0, 0, 0}, kPi / 2));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(commands(fake, 176).size(), 1u);
  v->wait_until(v->now() + 0.1);
  const auto sp2 = fake.received_of<mavlink::SetPositionTargetLocalNed>().back().second;
  EXPECT_EQ(sp2.type_mask, 1 | 2 | 4 | 64 | 128 | 256 | 2048);
  EXPECT_FLOAT_EQ(sp2.yaw, 0.0f);  // ENU yaw π/2 is north: NED yaw 0

  r = v->land();
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_FALSE(v->streaming_setpoints());
  const double landed_at = steady_s();
  v->wait_until(v->now() + 0.3);
  EXPECT_EQ(count_in(fake.received_of<mavlink::SetPositionTargetLocalNed>(), landed_at + 0.05, 1e18), 0);
  const auto lands = commands(fake, 21);
  ASSERT_EQ(lands.size(), 1u);
  EXPECT_TRUE(std::isnan(lands[0].second.param5));  // PX4: here
  EXPECT_EQ(v->state().landed, Landed::kNo);  // armed, no landed state: not yet
  ASSERT_TRUE(fly_until(*v, [](const VehicleState& st) { return !st.armed; }, 4.0));
  EXPECT_FALSE(v->state().in_air);
  // This autopilot sends no EXTENDED_SYS_STATE: the disarm is the touch-down report.
  EXPECT_EQ(v->state().landed, Landed::kDisarmed);

  // Every command was answered at the first try.
  for (const auto& [t, c] : fake.received_of<mavlink::CommandLong>()) EXPECT_EQ(c.confirmation, 0);
  EXPECT_EQ(v->stats().link_losses, 0);
  EXPECT_EQ(v->link().parser_stats().bad_crc, 0u);
}

TEST(MavlinkVehicle, ArduPilotOverUdpout) {
  MavlinkVehicleOptions o = test_options();
  o.autopilot = AutopilotFlavour::kArduPilot;
  FakeAutopilot fake({.flavour = AutopilotFlavour::kArduPilot, .endpoint = "udp://127.0.0.1:0"});
  o.endpoint = "udpout://127.0.0.1:" + std::to_string(fake.port());
  auto v = open_vehicle(o);
  CommandResult r = v->connect();  // our heartbeat goes first: the fake learns where we are
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NE(r.message.find("ArduPilot"), std::string::npos);
  ASSERT_TRUE(v->arm().ok());
  r = v->takeoff(2.0);
  ASSERT_TRUE(r.ok()) << r.message;
  auto modes = commands(fake, 176);
  ASSERT_EQ(modes.size(), 1u);
  EXPECT_EQ(modes[0].second.param2, 4.0f);  // GUIDED first
  const auto takeoffs = commands(fake, 22);
  ASSERT_EQ(takeoffs.size(), 1u);
  EXPECT_FLOAT_EQ(takeoffs[0].second.param7, 2.0f);  // above home
  ASSERT_TRUE(fly_until(*v, [](const VehicleState& st) { return st.p_world.z() > 1.9; }, 4.0));

  r = v->set_velocity(velocity({0, 1, 0}));  // north
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.message, "set_velocity: GUIDED: accepted");
  const Vec3 before = v->state().p_world;
  v->wait_until(v->now() + 1.0);
  EXPECT_GT(v->state().p_world.y() - before.y(), 0.5);

  r = v->hold();
  ASSERT_TRUE(r.ok()) << r.message;
  modes = commands(fake, 176);
  ASSERT_EQ(modes.size(), 3u);
  EXPECT_EQ(modes[2].second.param2, 5.0f);  // LOITER
  r = v->stop(Failsafe::kLand);
  ASSERT_TRUE(r.ok()) << r.message;
  const auto lands = commands(fake, 21);
  ASSERT_EQ(lands.size(), 1u);
  EXPECT_EQ(lands[0].second.param5, 0.0f);  // ArduPilot: 0 = here
}

TEST(MavlinkVehicle, RejectedCommandNamesTheResult) {
  auto v = open_vehicle(test_options());
  FakeAutopilot fake({.endpoint = to_vehicle(*v), .results = {{400, 2}}});
  ASSERT_TRUE(v->connect().ok());
  const CommandResult r = v->arm();
  EXPECT_EQ(r.status, CommandStatus::kRejected);
  EXPECT_EQ(r.message, "arm: the autopilot answered MAV_RESULT_DENIED (2)");
  EXPECT_EQ(commands(fake, 400).size(), 1u);  // a refusal is not retried
}

TEST(MavlinkVehicle, AckTimeoutRetriesWithConfirmation) {
  MavlinkVehicleOptions o = test_options();
  o.command_timeout_s = 0.15;
  o.command_retries = 2;
  auto v = open_vehicle(o);
  FakeAutopilot fake({.endpoint = to_vehicle(*v), .ignore_first = {{400, 2}, {22, 100}}});
  ASSERT_TRUE(v->connect().ok());

  CommandResult r = v->arm();  // the third try is answered
  ASSERT_TRUE(r.ok()) << r.message;
  auto arms = commands(fake, 400);
  ASSERT_EQ(arms.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(arms[i].second.confirmation, i);
  // Retransmitted a timeout apart (never early).
  EXPECT_GE(arms[1].first - arms[0].first, o.command_timeout_s * 0.99);

  r = v->takeoff(2.0);  // never answered
  EXPECT_EQ(r.status, CommandStatus::kTimeout);
  EXPECT_EQ(r.message, "takeoff: no COMMAND_ACK from system 1 component 1 after 3 tries, 0.15 s each");
  const auto takeoffs = commands(fake, 22);
  ASSERT_EQ(takeoffs.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(takeoffs[i].second.confirmation, i);
}

TEST(MavlinkVehicle, InProgressStopsRetransmission) {
  MavlinkVehicleOptions o = test_options();
  o.command_timeout_s = 0.1;
  auto v = open_vehicle(o);
  FakeAutopilot fake({.endpoint = to_vehicle(*v), .results = {{22, 5}}});  // MAV_RESULT_IN_PROGRESS
  ASSERT_TRUE(v->connect().ok());
  const CommandResult r = v->takeoff(2.0);
  EXPECT_EQ(r.status, CommandStatus::kTimeout);
  EXPECT_EQ(r.message, "takeoff: still in progress (MAV_RESULT_IN_PROGRESS) after 0.40 s");
  EXPECT_EQ(commands(fake, 22).size(), 1u);
}

TEST(MavlinkVehicle, HeartbeatLossStopsSetpointsAndCommandsTheFailsafe) {
  const MavlinkVehicleOptions o = test_options();  // link_timeout_s 0.5, failsafe hold
  auto v = open_vehicle(o);
  FakeAutopilot fake({.endpoint = to_vehicle(*v), .stop_heartbeat_after_s = 3.0});
  ASSERT_TRUE(v->connect().ok());
  ASSERT_TRUE(v->arm().ok());
  ASSERT_TRUE(v->set_velocity(velocity({0, 0, 0.5})).ok());
  ASSERT_TRUE(v->streaming_setpoints());
  const auto lost = [&] { return !v->link_ok(); };
  for (int i = 0; i < 100 && !lost(); ++i) v->wait_until(v->now() + 0.1);  // bounded: 10 s
  ASSERT_TRUE(lost());
  EXPECT_FALSE(v->wait_until(v->now() + 1.0));  // keeps reporting the loss
  EXPECT_FALSE(v->streaming_setpoints());

  const double last_hb = fake.last_heartbeat_sent_s();
  const auto holds = commands(fake, 176);
  ASSERT_GE(holds.size(), 2u);  // OFFBOARD, then the failsafe
  const auto& failsafe = holds[1];
  EXPECT_EQ(failsafe.second.param2, 4.0f);  // AUTO
  EXPECT_EQ(failsafe.second.param3, 3.0f);  // LOITER
  EXPECT_LT(failsafe.first - last_hb, 1.0);
  EXPECT_GE(failsafe.first - last_hb, o.link_timeout_s);
  // The fake still answers commands: the failsafe is acknowledged, not retransmitted.
  EXPECT_EQ(holds.size(), 2u);
  EXPECT_TRUE(v->stats().failsafe_acknowledged);
  // No setpoint after the loss was seen: at most link_timeout + one period after the last heartbeat.
  const auto setpoints = fake.received_of<mavlink::SetPositionTargetLocalNed>();
  ASSERT_FALSE(setpoints.empty());
  EXPECT_LE(setpoints.back().first - last_hb, o.link_timeout_s + 1.0 / o.setpoint_rate_hz);
  ASSERT_TRUE(v->stats().link_lost_at_s && v->stats().last_heartbeat_s);
  EXPECT_GE(*v->stats().link_lost_at_s - *v->stats().last_heartbeat_s, o.link_timeout_s);
  EXPECT_EQ(v->stats().link_losses, 1);

  // Commands now answer kLinkLost and send nothing.
  const std::size_t before = fake.received_of<mavlink::CommandLong>().size();
  const CommandResult r = v->arm();
  EXPECT_EQ(r.status, CommandStatus::kLinkLost);
  EXPECT_NE(r.message.find("nothing was sent"), std::string::npos) << r.message;
  EXPECT_EQ(v->set_velocity({}).status, CommandStatus::kLinkLost);
  EXPECT_EQ(v->stop(Failsafe::kLand).status, CommandStatus::kLinkLost);
  EXPECT_FALSE(v->send_tracking_status({}));
  v->wait_until(v->now() + 0.1);
  EXPECT_EQ(fake.received_of<mavlink::CommandLong>().size(), before);
}

TEST(MavlinkVehicle, UnacknowledgedFailsafeIsRetransmittedBounded) {
  MavlinkVehicleOptions o = test_options();
  o.failsafe = Failsafe::kLand;
  o.command_timeout_s = 0.1;
  o.command_retries = 2;
  auto v = open_vehicle(o);
  FakeAutopilot fake({.endpoint = to_vehicle(*v), .stop_heartbeat_after_s = 2.0,
                      .ignore_first = {{21, 100}}});
  ASSERT_TRUE(v->connect().ok());
  for (int i = 0; i < 100 && v->link_ok(); ++i) v->wait_until(v->now() + 0.1);
  ASSERT_FALSE(v->link_ok());
  v->wait_until(v->now() + 0.6);  // past 1 + 2 retransmissions
  const auto lands = commands(fake, 21);
  ASSERT_EQ(lands.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(lands[i].second.confirmation, i);
  EXPECT_LT(lands[0].first - fake.last_heartbeat_sent_s(), 1.0);
  EXPECT_FALSE(v->stats().failsafe_acknowledged);
}

TEST(MavlinkVehicle, PilotTakingOverEndsVelocityControl) {
  auto v = open_vehicle(test_options());
  FakeAutopilot fake({.endpoint = to_vehicle(*v)});
  ASSERT_TRUE(v->connect().ok());
  ASSERT_TRUE(v->set_velocity(velocity({1, 0, 0})).ok());
  v->wait_until(v->now() + 1.2);  // past the grace after the switch
  fake.force_mode(FlightMode::kHold);
  for (int i = 0; i < 40 && v->streaming_setpoints(); ++i) v->wait_until(v->now() + 0.05);
  EXPECT_FALSE(v->streaming_setpoints());
  EXPECT_TRUE(v->stats().velocity_mode_left);
  const CommandResult r = v->set_velocity(velocity({1, 0, 0}));
  EXPECT_EQ(r.status, CommandStatus::kRejected);
  EXPECT_EQ(r.message, "set_velocity: the autopilot left OFFBOARD on its own (now AUTO.LOITER); "
                       "flyloc does not take control back");
  EXPECT_EQ(commands(fake, 176).size(), 1u);
}

TEST(MavlinkVehicle, ConnectRefusesALinkTimeoutShorterThanTheHeartbeatGap) {
  MavlinkVehicleOptions o = test_options();
  auto v = open_vehicle(o);
  // 2.5 Hz heartbeats, and the rate request refused: 0.4 s gaps, 1.5 x 0.4 > link_timeout_s 0.5.
  FakeAutopilot fake({.endpoint = to_vehicle(*v), .heartbeat_rate_hz = 2.5, .results = {{511, 3}}});
  const CommandResult r = v->connect();
  EXPECT_EQ(r.status, CommandStatus::kRejected);
  EXPECT_NE(r.message.find("link_timeout_s (0.50 s) must be at least 1.5 times"), std::string::npos)
      << r.message;
  EXPECT_NE(r.message.find("SET_MESSAGE_INTERVAL HEARTBEAT: the autopilot answered "
                           "MAV_RESULT_UNSUPPORTED (3)"),
            std::string::npos)
      << r.message;
  // Not connected: nothing may fly, as no heartbeat loss would be watched.
  const CommandResult arm = v->arm();
  EXPECT_EQ(arm.status, CommandStatus::kLinkLost);
  EXPECT_EQ(arm.message, "arm: not connected (connect() first); nothing was sent");
  EXPECT_EQ(v->set_velocity(velocity({1, 0, 0})).status, CommandStatus::kLinkLost);
  EXPECT_EQ(v->stop(Failsafe::kHold).status, CommandStatus::kLinkLost);
  EXPECT_FALSE(v->send_tracking_status({}));
  v->wait_until(v->now() + 0.1);
  EXPECT_TRUE(commands(fake, 400).empty());
  EXPECT_TRUE(commands(fake, 176).empty());
  EXPECT_TRUE(fake.received_of<mavlink::SetPositionTargetLocalNed>().empty());
}

TEST(MavlinkVehicle, ConnectTimesOutWithoutAnAutopilot) {
  MavlinkVehicleOptions o = test_options();
  o.connect_timeout_s = 0.2;
  auto v = open_vehicle(o);
  const CommandResult r = v->connect();
  EXPECT_EQ(r.status, CommandStatus::kTimeout);
  EXPECT_EQ(r.message, "connect: no autopilot heartbeat on udp://127.0.0.1:0 within 0.20 s "
                       "(0 datagrams received)");
  EXPECT_FALSE(v->link_ok());
  EXPECT_EQ(v->arm().status, CommandStatus::kLinkLost);
  EXPECT_FALSE(v->state().valid);
}

TEST(MavlinkVehicle, InvalidSetpointsAndAltitudesAreRejected) {
  auto v = open_vehicle(test_options());
  FakeAutopilot fake({.endpoint = to_vehicle(*v)});
  ASSERT_TRUE(v->connect().ok());
  EXPECT_EQ(v->set_velocity(velocity({std::nan(""), 0, 0})).status, CommandStatus::kRejected);
  EXPECT_EQ(v->set_velocity(velocity({0, 0, 0}, INFINITY)).status, CommandStatus::kRejected);
  EXPECT_EQ(v->takeoff(0).status, CommandStatus::kRejected);
  EXPECT_EQ(v->takeoff(std::nan("")).status, CommandStatus::kRejected);
  EXPECT_FALSE(v->streaming_setpoints());
  EXPECT_TRUE(fake.received_of<mavlink::SetPositionTargetLocalNed>().empty());
}

TEST(MavlinkVehicle, SendsTrackingStatus) {
  auto v = open_vehicle(test_options());
  FakeAutopilot fake({.endpoint = to_vehicle(*v)});
  ASSERT_TRUE(v->connect().ok());
  TrackedTarget t;
  t.position = {47.5, 8.25, 400};
  t.P_world = Vec3(4, 1, 9).asDiagonal();
  ASSERT_TRUE(v->send_tracking_status(t));
  v->wait_until(v->now() + 0.1);
  const auto got = fake.received_of<mavlink::CameraTrackingGeoStatus>();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].second.lat, 475000000);
  EXPECT_FLOAT_EQ(got[0].second.h_acc, 2.0f);
  EXPECT_FLOAT_EQ(got[0].second.v_acc, 3.0f);
}

}  // namespace
}  // namespace flyloc::vehicle
