// End-to-end: `flyloc localize --mavlink` (issue 11; docs/cli.md, "localize --mavlink"). An
// in-process sender on 127.0.0.1 plays the autopilot: it streams a simulated flight's
// GLOBAL_POSITION_INT and ATTITUDE_QUATERNION in real time while the binary localizes detections
// timed on the same clock (UNIX s); the estimate must be the one the same samples give as files.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "e2e_util.hpp"
#include "flyloc/flightlog/telemetry.hpp"
#include "flyloc/geodesy/local_frame.hpp"
#include "flyloc/mavlink/messages.hpp"
#include "flyloc/mavlink/parser.hpp"
#include "flyloc/mavlink/udp.hpp"
#include "flyloc/vehicle/mount.hpp"
#include "flyloc/vehicle/ned_enu.hpp"

namespace flyloc::e2e {
namespace {

namespace mav = flyloc::mavlink;

const Geodetic kOrigin{.lat_deg = 47.3977419, .lon_deg = 8.5455938, .alt_m = 488.0};
constexpr double kLeadInS = 1.0;    // the first pose held before the first frame
constexpr double kStartInS = 3.0;   // the binary's start-up, before the first sample
// The receiver stamps each datagram with the kernel's arrival time (SO_TIMESTAMP), which on
// loopback falls inside the sender's sendto(): between the sender's clock reads around it. This
// margin covers the clock reads themselves.
constexpr double kClockReadS = 0.001;

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// ",v1,v2,...": the columns after time_s.
std::string row_of(std::initializer_list<double> values) {
  std::string r;
  for (const double v : values) {
    r += ',';
    r += num(v);
  }
  return r;
}

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// One scheduled message: at `t_s` after the flight's start; `row` its sample as the receiver
// decodes it, the columns after time_s of a --gps or --attitude file.
struct Scheduled {
  double t_s = 0;
  std::optional<mav::GlobalPositionInt> position;
  std::optional<mav::AttitudeQuaternion> attitude;
  std::string row;
};

// The simulator's streams as the autopilot would send them (degE7, mm, float quaternions of the
// body FRD in NED, the camera fixed on the airframe: mount 0,0,0).
struct Flight {
  std::vector<Scheduled> messages;
};

Flight flight_of(const std::string& sim) {
  const Table gps = Table::read(sim + "/gps.csv"), att = Table::read(sim + "/attitude.csv");
  const LocalFrame frame(kOrigin);
  const Quat R_cam_body(vehicle::R_body_cam({}).transpose());
  Flight f;
  // The lead-in repeats the first sample at earlier times: the drone hovering before the burst.
  const auto times = [&](const Table& t, std::size_t r) {
    std::vector<double> out;
    if (r == 0) {
      for (double lead = kLeadInS; lead > 1e-9; lead -= 0.05) out.push_back(t.number(0, "time_s") - lead);
    }
    out.push_back(t.number(r, "time_s"));
    return out;
  };
  for (std::size_t r = 0; r < gps.rows.size(); ++r) {
    const Vec3 p(gps.number(r, "x_m"), gps.number(r, "y_m"), gps.number(r, "z_m"));
    const Geodetic g = frame.to_geodetic(p);
    mav::GlobalPositionInt m{.lat = static_cast<std::int32_t>(std::lround(g.lat_deg * 1e7)),
                             .lon = static_cast<std::int32_t>(std::lround(g.lon_deg * 1e7)),
                             .alt = static_cast<std::int32_t>(std::lround(g.alt_m * 1e3)),
                             .relative_alt = static_cast<std::int32_t>(std::lround(p.z() * 1e3))};
    for (const double t : times(gps, r)) {
      m.time_boot_ms = static_cast<std::uint32_t>(std::lround((t + 100) * 1e3));
      f.messages.push_back({.t_s = t, .position = m, .attitude = std::nullopt,
                            .row = row_of({m.lat / 1e7, m.lon / 1e7, m.alt / 1e3})});
    }
  }
  for (std::size_t r = 0; r < att.rows.size(); ++r) {
    const Quat q_world_cam(att.number(r, "qw"), att.number(r, "qx"), att.number(r, "qy"), att.number(r, "qz"));
    const Quat q = vehicle::q_ned_frd_from_enu_flu((q_world_cam * R_cam_body).normalized());
    mav::AttitudeQuaternion m{.q1 = static_cast<float>(q.w()), .q2 = static_cast<float>(q.x()),
                              .q3 = static_cast<float>(q.y()), .q4 = static_cast<float>(q.z())};
    // What the receiver makes of it (flightlog/telemetry.hpp), so both runs see the same attitudes.
    const Quat sent = Quat(m.q1, m.q2, m.q3, m.q4).normalized();
    const Quat cam = flightlog::camera_attitude_from_body(sent, {});
    for (const double t : times(att, r)) {
      m.time_boot_ms = static_cast<std::uint32_t>(std::lround((t + 100) * 1e3));
      f.messages.push_back({.t_s = t, .position = std::nullopt, .attitude = m,
                            .row = row_of({cam.w(), cam.x(), cam.y(), cam.z()})});
    }
  }
  std::stable_sort(f.messages.begin(), f.messages.end(),
                   [](const Scheduled& a, const Scheduled& b) { return a.t_s < b.t_s; });
  return f;
}

// The autopilot: waits for the binary's HEARTBEAT (so it knows where to send), then sends each
// message at t0 + t_s on the system clock, noting the clock just before and after its send.
// Bounded: a fixed list, and the heartbeat waited for until the lead-in at the latest.
class Sender {
 public:
  Sender() {
    std::string error;
    udp_ = mav::UdpLink::open({.mode = mav::UdpMode::kListen, .host = "127.0.0.1", .port = 0}, &error);
    EXPECT_TRUE(udp_.has_value()) << error;
  }
  [[nodiscard]] std::uint16_t port() const { return udp_ ? udp_->local_port() : 0; }

  void start(const Flight& flight, double t0_unix) {
    thread_ = std::thread([this, &flight, t0_unix] {
      mav::Parser parser;
      while (!heartbeat_ && unix_now() < t0_unix - kLeadInS) {
        for (const mav::Datagram& d : udp_->receive(0.05)) {
          for (const mav::Frame& f : parser.push(d.bytes)) heartbeat_ = heartbeat_ || f.msgid == mav::Heartbeat::kId;
        }
      }
      if (!heartbeat_) return;
      std::uint8_t seq = 0;
      for (const Scheduled& m : flight.messages) {
        const double at = t0_unix + m.t_s;
        std::this_thread::sleep_for(std::chrono::duration<double>(std::max(0.0, at - unix_now())));
        const mav::Header h{.seq = seq++, .sysid = 1, .compid = 1};
        const std::vector<std::uint8_t> bytes = m.position ? mav::encode(*m.position, h) : mav::encode(*m.attitude, h);
        const double before = unix_now();
        (void)udp_->send(bytes);
        const double after = unix_now();
        sent_s_.push_back(before);
        send_s_ = std::max(send_s_, after - before);
      }
    });
  }
  void join() {
    if (thread_.joinable()) thread_.join();
  }
  ~Sender() { join(); }
  [[nodiscard]] bool heard_heartbeat() const { return heartbeat_; }
  /// After join(): when each message went out (the clock before its send), and the longest send.
  [[nodiscard]] const std::vector<double>& sent_s() const { return sent_s_; }
  [[nodiscard]] double longest_send_s() const { return send_s_; }

 private:
  std::optional<mav::UdpLink> udp_;
  std::thread thread_;
  std::atomic<bool> heartbeat_ = false;
  std::vector<double> sent_s_;  // written by the thread, read after join()
  double send_s_ = 0;
};

Vec position(const std::string& result_json) {
  return vec(Json::parse(read_text(result_json)).at("targets").at(0).at("position_m"));
}
// The last estimate line's position (--stream), and how many lines there are.
Vec last_line_position(const std::string& lines_file, std::size_t* count) {
  const auto lines = read_lines(lines_file);
  *count = lines.size();
  if (lines.empty()) return {NAN, NAN, NAN};
  return vec(Json::parse(lines.back()).at("position"));
}
double distance(const Vec& a, const Vec& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

// A simulated flight, its streams as the sender's files, and the frames on the receive clock
// from t0 (the flight's time 0, a few seconds from now).
struct LiveFlight {
  Sandbox sb;
  std::string sim;
  double t0 = 0;
  Flight flight;
  std::vector<std::string> common;

  LiveFlight() {
    const Outcome simulated = sb.run({"simulate", "--preset", "paper", "--seed", "3", "--out", sb.path("sim"),
                                      "--gps-hz", "20", "--attitude-hz", "20", "--quiet"});
    EXPECT_EQ(simulated.code, 0) << simulated;
    sim = sb.path("sim");
    t0 = std::floor(unix_now()) + kStartInS + 1;
    flight = flight_of(sim);
    const Table frames = Table::read(sim + "/frames.csv");
    std::string live_frames = "frame,time_s\n";
    for (std::size_t r = 0; r < frames.rows.size(); ++r) {
      live_frames += std::to_string(static_cast<int>(frames.number(r, "frame"))) + "," +
                     num(t0 + frames.number(r, "time_s")) + "\n";
    }
    write_text(sb.path("frames.csv"), live_frames);
    const std::string origin = num(kOrigin.lat_deg) + "," + num(kOrigin.lon_deg) + "," + num(kOrigin.alt_m);
    common = {"localize", "--camera", sim + "/camera.yaml", "--detections", sim + "/detections.txt", "--frame-times",
              sb.path("frames.csv"), "--origin", origin, "--method", "mle", "--quiet"};
  }
  [[nodiscard]] std::vector<std::string> with(const std::vector<std::string>& more) const {
    std::vector<std::string> args = common;
    args.insert(args.end(), more.begin(), more.end());
    return args;
  }
  // localize --mavlink against the sender, which streams the flight in real time.
  [[nodiscard]] Outcome live(const std::vector<std::string>& more) {
    Sender sender;
    EXPECT_NE(sender.port(), 0);
    sender.start(flight, t0);
    std::vector<std::string> args = with({"--mavlink", "udpout://127.0.0.1:" + std::to_string(sender.port()),
                                          "--mavlink-timeout", "3"});
    args.insert(args.end(), more.begin(), more.end());
    const Outcome r = sb.run(args);
    sender.join();
    EXPECT_TRUE(sender.heard_heartbeat()) << r;
    // The same samples at the times they went out, as files.
    std::string gps = "time_s,lat_deg,lon_deg,alt_m\n", attitude = "time_s,qw,qx,qy,qz\n";
    for (std::size_t i = 0; i < sender.sent_s().size(); ++i) {
      const Scheduled& m = flight.messages[i];
      std::string& file = m.position ? gps : attitude;
      file += num(sender.sent_s()[i]);
      file += m.row;
      file += '\n';
    }
    write_text(sb.path("gps.csv"), gps);
    write_text(sb.path("attitude.csv"), attitude);
    EXPECT_EQ(sender.sent_s().size(), flight.messages.size());
    max_delay_s = sender.longest_send_s() + kClockReadS;
    return r;
  }
  double max_delay_s = 0;  // of the last live run: the bound on any sample's stamp after its file time
  // The same samples as --gps/--attitude files; `delay_s` stamps them that much late
  // (--time-offset-s), as a receipt delay would.
  [[nodiscard]] Outcome files(double delay_s, const std::vector<std::string>& more) const {
    std::vector<std::string> args = with({"--gps", sb.path("gps.csv"), "--attitude", sb.path("attitude.csv"),
                                          "--time-offset-s", num(delay_s)});
    args.insert(args.end(), more.begin(), more.end());
    return sb.run(args);
  }
};

// The live samples are the files' samples (at the times they were sent) stamped later by a delay
// d in [0, max_delay_s] (the kernel stamps each on arrival, inside the send): the pose at frame
// time T is the files' pose at T - d, which --time-offset-s d reproduces. Both interpolate the
// same 20 Hz samples, so the streamed rate's interpolation error is common to them; the tolerance
// is how far the estimate moves for the largest delay, from the flight's speed and geometry.
TEST(MavlinkLive, LocalizesOnStreamedTelemetryAsOnTheSameSamplesFromFiles) {
  LiveFlight s;
  ASSERT_FALSE(HasFailure());
  const Outcome live = s.live({"--out", s.sb.path("live.json")});
  ASSERT_EQ(live.code, 0) << live;
  ASSERT_EQ(s.files(0, {"--out", s.sb.path("files.json")}).code, 0);
  ASSERT_EQ(s.files(s.max_delay_s, {"--out", s.sb.path("shifted.json")}).code, 0);
  const Vec p_live = position(s.sb.path("live.json")), p_files = position(s.sb.path("files.json"));
  const double tolerance = distance(position(s.sb.path("shifted.json")), p_files);
  ::testing::Test::RecordProperty("live_minus_files_mm", std::to_string(1000 * distance(p_live, p_files)));
  ::testing::Test::RecordProperty("tolerance_mm", std::to_string(1000 * tolerance));
  ::testing::Test::RecordProperty("max_delay_ms", std::to_string(1000 * s.max_delay_s));
  EXPECT_GT(tolerance, 0.0);  // the delay does move the estimate: the comparison can fail
  EXPECT_LE(distance(p_live, p_files), tolerance) << "live " << p_live[0] << "," << p_live[1] << "," << p_live[2]
                                                  << " files " << p_files[0] << "," << p_files[1] << ","
                                                  << p_files[2];
}

// --stream, what a live user runs: one line per frame as each is posed, the last as the files'.
TEST(MavlinkLive, StreamsALinePerFrame) {
  LiveFlight s;
  ASSERT_FALSE(HasFailure());
  const Outcome live = s.live({"--stream", "--out", s.sb.path("live.jsonl")});
  ASSERT_EQ(live.code, 0) << live;
  ASSERT_EQ(s.files(0, {"--stream", "--out", s.sb.path("files.jsonl")}).code, 0);
  ASSERT_EQ(s.files(s.max_delay_s, {"--stream", "--out", s.sb.path("shifted.jsonl")}).code, 0);
  std::size_t n_live = 0, n_files = 0, n_shifted = 0;
  const Vec p_live = last_line_position(s.sb.path("live.jsonl"), &n_live);
  const Vec p_files = last_line_position(s.sb.path("files.jsonl"), &n_files);
  const double tolerance = distance(last_line_position(s.sb.path("shifted.jsonl"), &n_shifted), p_files);
  EXPECT_EQ(n_live, 40u);  // the paper's 40 frames, one target
  EXPECT_EQ(n_files, 40u);
  EXPECT_GT(tolerance, 0.0);
  EXPECT_LE(distance(p_live, p_files), tolerance);
}

TEST(MavlinkLive, NoTelemetryIsExitTwoNamingTheEndpoint) {
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 3);
  ASSERT_FALSE(HasFailure());
  // A port nobody sends to: listen on loopback, nothing arrives.
  std::string error;
  std::optional<mav::UdpLink> probe = mav::UdpLink::open({.mode = mav::UdpMode::kListen, .host = "127.0.0.1"}, &error);
  ASSERT_TRUE(probe) << error;
  const std::string endpoint = "udp://127.0.0.1:" + std::to_string(probe->local_port());
  probe.reset();  // free the port for the binary
  const Outcome r = sb.run({"localize", "--camera", sim + "/camera.yaml", "--detections", sim + "/detections.txt",
                            "--fps", "5", "--mavlink", endpoint, "--mavlink-timeout", "0.5", "--out",
                            sb.path("r.json")});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, endpoint) && contains(r.err, "no position arrived within 0.5 s")) << r;
  EXPECT_FALSE(fs::exists(sb.path("r.json")));

  const Outcome bad = sb.run({"localize", "--camera", sim + "/camera.yaml", "--detections", sim + "/detections.txt",
                              "--fps", "5", "--mavlink", "tcp://1.2.3.4:5"});
  EXPECT_EQ(bad.code, 2) << bad;
  EXPECT_TRUE(contains(bad.err, "--mavlink")) << bad;
  const Outcome images = sb.run({"localize", "--camera", sim + "/camera.yaml", "--images", sb.path("f_*.png"),
                                 "--mavlink", "udp://127.0.0.1:14540"});
  EXPECT_EQ(images.code, 2) << images;
  EXPECT_TRUE(contains(images.err, "--images") && contains(images.err, "--frame-times")) << images;
  const Outcome recorded = sb.run({"localize", "--camera", sim + "/camera.yaml", "--video", sb.path("x.mp4"),
                                   "--mavlink", "udp://127.0.0.1:14540"});
  EXPECT_EQ(recorded.code, 2) << recorded;
  EXPECT_TRUE(contains(recorded.err, "--video") && contains(recorded.err, "recorded")) << recorded;
}

}  // namespace
}  // namespace flyloc::e2e
