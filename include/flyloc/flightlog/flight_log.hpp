#pragma once
/// What every flight-log reader shares (docs/formats.md, "Flight logs"): reading a whole file,
/// appending samples in time order and counting what was skipped. The readers themselves are
/// ulog.hpp, tlog.hpp, dataflash.hpp and dji_srt.hpp; telemetry.hpp makes camera poses of a log.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "flyloc/core/flight_log.hpp"

namespace flyloc::flightlog {

/// The bytes of a file; InputError naming the file when it cannot be opened or read.
[[nodiscard]] std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& path);

/// Counts one skipped record under `reason` ("bad_crc", "time_back", "no_fix", ...).
void count_skip(FlightLog& log, const std::string& reason, std::int64_t n = 1);

/// Append a sample when its time is finite and after the last sample's of its kind; otherwise
/// count it ("time_back" for a time at or before the last, "bad_time" for a non-finite one) and
/// return false. Logs step back in time (reboots, clock corrections): the streams after them must
/// stay strictly increasing for interpolation.
bool append(FlightLog& log, LogPosition sample);
bool append(FlightLog& log, LogAttitude sample);
bool append(FlightLog& log, LogGimbal sample);

}  // namespace flyloc::flightlog
