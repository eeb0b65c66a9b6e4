#include "flyloc/flightlog/flight_log.hpp"

#include <cmath>
#include <fstream>
#include <iterator>

#include "flyloc/core/error.hpp"

namespace flyloc::flightlog {

std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "", "cannot open the file");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path.string(), 0, "", "cannot read the file");
  return bytes;
}

void count_skip(FlightLog& log, const std::string& reason, std::int64_t n) { log.skipped[reason] += n; }

namespace {
template <typename Sample>
bool append_in_order(FlightLog& log, std::vector<Sample>& samples, Sample&& sample) {
  if (!std::isfinite(sample.time_s)) {
    count_skip(log, "bad_time");
    return false;
  }
  if (!samples.empty() && !(sample.time_s > samples.back().time_s)) {
    count_skip(log, "time_back");
    return false;
  }
  samples.push_back(std::move(sample));
  return true;
}
}  // namespace

bool append(FlightLog& log, LogPosition sample) { return append_in_order(log, log.positions, std::move(sample)); }
bool append(FlightLog& log, LogAttitude sample) { return append_in_order(log, log.attitudes, std::move(sample)); }
bool append(FlightLog& log, LogGimbal sample) { return append_in_order(log, log.gimbal, std::move(sample)); }

}  // namespace flyloc::flightlog
