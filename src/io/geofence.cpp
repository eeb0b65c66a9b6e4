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

std::vector<Geodetic> polygon(const Reader& r, const Json& geometry, const std::string& where) {
  const std::string field = where.empty() ? "type" : where + ".type";
  if (const std::string t = r.type(geometry, where); t != "Polygon") {
    r.fail(field, fmt::format("is '{}': the geofence must be a Polygon", t));
  }
  const std::string cw = where.empty() ? "coordinates" : where + ".coordinates";
  const Json& rings = r.at(geometry, "coordinates", where);
  if (!rings.is_array() || rings.empty()) r.fail(cw, "must be an array of rings (the outer ring first)");
  if (rings.size() > 1) r.fail(cw, fmt::format("has {} rings: a fence with holes is not supported", rings.size()));
  const Json& ring = rings[0];
  const std::string rw = cw + "[0]";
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

}  // namespace

std::vector<Geodetic> parse_geofence(const std::string& text, const std::string& source) {
  const Reader r{source};
  Json doc;
  try {
    doc = Json::parse(text);
  } catch (const Json::exception& e) {
    std::string what = e.what();
    if (const auto p = what.find("] "); p != std::string::npos) what = what.substr(p + 2);
    throw InputError(source, 0, "", "not JSON: " + what);
  }
  const std::string t = r.type(doc, "");
  if (t == "Polygon") return polygon(r, doc, "");
  if (t == "Feature") return polygon(r, r.at(doc, "geometry", ""), "geometry");
  if (t == "FeatureCollection") {
    const Json& features = r.at(doc, "features", "");
    if (!features.is_array()) r.fail("features", "must be an array");
    std::vector<std::size_t> polygons;
    for (std::size_t i = 0; i < features.size(); ++i) {
      const Json& g = r.at(features[i], "geometry", fmt::format("features[{}]", i));
      if (g.is_object() && g.value("type", "") == "Polygon") polygons.push_back(i);
    }
    if (polygons.size() != 1) {
      r.fail("features", fmt::format("holds {} Polygon features: give exactly one", polygons.size()));
    }
    return polygon(r, features[polygons[0]]["geometry"], fmt::format("features[{}].geometry", polygons[0]));
  }
  r.fail("type", fmt::format("is '{}': give a Polygon, a Feature or a FeatureCollection", t));
}

std::vector<Geodetic> read_geofence(const std::string& path) { return parse_geofence(read_text_file(path), path); }

}  // namespace flyloc::io
