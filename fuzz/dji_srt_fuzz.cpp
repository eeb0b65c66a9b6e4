// DJI SRT telemetry (docs/formats.md, "DJI SRT"): flightlog::parse_dji_srt on memory. First byte:
// '0' times the cues by their timecodes, '1' by their date lines.
#include <cmath>

#include "flyloc/core/records.hpp"
#include "flyloc/flightlog/dji_srt.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using flyloc::flightlog::DjiSrtTime;
  const auto input = flyloc::fuzz::split_variant(flyloc::fuzz::as_text(data, size), 2);
  const std::string source = "fuzz.srt";
  flyloc::flightlog::DjiSrtOptions options;
  options.time = input.index == 0 ? DjiSrtTime::kTimecode : DjiSrtTime::kDateLine;
  flyloc::fuzz::expect_only_input_error(
      [&] {
        const auto log = flyloc::flightlog::parse_dji_srt(input.rest, source, options);
        // The reader's promises: streams strictly increasing, positions valid.
        for (std::size_t i = 1; i < log.positions.size(); ++i) {
          if (!(log.positions[i].time_s > log.positions[i - 1].time_s)) {
            flyloc::fuzz::fail("positions not increasing", source);
          }
        }
        for (const auto& p : log.positions) {
          if (!p.geodetic || !flyloc::geodetic_problem(*p.geodetic).field.empty()) {
            flyloc::fuzz::fail("a position without a valid geodetic point", source);
          }
        }
        for (const auto& g : log.gimbal) {
          if (!(std::abs(g.q.norm() - 1.0) < 1e-9)) flyloc::fuzz::fail("a gimbal quaternion not unit", source);
        }
      },
      source, input.rest);
  return 0;
}
