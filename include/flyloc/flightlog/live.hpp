#pragma once
/// MAVLink telemetry as a live pose source (docs/cli.md, "localize --mavlink"): the vehicle's
/// GLOBAL_POSITION_INT, ATTITUDE_QUATERNION (or ATTITUDE) and GIMBAL_DEVICE_ATTITUDE_STATUS (or
/// MOUNT_STATUS) from a UDP endpoint, read as the tlog reader reads them (the same code, per
/// message), stamped by the receive clock and made camera poses as telemetry_from_log makes
/// them: the same mount, camera-attitude, origin and agl options.
///
/// The receive clock is the system clock (UNIX s) when each datagram reached the socket (the
/// kernel's stamp, mavlink::Datagram::received_unix_s; when it is read, where the system gives
/// none): the clock of a tlog's receive stamps. Frames must be timed on it.
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "flyloc/core/flight_log.hpp"
#include "flyloc/core/live_poses.hpp"
#include "flyloc/flightlog/telemetry.hpp"
#include "flyloc/mavlink/parser.hpp"
#include "flyloc/mavlink/udp.hpp"

namespace flyloc::flightlog {

struct MavlinkPoseOptions {
  std::string endpoint;  ///< "udp://:14540" (listen) or "udpout://host:port" (mavlink/udp.hpp)
  /// The vehicle's system id; unset: the first system that sends a position or an attitude.
  std::optional<int> sysid{};
  GimbalReference mount_status_reference = GimbalReference::kBody;  ///< TlogOptions' meaning
  /// The camera poses, as for a log. attitude kAuto is the mount here: a link cannot say
  /// whether a gimbal will report; kGimbal takes the gimbal's samples.
  LogPoseOptions poses{};
  /// Our HEARTBEAT to the peer (how an autopilot behind udpout learns where to send), s.
  double heartbeat_interval_s = 1.0;
  /// Datagrams read in one poll at most (the rest wait for the next).
  int max_datagrams_per_poll = 256;

  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// What the source received and dropped.
struct MavlinkPoseStats {
  std::int64_t datagrams = 0;
  int sysid = 0, compid = 0;  ///< the vehicle read (0 before it is chosen)
  std::int64_t positions = 0, attitudes = 0;  ///< camera-pose samples given out
  std::int64_t gimbal_waiting = 0;  ///< gimbal samples waiting for the body attitude after them
};

class MavlinkPoseSource final : public LivePoseSource {
 public:
  /// Opens the endpoint. InputError("", 0, "endpoint", sentence) for an endpoint that does not
  /// parse or options that are not valid (the field named); InputError(endpoint, 0, "", the
  /// system's reason) when the socket is refused.
  explicit MavlinkPoseSource(MavlinkPoseOptions options);
  ~MavlinkPoseSource() override;

  PoseUpdate poll(double timeout_s) override;
  [[nodiscard]] double now() const override;
  [[nodiscard]] std::optional<Geodetic> origin() const override { return origin_; }
  [[nodiscard]] std::string name() const override { return options_.endpoint; }

  /// The samples received so far as a flight log (LogTime::kUnix), skips counted.
  [[nodiscard]] const FlightLog& log() const { return log_; }
  [[nodiscard]] const mavlink::ParserStats& parser_stats() const { return parser_.stats(); }
  [[nodiscard]] const MavlinkPoseStats& stats() const { return stats_; }
  /// How the camera's attitude is made: "mount" or a gimbal reference (telemetry.hpp).
  [[nodiscard]] std::string attitude_source() const;
  [[nodiscard]] std::uint16_t local_port() const { return udp_->local_port(); }

 private:
  void take(const mavlink::Frame& frame, double stamp_s, PoseUpdate& out);
  void camera_attitudes(PoseUpdate& out);
  void heartbeat();

  MavlinkPoseOptions options_;
  std::optional<mavlink::UdpLink> udp_;
  mavlink::Parser parser_;
  FlightLog log_;
  std::optional<Geodetic> origin_;
  std::optional<int> sysid_, compid_, gimbal_compid_;
  bool quaternions_ = false, quaternions_gimbal_ = false;
  bool gimbal_ = false;  // camera attitude from the gimbal
  std::size_t attitudes_done_ = 0, gimbal_done_ = 0;  // log samples already made camera attitudes
  std::uint8_t seq_ = 0;
  double next_heartbeat_s_ = 0;
  MavlinkPoseStats stats_;
};

}  // namespace flyloc::flightlog
