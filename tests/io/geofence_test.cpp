// GeoJSON geofences (io/geofence.hpp): the forms read to the same rings, holes and several
// polygons, and every error names the file and the field.
#include "flyloc/io/geofence.hpp"

#include <gtest/gtest.h>

#include "flyloc/core/error.hpp"

namespace flyloc::io {
namespace {

const std::string kRing = "[[[8.0, 47.0], [8.1, 47.0], [8.1, 47.1], [8.0, 47.1], [8.0, 47.0]]]";

TEST(Geofence, PolygonFeatureAndCollectionGiveTheOpenRingAsLatLon) {
  const std::string polygon = R"({"type": "Polygon", "coordinates": )" + kRing + "}";
  const std::string feature = R"({"type": "Feature", "properties": {}, "geometry": )" + polygon + "}";
  const std::string collection = R"({"type": "FeatureCollection", "features": [{"type": "Feature", "geometry": )"
                                 R"({"type": "LineString", "coordinates": [[8, 47], [9, 48]]}}, )" +
                                 feature + "]}";
  for (const std::string& text : {polygon, feature, collection}) {
    const std::vector<GeofencePolygon> fence = parse_geofence(text, "fence.geojson");
    ASSERT_EQ(fence.size(), 1u) << text;
    EXPECT_TRUE(fence[0].holes.empty());
    const std::vector<Geodetic>& ring = fence[0].outer;
    ASSERT_EQ(ring.size(), 4u) << text;  // the closing position dropped
    EXPECT_EQ(ring[1].lat_deg, 47.0);
    EXPECT_EQ(ring[1].lon_deg, 8.1);  // [lon, lat], RFC 7946
    EXPECT_EQ(ring[2].lat_deg, 47.1);
  }
}

TEST(Geofence, ErrorsNameTheFileAndTheField) {
  const auto field_of = [](const std::string& text) {
    try {
      (void)parse_geofence(text, "f.geojson");
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), "f.geojson");
      return e.field();
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(field_of("{"), "");  // not JSON: the file
  EXPECT_EQ(field_of(R"({"type": "Point", "coordinates": [8, 47]})"), "type");
  EXPECT_EQ(field_of(R"({"type": "Polygon"})"), "coordinates");
  EXPECT_EQ(field_of(R"({"type": "Polygon", "coordinates": [[[8, 47], [9, 47], [9, 48]]]})"), "coordinates[0]");
  EXPECT_EQ(field_of(R"({"type": "Polygon", "coordinates": [[[8, 47], [9, 47], [9, 48], [8, 48]]]})"),
            "coordinates[0]");  // not closed
  EXPECT_EQ(field_of(R"({"type": "Polygon", "coordinates": [[[8, 47], [9, 47], [9, 48], [8, 47]], [[8, 47]]]})"),
            "coordinates[1]");  // a hole of one position
  EXPECT_EQ(field_of(R"({"type": "MultiPolygon", "coordinates": [[[[8, 47], [9, 47], [9, 48], [8, 47]]], 3]})"),
            "coordinates[1]");
  EXPECT_EQ(field_of(R"({"type": "MultiPolygon", "coordinates": []})"), "coordinates");
  EXPECT_EQ(field_of(R"({"type": "FeatureCollection", "features": [{"geometry": {"type": "Point"}}, )"
                     R"({"geometry": {"type": "Polygon", "coordinates": [[[8, 47], [9, 47], [9, 48], [8, 47]]]}}, )"
                     R"({"geometry": {"type": "Polygon", "coordinates": [[[8, 47], [9, 47], [9, 48], [8, 48]]]}}]})"),
            "features[2].geometry.coordinates[0]");  // the third feature's ring is not closed
  EXPECT_EQ(field_of(R"({"type": "Polygon", "coordinates": [[[8, 47], [9, 97], [9, 48], [8, 47]]]})"),
            "coordinates[0][1]");  // latitude 97
  EXPECT_EQ(field_of(R"({"type": "Polygon", "coordinates": [[[8, 47], "x", [9, 48], [8, 47]]]})"), "coordinates[0][1]");
  EXPECT_EQ(field_of(R"({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [[[8, 47]]]}})"),
            "geometry.coordinates[0]");
  EXPECT_EQ(field_of(R"({"type": "FeatureCollection", "features": []})"), "features");
  // A feature's geometry that is not null must be a typed object (a fuzz finding: a numeric type).
  EXPECT_EQ(field_of(R"({"type": "FeatureCollection", "features": [{"geometry": {"type": 1}}]})"),
            "features[0].geometry.type");
  EXPECT_EQ(field_of(R"({"type": "FeatureCollection", "features": [{"geometry": 3}]})"), "features[0].geometry");
  EXPECT_EQ(field_of(R"({"type": "FeatureCollection", "features": [{"geometry": {}}]})"), "features[0].geometry.type");
  EXPECT_EQ(field_of(R"({"type": "FeatureCollection", "features": [{"geometry": null}]})"), "features");
  EXPECT_THROW((void)read_geofence("/nonexistent/fence.geojson"), InputError);
}

// Holes are the rings after the first; a MultiPolygon and a collection of several polygon
// features give one polygon each, in file order, each naming where it is.
TEST(Geofence, HolesAndSeveralPolygons) {
  const std::string outer = "[[8.0, 47.0], [8.1, 47.0], [8.1, 47.1], [8.0, 47.1], [8.0, 47.0]]";
  const std::string hole = "[[8.04, 47.04], [8.06, 47.04], [8.06, 47.06], [8.04, 47.04]]";
  const std::string other = "[[9.0, 47.0], [9.1, 47.0], [9.1, 47.1], [9.0, 47.0]]";
  const std::string holed = "[" + outer + ", " + hole + "]";
  auto f = parse_geofence(R"({"type": "Polygon", "coordinates": )" + holed + "}", "f");
  ASSERT_EQ(f.size(), 1u);
  ASSERT_EQ(f[0].holes.size(), 1u);
  ASSERT_EQ(f[0].holes[0].size(), 3u);
  EXPECT_EQ(f[0].holes[0][1].lon_deg, 8.06);
  EXPECT_EQ(f[0].field, "coordinates");
  f = parse_geofence(R"({"type": "MultiPolygon", "coordinates": [)" + holed + ", [" + other + "]]}", "f");
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].holes.size(), 1u);
  EXPECT_EQ(f[1].holes.size(), 0u);
  EXPECT_EQ(f[1].outer[0].lon_deg, 9.0);
  EXPECT_EQ(f[0].field, "coordinates[0]");
  EXPECT_EQ(f[1].field, "coordinates[1]");
  f = parse_geofence(R"({"type": "FeatureCollection", "features": [)"
                     R"({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": )" + holed + "}}, " +
                         R"({"type": "Feature", "geometry": {"type": "LineString", "coordinates": [[8, 47], [9, 48]]}}, )" +
                         R"({"type": "Feature", "geometry": {"type": "MultiPolygon", "coordinates": [[)" + other + "]]}}]}",
                     "f");
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].field, "features[0].geometry.coordinates");
  EXPECT_EQ(f[1].field, "features[2].geometry.coordinates[0]");
}

}  // namespace
}  // namespace flyloc::io
