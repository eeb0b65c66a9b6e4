#pragma once
// An in-process autopilot for the MavlinkVehicle tests: a thread with its own UdpLink on the
// loopback interface that plays PX4 or ArduPilot as far as flyloc needs it (heartbeat, acks,
// modes, velocity setpoints integrated to positions, telemetry), and records every frame it
// receives with the steady-clock time it arrived. Its loop is bounded: it ends after lifetime_s or
// when the test destroys it. The node-mavlink autopilot (tests/peers/node/autopilot.js) is its
// independent twin for the cross tests.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "flyloc/mavlink/link.hpp"
#include "flyloc/vehicle/mavlink_vehicle.hpp"

namespace flyloc::vehicle::testing {

/// Seconds on the steady clock (the vehicle and the fake share it: one process).
inline double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct FakeAutopilotOptions {
  AutopilotFlavour flavour = AutopilotFlavour::kPx4;
  std::string endpoint;  ///< the fake's own: "udpout://127.0.0.1:<vehicle port>" or "udp://127.0.0.1:0"
  std::uint8_t sysid = 1, compid = 1;
  double heartbeat_rate_hz = 2;  ///< until a SET_MESSAGE_INTERVAL for HEARTBEAT changes it
  double telemetry_rate_hz = 20;
  double stop_heartbeat_after_s = 1e9;  ///< from the start; it keeps answering and recording
  double lifetime_s = 30;               ///< hard bound of the thread
  std::map<std::uint16_t, std::uint8_t> results{};  ///< MAV_RESULT per command (default ACCEPTED)
  std::map<std::uint16_t, int> ignore_first{};    ///< tries of a command left unanswered
  /// Where the vehicle starts in the local NED frame, and home there.
  double start_north_m = 1, start_east_m = 2;
  double home_lat_deg = 47.3977419, home_lon_deg = 8.5455938, home_alt_m = 488.0;
};

struct Received {
  double t_s;  ///< steady_s() when it arrived
  mavlink::Frame frame;
};

class FakeAutopilot {
 public:
  explicit FakeAutopilot(FakeAutopilotOptions options) : options_(std::move(options)) {
    const mavlink::EndpointParse p = mavlink::parse_endpoint(options_.endpoint);
    std::string error;
    auto udp = p.ok() ? mavlink::UdpLink::open(p.endpoint, &error) : std::nullopt;
    if (!udp) {
      std::fprintf(stderr, "fake autopilot: %s%s\n", p.error.c_str(), error.c_str());
      std::abort();
    }
    link_ = std::make_unique<mavlink::Link>(std::move(*udp), options_.sysid, options_.compid);
    port_ = link_->udp().local_port();
    start_s_ = steady_s();
    heartbeat_rate_hz_ = options_.heartbeat_rate_hz;
    north_ = options_.start_north_m;
    east_ = options_.start_east_m;
    thread_ = std::thread([this] { run(); });
  }
  ~FakeAutopilot() {
    stop_ = true;
    thread_.join();
  }
  FakeAutopilot(const FakeAutopilot&) = delete;
  FakeAutopilot& operator=(const FakeAutopilot&) = delete;

  [[nodiscard]] std::uint16_t port() const { return port_; }
  [[nodiscard]] std::vector<Received> received() const {
    std::lock_guard lock(mutex_);
    return received_;
  }
  /// The received frames of one message type, decoded, with their times.
  template <class M>
  [[nodiscard]] std::vector<std::pair<double, M>> received_of() const {
    std::vector<std::pair<double, M>> out;
    for (const Received& r : received()) {
      if (auto m = mavlink::decode<M>(r.frame)) out.emplace_back(r.t_s, *m);
    }
    return out;
  }
  /// When the last heartbeat went out (steady_s), 0 before the first.
  [[nodiscard]] double last_heartbeat_sent_s() const {
    std::lock_guard lock(mutex_);
    return last_heartbeat_sent_s_;
  }
  [[nodiscard]] std::uint32_t custom_mode() const {
    std::lock_guard lock(mutex_);
    return custom_mode_;
  }
  /// Leaves the mode flyloc set, as a pilot taking over would.
  void force_mode(FlightMode mode) {
    std::lock_guard lock(mutex_);
    custom_mode_ = custom_mode_of(options_.flavour, mode);
  }

 private:
  void run() {
    double last_s = steady_s();
    double next_heartbeat_s = last_s, next_telemetry_s = last_s, next_home_s = last_s;
    // Bounded: at most lifetime_s, and each pass waits up to 5 ms.
    while (!stop_ && steady_s() - start_s_ < options_.lifetime_s) {
      const std::vector<mavlink::Frame> frames = link_->receive(0.005);
      const double t = steady_s();
      std::lock_guard lock(mutex_);
      for (const mavlink::Frame& f : frames) {
        received_.push_back({t, f});
        handle(f, t);
      }
      step(t - last_s, t);
      last_s = t;
      if (t >= next_heartbeat_s && t - start_s_ < options_.stop_heartbeat_after_s) {
        send_heartbeat();
        last_heartbeat_sent_s_ = t;
        next_heartbeat_s = std::max(next_heartbeat_s + 1.0 / heartbeat_rate_hz_, t);
      }
      if (t >= next_telemetry_s) {
        send_telemetry(t);
        next_telemetry_s = std::max(next_telemetry_s + 1.0 / options_.telemetry_rate_hz, t);
      }
      if (t >= next_home_s) {
        send_home();
        next_home_s = t + 1.0;
      }
    }
  }

  bool is(FlightMode mode) const { return custom_mode_ == custom_mode_of(options_.flavour, mode); }
  bool in_air() const { return down_ < -0.05; }

  void handle(const mavlink::Frame& f, double t) {
    if (auto sp = mavlink::decode<mavlink::SetPositionTargetLocalNed>(f)) {
      setpoint_ = *sp;
      last_setpoint_s_ = t;
      return;
    }
    auto cmd = mavlink::decode<mavlink::CommandLong>(f);
    if (!cmd) return;
    int& ignored = ignored_[cmd->command];
    if (const auto it = options_.ignore_first.find(cmd->command);
        it != options_.ignore_first.end() && ignored < it->second) {
      ++ignored;
      return;
    }
    std::uint8_t result = 0;  // MAV_RESULT_ACCEPTED
    if (const auto it = options_.results.find(cmd->command); it != options_.results.end()) {
      result = it->second;
    } else {
      result = execute(*cmd, t);
    }
    link_->send(mavlink::CommandAck{.command = cmd->command, .result = result,
                                    .target_system = f.header.sysid,
                                    .target_component = f.header.compid});
  }

  std::uint8_t execute(const mavlink::CommandLong& cmd, double t) {
    constexpr std::uint8_t kAccepted = 0, kTemporarilyRejected = 1, kDenied = 2, kUnsupported = 3;
    const bool px4 = options_.flavour == AutopilotFlavour::kPx4;
    switch (cmd.command) {
      case 400:  // MAV_CMD_COMPONENT_ARM_DISARM
        armed_ = cmd.param1 > 0.5f;
        return kAccepted;
      case 22: {  // MAV_CMD_NAV_TAKEOFF
        if (!armed_) return kDenied;
        if (!px4 && !is(FlightMode::kVelocity)) return kDenied;  // ArduPilot: GUIDED only
        takeoff_height_m_ = px4 ? cmd.param7 - options_.home_alt_m : cmd.param7;
        if (px4) custom_mode_ = custom_mode_of(options_.flavour, FlightMode::kTakeoff);
        taking_off_ = true;
        return kAccepted;
      }
      case 21:  // MAV_CMD_NAV_LAND
        custom_mode_ = custom_mode_of(options_.flavour, FlightMode::kLand);
        return kAccepted;
      case 176: {  // MAV_CMD_DO_SET_MODE
        const auto main = static_cast<std::uint32_t>(cmd.param2), sub = static_cast<std::uint32_t>(cmd.param3);
        const std::uint32_t mode = px4 ? (main << 16 | sub << 24) : main;
        // PX4's rule: OFFBOARD only while setpoints arrive.
        if (px4 && mode == custom_mode_of(options_.flavour, FlightMode::kVelocity) &&
            !(t - last_setpoint_s_ < 0.5)) {
          return kTemporarilyRejected;
        }
        custom_mode_ = mode;
        taking_off_ = false;
        return kAccepted;
      }
      case 511:  // MAV_CMD_SET_MESSAGE_INTERVAL
        if (static_cast<int>(cmd.param1) == 0 && cmd.param2 > 0) {
          heartbeat_rate_hz_ = 1e6 / cmd.param2;
        }
        return kAccepted;
      default:
        return kUnsupported;
    }
  }

  // First-order response (0.2 s) to the velocity the mode asks for; ground at down = 0.
  void step(double dt, double t) {
    double vn = 0, ve = 0, vd = 0;
    if (is(FlightMode::kVelocity) && t - last_setpoint_s_ < 0.5 && !taking_off_) {
      vn = setpoint_.vx, ve = setpoint_.vy, vd = setpoint_.vz;
      if ((setpoint_.type_mask & 1024) == 0) yaw_ = setpoint_.yaw;
    } else if (taking_off_) {
      vd = -3;
      if (-down_ >= takeoff_height_m_) {
        taking_off_ = false;
        if (options_.flavour == AutopilotFlavour::kPx4) custom_mode_ = custom_mode_of(options_.flavour, FlightMode::kHold);
      }
    } else if (is(FlightMode::kLand)) {
      vd = 3;
    }
    if (!armed_) vn = ve = vd = 0;
    const double a = std::min(1.0, dt / 0.2);
    vn_ += (vn - vn_) * a, ve_ += (ve - ve_) * a, vd_ += (vd - vd_) * a;
    north_ += vn_ * dt, east_ += ve_ * dt, down_ += vd_ * dt;
    if (down_ > 0) {
      down_ = 0, vd_ = 0;
      if (is(FlightMode::kLand)) armed_ = false;
    }
  }

  void send_heartbeat() {
    const bool px4 = options_.flavour == AutopilotFlavour::kPx4;
    link_->send(mavlink::Heartbeat{.type = 2, .autopilot = static_cast<std::uint8_t>(px4 ? 12 : 3),
                                   .base_mode = static_cast<std::uint8_t>(1 | (armed_ ? 128 : 0)),
                                   .custom_mode = custom_mode_,
                                   .system_status = static_cast<std::uint8_t>(armed_ ? 4 : 3)});
  }

  void send_telemetry(double t) {
    const auto ms = static_cast<std::uint32_t>((t - start_s_) * 1e3);
    link_->send(mavlink::LocalPositionNed{.time_boot_ms = ms, .x = static_cast<float>(north_),
                                          .y = static_cast<float>(east_), .z = static_cast<float>(down_),
                                          .vx = static_cast<float>(vn_), .vy = static_cast<float>(ve_),
                                          .vz = static_cast<float>(vd_)});
    constexpr double kR = 6378137.0, kDeg = 180.0 / 3.14159265358979323846;
    const double dn = north_ - options_.start_north_m, de = east_ - options_.start_east_m;
    const double lat = options_.home_lat_deg + dn / kR * kDeg;
    const double lon = options_.home_lon_deg + de / (kR * std::cos(options_.home_lat_deg / kDeg)) * kDeg;
    link_->send(mavlink::GlobalPositionInt{
        .time_boot_ms = ms, .lat = static_cast<std::int32_t>(std::lround(lat * 1e7)),
        .lon = static_cast<std::int32_t>(std::lround(lon * 1e7)),
        .alt = static_cast<std::int32_t>(std::lround((options_.home_alt_m - down_) * 1e3)),
        .relative_alt = static_cast<std::int32_t>(std::lround(-down_ * 1e3)),
        .vx = static_cast<std::int16_t>(vn_ * 100), .vy = static_cast<std::int16_t>(ve_ * 100),
        .vz = static_cast<std::int16_t>(vd_ * 100), .hdg = 0});
    link_->send(mavlink::AttitudeQuaternion{.time_boot_ms = ms,
                                            .q1 = static_cast<float>(std::cos(yaw_ / 2)), .q2 = 0, .q3 = 0,
                                            .q4 = static_cast<float>(std::sin(yaw_ / 2))});
  }

  void send_home() {
    link_->send(mavlink::HomePosition{
        .latitude = static_cast<std::int32_t>(std::lround(options_.home_lat_deg * 1e7)),
        .longitude = static_cast<std::int32_t>(std::lround(options_.home_lon_deg * 1e7)),
        .altitude = static_cast<std::int32_t>(std::lround(options_.home_alt_m * 1e3)),
        .x = static_cast<float>(options_.start_north_m), .y = static_cast<float>(options_.start_east_m),
        .z = 0, .q = {1, 0, 0, 0}});
  }

  FakeAutopilotOptions options_;
  std::unique_ptr<mavlink::Link> link_;
  std::uint16_t port_ = 0;
  double start_s_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;

  mutable std::mutex mutex_;  // everything below
  std::vector<Received> received_;
  double last_heartbeat_sent_s_ = 0;
  double heartbeat_rate_hz_ = 2;
  std::map<std::uint16_t, int> ignored_;
  bool armed_ = false, taking_off_ = false;
  double takeoff_height_m_ = 0;
  std::uint32_t custom_mode_ = 0;
  mavlink::SetPositionTargetLocalNed setpoint_;
  double last_setpoint_s_ = -1e9;
  double north_ = 0, east_ = 0, down_ = 0, vn_ = 0, ve_ = 0, vd_ = 0, yaw_ = 0;
};

}  // namespace flyloc::vehicle::testing
