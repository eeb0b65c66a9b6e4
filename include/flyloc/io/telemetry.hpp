#pragma once
/// Camera pose files (docs/formats.md): telemetry.csv (one pose per frame, ENU or WGS84 position,
/// quaternion or yaw/pitch/roll orientation), the paper-style baselines.csv, and telemetry at its
/// own rates: position and attitude streams (two files, or one file with gaps) and the frames
/// file that gives each frame's capture time.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "flyloc/core/records.hpp"
#include "flyloc/core/telemetry_streams.hpp"

namespace flyloc::io {

struct TelemetryReadOptions {
  /// Origin of the local ENU frame for lat/lon positions (default: the first row's position).
  /// With x/y/z positions it is only recorded in Telemetry::origin.
  std::optional<Geodetic> origin;
};

/// Reads telemetry.csv. Columns by name, any order, unknown ones ignored; the optional agl_m
/// (the camera's height above the ground below it, m) fills CameraSample::agl_m. Throws
/// InputError naming file, line and column for any malformed input (the list is in
/// docs/formats.md).
[[nodiscard]] Telemetry read_telemetry(const std::string& path,
                                       const TelemetryReadOptions& options = {});

/// telemetry.csv text: frame,time_s,x_m,y_m,z_m,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg (plus
/// lat_deg,lon_deg,alt_m when the origin is set, and agl_m when every sample has one), numbers
/// in shortest round-trip form.
[[nodiscard]] std::string telemetry_to_csv(const Telemetry& telemetry);
/// Writes telemetry_to_csv atomically (atomic_file.hpp).
void write_telemetry(const std::string& path, const Telemetry& telemetry);

/// Reads baselines.csv (frame,time_s,baseline_m: cumulative distance flown since the first
/// image; optional roll_deg: the camera's roll with the airframe). The camera looks north, level
/// (or rolled by roll_deg), and flies west (kLeft: position (-b, 0, 0)) or east (kRight:
/// (+b, 0, 0)).
[[nodiscard]] Telemetry read_baselines(const std::string& path, FlightSide direction);

/// baselines.csv text: baseline_m = length of the camera path from the first sample; roll_deg
/// (the camera roll, core/rotation.hpp) only when some sample's roll is not zero.
[[nodiscard]] std::string baselines_to_csv(const Telemetry& telemetry);
void write_baselines(const std::string& path, const Telemetry& telemetry);

// ---- Telemetry at its own rates (docs/formats.md, "Telemetry streams") ----------------------

/// What a stream file holds.
enum class StreamContent {
  kPosition,  ///< time_s + x_m,y_m,z_m or lat_deg,lon_deg,alt_m in every row (gps.csv), optional agl_m
  kAttitude,  ///< time_s + qw,qx,qy,qz or yaw_deg,pitch_deg,roll_deg in every row (attitude.csv)
  kBoth,      ///< both forms; a row may leave the position or the attitude fields empty (a gap)
};

/// Reads a stream file: time_s and the forms of `content` (which form wins when both are
/// present, and the lat/lon origin, as read_telemetry; a `frame` column and other columns are
/// ignored). A stream gets the rows that fill its fields; its times must increase strictly and
/// it needs at least 2 samples. Only with kBoth may a row leave a quantity's fields all empty,
/// and not both quantities. The sources in the result are `path`. Throws InputError naming
/// file, line and column (list in docs/formats.md).
[[nodiscard]] TelemetryStreams read_telemetry_streams(const std::string& path, StreamContent content,
                                                      const TelemetryReadOptions& options = {});
/// Positions from `position_path` (kPosition) and attitudes from `attitude_path` (kAttitude).
[[nodiscard]] TelemetryStreams read_telemetry_streams(const std::string& position_path,
                                                      const std::string& attitude_path,
                                                      const TelemetryReadOptions& options = {});

/// gps.csv text: time_s,x_m,y_m,z_m (plus lat_deg,lon_deg,alt_m when the origin is set, and
/// agl_m when every position has one).
[[nodiscard]] std::string position_stream_to_csv(const TelemetryStreams& streams);
/// attitude.csv text: time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg (qw >= 0).
[[nodiscard]] std::string attitude_stream_to_csv(const TelemetryStreams& streams);
/// Both streams in one file with gaps, rows by time (a position and an attitude at the same
/// time share a row): time_s,x_m,y_m,z_m,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg (+ lat/lon/alt).
[[nodiscard]] std::string telemetry_streams_to_csv(const TelemetryStreams& streams);

/// Reads a frames file: frame,time_s (the camera clock), frames and times strictly increasing.
[[nodiscard]] std::vector<FrameTime> read_frame_times(const std::string& path);
/// frames.csv text: frame,time_s.
[[nodiscard]] std::string frame_times_to_csv(std::span<const FrameTime> frames);

}  // namespace flyloc::io
