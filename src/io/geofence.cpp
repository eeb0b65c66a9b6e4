#include "flyloc/io/geofence.hpp"

#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "flyloc/core/error.hpp"
#include "text_file.hpp"

namespace flyloc::io {
namespace {

using Json = nlohmann::json;

struct Reader {
  const std::string& source;
  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw InputError(source, 0, field, message);
  }
  const Json& at(const Json& obj, const std::string& key, const std::string& where) const {
    if (!obj.is_object()) fail(where.empty() ? "(document)" : where, "must be a JSON object");
    const auto it = obj.find(key);
    if (it == obj.end()) fail(where.empty() ? key : where + "." + key, "missing");
    return *it;
  }
  std::string type(const Json& obj, const std::string& where) const {
    const Json& t = at(obj, "type", where);
    if (!t.is_string()) fail(where.empty() ? "type" : where + ".type", "must be a string");
    return t.get<std::string>();
  }
};

// One linear ring: [lon, lat] positions, closed, at least four; the closing one dropped.
std::vector<Geodetic> ring_of(const Reader& r, const Json& ring, const std::string& rw) {
  if (!ring.is_array()) r.fail(rw, "must be an array of [lon, lat] positions");
  std::vector<Geodetic> out;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Json& p = ring[i];
    const std::string pw = fmt::format("{}[{}]", rw, i);
    if (!p.is_array() || p.size() < 2 || !p[0].is_number() || !p[1].is_number()) {
      r.fail(pw, "must be a position [lon, lat] of numbers");
    }
    const Geodetic g{.lat_deg = p[1].get<double>(), .lon_deg = p[0].get<double>(), .alt_m = 0};
    if (const auto bad = geodetic_problem(g); !bad.field.empty()) r.fail(pw, bad.message);
    out.push_back(g);
  }
  // RFC 7946: a linear ring closes on its first position, with at least four positions.
  if (out.size() < 4) r.fail(rw, fmt::format("has {} positions: a ring needs at least 4 (the last repeats the first)", out.size()));
  if (out.front().lat_deg != out.back().lat_deg || out.front().lon_deg != out.back().lon_deg) {
    r.fail(rw, "is not closed: its last position must repeat the first");
  }
  out.pop_back();
  return out;
}

// A Polygon's coordinates (the outer ring, then the holes) at `cw`.
GeofencePolygon polygon_of(const Reader& r, const Json& rings, const std::string& cw) {
  if (!rings.is_array() || rings.empty()) r.fail(cw, "must be an array of rings (the outer ring first, then the holes)");
  GeofencePolygon p;
  p.field = cw;
  p.outer = ring_of(r, rings[0], cw + "[0]");
  for (std::size_t k = 1; k < rings.size(); ++k) p.holes.push_back(ring_of(r, rings[k], fmt::format("{}[{}]", cw, k)));
  return p;
}

// A Polygon or MultiPolygon geometry at `where` ("" for the document), appended to `out`.
void geometry(const Reader& r, const Json& g, const std::string& where, std::vector<GeofencePolygon>& out) {
  const std::string t = r.type(g, where);
  const std::string cw = where.empty() ? "coordinates" : where + ".coordinates";
  if (t == "Polygon") {
    out.push_back(polygon_of(r, r.at(g, "coordinates", where), cw));
    return;
  }
  if (t == "MultiPolygon") {
    const Json& polygons = r.at(g, "coordinates", where);
    if (!polygons.is_array() || polygons.empty()) r.fail(cw, "must be an array of polygons");
    for (std::size_t i = 0; i < polygons.size(); ++i) out.push_back(polygon_of(r, polygons[i], fmt::format("{}[{}]", cw, i)));
    return;
  }
  r.fail(where.empty() ? "type" : where + ".type", fmt::format("is '{}': the geofence must be a Polygon or a MultiPolygon", t));
}

// A feature's geometry may be null (RFC 7946 3.2) or another type (a LineString, a Point), which
// the fence skips; a geometry that is there must still be a typed object.
bool is_area(const Reader& r, const Json& g, const std::string& where) {
  if (g.is_null()) return false;
  const std::string t = r.type(g, where);
  return t == "Polygon" || t == "MultiPolygon";
}

}  // namespace

std::vector<GeofencePolygon> parse_geofence(const std::string& text, const std::string& source) {
  const Reader r{source};
  Json doc;
  try {
    doc = Json::parse(text);
  } catch (const Json::exception& e) {
    std::string what = e.what();
    if (const auto p = what.find("] "); p != std::string::npos) what = what.substr(p + 2);
    throw InputError(source, 0, "", "not JSON: " + what);
  }
  std::vector<GeofencePolygon> out;
  const std::string t = r.type(doc, "");
  if (t == "Polygon" || t == "MultiPolygon") {
    geometry(r, doc, "", out);
  } else if (t == "Feature") {
    geometry(r, r.at(doc, "geometry", ""), "geometry", out);
  } else if (t == "FeatureCollection") {
    const Json& features = r.at(doc, "features", "");
    if (!features.is_array()) r.fail("features", "must be an array");
    for (std::size_t i = 0; i < features.size(); ++i) {
      const std::string fw = fmt::format("features[{}]", i);
      const Json& g = r.at(features[i], "geometry", fw);
      if (is_area(r, g, fw + ".geometry")) geometry(r, g, fw + ".geometry", out);
    }
    if (out.empty()) r.fail("features", "holds no Polygon or MultiPolygon feature");
  } else {
    r.fail("type", fmt::format("is '{}': give a Polygon, a MultiPolygon, a Feature or a FeatureCollection", t));
  }
  return out;
}

std::vector<GeofencePolygon> read_geofence(const std::string& path) { return parse_geofence(read_text_file(path), path); }

}  // namespace flyloc::io
