// The tlog reader (docs/formats.md, "MAVLink tlog"): flightlog::parse_tlog on the bytes after the
// first, which picks the options ('0' + k: k % 2 the clock, receive or boot; k / 2 % 4 the sysid,
// unset, 1, 2 or 255). It may reject an input only with an InputError naming the source at
// record 0 (the reader's errors are about the whole file); anything else escaping is a finding.
// Beyond the sanitizers the target checks the reader's promises: every stream strictly
// increasing in finite time, unit quaternions, valid geodetic points, and the byte counts.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include "flyloc/core/error.hpp"
#include "flyloc/core/records.hpp"
#include "flyloc/flightlog/tlog.hpp"
#include "fuzz_util.hpp"

namespace {

using flyloc::fuzz::fail;

template <class S>
void check_increasing(const std::vector<S>& samples, const char* what) {
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!std::isfinite(samples[i].time_s)) fail("a sample time is not finite", what);
    if (i > 0 && !(samples[i].time_s > samples[i - 1].time_s)) fail("a stream goes back", what);
  }
}

bool unit(const flyloc::Quat& q) { return std::abs(q.norm() - 1.0) < 1e-9; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto variant = flyloc::fuzz::split_variant(flyloc::fuzz::as_text(data, size), 8);
  const int sysids[] = {0, 1, 2, 255};
  flyloc::flightlog::TlogOptions options;
  options.clock = variant.index % 2 == 0 ? flyloc::flightlog::TlogClock::kReceive
                                         : flyloc::flightlog::TlogClock::kBoot;
  if (const int s = sysids[variant.index / 2 % 4]; s != 0) options.sysid = s;
  const std::span<const std::uint8_t> bytes(
      reinterpret_cast<const std::uint8_t*>(variant.rest.data()), variant.rest.size());
  const std::string source = "fuzz.tlog";
  try {
    flyloc::flightlog::TlogStats st;
    const flyloc::FlightLog log = flyloc::flightlog::parse_tlog(bytes, source, options, &st);
    check_increasing(log.positions, "positions");
    check_increasing(log.attitudes, "attitudes");
    check_increasing(log.gimbal, "gimbal");
    for (const auto& p : log.positions) {
      if (!p.geodetic || !flyloc::geodetic_problem(*p.geodetic).field.empty()) {
        fail("a position without a valid geodetic point", source);
      }
    }
    for (const auto& a : log.attitudes) {
      if (!unit(a.q_ned_frd)) fail("an attitude is not a unit quaternion", source);
    }
    for (const auto& g : log.gimbal) {
      if (!unit(g.q)) fail("a gimbal attitude is not a unit quaternion", source);
    }
    if (st.records < 1 || st.v1_records + st.v2_records != st.records) {
      fail("record counts do not add up", source);
    }
    if (st.garbage_bytes < 0 || st.truncated_bytes < 0 ||
        st.garbage_bytes + st.truncated_bytes > static_cast<std::int64_t>(bytes.size())) {
      fail("more bytes skipped than read", source);
    }
  } catch (const flyloc::InputError& e) {
    if (e.source() != source || e.line() != 0) {
      fail("InputError names another source or line", e.what());
    }
  }
  return 0;
}
