#pragma once
/// A polygon geofence from GeoJSON (docs/mission.md, "Safety"; RFC 7946): a Polygon or a
/// MultiPolygon, or a Feature with one, or a FeatureCollection whose Polygon and MultiPolygon
/// features together make the fence (other geometries are ignored). The allowed region is the
/// union of the polygons, each minus its holes (its rings after the first). Positions are
/// [lon, lat] (WGS84 degrees; an altitude is ignored); every ring closes on its first position and
/// has at least four, the closing one dropped here. Whether the rings are simple and the holes lie
/// inside their outer rings is checked where they are placed (mission::fence_polygon_problem, in
/// metres), with `field` naming the ring.
#include <string>
#include <vector>

#include "flyloc/core/records.hpp"

namespace flyloc::io {

/// One polygon of a fence file, lat/lon (alt_m 0).
struct GeofencePolygon {
  std::vector<Geodetic> outer;
  std::vector<std::vector<Geodetic>> holes;  ///< hole k is ring k + 1 in the file
  /// Where its rings are in the file ("coordinates", "features[2].geometry.coordinates",
  /// "coordinates[1]" for a MultiPolygon's second): ring r is field + "[r]".
  std::string field;
};

/// The fence's polygons in file order (at least one). Throws InputError naming `source` and the
/// field ("features[0].geometry.coordinates[1][3]") for anything else.
[[nodiscard]] std::vector<GeofencePolygon> parse_geofence(const std::string& text, const std::string& source);
[[nodiscard]] std::vector<GeofencePolygon> read_geofence(const std::string& path);

}  // namespace flyloc::io
