#pragma once
/// A polygon geofence from GeoJSON (docs/mission.md, "Safety"; RFC 7946): a Polygon, or a Feature
/// or a FeatureCollection holding exactly one Polygon feature. Positions are [lon, lat] (WGS84
/// degrees; an altitude is ignored); only the outer ring is read (holes are exit 2: a fence with a
/// hole is not supported), its closing vertex (equal to the first) dropped.
#include <string>
#include <vector>

#include "flyloc/core/records.hpp"

namespace flyloc::io {

/// The outer ring's vertices (lat/lon; alt_m 0), in file order. Throws InputError naming `source`
/// and the field ("features[0].geometry.coordinates[0][3]") for anything else.
[[nodiscard]] std::vector<Geodetic> parse_geofence(const std::string& text, const std::string& source);
[[nodiscard]] std::vector<Geodetic> read_geofence(const std::string& path);

}  // namespace flyloc::io
