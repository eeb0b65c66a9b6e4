// ArduPilot DataFlash logs (docs/formats.md, "ArduPilot DataFlash"): flightlog::parse_dataflash on
// the bytes as they are. The first byte picks the options (k % 3: positions auto, POS, GPS; k / 3
// % 2: ATT or AHR2) and stays in the log, where it is one more byte to resync over. The parser
// may reject a log only with an InputError that names the source and a record the input can
// hold (every record is at least 3 bytes; 0 when the error is about no one record).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "flyloc/flightlog/dataflash.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using flyloc::flightlog::DataflashAttitudeSource;
  using flyloc::flightlog::DataflashPositionSource;
  const unsigned k = size > 0 ? data[0] : 0;
  constexpr DataflashPositionSource kPositions[] = {
      DataflashPositionSource::kAuto, DataflashPositionSource::kPos, DataflashPositionSource::kGps};
  const flyloc::flightlog::DataflashOptions options{
      .position = kPositions[k % 3],
      .attitude = k / 3 % 2 == 0 ? DataflashAttitudeSource::kAtt : DataflashAttitudeSource::kAhr2};
  const std::string source = "fuzz.bin";
  try {
    flyloc::flightlog::DataflashCounts counts;
    const auto log = flyloc::flightlog::parse_dataflash(std::span(data, size), source, options, &counts);
    if (log.positions.empty() && log.attitudes.empty())
      flyloc::fuzz::fail("a log with nothing in it", source);
    if (counts.fmt_definitions == 0) flyloc::fuzz::fail("a log without FMT", source);
    for (std::size_t i = 1; i < log.attitudes.size(); ++i) {
      if (!(log.attitudes[i].time_s > log.attitudes[i - 1].time_s))
        flyloc::fuzz::fail("attitudes out of order", source);
    }
    for (std::size_t i = 1; i < log.positions.size(); ++i) {
      if (!(log.positions[i].time_s > log.positions[i - 1].time_s))
        flyloc::fuzz::fail("positions out of order", source);
    }
  } catch (const flyloc::InputError& e) {
    if (e.source() != source) flyloc::fuzz::fail("InputError names another source", e.what());
    if (e.line() < 0 || static_cast<std::size_t>(e.line()) > size / 3) {
      flyloc::fuzz::fail("InputError names a record the input cannot hold", e.what());
    }
  }
  return 0;
}
