#pragma once
// Python data <-> core's records. An input argument is a path (a str: read by io, errors name the
// file and line) or Python data (numpy arrays, dicts: checked here as io checks the file formats,
// errors name "<keyword>" as the source, the row counted from 1 as the line, and the column).
// docs/python.md, "Inputs", lists the shapes.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "flyloc/core/records.hpp"
#include "flyloc/core/telemetry_streams.hpp"
#include "flyloc/geometry/camera.hpp"

namespace flyloc::python {

namespace py = pybind11;

/// The name an input has in messages and in a result's sources: the path, or "<keyword>".
[[nodiscard]] std::string source_name(const py::object& arg, const std::string& keyword);
[[nodiscard]] bool is_path(const py::object& arg);

/// A camera file, or a dict {width, height, fx, fy, cx, cy[, distortion]}.
[[nodiscard]] CameraModel camera_arg(const py::object& arg, const std::string& keyword);
/// A telemetry file (read_telemetry with `origin`), or a dict {frame, time_s, position, one of
/// R_world_cam / quaternion / ypr_deg[, agl_m][, origin]}; `origin` overrides the dict's.
[[nodiscard]] Telemetry telemetry_arg(const py::object& arg, const std::string& keyword,
                                      const std::optional<Geodetic>& origin);
/// A MOT file, or an (N, 6), (N, 7) or (N, 10) array: frame, id, left, top, width, height[, conf[, x, y, z]].
[[nodiscard]] std::vector<Detection> detections_arg(const py::object& arg, const std::string& keyword);
/// A frames file, or an (N, 2) array: frame, time_s.
[[nodiscard]] std::vector<FrameTime> frame_times_arg(const py::object& arg, const std::string& keyword);
/// Position and attitude streams: each a stream file or an array, (N, 4) or (N, 5) time_s, x, y, z[, agl_m]
/// for positions; (N, 5) time_s, qw, qx, qy, qz or (N, 4) time_s, yaw_deg, pitch_deg, roll_deg for attitudes.
[[nodiscard]] TelemetryStreams streams_arg(const py::object& gps, const py::object& attitude,
                                           const std::optional<Geodetic>& origin);
/// (lat_deg, lon_deg, alt_m), range-checked; InputError(source, 0, keyword, ...) otherwise.
[[nodiscard]] std::optional<Geodetic> geodetic_arg(const py::object& arg, const std::string& source,
                                                   const std::string& keyword);

[[nodiscard]] py::dict camera_dict(const CameraModel& camera);
/// {frame, time_s, position, R_world_cam, ypr_deg[, agl_m], origin}: what telemetry_arg reads.
[[nodiscard]] py::dict telemetry_dict(const Telemetry& telemetry);
/// (N, 7): frame, id, left, top, width, height, conf.
[[nodiscard]] py::array_t<double> detections_array(std::span<const Detection> detections);
/// (N, 9): frame, id, time_s, x, y, z, vx, vy, vz.
[[nodiscard]] py::array_t<double> truth_array(std::span<const TruthRow> truth);
/// (N, 2): frame, time_s.
[[nodiscard]] py::array_t<double> frame_times_array(std::span<const FrameTime> frames);
/// A matrix as an (R, C) array.
[[nodiscard]] py::array_t<double> matrix_array(const Eigen::MatrixXd& m);

}  // namespace flyloc::python
