// GeoJSON geofences (io/geofence.hpp): the three forms read to the same ring, and every error
// names the file and the field.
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
    const std::vector<Geodetic> ring = parse_geofence(text, "fence.geojson");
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
            "coordinates");  // a hole
  EXPECT_EQ(field_of(R"({"type": "Polygon", "coordinates": [[[8, 47], [9, 97], [9, 48], [8, 47]]]})"),
            "coordinates[0][1]");  // latitude 97
  EXPECT_EQ(field_of(R"({"type": "Polygon", "coordinates": [[[8, 47], "x", [9, 48], [8, 47]]]})"), "coordinates[0][1]");
  EXPECT_EQ(field_of(R"({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [[[8, 47]]]}})"),
            "geometry.coordinates[0]");
  EXPECT_EQ(field_of(R"({"type": "FeatureCollection", "features": []})"), "features");
  EXPECT_THROW((void)read_geofence("/nonexistent/fence.geojson"), InputError);
}

}  // namespace
}  // namespace flyloc::io
