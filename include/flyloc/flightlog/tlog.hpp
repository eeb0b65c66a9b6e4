#pragma once
/// MAVLink telemetry logs (.tlog, as Mission Planner, QGroundControl and MAVProxy write them) into
/// a FlightLog (docs/formats.md, "MAVLink tlog"). A tlog is records of an 8-byte big-endian UNIX
/// receive time in µs followed by one raw MAVLink frame (v1 or v2, maybe signed), no header. The
/// frames are checked and decoded by the mavlink module; the reader takes the vehicle's
/// GLOBAL_POSITION_INT, ATTITUDE_QUATERNION or ATTITUDE, and GIMBAL_DEVICE_ATTITUDE_STATUS or
/// MOUNT_STATUS.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>

#include "flyloc/core/flight_log.hpp"

namespace flyloc::flightlog {

/// The time axis of the samples.
enum class TlogClock {
  kReceive,  ///< the records' receive stamps, UNIX s (LogTime::kUnix): monotonic over reboots
  kBoot,     ///< the vehicle's time_boot_ms, s (LogTime::kBoot): one boot segment kept
};

struct TlogOptions {
  TlogClock clock = TlogClock::kReceive;
  /// The vehicle's MAVLink system id; unset: the system that sends GLOBAL_POSITION_INT most often
  /// (ATTITUDE when none does). A file holds vehicle, ground-station and radio traffic.
  std::optional<int> sysid{};
  /// What MOUNT_STATUS angles are relative to. ArduPilot's servo mount driver reports the angles
  /// it drives the servos to, relative to the airframe (kBody, as in the dronekit sample); its
  /// Solo and MAVLink gimbal drivers report earth-frame targets instead. The file does not say
  /// which driver sent them (docs/formats.md, "MAVLink tlog").
  GimbalReference mount_status_reference = GimbalReference::kBody;
  /// Empty when valid, else a sentence naming the field.
  [[nodiscard]] std::string validate() const;
};

/// What the reader found in the file, for tests and diagnostics. Frame counts are over every
/// system; FlightLog::skipped has what was dropped of the vehicle's samples, and why.
struct TlogStats {
  std::int64_t records = 0;     ///< records framed: frames decoded + frames skipped by length
  std::int64_t v1_records = 0;  ///< of those, MAVLink 1
  std::int64_t v2_records = 0;  ///< of those, MAVLink 2
  std::int64_t signed_records = 0;  ///< of the v2 ones, signed (the signature is not checked)
  std::map<std::string, std::int64_t> decoded;  ///< checksum matched, by message name
  std::map<std::uint32_t, std::int64_t> unknown_ids;  ///< skipped by length: no CRC_EXTRA known
  std::int64_t bad_crc = 0;        ///< candidates of a known id rejected (checksum, length, flags)
  std::int64_t garbage_bytes = 0;  ///< bytes passed over while resynchronising
  std::int64_t truncated_bytes = 0;  ///< an incomplete last record
  std::map<int, std::int64_t> positions_by_sysid;  ///< GLOBAL_POSITION_INT frames per system
  int sysid = 0;   ///< the vehicle read
  int compid = 0;  ///< its component whose positions and attitudes were read (the autopilot)
  int boots = 0;   ///< boot segments of the vehicle's time_boot_ms (a reboot starts one)
  int boot_kept = 0;  ///< TlogClock::kBoot: the 1-based boot segment kept; 0 with kReceive
};

/// The tlog at `path`. InputError when it cannot be read, holds no MAVLink record, or the vehicle
/// (options.sysid, or any) sent no position or attitude; everything else is skipped and counted.
[[nodiscard]] FlightLog read_tlog(const std::filesystem::path& path,
                                  const TlogOptions& options = {}, TlogStats* stats = nullptr);

/// The same on the bytes of a tlog; `source` names it in messages and FlightLog::source.
[[nodiscard]] FlightLog parse_tlog(std::span<const std::uint8_t> bytes, const std::string& source,
                                   const TlogOptions& options = {}, TlogStats* stats = nullptr);

}  // namespace flyloc::flightlog
