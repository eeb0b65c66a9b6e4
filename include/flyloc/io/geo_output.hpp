#pragma once
/// The localization result for GIS tools and spreadsheets (docs/formats.md, "GeoJSON, KML and
/// CSV results"): GeoJSON (RFC 7946), KML 2.2 and a one-row-per-target CSV. Deterministic text,
/// built in memory; the write_* wrappers write it through write_file_atomic.
#include <string>

#include "flyloc/core/records.hpp"
#include "flyloc/core/result.hpp"

namespace flyloc::io {

/// Chi-square quantile for 2 degrees of freedom at 95 %: -2 ln(0.05). The horizontal
/// uncertainty ellipse is { p : (p - mu)^T C^-1 (p - mu) = kEllipseChi2 } with C the 2x2 east/north
/// block of the position covariance.
inline constexpr double kEllipseChi2 = 5.991464547107979;
/// Distinct vertices of the ellipse polygon (the ring repeats the first one to close).
inline constexpr int kEllipseVertices = 64;

/// The geodetic origin the geo formats use: result.origin, else telemetry.origin. Throws
/// InputError(`what`, 0, "", "needs a geodetic origin ...") when neither is set.
[[nodiscard]] Geodetic geo_origin(const LocalizeResult& result, const Telemetry& telemetry,
                                  const std::string& what);

/// RFC 7946 FeatureCollection (lon, lat, alt order; no "crs"). Per ok target: a Point at the
/// estimate, a Polygon of its horizontal 95 % ellipse (when the 2x2 covariance is positive
/// definite), a LineString of its constant-velocity track over the telemetry's time span; per
/// target that is not ok: a Feature with null geometry carrying status and message; and a
/// LineString of the drone's path (when telemetry has two or more samples).
/// Throws InputError when no geodetic origin is known (see geo_origin).
[[nodiscard]] std::string result_to_geojson(const LocalizeResult& result,
                                            const Telemetry& telemetry);

/// KML 2.2 Document with Placemarks for the same things (coordinates lon,lat,alt; text
/// XML-escaped). Throws InputError when no geodetic origin is known.
[[nodiscard]] std::string result_to_kml(const LocalizeResult& result, const Telemetry& telemetry);

/// One row per target, header
/// id,status,method,frame,time_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,sigma_x_m,sigma_y_m,sigma_z_m,
/// range_m,lat_deg,lon_deg,alt_m,message. State fields empty when the target is not ok, lat/lon/alt
/// empty also without an origin; message quoted ("" doubling) when it holds , " CR or LF.
[[nodiscard]] std::string result_to_csv(const LocalizeResult& result);

void write_result_geojson(const std::string& path, const LocalizeResult& result,
                          const Telemetry& telemetry);
void write_result_kml(const std::string& path, const LocalizeResult& result,
                      const Telemetry& telemetry);
void write_result_csv(const std::string& path, const LocalizeResult& result);

}  // namespace flyloc::io
