#pragma once
/// Camera pose files (docs/formats.md): telemetry.csv (one pose per frame, ENU or WGS84 position,
/// quaternion or yaw/pitch/roll orientation) and the paper-style baselines.csv.
#include <optional>
#include <string>

#include "flyloc/core/records.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::io {

struct TelemetryReadOptions {
  /// Origin of the local ENU frame for lat/lon positions (default: the first row's position).
  /// With x/y/z positions it is only recorded in Telemetry::origin.
  std::optional<Geodetic> origin;
};

/// Reads telemetry.csv. Columns by name, any order, unknown ones ignored. Throws InputError
/// naming file, line and column for any malformed input (the list is in docs/formats.md).
[[nodiscard]] Telemetry read_telemetry(const std::string& path,
                                       const TelemetryReadOptions& options = {});

/// telemetry.csv text: frame,time_s,x_m,y_m,z_m,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg (plus
/// lat_deg,lon_deg,alt_m when the origin is set), numbers in shortest round-trip form.
[[nodiscard]] std::string telemetry_to_csv(const Telemetry& telemetry);
/// Writes telemetry_to_csv atomically (atomic_file.hpp).
void write_telemetry(const std::string& path, const Telemetry& telemetry);

/// Reads baselines.csv (frame,time_s,baseline_m: cumulative distance flown since the first
/// image). The camera looks north, level, and flies west (kLeft: position (-b, 0, 0)) or east
/// (kRight: (+b, 0, 0)).
[[nodiscard]] Telemetry read_baselines(const std::string& path, sim::Side direction);

/// baselines.csv text: baseline_m = length of the camera path from the first sample.
[[nodiscard]] std::string baselines_to_csv(const Telemetry& telemetry);
void write_baselines(const std::string& path, const Telemetry& telemetry);

}  // namespace flyloc::io
