// flyloc's MAVLink offboard vehicle against the node-mavlink autopilot (tests/peers/node/autopilot.js,
// docs/mavlink.md "The test autopilot") on 127.0.0.1: a flight (connect, arm, take off, a velocity
// setpoint for 2 s, a CAMERA_TRACKING_GEO_STATUS, land) and a heartbeat that stops (setpoints stop,
// the failsafe within 1 s). The autopilot logs what it receives; the tests read that log. Each
// test is bounded: the autopilot exits after its --lifetime, and every wait here has a timeout.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "flyloc/vehicle/mavlink_vehicle.hpp"
#include "peers/node_log.hpp"

extern char** environ;

namespace flyloc::vehicle {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kPeerDir = peers::kNodePeerDir;
using peers::commands;
using peers::messages;

// autopilot.js as a child process; its log is read once it has ended. The destructor ends it
// (SIGTERM, which makes it flush and exit; SIGKILL if it has not after 3 s): no test leaves it.
class NodeAutopilot {
 public:
  explicit NodeAutopilot(const std::vector<std::string>& args, const std::string& name)
      : dir_(fs::temp_directory_path() /
             ("flyloc-vehicle-peer-" + std::to_string(::getpid()) + "-" + name)) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::vector<std::string> argv = {"node", (kPeerDir / "autopilot.js").string(), "--log",
                                     log_path().string()};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> c_argv;
    for (std::string& a : argv) c_argv.push_back(a.data());
    c_argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    const std::string out = (dir_ / "stdout").string(), err = (dir_ / "stderr").string();
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int rc = posix_spawnp(&pid_, "node", &actions, nullptr, c_argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) pid_ = -1;
  }
  ~NodeAutopilot() {
    finish();
    fs::remove_all(dir_);
  }
  NodeAutopilot(const NodeAutopilot&) = delete;
  NodeAutopilot& operator=(const NodeAutopilot&) = delete;

  [[nodiscard]] bool started() const { return pid_ > 0; }

  /// Ends the process (bounded) and returns its log, one JSON object per line.
  std::vector<json> finish() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int status = 0;
      bool ended = false;
      for (int i = 0; i < 300 && !ended; ++i) {  // 3 s
        ended = ::waitpid(pid_, &status, WNOHANG) == pid_;
        if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      if (!ended) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
      }
      exit_status_ = status;
      pid_ = -1;
    }
    std::vector<json> out;
    std::ifstream in(log_path());
    for (std::string line; std::getline(in, line);) {
      if (!line.empty()) out.push_back(json::parse(line, nullptr, false));
    }
    return out;
  }
  [[nodiscard]] std::string stderr_text() const {
    std::ifstream in(dir_ / "stderr");
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  [[nodiscard]] fs::path log_path() const { return dir_ / "log.jsonl"; }
  fs::path dir_;
  pid_t pid_ = -1;
  int exit_status_ = 0;
};

std::unique_ptr<MavlinkVehicle> open_vehicle(const MavlinkVehicleOptions& o) {
  MavlinkVehicle::Opened opened = MavlinkVehicle::open(o);
  EXPECT_NE(opened.vehicle, nullptr) << opened.error;
  return std::move(opened.vehicle);
}

MavlinkVehicleOptions peer_options() {
  MavlinkVehicleOptions o;
  o.endpoint = "udp://127.0.0.1:0";  // the autopilot sends to us, as PX4 SITL does
  o.connect_timeout_s = 5;           // node starts in well under a second
  return o;
}

VelocitySetpoint velocity(const Vec3& v_world) {
  VelocitySetpoint s;
  s.v_world = v_world;
  return s;
}

bool fly_until(MavlinkVehicle& v, const std::function<bool(const VehicleState&)>& done,
               double timeout_s) {
  const double end = v.now() + timeout_s;
  while (v.now() < end) {
    if (done(v.state())) return true;
    v.wait_until(std::min(end, v.now() + 0.05));
  }
  return done(v.state());
}

TEST(MavlinkVehicleNodePeer, FliesAgainstTheNodeAutopilot) {
  FLYLOC_REQUIRE_NODE_MAVLINK();
  const MavlinkVehicleOptions o = peer_options();
  auto v = open_vehicle(o);
  ASSERT_NE(v, nullptr);
  NodeAutopilot ap({"--connect", std::to_string(v->link().udp().local_port()), "--lifetime", "14"},
                   "flight");
  ASSERT_TRUE(ap.started());

  CommandResult r = v->connect();
  ASSERT_TRUE(r.ok()) << r.message << "\n" << ap.stderr_text();
  ASSERT_TRUE(v->state().valid);
  EXPECT_LT(v->state().p_world.norm(), 1e-3);  // home is the world origin
  ASSERT_TRUE(v->state().home.has_value());
  EXPECT_NEAR(v->state().home->lat_deg, 47.3977419, 1e-7);

  r = v->arm();
  ASSERT_TRUE(r.ok()) << r.message;
  r = v->takeoff(2.0);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(fly_until(*v, [](const VehicleState& s) {
    return s.p_world.z() > 1.9 && std::abs(s.v_world.z()) < 0.02;
  }, 6.0)) << v->state().p_world.transpose();
  EXPECT_TRUE(v->state().in_air);

  // 1 m/s east and 0.5 m/s north for 2 s: the reported position follows, through the
  // autopilot's 0.2 s first-order lag.
  const Vec3 before = v->state().p_world;
  r = v->set_velocity(velocity({1.0, 0.5, 0}));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(v->wait_until(v->now() + 2.0));
  const Vec3 moved = v->state().p_world - before;
  EXPECT_NEAR(moved.x(), 1.0 * (2.0 - 0.2), 0.3) << moved.transpose();
  EXPECT_NEAR(moved.y(), 0.5 * (2.0 - 0.2), 0.15) << moved.transpose();
  EXPECT_NEAR(moved.z(), 0.0, 0.05) << moved.transpose();
  EXPECT_NEAR(v->state().v_world.x(), 1.0, 0.05);
  EXPECT_NEAR(v->state().v_world.y(), 0.5, 0.05);

  TrackedTarget target;
  target.position = {47.3981234, 8.5461234, 490.5};
  target.P_world << 4, 1, 0, 1, 2, 0, 0, 0, 9;  // h_acc = sqrt(3 + sqrt 2), v_acc = 3
  target.v_world = {1, 2, -0.5};
  target.P_v_world = Vec3(0.04, 0.09, 0.01).asDiagonal();  // vel_acc 0.3
  target.distance_m = 87.5;
  ASSERT_TRUE(v->send_tracking_status(target));

  EXPECT_EQ(v->state().landed, Landed::kNo);  // in the air: EXTENDED_SYS_STATE IN_AIR, armed
  r = v->land();
  ASSERT_TRUE(r.ok()) << r.message;
  // Touch-down: first the autopilot's landed state ON_GROUND, then (1 s later) its disarm.
  ASSERT_TRUE(fly_until(*v, [](const VehicleState& s) { return s.landed != Landed::kNo; }, 5.0));
  EXPECT_EQ(v->state().landed, Landed::kOnGround);
  EXPECT_TRUE(v->state().armed);
  ASSERT_TRUE(fly_until(*v, [](const VehicleState& s) { return !s.armed; }, 5.0));
  EXPECT_FALSE(v->state().in_air);
  EXPECT_EQ(v->state().landed, Landed::kOnGround);

  const std::vector<json> log = ap.finish();
  ASSERT_FALSE(log.empty()) << ap.stderr_text();
  for (const json& j : log) {
    ASSERT_FALSE(j.is_discarded());
    EXPECT_NE(j.value("event", ""), "crc_error");
  }
  // Our heartbeat, as an onboard computer.
  const auto heartbeats = messages(log, "HEARTBEAT");
  ASSERT_FALSE(heartbeats.empty());
  EXPECT_EQ(heartbeats[0]["sysid"], 1);
  EXPECT_EQ(heartbeats[0]["compid"], 191);
  EXPECT_EQ(heartbeats[0]["fields"]["type"], 18);

  // The commands, in order, each answered at the first try.
  std::vector<int> ids;
  for (const json& c : messages(log, "COMMAND_LONG")) {
    ids.push_back(c["fields"]["command"]);
    EXPECT_EQ(c["fields"]["confirmation"], 0);
    EXPECT_EQ(c["fields"]["target_system"], 1);
  }
  EXPECT_EQ(ids, (std::vector<int>{511, 511, 511, 511, 511, 511, 400, 22, 176, 21}));
  EXPECT_EQ(commands(log, 511)[5]["fields"]["param1"], 245);  // EXTENDED_SYS_STATE asked for ...
  EXPECT_EQ(commands(log, 511)[5]["fields"]["param2"], 200000);  // ... at 5 Hz (us)
  EXPECT_NEAR(commands(log, 22)[0]["fields"]["param7"].get<double>(), 490.0, 1e-3);  // AMSL
  EXPECT_EQ(commands(log, 176)[0]["fields"]["param2"], 6);  // OFFBOARD
  EXPECT_TRUE(commands(log, 21)[0]["fields"]["param5"].is_null());  // NaN: land here

  // The setpoints: NED velocity, north 0.5, east 1.
  const auto setpoints = messages(log, "SET_POSITION_TARGET_LOCAL_NED");
  ASSERT_GT(setpoints.size(), 40u);
  const json& sp = setpoints.back()["fields"];
  EXPECT_EQ(sp["coordinate_frame"], 1);
  EXPECT_EQ(sp["type_mask"], 1479);
  EXPECT_DOUBLE_EQ(sp["vx"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(sp["vy"].get<double>(), 1.0);

  // The tracking status, decoded by node-mavlink.
  const auto tracking = messages(log, "CAMERA_TRACKING_GEO_STATUS");
  ASSERT_EQ(tracking.size(), 1u);
  const json& f = tracking[0]["fields"];
  EXPECT_EQ(f["tracking_status"], 1);
  EXPECT_EQ(f["lat"], 473981234);
  EXPECT_EQ(f["lon"], 85461234);
  EXPECT_FLOAT_EQ(f["alt"].get<float>(), 490.5f);
  EXPECT_FLOAT_EQ(f["h_acc"].get<float>(), static_cast<float>(std::sqrt(3 + std::sqrt(2.0))));
  EXPECT_FLOAT_EQ(f["v_acc"].get<float>(), 3.0f);
  EXPECT_FLOAT_EQ(f["vel_n"].get<float>(), 2.0f);
  EXPECT_FLOAT_EQ(f["vel_e"].get<float>(), 1.0f);
  EXPECT_FLOAT_EQ(f["vel_d"].get<float>(), 0.5f);
  EXPECT_FLOAT_EQ(f["vel_acc"].get<float>(), 0.3f);
  EXPECT_FLOAT_EQ(f["dist"].get<float>(), 87.5f);
  EXPECT_TRUE(f["hdg"].is_null());  // NaN
}

TEST(MavlinkVehicleNodePeer, HeartbeatStopCommandsTheFailsafeWithinOneSecond) {
  FLYLOC_REQUIRE_NODE_MAVLINK();
  const MavlinkVehicleOptions o = peer_options();  // link_timeout_s 0.5, failsafe hold
  auto v = open_vehicle(o);
  ASSERT_NE(v, nullptr);
  NodeAutopilot ap({"--connect", std::to_string(v->link().udp().local_port()),
                    "--stop-heartbeat-after", "3", "--lifetime", "10"},
                   "failsafe");
  ASSERT_TRUE(ap.started());
  CommandResult r = v->connect();
  ASSERT_TRUE(r.ok()) << r.message << "\n" << ap.stderr_text();
  ASSERT_TRUE(v->arm().ok());
  r = v->set_velocity(velocity({0, 0, 0.5}));
  ASSERT_TRUE(r.ok()) << r.message;
  for (int i = 0; i < 80 && v->link_ok(); ++i) v->wait_until(v->now() + 0.1);  // bounded: 8 s
  ASSERT_FALSE(v->link_ok());
  EXPECT_FALSE(v->streaming_setpoints());
  EXPECT_FALSE(v->wait_until(v->now() + 1.0));  // the autopilot keeps logging what comes

  const std::vector<json> log = ap.finish();
  double last_heartbeat = -1;
  for (const json& j : log) {
    if (j.value("event", "") == "heartbeat_stopped") last_heartbeat = j["last_heartbeat_t"];
  }
  ASSERT_GT(last_heartbeat, 0) << "no heartbeat_stopped event";
  const auto modes = commands(log, 176);
  ASSERT_EQ(modes.size(), 2u);  // OFFBOARD, then the failsafe
  const json& failsafe = modes[1];
  EXPECT_EQ(failsafe["fields"]["param2"], 4);  // AUTO
  EXPECT_EQ(failsafe["fields"]["param3"], 3);  // LOITER
  const double after = failsafe["t"].get<double>() - last_heartbeat;
  EXPECT_LT(after, 1.0);
  EXPECT_GE(after, o.link_timeout_s);
  const auto setpoints = messages(log, "SET_POSITION_TARGET_LOCAL_NED");
  ASSERT_FALSE(setpoints.empty());
  EXPECT_LE(setpoints.back()["t"].get<double>() - last_heartbeat,
            o.link_timeout_s + 1.0 / o.setpoint_rate_hz);
  EXPECT_TRUE(v->stats().failsafe_acknowledged);  // the autopilot still answers commands
}

}  // namespace
}  // namespace flyloc::vehicle
