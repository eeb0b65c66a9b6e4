#pragma once
/// A flight log as its reader found it (docs/formats.md, "Flight logs"): the vehicle's position,
/// attitude and, where the log has one, its gimbal's attitude over time, in the log's own frames
/// (geodetic WGS84 or the autopilot's local NED; body FRD to NED), before flyloc makes camera
/// poses of them (flightlog/telemetry.hpp). One record for every format (ULog, tlog, DataFlash,
/// DJI SRT), so everything after the reader is shared.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "flyloc/core/records.hpp"
#include "flyloc/core/types.hpp"

namespace flyloc {

/// Where a sample came from, for messages: the message or topic name and its index in the file
/// (record number for tlog/DataFlash/ULog, cue number for SRT; 1-based).
struct LogPlace {
  std::string message;
  std::int64_t index = 0;
};

/// The vehicle's position at one time. At least one of geodetic / local_ned is set.
struct LogPosition {
  double time_s = 0;                   ///< the log's time axis (LogTime), s
  std::optional<Geodetic> geodetic{};  ///< WGS84 lat/lon deg, alt m (above mean sea level)
  std::optional<Vec3> local_ned{};     ///< m, in the autopilot's local frame (north, east, down)
  std::optional<double> relative_alt_m{};  ///< height above home / take-off, m, when the log says
  LogPlace place{};
};

/// The vehicle body's attitude: q_ned_frd rotates body FRD (x forward, y right, z down) into NED.
struct LogAttitude {
  double time_s = 0;
  Quat q_ned_frd = Quat::Identity();
  LogPlace place{};
};

/// What a gimbal attitude is relative to. The gimbal frame is FRD with x along the optical axis.
enum class GimbalReference {
  kEarth,           ///< q relative to NED (yaw from north)
  kEarthVehicleYaw, ///< roll and pitch relative to the horizon, yaw relative to the vehicle's heading
  kBody,            ///< q relative to the vehicle's body FRD frame
};

struct LogGimbal {
  double time_s = 0;
  Quat q = Quat::Identity();  ///< gimbal FRD into the reference frame
  GimbalReference reference = GimbalReference::kEarth;
  LogPlace place{};
};

/// The time axis of a log's samples.
enum class LogTime {
  kBoot,      ///< seconds since the autopilot booted (ULog timestamps, time_boot_ms, TimeUS)
  kUnix,      ///< UNIX time, s (tlog receive stamps, dated SRT cues)
  kRelative,  ///< seconds from the log's start (SRT timecodes)
};

/// Everything a reader recovered, and what it had to skip.
struct FlightLog {
  std::string source;  ///< file name, for messages
  std::string format;  ///< "ulog", "tlog", "dataflash", "dji-srt"
  LogTime time_axis = LogTime::kBoot;
  std::vector<LogPosition> positions;  ///< strictly increasing time_s (readers drop the rest)
  std::vector<LogAttitude> attitudes;  ///< strictly increasing time_s
  std::vector<LogGimbal> gimbal;       ///< strictly increasing time_s; empty when the log has none
  /// Where the log's local NED frame sits, when it says (ULog's ref_lat/ref_lon/ref_alt).
  std::optional<Geodetic> local_origin{};
  /// How the readers got their attitude, when it is not the vehicle's full attitude, for the
  /// result's assumptions (e.g. "camera attitude from aircraft yaw and gimbal pitch").
  std::vector<std::string> notes;
  /// Counts of what was skipped, by reason ("bad_crc", "unknown_id", "time_back", "no_fix", ...).
  std::map<std::string, std::int64_t> skipped;
};

}  // namespace flyloc
