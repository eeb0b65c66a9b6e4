#pragma once
/// Any flight log by its format (docs/formats.md, "Flight logs"): what localize's --ulog, --tlog,
/// --dataflash and --dji-srt and the Python module call.
#include <filesystem>

#include "flyloc/core/flight_log.hpp"
#include "flyloc/flightlog/dataflash.hpp"
#include "flyloc/flightlog/dji_srt.hpp"
#include "flyloc/flightlog/tlog.hpp"
#include "flyloc/flightlog/ulog.hpp"

namespace flyloc::flightlog {

enum class LogFormat { kUlog, kTlog, kDataflash, kDjiSrt };

/// Each reader's options; only the format's own are used.
struct LogReadOptions {
  UlogOptions ulog{};
  TlogOptions tlog{};
  DataflashOptions dataflash{};
  DjiSrtOptions dji_srt{};
};

/// The log of `path` read by its format's reader. Throws InputError as that reader does.
[[nodiscard]] FlightLog read_flight_log(LogFormat format, const std::filesystem::path& path,
                                        const LogReadOptions& options = {});

}  // namespace flyloc::flightlog
