#include "flyloc/io/geo_output.hpp"

#include "flyloc/core/text.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <vector>

#include "flyloc/core/error.hpp"
#include "flyloc/core/text.hpp"
#include "flyloc/geodesy/local_frame.hpp"
#include "flyloc/io/atomic_file.hpp"

namespace flyloc::io {
namespace {

using Json = nlohmann::ordered_json;  // keys in the documented order

constexpr double kPi = 3.14159265358979323846;
constexpr int kTrackPoints = 9;  // the track is straight in ENU; a few points follow the geodesic

/// The horizontal 95 % ellipse of a position estimate, in ENU at the estimate's height.
struct Ellipse {
  std::vector<Vec3> ring;  ///< kEllipseVertices + 1 points, counter-clockwise seen from above
  double semi_major_m = 0, semi_minor_m = 0;
  double azimuth_deg = 0;  ///< of the major axis, clockwise from north, in [0, 180)
};

/// Points p = mu + sqrt(k) V diag(sqrt(lambda)) (cos t, sin t) with C = V diag(lambda) V^T and
/// det V = +1, so (p - mu)^T C^-1 (p - mu) = k and the ring turns counter-clockwise
/// (east -> north).
/// Empty when the 2x2 block is not positive definite or not finite.
std::optional<Ellipse> horizontal_ellipse(const Vec3& mu, const Mat6& cov) {
  Mat2 C = cov.topLeftCorner<2, 2>();
  C = 0.5 * (C + C.transpose());
  if (!C.allFinite()) return std::nullopt;
  const Eigen::SelfAdjointEigenSolver<Mat2> eig(C);
  if (eig.info() != Eigen::Success) return std::nullopt;
  const Vec2 lambda = eig.eigenvalues();  // ascending
  if (!(lambda(0) > 0)) return std::nullopt;
  Mat2 V = eig.eigenvectors();
  if (V.determinant() < 0) V.col(1) = -V.col(1);
  const Mat2 A = std::sqrt(kEllipseChi2) * V * lambda.cwiseSqrt().asDiagonal();
  Ellipse e;
  e.ring.reserve(kEllipseVertices + 1);
  for (int i = 0; i < kEllipseVertices; ++i) {
    const double t = 2 * kPi * i / kEllipseVertices;
    const Vec2 d = A * Vec2(std::cos(t), std::sin(t));
    e.ring.emplace_back(mu.x() + d.x(), mu.y() + d.y(), mu.z());
  }
  e.ring.push_back(e.ring.front());
  e.semi_minor_m = std::sqrt(kEllipseChi2 * lambda(0));
  e.semi_major_m = std::sqrt(kEllipseChi2 * lambda(1));
  double az = std::atan2(V(0, 1), V(1, 1)) * 180 / kPi;  // major axis: east, north components
  if (az < 0) az += 180;
  if (az >= 180) az -= 180;
  e.azimuth_deg = az;
  return e;
}

/// The target's constant-velocity positions over the telemetry's time span (empty when the
/// span is empty).
std::vector<Vec3> track_points(const TargetState& s, const Telemetry& telemetry) {
  if (telemetry.samples.size() < 2) return {};
  const double t0 = telemetry.samples.front().time_s;
  const double t1 = telemetry.samples.back().time_s;
  if (!(t1 > t0)) return {};
  std::vector<Vec3> pts;
  for (int i = 0; i < kTrackPoints; ++i) {
    pts.push_back(s.position_at(t0 + (t1 - t0) * i / (kTrackPoints - 1)));
  }
  return pts;
}

std::vector<Vec3> drone_points(const Telemetry& telemetry) {
  std::vector<Vec3> pts;
  if (telemetry.samples.size() < 2) return pts;
  for (const auto& s : telemetry.samples) pts.push_back(s.T_world_cam.t);
  return pts;
}

Vec3 sigmas(const TargetState& s) {
  return s.covariance.diagonal().head<3>().cwiseMax(0.0).cwiseSqrt();
}

// ---------------------------------------------------------------- GeoJSON

Json position_json(const LocalFrame& frame, const Vec3& p) {
  const Geodetic g = frame.to_geodetic(p);
  return Json::array({g.lon_deg, g.lat_deg, g.alt_m});
}

Json positions_json(const LocalFrame& frame, const std::vector<Vec3>& pts) {
  Json a = Json::array();
  for (const auto& p : pts) a.push_back(position_json(frame, p));
  return a;
}

Json vec_json(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json feature(Json geometry, Json properties) {
  Json f;
  f["type"] = "Feature";
  f["geometry"] = std::move(geometry);
  f["properties"] = std::move(properties);
  return f;
}

Json geometry(const char* type, Json coordinates) {
  Json g;
  g["type"] = type;
  g["coordinates"] = std::move(coordinates);
  return g;
}

Json base_properties(const TargetResult& t, const char* kind) {
  Json p;
  p["kind"] = kind;
  p["id"] = t.id;
  return p;
}

// ---------------------------------------------------------------- KML

std::string kml_coordinates(const LocalFrame& frame, const std::vector<Vec3>& pts) {
  std::string out;
  for (const auto& p : pts) {
    const Geodetic g = frame.to_geodetic(p);
    if (!out.empty()) out += ' ';
    out += fmt::format("{},{},{}", g.lon_deg, g.lat_deg, g.alt_m);
  }
  return out;
}

struct KmlData {
  std::string name, value;
};

void kml_placemark(std::string& out, const std::string& name, const std::string& description,
                   const std::vector<KmlData>& data, const std::string& geometry) {
  out += "    <Placemark>\n";
  out += fmt::format("      <name>{}</name>\n", xml_escape(name));
  if (!description.empty()) {
    out += fmt::format("      <description>{}</description>\n", xml_escape(description));
  }
  if (!data.empty()) {
    out += "      <ExtendedData>\n";
    for (const auto& d : data) {
      out += fmt::format("        <Data name=\"{}\"><value>{}</value></Data>\n", xml_escape(d.name),
                         xml_escape(d.value));
    }
    out += "      </ExtendedData>\n";
  }
  out += geometry;
  out += "    </Placemark>\n";
}

std::string kml_line(const LocalFrame& frame, const std::vector<Vec3>& pts) {
  return fmt::format(
      "      <LineString>\n        <altitudeMode>absolute</altitudeMode>\n"
      "        <coordinates>{}</coordinates>\n      </LineString>\n",
      kml_coordinates(frame, pts));
}

// ---------------------------------------------------------------- CSV

std::string csv_quote(std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(s);
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

}  // namespace

Geodetic geo_origin(const LocalizeResult& result, const Telemetry& telemetry,
                    const std::string& what) {
  if (result.origin) return *result.origin;
  if (telemetry.origin) return *telemetry.origin;
  throw InputError(what, 0, "",
                   "needs a geodetic origin: telemetry with lat_deg/lon_deg/alt_m, or an origin given "
                   "with it");
}

std::string result_to_geojson(const LocalizeResult& result, const Telemetry& telemetry) {
  const LocalFrame frame(geo_origin(result, telemetry, "GeoJSON output"));
  Json features = Json::array();
  for (const TargetResult& t : result.targets) {
    const Estimate& e = t.estimate;
    const TargetState& s = e.state;
    if (!e.ok()) {
      Json p = base_properties(t, "target");
      p["status"] = std::string(to_string(e.status));
      p["message"] = e.message;
      p["method"] = e.method;
      p["frame"] = s.frame;
      p["time_s"] = s.time_s;
      features.push_back(feature(nullptr, std::move(p)));
      continue;
    }
    const Geodetic g = frame.to_geodetic(s.position);
    Json p = base_properties(t, "target");
    p["method"] = e.method;
    p["status"] = std::string(to_string(e.status));
    p["message"] = e.message;
    p["frame"] = s.frame;
    p["time_s"] = s.time_s;
    p["range_m"] = e.range_m;
    p["alt_m"] = g.alt_m;
    p["velocity_mps"] = vec_json(s.velocity);
    p["position_sigma_m"] = vec_json(sigmas(s));
    features.push_back(
        feature(geometry("Point", Json::array({g.lon_deg, g.lat_deg, g.alt_m})), std::move(p)));

    if (const auto ell = horizontal_ellipse(s.position, s.covariance)) {
      Json q = base_properties(t, "uncertainty_ellipse");
      q["confidence"] = 0.95;
      q["chi2"] = kEllipseChi2;
      q["semi_major_m"] = ell->semi_major_m;
      q["semi_minor_m"] = ell->semi_minor_m;
      q["azimuth_deg"] = ell->azimuth_deg;
      features.push_back(feature(
          geometry("Polygon", Json::array({positions_json(frame, ell->ring)})), std::move(q)));
    }
    if (const auto pts = track_points(s, telemetry); !pts.empty()) {
      Json q = base_properties(t, "track");
      q["time_start_s"] = telemetry.samples.front().time_s;
      q["time_end_s"] = telemetry.samples.back().time_s;
      features.push_back(
          feature(geometry("LineString", positions_json(frame, pts)), std::move(q)));
    }
  }
  if (const auto pts = drone_points(telemetry); !pts.empty()) {
    Json q;
    q["kind"] = "drone_path";
    q["samples"] = pts.size();
    features.push_back(feature(geometry("LineString", positions_json(frame, pts)), std::move(q)));
  }
  Json doc;
  doc["type"] = "FeatureCollection";
  doc["features"] = std::move(features);
  return doc.dump(2) + "\n";
}

std::string result_to_kml(const LocalizeResult& result, const Telemetry& telemetry) {
  const LocalFrame frame(geo_origin(result, telemetry, "KML output"));
  std::string out =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n"
      "  <Document>\n"
      "    <name>flyloc localization</name>\n";
  for (const TargetResult& t : result.targets) {
    const Estimate& e = t.estimate;
    const TargetState& s = e.state;
    const std::string status(to_string(e.status));
    std::vector<KmlData> data{{"id", fmt::format("{}", t.id)},
                              {"status", status},
                              {"method", e.method},
                              {"frame", fmt::format("{}", s.frame)},
                              {"time_s", fmt::format("{}", s.time_s)}};
    if (!e.ok()) {
      kml_placemark(out, fmt::format("target {} ({})", t.id, status), e.message, data, "");
      continue;
    }
    const Geodetic g = frame.to_geodetic(s.position);
    const Vec3 sig = sigmas(s);
    data.push_back({"range_m", fmt::format("{}", e.range_m)});
    data.push_back({"alt_m", fmt::format("{}", g.alt_m)});
    data.push_back(
        {"velocity_mps", fmt::format("{},{},{}", s.velocity.x(), s.velocity.y(), s.velocity.z())});
    data.push_back({"position_sigma_m", fmt::format("{},{},{}", sig.x(), sig.y(), sig.z())});
    kml_placemark(out, fmt::format("target {}", t.id), e.message, data,
                  fmt::format("      <Point>\n        <altitudeMode>absolute</altitudeMode>\n"
                              "        <coordinates>{},{},{}</coordinates>\n      </Point>\n",
                              g.lon_deg, g.lat_deg, g.alt_m));
    if (const auto ell = horizontal_ellipse(s.position, s.covariance)) {
      kml_placemark(
          out, fmt::format("target {} 95% ellipse", t.id),
          fmt::format("semi-axes {:.3f} m x {:.3f} m, major axis azimuth {:.1f} deg",
                      ell->semi_major_m, ell->semi_minor_m, ell->azimuth_deg),
          {},
          fmt::format("      <Polygon>\n        <altitudeMode>absolute</altitudeMode>\n"
                      "        <outerBoundaryIs>\n          <LinearRing>\n"
                      "            <coordinates>{}</coordinates>\n          </LinearRing>\n"
                      "        </outerBoundaryIs>\n      </Polygon>\n",
                      kml_coordinates(frame, ell->ring)));
    }
    if (const auto pts = track_points(s, telemetry); !pts.empty()) {
      kml_placemark(out, fmt::format("target {} track", t.id), "", {}, kml_line(frame, pts));
    }
  }
  if (const auto pts = drone_points(telemetry); !pts.empty()) {
    kml_placemark(out, "drone path", "", {}, kml_line(frame, pts));
  }
  out += "  </Document>\n</kml>\n";
  return out;
}

std::string result_to_csv(const LocalizeResult& result) {
  std::string out =
      "id,status,method,frame,time_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,sigma_x_m,sigma_y_m,"
      "sigma_z_m,range_m,lat_deg,lon_deg,alt_m,message\n";
  std::optional<LocalFrame> frame;
  if (result.origin) frame.emplace(*result.origin);
  for (const TargetResult& t : result.targets) {
    const Estimate& e = t.estimate;
    const TargetState& s = e.state;
    out += fmt::format("{},{},{},{},{},", t.id, to_string(e.status), e.method, s.frame, s.time_s);
    if (e.ok()) {
      const Vec3& p = s.position;
      const Vec3& v = s.velocity;
      const Vec3 sig = sigmas(s);
      out += fmt::format("{},{},{},{},{},{},{},{},{},{},", p.x(), p.y(), p.z(), v.x(), v.y(),
                         v.z(), sig.x(), sig.y(), sig.z(), e.range_m);
      std::optional<Geodetic> g = t.geodetic;
      if (!g && frame) g = frame->to_geodetic(p);
      out += g ? fmt::format("{},{},{},", g->lat_deg, g->lon_deg, g->alt_m) : std::string(",,,");
    } else {
      out += ",,,,,,,,,,,,,";
    }
    out += csv_quote(e.message);
    out += '\n';
  }
  return out;
}

void write_result_geojson(const std::string& path, const LocalizeResult& result,
                          const Telemetry& telemetry) {
  write_file_atomic(path, result_to_geojson(result, telemetry));
}

void write_result_kml(const std::string& path, const LocalizeResult& result,
                      const Telemetry& telemetry) {
  write_file_atomic(path, result_to_kml(result, telemetry));
}

void write_result_csv(const std::string& path, const LocalizeResult& result) {
  write_file_atomic(path, result_to_csv(result));
}

}  // namespace flyloc::io
