#pragma once
/// ArduPilot DataFlash logs (`.bin`, the autopilot's on-board log) into a FlightLog
/// (docs/formats.md, "ArduPilot DataFlash"). The file is a run of records `0xA3 0x95 <type>
/// payload`; FMT records (type 128) give each type its name, length, format characters and column
/// names, and every other record is decoded through its type's FMT, by column name, so the
/// layouts of all firmware eras are read alike (the TimeMS era of 2014 and the TimeUS era since).
///
/// What is read: positions from POS (the EKF's fused position) when the log has POS records, else
/// from GPS records with a 3D fix (Status >= 3); attitudes from ATT (Roll, Pitch, Yaw in degrees,
/// the Z-Y-X Euler angles of body FRD in NED). All times are seconds since boot (LogTime::kBoot):
/// TimeUS where a message has it; else TimeMS, except in GPS, whose TimeMS is the GPS time of
/// week and whose `T` column is the time since boot.
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>

#include "flyloc/core/flight_log.hpp"

namespace flyloc::flightlog {

/// Which message gives the positions.
enum class DataflashPositionSource {
  kAuto,  ///< POS when the log has usable POS records, else GPS
  kPos,   ///< POS only (the EKF's position: Lat, Lng, Alt, RelHomeAlt)
  kGps,   ///< GPS only (the receiver's fix: Lat, Lng, Alt, RelAlt), records with Status >= 3
};

/// Which message gives the body attitude.
enum class DataflashAttitudeSource {
  kAtt,   ///< ATT: the attitude the autopilot flies by (its primary estimator)
  kAhr2,  ///< AHR2: the secondary estimate (ArduPilot's "backup AHRS"), the same Euler columns
};

struct DataflashOptions {
  DataflashPositionSource position = DataflashPositionSource::kAuto;
  DataflashAttitudeSource attitude = DataflashAttitudeSource::kAtt;
};

/// What the file held, for tests and for a log's summary: every framed record counts, FMT too.
struct DataflashCounts {
  std::int64_t fmt_definitions = 0;             ///< FMT records
  std::map<std::string, std::int64_t> records;  ///< records by message name ("ATT", "FMT", ...)
  std::int64_t bytes = 0;                       ///< file size
};

/// Decodes a DataFlash log held in memory; `source` names it in errors and in FlightLog::source.
/// Skips and counts (FlightLog::skipped) what it cannot use: bytes that do not start a record of
/// a defined type ("resync_bytes", and "unknown_type" for each header of an undefined type), a
/// record cut off by the end of the file ("truncated"), GPS without a 3D fix ("no_fix"), a second
/// GPS receiver ("gps_instance"), POS at (0, 0) ("no_position"), out-of-range or non-finite
/// values ("bad_position", "bad_attitude"), records of unused types whose FMT cannot be decoded
/// ("bad_format"), and samples out of time order ("time_back", "bad_time").
/// Throws InputError(source, record number, field, message) for a FMT whose Length cannot hold
/// the header, for a FMT of a message it uses (ATT/AHR2, POS, GPS) that cannot be decoded (an
/// unknown format character, a Length that is not the Format's size, a Columns list that does not
/// match the Format, a missing or non-numeric column), for a file with no FMT record, and for one
/// with neither a position nor an attitude. Record numbers are 1-based over the framed records.
/// `counts`, when given, receives what the file held.
[[nodiscard]] FlightLog parse_dataflash(std::span<const std::uint8_t> bytes, const std::string& source,
                                        const DataflashOptions& options = {},
                                        DataflashCounts* counts = nullptr);

/// Reads a `.bin` file and parses it (parse_dataflash); InputError when it cannot be read.
[[nodiscard]] FlightLog read_dataflash(const std::filesystem::path& path,
                                       const DataflashOptions& options = {},
                                       DataflashCounts* counts = nullptr);

}  // namespace flyloc::flightlog
