#include "flyloc/flightlog/read.hpp"

namespace flyloc::flightlog {

FlightLog read_flight_log(LogFormat format, const std::filesystem::path& path, const LogReadOptions& options) {
  switch (format) {
    case LogFormat::kUlog: return read_ulog(path, options.ulog);
    case LogFormat::kTlog: return read_tlog(path, options.tlog);
    case LogFormat::kDataflash: return read_dataflash(path, options.dataflash);
    case LogFormat::kDjiSrt: return read_dji_srt(path, options.dji_srt);
  }
  return {};
}

}  // namespace flyloc::flightlog
