#include "flyloc/io/geo_output.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "flyloc/geodesy/local_frame.hpp"
#include "io_test_util.hpp"
#include "support/require_installed.hpp"

namespace flyloc::io {
namespace {

using flyloc::testing::expect_input_error;
using flyloc::testing::TempDir;
using Json = nlohmann::json;

const Geodetic kOrigin{45.0, 7.0, 300.0};
const char* kNastyMessage = "depth <not> observable & \"unknown\", try more frames";

TargetResult ok_target() {
  TargetResult t;
  t.id = 1;
  t.detections = 40;
  Estimate& e = t.estimate;
  e.status = Status::kOk;
  e.message = "converged";
  e.method = "mle";
  e.state.frame = 40;
  e.state.time_s = 0.6;
  e.state.position = Vec3(-120.123456, 80.654321, 1.5);
  e.state.velocity = Vec3(1.25, -0.5, 0.0);
  e.state.covariance = Mat6::Identity() * 0.01;
  e.state.covariance.topLeftCorner<3, 3>() << 4.0, 1.2, 0.3, 1.2, 9.0, -0.2, 0.3, -0.2, 0.25;
  e.range_m = 123.5;
  e.frames_used = {1, 2, 3, 4, 5};
  t.geodetic = LocalFrame(kOrigin).to_geodetic(e.state.position);
  return t;
}

TargetResult unobservable_target() {
  TargetResult t;
  t.id = 2;
  Estimate& e = t.estimate;
  e.status = Status::kUnobservable;
  e.message = kNastyMessage;
  e.method = "mle";
  e.state.frame = 40;
  e.state.time_s = 0.6;
  e.state.position = Vec3(1, 2, 3);  // garbage that must not be written
  return t;
}

Telemetry flight() {
  Telemetry tel;
  for (int i = 0; i < 5; ++i) {
    CameraSample s;
    s.frame = i + 1;
    s.time_s = 0.2 * i;
    s.T_world_cam.t = Vec3(-3.0 * i, 0.5 * i, 50.0);
    tel.samples.push_back(s);
  }
  tel.origin = kOrigin;
  return tel;
}

LocalizeResult result_with_origin() {
  LocalizeResult r;
  r.targets = {ok_target(), unobservable_target()};
  r.origin = kOrigin;
  return r;
}

Vec3 enu_of(const Json& position) {
  return LocalFrame(kOrigin).to_enu(Geodetic{position.at(1).get<double>(),
                                             position.at(0).get<double>(),
                                             position.at(2).get<double>()});
}

// ---- The RFC 7946 rules flyloc relies on, as a schema check. Returns the first violation.

std::string check_position(const Json& p) {
  if (!p.is_array() || p.size() < 2 || p.size() > 3) return "position must have 2 or 3 numbers";
  for (const auto& x : p) {
    if (!x.is_number()) return "position element not a number";
  }
  const double lon = p[0].get<double>(), lat = p[1].get<double>();
  if (lon < -180 || lon > 180) return "longitude out of [-180, 180]";
  if (lat < -90 || lat > 90) return "latitude out of [-90, 90]";
  return {};
}

std::string check_positions(const Json& a, std::size_t min) {
  if (!a.is_array() || a.size() < min) return "too few positions";
  for (const auto& p : a) {
    if (auto bad = check_position(p); !bad.empty()) return bad;
  }
  return {};
}

/// Shoelace area in (lon, lat): > 0 for a counter-clockwise ring.
double signed_area(const Json& ring) {
  double a = 0;
  for (std::size_t i = 0; i + 1 < ring.size(); ++i) {
    a += ring[i][0].get<double>() * ring[i + 1][1].get<double>() -
         ring[i + 1][0].get<double>() * ring[i][1].get<double>();
  }
  return a / 2;
}

std::string check_geometry(const Json& g) {
  if (g.is_null()) return {};
  if (!g.is_object() || !g.contains("type") || !g.contains("coordinates")) {
    return "geometry must be null or {type, coordinates}";
  }
  const std::string type = g["type"];
  const Json& c = g["coordinates"];
  if (type == "Point") return check_position(c);
  if (type == "LineString") return check_positions(c, 2);
  if (type == "Polygon") {
    if (!c.is_array() || c.empty()) return "polygon without rings";
    for (std::size_t r = 0; r < c.size(); ++r) {
      if (auto bad = check_positions(c[r], 4); !bad.empty()) return "ring: " + bad;
      if (c[r].front() != c[r].back()) return "ring not closed";
      const double area = signed_area(c[r]);
      if (r == 0 && !(area > 0)) return "exterior ring not counter-clockwise";
      if (r > 0 && !(area < 0)) return "hole not clockwise";
    }
    return {};
  }
  return "unexpected geometry type " + type;
}

std::string check_geojson(const Json& doc) {
  if (doc.value("type", "") != "FeatureCollection") return "not a FeatureCollection";
  if (doc.contains("crs")) return "RFC 7946 removed the crs member";
  if (!doc.contains("features") || !doc["features"].is_array()) return "features not an array";
  for (const auto& f : doc["features"]) {
    if (f.value("type", "") != "Feature") return "feature type not Feature";
    if (!f.contains("geometry")) return "feature without geometry member";
    if (!f.contains("properties") || !(f["properties"].is_object() || f["properties"].is_null())) {
      return "feature properties not an object or null";
    }
    if (auto bad = check_geometry(f["geometry"]); !bad.empty()) return bad;
  }
  return {};
}

std::vector<Json> features_of(const Json& doc, const std::string& kind, int id = -1) {
  std::vector<Json> out;
  for (const auto& f : doc["features"]) {
    const Json& p = f["properties"];
    if (p.value("kind", "") == kind && (id < 0 || p.value("id", -1) == id)) out.push_back(f);
  }
  return out;
}

TEST(GeoJson, FollowsRfc7946) {
  const Json doc = Json::parse(result_to_geojson(result_with_origin(), flight()));
  EXPECT_EQ(check_geojson(doc), "");
  // target 1: point, ellipse, track; target 2: null geometry; the drone's path.
  ASSERT_EQ(doc["features"].size(), 5U) << doc.dump(1);
  ASSERT_EQ(features_of(doc, "target", 1).size(), 1U);
  EXPECT_EQ(features_of(doc, "target", 1)[0]["geometry"]["type"], "Point");
  ASSERT_EQ(features_of(doc, "uncertainty_ellipse", 1).size(), 1U);
  ASSERT_EQ(features_of(doc, "track", 1).size(), 1U);
  ASSERT_EQ(features_of(doc, "drone_path").size(), 1U);

  const Json bad = features_of(doc, "target", 2).at(0);
  EXPECT_TRUE(bad["geometry"].is_null());
  EXPECT_EQ(bad["properties"]["status"], "unobservable");
  EXPECT_EQ(bad["properties"]["message"], kNastyMessage);
  EXPECT_FALSE(bad["properties"].contains("range_m"));

  const Json p = features_of(doc, "target", 1)[0]["properties"];
  EXPECT_EQ(p["method"], "mle");
  EXPECT_EQ(p["status"], "ok");
  EXPECT_EQ(p["frame"], 40);
  EXPECT_DOUBLE_EQ(p["range_m"].get<double>(), 123.5);
  EXPECT_DOUBLE_EQ(p["velocity_mps"][0].get<double>(), 1.25);
  EXPECT_DOUBLE_EQ(p["position_sigma_m"][1].get<double>(), 3.0);  // sqrt(9)
  EXPECT_DOUBLE_EQ(p["position_sigma_m"][2].get<double>(), 0.5);
}

TEST(GeoJson, SchemaCheckRejectsBrokenDocuments) {
  // The check itself must bite, or the test above proves nothing.
  Json doc = Json::parse(result_to_geojson(result_with_origin(), flight()));
  Json cw = doc;
  for (auto& f : cw["features"]) {
    if (f["geometry"].is_object() && f["geometry"]["type"] == "Polygon") {
      auto& ring = f["geometry"]["coordinates"][0];
      std::reverse(ring.begin(), ring.end());
    }
  }
  EXPECT_EQ(check_geojson(cw), "exterior ring not counter-clockwise");
  Json swapped = doc;
  swapped["features"][0]["geometry"]["coordinates"] = Json::array({45.0, 190.0, 0.0});
  EXPECT_EQ(check_geojson(swapped), "latitude out of [-90, 90]");
  Json crs = doc;
  crs["crs"] = Json::object();
  EXPECT_NE(check_geojson(crs), "");
}

TEST(GeoJson, PositionsRoundTripToTheMillimetre) {
  const LocalizeResult r = result_with_origin();
  const Telemetry tel = flight();
  const Json doc = Json::parse(result_to_geojson(r, tel));
  const TargetState& s = r.targets[0].estimate.state;

  const Json point = features_of(doc, "target", 1).at(0)["geometry"]["coordinates"];
  EXPECT_LT((enu_of(point) - s.position).norm(), 1e-3);
  EXPECT_DOUBLE_EQ(features_of(doc, "target", 1)[0]["properties"]["alt_m"].get<double>(),
                   point[2].get<double>());

  const Json track = features_of(doc, "track", 1).at(0)["geometry"]["coordinates"];
  EXPECT_LT((enu_of(track.front()) - s.position_at(tel.samples.front().time_s)).norm(), 1e-3);
  EXPECT_LT((enu_of(track.back()) - s.position_at(tel.samples.back().time_s)).norm(), 1e-3);

  const Json path = features_of(doc, "drone_path").at(0)["geometry"]["coordinates"];
  ASSERT_EQ(path.size(), tel.samples.size());
  for (std::size_t i = 0; i < path.size(); ++i) {
    EXPECT_LT((enu_of(path[i]) - tel.samples[i].T_world_cam.t).norm(), 1e-3) << i;
  }
}

TEST(GeoJson, EllipseIsTheChiSquareContour) {
  EXPECT_NEAR(kEllipseChi2, -2 * std::log(0.05), 1e-12);
  EXPECT_NEAR(kEllipseChi2, 5.991, 5e-4);  // the textbook table value

  const LocalizeResult r = result_with_origin();
  const TargetState& s = r.targets[0].estimate.state;
  const Mat2 C_inv = s.covariance.topLeftCorner<2, 2>().inverse();
  const Json doc = Json::parse(result_to_geojson(r, flight()));
  const Json ring = features_of(doc, "uncertainty_ellipse", 1).at(0)["geometry"]["coordinates"][0];
  ASSERT_EQ(ring.size(), static_cast<std::size_t>(kEllipseVertices + 1));
  EXPECT_EQ(ring.front(), ring.back());
  for (std::size_t i = 0; i + 1 < ring.size(); ++i) {
    const Vec3 p = enu_of(ring[i]);
    const Vec2 d = (p - s.position).head<2>();
    EXPECT_NEAR(d.dot(C_inv * d), kEllipseChi2, 1e-6 * kEllipseChi2) << "vertex " << i;
    EXPECT_NEAR(p.z(), s.position.z(), 1e-3);
  }
}

TEST(GeoJson, EllipseAxesHandComputed) {
  // C = diag(4, 1) m^2: major axis east, semi-axes sqrt(k * 4) and sqrt(k).
  LocalizeResult r = result_with_origin();
  r.targets.resize(1);
  Mat6& P = r.targets[0].estimate.state.covariance;
  P.topLeftCorner<3, 3>() = Vec3(4, 1, 1).asDiagonal();
  const Json doc = Json::parse(result_to_geojson(r, flight()));
  const Json q = features_of(doc, "uncertainty_ellipse", 1).at(0)["properties"];
  EXPECT_NEAR(q["semi_major_m"].get<double>(), 2 * std::sqrt(kEllipseChi2), 1e-12);
  EXPECT_NEAR(q["semi_minor_m"].get<double>(), std::sqrt(kEllipseChi2), 1e-12);
  EXPECT_NEAR(q["azimuth_deg"].get<double>(), 90.0, 1e-9);
  EXPECT_DOUBLE_EQ(q["confidence"].get<double>(), 0.95);
}

TEST(GeoJson, DegenerateCovarianceHasNoEllipse) {
  LocalizeResult r = result_with_origin();
  r.targets[0].estimate.state.covariance.setZero();
  Telemetry one = flight();
  one.samples.resize(1);  // no span: no track, no path
  const Json doc = Json::parse(result_to_geojson(r, one));
  EXPECT_EQ(check_geojson(doc), "");
  EXPECT_EQ(features_of(doc, "target", 1).size(), 1U);
  EXPECT_TRUE(features_of(doc, "uncertainty_ellipse").empty());
  EXPECT_TRUE(features_of(doc, "track").empty());
  EXPECT_TRUE(features_of(doc, "drone_path").empty());
}

TEST(GeoOutput, NoOriginIsAnInputError) {
  LocalizeResult r = result_with_origin();
  r.origin.reset();
  Telemetry tel = flight();
  tel.origin.reset();
  const std::string what =
      expect_input_error([&] { (void)result_to_geojson(r, tel); }, "GeoJSON output", 0, "");
  EXPECT_NE(what.find("origin"), std::string::npos) << what;
  expect_input_error([&] { (void)result_to_kml(r, tel); }, "KML output", 0, "");
  expect_input_error([&] { (void)geo_origin(r, tel, "--geojson"); }, "--geojson", 0, "");
  // The telemetry's origin is enough.
  tel.origin = kOrigin;
  EXPECT_NO_THROW((void)result_to_geojson(r, tel));
}

// ---- KML

struct XmlCheck {
  std::string error;                 ///< empty when well formed
  std::vector<std::string> texts;    ///< text content of every <coordinates> element
};

/// A tiny well-formedness check: balanced tags (stack), no raw '<' or bare '&' in text.
XmlCheck check_xml(const std::string& s) {
  XmlCheck out;
  std::vector<std::string> stack;
  std::size_t i = 0;
  bool root_seen = false;
  while (i < s.size()) {
    if (s[i] == '<') {
      const std::size_t end = s.find('>', i);
      if (end == std::string::npos) return {"unterminated tag", {}};
      const std::string tag = s.substr(i + 1, end - i - 1);
      i = end + 1;
      if (tag.empty()) return {"empty tag", {}};
      if (tag[0] == '?') continue;  // declaration
      if (tag[0] == '/') {
        if (stack.empty() || stack.back() != tag.substr(1)) return {"unbalanced </" + tag, {}};
        stack.pop_back();
        continue;
      }
      const bool self_closing = tag.back() == '/';
      const std::string name = tag.substr(0, tag.find_first_of(" /"));
      if (stack.empty() && root_seen) return {"second root element", {}};
      root_seen = true;
      if (!self_closing) stack.push_back(name);
      continue;
    }
    const std::size_t next = std::min(s.find('<', i), s.size());
    const std::string text = s.substr(i, next - i);
    for (std::size_t k = 0; k < text.size(); ++k) {
      if (text[k] != '&') continue;
      const std::size_t semi = text.find(';', k);
      const std::string ent = semi == std::string::npos ? "" : text.substr(k, semi - k + 1);
      if (ent != "&amp;" && ent != "&lt;" && ent != "&gt;" && ent != "&quot;" && ent != "&apos;" &&
          ent != "&#39;") {
        return {"bare & in text", {}};
      }
    }
    if (!stack.empty() && stack.back() == "coordinates") out.texts.push_back(text);
    i = next;
  }
  if (!stack.empty()) return {"unclosed <" + stack.back() + ">", {}};
  if (!root_seen) return {"no root element", {}};
  return out;
}

std::vector<Vec3> kml_positions(const std::string& text) {
  std::vector<Vec3> out;
  std::istringstream in(text);
  std::string tuple;
  while (in >> tuple) {
    double lon = 0, lat = 0, alt = 0;
    char c1 = 0, c2 = 0;
    std::istringstream t(tuple);
    t >> lon >> c1 >> lat >> c2 >> alt;
    EXPECT_TRUE(t && c1 == ',' && c2 == ',') << tuple;
    out.push_back(LocalFrame(kOrigin).to_enu(Geodetic{lat, lon, alt}));
  }
  return out;
}

TEST(GeoKml, WellFormedWithRoundTrippingCoordinates) {
  const LocalizeResult r = result_with_origin();
  const Telemetry tel = flight();
  const std::string kml = result_to_kml(r, tel);
  EXPECT_EQ(kml.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n", 0), 0U);
  EXPECT_NE(kml.find("<kml xmlns=\"http://www.opengis.net/kml/2.2\">"), std::string::npos);
  EXPECT_NE(kml.find("<Document>"), std::string::npos);
  EXPECT_NE(kml.find("<outerBoundaryIs>\n          <LinearRing>"), std::string::npos);
  const XmlCheck x = check_xml(kml);
  ASSERT_EQ(x.error, "");
  // Point, ellipse ring, track, drone path, in that order.
  ASSERT_EQ(x.texts.size(), 4U) << kml;
  const TargetState& s = r.targets[0].estimate.state;
  const auto point = kml_positions(x.texts[0]);
  ASSERT_EQ(point.size(), 1U);
  EXPECT_LT((point[0] - s.position).norm(), 1e-3);
  const auto ring = kml_positions(x.texts[1]);
  ASSERT_EQ(ring.size(), static_cast<std::size_t>(kEllipseVertices + 1));
  const Mat2 C_inv = s.covariance.topLeftCorner<2, 2>().inverse();
  for (const auto& p : ring) {
    const Vec2 d = (p - s.position).head<2>();
    EXPECT_NEAR(d.dot(C_inv * d), kEllipseChi2, 1e-6 * kEllipseChi2);
  }
  const auto path = kml_positions(x.texts[3]);
  ASSERT_EQ(path.size(), tel.samples.size());
  EXPECT_LT((path.back() - tel.samples.back().T_world_cam.t).norm(), 1e-3);
}

TEST(GeoKml, EscapesText) {
  const std::string kml = result_to_kml(result_with_origin(), flight());
  EXPECT_NE(kml.find("depth &lt;not&gt; observable &amp; &quot;unknown&quot;, try more frames"),
            std::string::npos)
      << kml;
  EXPECT_EQ(kml.find(kNastyMessage), std::string::npos);
  EXPECT_NE(check_xml("<a><b>x & y</b></a>").error, "");  // the checker bites
  EXPECT_NE(check_xml("<a><b>x</a></b>").error, "");
}

TEST(GeoKml, XmllintAcceptsIt) {
  const std::filesystem::path xmllint = "/usr/bin/xmllint";
  FLYLOC_REQUIRE_INSTALLED(xmllint, "libxml2-utils");
  TempDir dir;
  write_result_kml(dir.path("r.kml"), result_with_origin(), flight());
  const std::string cmd =
      xmllint.string() + " --noout " + dir.path("r.kml") + " > " + dir.path("log") + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << dir.read("log");
}

// ---- CSV

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out(1);
  for (const char c : s) {
    if (c == ',') out.emplace_back();
    else out.back() += c;
  }
  return out;
}

TEST(GeoCsv, OneRowPerTarget) {
  const LocalizeResult r = result_with_origin();
  const auto lines = lines_of(result_to_csv(r));
  ASSERT_EQ(lines.size(), 3U);
  EXPECT_EQ(lines[0],
            "id,status,method,frame,time_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,sigma_x_m,sigma_y_m,"
            "sigma_z_m,range_m,lat_deg,lon_deg,alt_m,message");
  const auto ok = split(lines[1]);
  ASSERT_EQ(ok.size(), 19U) << lines[1];
  EXPECT_EQ(ok[0], "1");
  EXPECT_EQ(ok[1], "ok");
  EXPECT_EQ(ok[2], "mle");
  EXPECT_EQ(ok[3], "40");
  EXPECT_EQ(ok[4], "0.6");
  EXPECT_EQ(ok[5], "-120.123456");  // shortest round-trip digits
  EXPECT_EQ(ok[8], "1.25");
  EXPECT_EQ(ok[11], "2");  // sqrt(4)
  EXPECT_EQ(ok[13], "0.5");
  EXPECT_EQ(ok[14], "123.5");
  const Vec3 back = LocalFrame(kOrigin).to_enu(
      Geodetic{std::stod(ok[15]), std::stod(ok[16]), std::stod(ok[17])});
  EXPECT_LT((back - r.targets[0].estimate.state.position).norm(), 1e-3);
  EXPECT_EQ(ok[18], "converged");

  // Not ok: state fields empty, the message (with a comma and quotes) quoted with "" doubling.
  const std::string quoted = "\"depth <not> observable & \"\"unknown\"\", try more frames\"";
  ASSERT_GE(lines[2].size(), quoted.size());
  EXPECT_EQ(lines[2].substr(lines[2].size() - quoted.size()), quoted) << lines[2];
  const auto bad = split(lines[2].substr(0, lines[2].size() - quoted.size()));
  ASSERT_EQ(bad.size(), 19U) << lines[2];
  EXPECT_EQ(bad[0], "2");
  EXPECT_EQ(bad[1], "unobservable");
  EXPECT_EQ(bad[3], "40");
  for (int i = 5; i <= 17; ++i) EXPECT_EQ(bad[i], "") << "field " << i;
}

TEST(GeoCsv, NoOriginLeavesLatLonEmpty) {
  LocalizeResult r = result_with_origin();
  r.origin.reset();
  r.targets[0].geodetic.reset();
  const auto row = split(lines_of(result_to_csv(r)).at(1));
  ASSERT_EQ(row.size(), 19U);
  EXPECT_EQ(row[14], "123.5");
  EXPECT_EQ(row[15], "");
  EXPECT_EQ(row[16], "");
  EXPECT_EQ(row[17], "");
}

TEST(GeoOutput, WritersWriteTheText) {
  TempDir dir;
  const LocalizeResult r = result_with_origin();
  const Telemetry tel = flight();
  write_result_geojson(dir.path("r.geojson"), r, tel);
  write_result_csv(dir.path("r.csv"), r);
  EXPECT_EQ(dir.read("r.geojson"), result_to_geojson(r, tel));
  EXPECT_EQ(dir.read("r.csv"), result_to_csv(r));
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"r.csv", "r.geojson"}));
}

// ---- GDAL/OGR: an independent reader (Debian's gdal-bin, installed by scripts/install-deps.sh)

// `ogrinfo -al` of a file: exit status and the text it printed.
std::pair<int, std::string> ogrinfo(const TempDir& dir, const std::string& file) {
  const std::string cmd = "ogrinfo -ro -al " + dir.path(file) + " > " + dir.path("ogr.log") + " 2>&1";
  const int rc = std::system(cmd.c_str());
  return {rc, dir.read("ogr.log")};
}

// The (lon lat alt) of every "POINT Z (...)" line that ogrinfo prints.
std::vector<Geodetic> ogr_points(const std::string& text) {
  std::vector<Geodetic> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto at = line.find("POINT Z (");
    if (at == std::string::npos || line.find("MULTIPOINT") != std::string::npos) continue;
    std::istringstream nums(line.substr(at + 9));
    Geodetic g;
    nums >> g.lon_deg >> g.lat_deg >> g.alt_m;
    out.push_back(g);
  }
  return out;
}

TEST(GeoOgr, OgrinfoReadsTheGeoJsonAndItsPoint) {
  FLYLOC_REQUIRE_INSTALLED("ogrinfo", "gdal-bin");
  TempDir dir;
  const LocalizeResult r = result_with_origin();
  write_result_geojson(dir.path("r.geojson"), r, flight());
  const auto [rc, text] = ogrinfo(dir, "r.geojson");
  ASSERT_EQ(rc, 0) << text;
  EXPECT_EQ(text.find("ERROR"), std::string::npos) << text;
  EXPECT_EQ(text.find("Warning"), std::string::npos) << text;
  EXPECT_NE(text.find("Layer SRS WKT"), std::string::npos) << text;  // read as WGS84 (RFC 7946)
  const auto points = ogr_points(text);
  ASSERT_EQ(points.size(), 1u) << text;  // the ok target; the unobservable one has no geometry
  // GDAL prints 15 significant digits: 1e-9 deg is 0.1 mm.
  EXPECT_NEAR(points[0].lat_deg, r.targets[0].geodetic->lat_deg, 1e-9);
  EXPECT_NEAR(points[0].lon_deg, r.targets[0].geodetic->lon_deg, 1e-9);
  EXPECT_NEAR(points[0].alt_m, r.targets[0].geodetic->alt_m, 1e-6);
}

TEST(GeoOgr, OgrinfoReadsTheKml) {
  FLYLOC_REQUIRE_INSTALLED("ogrinfo", "gdal-bin");
  TempDir dir;
  const LocalizeResult r = result_with_origin();
  write_result_kml(dir.path("r.kml"), r, flight());
  const auto [rc, text] = ogrinfo(dir, "r.kml");
  ASSERT_EQ(rc, 0) << text;
  EXPECT_EQ(text.find("ERROR"), std::string::npos) << text;
  const auto points = ogr_points(text);
  ASSERT_GE(points.size(), 1u) << text;
  EXPECT_NEAR(points[0].lat_deg, r.targets[0].geodetic->lat_deg, 1e-9);
  EXPECT_NEAR(points[0].lon_deg, r.targets[0].geodetic->lon_deg, 1e-9);
}

}  // namespace
}  // namespace flyloc::io
