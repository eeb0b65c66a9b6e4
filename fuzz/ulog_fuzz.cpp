// PX4 ULog (docs/formats.md, "PX4 ULog") through flightlog::parse_ulog, on memory. First byte:
// '0' + k, k % 2 = the ground-truth topics, k / 2 % 2 = multi_id 1; the rest is the file. The
// reader may reject an input only with an InputError that names the source and a message number
// the input can hold (at most one per 3 bytes).
#include <cstdio>
#include <cstdlib>
#include <span>

#include "flyloc/flightlog/ulog.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto input = flyloc::fuzz::split_variant(flyloc::fuzz::as_text(data, size), 4);
  const std::span<const std::uint8_t> bytes(data + (size - input.rest.size()), input.rest.size());
  const flyloc::flightlog::UlogOptions options{.instance = static_cast<int>(input.index / 2 % 2),
                                               .ground_truth = input.index % 2 == 1};
  const std::string source = "fuzz.ulg";
  try {
    flyloc::flightlog::UlogSummary summary;
    const flyloc::FlightLog log = flyloc::flightlog::parse_ulog(bytes, source, options, &summary);
    if (log.positions.empty() && log.attitudes.empty()) {
      flyloc::fuzz::fail("a log with no samples was returned", source);
    }
  } catch (const flyloc::InputError& e) {
    if (e.source() != source) flyloc::fuzz::fail("InputError names another source", e.what());
    if (e.line() < 0 || static_cast<std::size_t>(e.line()) > bytes.size() / 3 + 1) {
      flyloc::fuzz::fail("InputError names a message the input cannot hold", e.what());
    }
  }
  return 0;
}
