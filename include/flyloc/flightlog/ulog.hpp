#pragma once
/// PX4 ULog (.ulg) into a FlightLog (docs/formats.md, "PX4 ULog"). The reader decodes every topic
/// it reads from the file's own format definitions (`F`), so layouts that changed between PX4
/// releases need no table here:
///   positions  vehicle_global_position (lat, lon deg, alt m AMSL), or, when it has no samples,
///              vehicle_local_position (x, y, z m NED; ref_lat/ref_lon/ref_alt -> local_origin)
///   attitude   vehicle_attitude.q = (w, x, y, z), body FRD into NED, as q_ned_frd
///   gimbal     gimbal_device_attitude_status.q with its device_flags' yaw frame
/// with `*_groundtruth` topics instead when UlogOptions::ground_truth. Time: each sample's
/// `timestamp` (µs) in s, LogTime::kBoot. Errors name the file, the 1-based message number (the
/// InputError's line, the samples' LogPlace::index) and the topic or field.
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <utility>

#include "flyloc/core/flight_log.hpp"

namespace flyloc::flightlog {

struct UlogOptions {
  /// multi_id of the vehicle topics to read (0: the primary estimator's). ULog logs a topic
  /// published by several instances once per instance.
  int instance = 0;
  /// Read the simulator's ground truth (vehicle_attitude_groundtruth,
  /// vehicle_global_position_groundtruth, vehicle_local_position_groundtruth) instead of the
  /// estimator's topics.
  bool ground_truth = false;
  /// multi_id of gimbal_device_attitude_status (one per gimbal device).
  int gimbal_instance = 0;
  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// What the file held, whether read or not, for tests and diagnostics.
struct UlogSummary {
  int version = 0;                   ///< header version byte (0 or 1)
  std::uint64_t start_time_us = 0;   ///< header timestamp
  /// Messages framed, by type ('F', 'A', 'D', ...), appended-data sections included.
  std::map<char, std::int64_t> messages;
  /// Data messages per subscribed (topic, multi_id); subscribed topics without data are 0.
  std::map<std::pair<std::string, int>, std::int64_t> samples;
  int appended_sections = 0;  ///< appended-data sections read (flag bits DATA_APPENDED)
  std::int64_t dropouts = 0;  ///< logger dropout messages (`O`)
  double dropout_s = 0;       ///< their total duration
  std::int64_t corrupt_bytes = 0;        ///< bytes skipped as not ULog messages (FlightLog "corrupt")
  std::int64_t first_corrupt_byte = -1;  ///< where the first such run starts; -1 when none
};

/// Reads `bytes`, the whole content of a ULog file named `source` (for messages). Throws
/// InputError for: a bad magic or header, an unsupported version or incompatible flag, a format
/// that a topic read here needs and that is undefined, recursive, of an unknown type or lacks a
/// needed field, and a file with no position or attitude samples of the options' instance.
/// Damage inside the file is skipped and counted in FlightLog::skipped (docs/formats.md).
/// @param summary  if non-null, receives what the file held.
[[nodiscard]] FlightLog parse_ulog(std::span<const std::uint8_t> bytes, const std::string& source,
                                   const UlogOptions& options = {}, UlogSummary* summary = nullptr);

/// parse_ulog on a file's bytes; InputError naming the file when it cannot be read.
[[nodiscard]] FlightLog read_ulog(const std::filesystem::path& path, const UlogOptions& options = {},
                                  UlogSummary* summary = nullptr);

}  // namespace flyloc::flightlog
