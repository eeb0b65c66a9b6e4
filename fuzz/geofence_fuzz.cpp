// Polygon geofence GeoJSON (docs/mission.md, "Safety"): parse_geofence takes the text and a name
// for messages. A fence it returns is a ring of at least three finite lat/lon vertices.
#include <cmath>
#include <cstdlib>

#include "flyloc/io/geofence.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(flyloc::fuzz::as_text(data, size));
  const std::string source = "fence.geojson";
  flyloc::fuzz::expect_only_input_error(
      [&] {
        const auto ring = flyloc::io::parse_geofence(text, source);
        if (ring.size() < 3) std::abort();
        for (const auto& v : ring) {
          if (!std::isfinite(v.lat_deg) || !std::isfinite(v.lon_deg) || std::abs(v.lat_deg) > 90 ||
              std::abs(v.lon_deg) > 180) {
            std::abort();
          }
        }
      },
      source, text);
  return 0;
}
