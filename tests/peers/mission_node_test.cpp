// flyloc mission --mavlink end to end against the node-mavlink autopilot (tests/peers/node/autopilot.js,
// docs/mission.md "Next to an autopilot (MAVLink)") on 127.0.0.1: the real binary flies one cycle
// at measurement level (arm, take off, setpoints, CAMERA_TRACKING_GEO_STATUS near the truth, land),
// and a heartbeat that stops mid-mission (setpoints stop, the failsafe within 1 s). Bounded: the
// autopilot exits after its --lifetime, flyloc's own waits are bounded (connect, the mission's
// limits, the failsafe's observation), so a lost peer ends as a failed test, not a hang.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "e2e/e2e_util.hpp"
#include "peers/node_log.hpp"

extern char** environ;

namespace flyloc::e2e {
namespace {

const fs::path kPeerDir = peers::kNodePeerDir;
using peers::commands;
using peers::messages;
// autopilot.js's HOME (its HOME constant): the geodetic origin flyloc takes from HOME_POSITION.
constexpr double kHomeLatDeg = 47.3977419, kHomeLonDeg = 8.5455938;


// autopilot.js --listen 0 as a child; port() waits (bounded) for its ready line. The destructor
// ends it (SIGTERM, then SIGKILL after 3 s).
class ListeningAutopilot {
 public:
  ListeningAutopilot(const fs::path& dir, const std::vector<std::string>& args) : dir_(dir) {
    std::vector<std::string> argv = {"node", (kPeerDir / "autopilot.js").string(), "--listen", "0", "--log",
                                     (dir_ / "log.jsonl").string()};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> c_argv;
    for (std::string& a : argv) c_argv.push_back(a.data());
    c_argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    const std::string out = (dir_ / "ap.stdout").string(), err = (dir_ / "ap.stderr").string();
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawnp(&pid_, "node", &actions, nullptr, c_argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~ListeningAutopilot() { finish(); }
  ListeningAutopilot(const ListeningAutopilot&) = delete;
  ListeningAutopilot& operator=(const ListeningAutopilot&) = delete;

  /// Its UDP port once it printed {"ready": true, "port": N}; 0 when it did not within 5 s.
  int port() const {
    for (int i = 0; i < 500 && pid_ > 0; ++i) {
      const auto j = Json::parse(read_text(dir_ / "ap.stdout"), nullptr, false);
      if (!j.is_discarded() && j.is_object() && j.value("ready", false)) return j.at("port").get<int>();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return 0;
  }
  /// Ends it (bounded) and returns its log, one JSON object per line.
  std::vector<Json> finish() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int status = 0;
      bool ended = false;
      for (int i = 0; i < 300 && !ended; ++i) {
        ended = ::waitpid(pid_, &status, WNOHANG) == pid_;
        if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      if (!ended) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
      }
      pid_ = -1;
    }
    std::vector<Json> out;
    for (const auto& line : read_lines(dir_ / "log.jsonl")) {
      if (!line.empty()) out.push_back(Json::parse(line, nullptr, false));
    }
    return out;
  }

 private:
  fs::path dir_;
  pid_t pid_ = -1;
};

// The one CAMERA_TRACKING_GEO_STATUS against the truth at the estimate's reference frame, in the
// log's own terms: its lat/lon brought back to metres east and north of home (a tangent plane:
// over tens of metres its error is far below a millimetre), within k h_acc of the truth (the
// issue's 2 by default; h_acc = sqrt of the horizontal covariance's largest eigenvalue) and, with
// max_h_acc, an estimate at least that sharp.
void expect_tracking_status_near_truth(const std::vector<Json>& log, const std::string& out, double k = 2.0,
                                       double max_h_acc = 5.0) {
  const auto tracking = messages(log, "CAMERA_TRACKING_GEO_STATUS");
  ASSERT_EQ(tracking.size(), 1U);
  const Json& f = tracking[0]["fields"];
  EXPECT_EQ(f["tracking_status"], 1);
  const Json result = Json::parse(read_text(out + "/result.json"));
  const Json& t = result.at("targets").at(0);
  ASSERT_EQ(t.at("status"), "ok") << t.dump();
  const Vec truth = truth_position(out + "/truth.csv", 1, t.at("frame").get<int>());
  constexpr double kR = 6378137.0, kDeg = M_PI / 180;
  const double lat = f["lat"].get<double>() * 1e-7, lon = f["lon"].get<double>() * 1e-7;
  const double north = (lat - kHomeLatDeg) * kDeg * kR;  // near enough on the sphere for 2 h_acc at ~10 m
  const double east = (lon - kHomeLonDeg) * kDeg * kR * std::cos(kHomeLatDeg * kDeg);
  const double h_acc = f["h_acc"].get<double>();
  EXPECT_GT(h_acc, 0.0);
  EXPECT_LT(h_acc, max_h_acc);
  const double err = std::hypot(east - truth[0], north - truth[1]);
  EXPECT_LE(err, k * h_acc) << "east " << east << " north " << north << " truth " << truth[0] << " " << truth[1];
  // And the same position as result.json's, to the message's 1e-7 deg.
  const Vec p = vec(t.at("position_m"));
  EXPECT_NEAR(east, p[0], 0.05);
  EXPECT_NEAR(north, p[1], 0.05);
}

// Waits (up to 3 s) for the autopilot's "landed": flyloc's landing ends once the vehicle is below
// its in-air height, the autopilot touches down a moment later.
void wait_for_landed(const fs::path& dir) {
  for (int i = 0; i < 300 && !contains(read_text(dir / "log.jsonl"), "\"landed\""); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

TEST(MissionMavlinkNodePeer, FliesOneCycleAndSendsTheTrackingStatus) {
  FLYLOC_REQUIRE_NODE_MAVLINK();
  Sandbox sb;
  ListeningAutopilot ap(sb.root(), {"--lifetime", "40"});
  const int port = ap.port();
  ASSERT_GT(port, 0) << read_text(sb.root() / "ap.stderr");
  const std::string out = sb.path("m");
  const auto t0 = std::chrono::steady_clock::now();
  const Outcome r = sb.run({"mission", "--mavlink", "udpout://127.0.0.1:" + std::to_string(port),
                            "--measurement-level", "--cycles", "1", "--out", out});
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "outcome: completed")) << r;
  EXPECT_TRUE(contains(r.out, "sent 1 CAMERA_TRACKING_GEO_STATUS")) << r;
  EXPECT_LT(wall_s, 35.0);
  wait_for_landed(sb.root());
  const std::vector<Json> log = ap.finish();

  // Arm, take off, velocity control, land, in that order.
  const auto t_of = [&](int id) { const auto c = commands(log, id); return c.empty() ? -1.0 : c.front()["t"].get<double>(); };
  const double arm = t_of(400), takeoff = t_of(22), mode = t_of(176), land = t_of(21);
  ASSERT_GT(arm, 0);
  EXPECT_GT(takeoff, arm);
  EXPECT_GT(mode, takeoff);
  EXPECT_GT(land, mode);
  EXPECT_EQ(commands(log, 400).front()["fields"]["param1"], 1);
  const auto setpoints = messages(log, "SET_POSITION_TARGET_LOCAL_NED");
  EXPECT_GT(setpoints.size(), 100U);  // 20 Hz over the burst's 8 s alone: 160
  bool landed = false;
  for (const Json& j : log) landed |= j.value("event", "") == "landed";
  EXPECT_TRUE(landed);
  // The mission's touch-down came from the autopilot's EXTENDED_SYS_STATE ON_GROUND (it disarms
  // only a second later): the report's events say how the vehicle reported it.
  EXPECT_TRUE(contains(read_text(out + "/report.html"), "the vehicle reports it landed"));

  expect_tracking_status_near_truth(log, out);
}

// An autopilot that sends no EXTENDED_SYS_STATE (refuses its interval): its disarm after
// touch-down is the report, and the mission completes.
TEST(MissionMavlinkNodePeer, WithoutALandedStateTheDisarmEndsTheLanding) {
  FLYLOC_REQUIRE_NODE_MAVLINK();
  Sandbox sb;
  ListeningAutopilot ap(sb.root(), {"--lifetime", "40", "--no-extended-sys-state"});
  const int port = ap.port();
  ASSERT_GT(port, 0) << read_text(sb.root() / "ap.stderr");
  const std::string out = sb.path("m");
  const Outcome r = sb.run({"mission", "--mavlink", "udpout://127.0.0.1:" + std::to_string(port),
                            "--measurement-level", "--cycles", "1", "--out", out});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "outcome: completed")) << r;
  const std::vector<Json> log = ap.finish();
  double touchdown = -1, disarmed = -1, last_flyloc = -1;
  for (const Json& j : log) {
    if (j.value("event", "") == "landed") touchdown = j["t"].get<double>();
    if (j.value("event", "") == "disarmed") disarmed = j["t"].get<double>();
    if (j.value("name", "") == "HEARTBEAT") last_flyloc = j["t"].get<double>();
  }
  ASSERT_GT(touchdown, 0);
  ASSERT_GT(disarmed, touchdown);
  // flyloc kept going (its heartbeat) until the disarm, a second after the touch-down.
  EXPECT_GT(last_flyloc, touchdown + 0.4);
  EXPECT_TRUE(contains(read_text(out + "/report.html"), "the vehicle disarmed"));
}

// Rendered frames (docs/mission.md, "The simulated camera"): each frame is rendered, detected and
// tracked on the camera worker while the loop keeps commanding, so the setpoints stream at their
// 20 Hz (one every 0.05 s) throughout; at the burst's end the loop hovers until the worker is done.
// The bound is 4 periods, 0.2 s: twice the 10 Hz floor's period and well inside PX4's
// offboard-loss timeout (COM_OF_LOSS_T, 1 s by default), with room for a loaded 2-core machine
// to deschedule the loop thread for a period or two behind the worker; the synchronous camera gave
// gaps of 2 to 3 s here (one frame's render + HOG each). A 20-frame burst keeps the test short.
TEST(MissionMavlinkNodePeer, RenderedFramesKeepTheSetpointsStreaming) {
  FLYLOC_REQUIRE_NODE_MAVLINK();
  Sandbox sb;
  ListeningAutopilot ap(sb.root(), {"--lifetime", "110"});
  const int port = ap.port();
  ASSERT_GT(port, 0) << read_text(sb.root() / "ap.stderr");
  const std::string out = sb.path("m");
  const Outcome r = sb.run({"mission", "--mavlink", "udpout://127.0.0.1:" + std::to_string(port), "--cycles", "1",
                            "--burst-frames", "20", "--out", out});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "outcome: completed")) << r;
  EXPECT_TRUE(contains(r.out, "sent 1 CAMERA_TRACKING_GEO_STATUS")) << r;
  wait_for_landed(sb.root());
  const std::vector<Json> log = ap.finish();
  bool landed = false;
  for (const Json& j : log) landed |= j.value("event", "") == "landed";
  EXPECT_TRUE(landed);

  // The setpoints stream from the first set_velocity to the land command without a gap.
  const auto setpoints = messages(log, "SET_POSITION_TARGET_LOCAL_NED");
  ASSERT_GT(setpoints.size(), 80U);  // 20 Hz over the 4 s burst alone
  double worst = 0, at = 0;
  for (std::size_t i = 1; i < setpoints.size(); ++i) {
    const double gap = setpoints[i]["t"].get<double>() - setpoints[i - 1]["t"].get<double>();
    if (gap > worst) worst = gap, at = setpoints[i - 1]["t"].get<double>();
  }
  EXPECT_LE(worst, 0.2) << "a " << worst << " s gap after t = " << at;
  const auto land = commands(log, 21);
  ASSERT_FALSE(land.empty());
  EXPECT_LT(land.front()["t"].get<double>() - setpoints.back()["t"].get<double>(), 0.2);
  // The frames were worked on by the time the loop localized: detections of the burst's frames.
  EXPECT_FALSE(read_lines(out + "/detections.txt").empty());
  // One rendered run is one draw, and its manoeuvre depends on the real-time trajectory (the
  // advisor's choice, how late HOG picks the walker up: 7 to 19 of the 20 frames tracked, h_acc 0.6
  // to 6 m). Its accuracy is checked statistically at measurement level; here only that the answer
  // is consistent with its covariance at 99.9 % (chi-square(2): err <= 3.72 h_acc; 2 h_acc failed 1
  // in 14 runs, at 2.4 h_acc with a 7-frame track).
  expect_tracking_status_near_truth(log, out, 3.72, INFINITY);
}

TEST(MissionMavlinkNodePeer, HeartbeatStopEndsInTheFailsafe) {
  FLYLOC_REQUIRE_NODE_MAVLINK();
  Sandbox sb;
  // Connect takes about 2 s, take-off and hover 2 to 3 s: at 7 s the burst is being flown.
  ListeningAutopilot ap(sb.root(), {"--stop-heartbeat-after", "7", "--lifetime", "30"});
  const int port = ap.port();
  ASSERT_GT(port, 0) << read_text(sb.root() / "ap.stderr");
  const Outcome r = sb.run({"mission", "--mavlink", "udpout://127.0.0.1:" + std::to_string(port),
                            "--measurement-level", "--cycles", "1", "--out", sb.path("m")});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "outcome: failsafe")) << r;
  const std::vector<Json> log = ap.finish();
  double last_heartbeat = -1;
  for (const Json& j : log) {
    if (j.value("event", "") == "heartbeat_stopped") last_heartbeat = j["last_heartbeat_t"];
  }
  ASSERT_GT(last_heartbeat, 0) << "no heartbeat_stopped event";
  const auto setpoints = messages(log, "SET_POSITION_TARGET_LOCAL_NED");
  ASSERT_FALSE(setpoints.empty());
  EXPECT_GT(setpoints.front()["t"].get<double>(), 0.0);
  EXPECT_LT(setpoints.back()["t"].get<double>() - last_heartbeat, 1.0);
  // The failsafe (hold: PX4 AUTO.LOITER) after the last heartbeat, within 1 s.
  double failsafe = -1;
  for (const Json& c : commands(log, 176)) {
    const double tc = c["t"].get<double>();
    if (tc > last_heartbeat && c["fields"]["param2"] == 4 && c["fields"]["param3"] == 3) {
      failsafe = tc;
      break;
    }
  }
  ASSERT_GT(failsafe, 0) << "no hold after the last heartbeat";
  EXPECT_LT(failsafe - last_heartbeat, 1.0);
}

}  // namespace
}  // namespace flyloc::e2e
