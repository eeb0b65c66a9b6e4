// Polygon geofence GeoJSON (docs/mission.md, "Safety"): parse_geofence takes the text and a name
// for messages. A fence it returns has at least one polygon, each naming its field, and every
// ring (outer and holes) has at least three finite lat/lon vertices.
#include <cmath>
#include <cstdlib>

#include "flyloc/io/geofence.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(flyloc::fuzz::as_text(data, size));
  const std::string source = "fence.geojson";
  flyloc::fuzz::expect_only_input_error(
      [&] {
        const auto fence = flyloc::io::parse_geofence(text, source);
        if (fence.empty()) std::abort();
        const auto check = [](const std::vector<flyloc::Geodetic>& ring) {
          if (ring.size() < 3) std::abort();
          for (const auto& v : ring) {
            if (!std::isfinite(v.lat_deg) || !std::isfinite(v.lon_deg) || std::abs(v.lat_deg) > 90 ||
                std::abs(v.lon_deg) > 180) {
              std::abort();
            }
          }
        };
        for (const auto& p : fence) {
          if (p.field.empty()) std::abort();
          check(p.outer);
          for (const auto& h : p.holes) check(h);
        }
      },
      source, text);
  return 0;
}
