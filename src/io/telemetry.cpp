#include "flyloc/io/telemetry.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "flyloc/core/check.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/core/rotation.hpp"
#include "flyloc/geodesy/local_frame.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/csv.hpp"
#include "telemetry_columns.hpp"

namespace flyloc::io {
namespace {

using detail::find_all;
using detail::first_missing;
using detail::kLla;
using detail::kQuat;
using detail::kXyz;
using detail::kYpr;
using detail::read_vec3;
constexpr const char* kTelemetryNeeds =
    "telemetry needs frame, time_s; x_m,y_m,z_m or lat_deg,lon_deg,alt_m; qw,qx,qy,qz or "
    "yaw_deg,pitch_deg,roll_deg";
constexpr const char* kBaselinesNeeds = "baselines need frame, time_s, baseline_m";

// A per-frame row needs its whole pose: an empty field is most likely a file of streams.
template <std::size_t N>
void require_filled(const CsvFile& csv, const CsvRow& row, const std::array<std::size_t, N>& cols) {
  if (detail::count_empty(row, cols) == 0) return;
  throw InputError(csv.path(), row.line, csv.column_name(detail::first_empty(row, cols)),
                   "empty field: a per-frame telemetry row needs its frame, time and whole pose (a "
                   "file whose rows "
                   "leave the position or the attitude empty holds streams at their own rates, "
                   "read with frame times: docs/formats.md, \"Telemetry streams\")");
}

// Frames and times must increase strictly; `samples` holds the rows read so far.
void check_order(const CsvFile& csv, const CsvRow& row, const std::vector<CameraSample>& samples,
                 std::size_t frame_col, std::size_t time_col) {
  if (samples.size() < 2) return;
  const CameraSample& prev = samples[samples.size() - 2];
  const CameraSample& cur = samples.back();
  if (cur.frame == prev.frame) {
    throw InputError(csv.path(), row.line, csv.column_name(frame_col),
                     fmt::format("duplicate frame {}", cur.frame));
  }
  if (cur.frame < prev.frame) {
    throw InputError(csv.path(), row.line, csv.column_name(frame_col),
                     fmt::format("frames must increase: {} after {}", cur.frame, prev.frame));
  }
  if (!(cur.time_s > prev.time_s)) {
    throw InputError(csv.path(), row.line, csv.column_name(time_col),
                     fmt::format("time must increase: {} after {}", cur.time_s, prev.time_s));
  }
}

}  // namespace

Telemetry read_telemetry(const std::string& path, const TelemetryReadOptions& options) {
  const CsvFile csv = CsvFile::with_header(path);
  const std::size_t frame_col = csv.require("frame", kTelemetryNeeds);
  const std::size_t time_col = csv.require("time_s", kTelemetryNeeds);
  const auto xyz = find_all(csv, kXyz);
  const auto lla = find_all(csv, kLla);
  const auto quat = find_all(csv, kQuat);
  const auto ypr = find_all(csv, kYpr);
  const auto agl = csv.find(detail::kAgl);  // optional
  // These throw, naming the missing column.
  if (!xyz && !lla) (void)csv.require(first_missing(csv, kXyz, kLla), kTelemetryNeeds);
  if (!quat && !ypr) (void)csv.require(first_missing(csv, kQuat, kYpr), kTelemetryNeeds);

  Telemetry telemetry;
  telemetry.origin = options.origin;
  std::optional<LocalFrame> frame;  // for lat/lon positions, made at the origin
  for (const CsvRow& row : csv.rows()) {
    CameraSample s;
    require_filled(csv, row, std::array{frame_col, time_col});
    s.frame = csv.integer(row, frame_col);
    s.time_s = csv.number(row, time_col);
    if (xyz) {
      require_filled(csv, row, *xyz);
      s.T_world_cam.t = read_vec3(csv, row, *xyz);
    } else {
      require_filled(csv, row, *lla);
      const Geodetic g = detail::read_geodetic(csv, row, *lla);
      if (!telemetry.origin) telemetry.origin = g;
      if (!frame) frame.emplace(*telemetry.origin);
      s.T_world_cam.t = frame->to_enu(g);
    }
    if (quat) {
      require_filled(csv, row, *quat);
      s.T_world_cam.R = detail::read_quaternion(csv, row, *quat).toRotationMatrix();
    } else {
      require_filled(csv, row, *ypr);
      s.T_world_cam.R = detail::read_ypr(csv, row, *ypr);
    }
    if (agl) s.agl_m = detail::read_agl(csv, row, *agl);
    telemetry.samples.push_back(s);
    check_order(csv, row, telemetry.samples, frame_col, time_col);
  }
  return telemetry;
}

std::string telemetry_to_csv(const Telemetry& telemetry) {
  std::string out = "frame,time_s,x_m,y_m,z_m,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg";
  std::optional<LocalFrame> frame;
  if (telemetry.origin) {
    frame.emplace(*telemetry.origin);
    out += ",lat_deg,lon_deg,alt_m";
  }
  // agl_m only when every sample has it: a reader needs it in every row or in none.
  const bool agl = !telemetry.samples.empty() &&
                   std::all_of(telemetry.samples.begin(), telemetry.samples.end(),
                               [](const CameraSample& s) { return s.agl_m.has_value(); });
  if (agl) out += ",agl_m";
  out += '\n';
  for (const CameraSample& s : telemetry.samples) {
    // Adding +0.0 turns -0 (e.g. the first position of a flight to the west) into 0.
    const Vec3 p = s.T_world_cam.t.array() + 0.0;
    Quat q(s.T_world_cam.R);
    if (q.w() < 0) q.coeffs() = -q.coeffs();  // one sign for the same rotation: stable output
    q.coeffs().array() += 0.0;
    const YawPitchRoll a = ypr_from_R_world_cam(s.T_world_cam.R);
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}", s.frame, s.time_s, p.x(), p.y(),
                       p.z(), q.w(), q.x(), q.y(), q.z(), rad2deg(a.yaw_rad), rad2deg(a.pitch_rad),
                       rad2deg(a.roll_rad));
    if (frame) {
      const Geodetic g = frame->to_geodetic(p);
      out += fmt::format(",{},{},{}", g.lat_deg, g.lon_deg, g.alt_m);
    }
    if (agl) out += fmt::format(",{}", *s.agl_m + 0.0);
    out += '\n';
  }
  return out;
}

void write_telemetry(const std::string& path, const Telemetry& telemetry) {
  write_file_atomic(path, telemetry_to_csv(telemetry));
}

Telemetry read_baselines(const std::string& path, FlightSide direction) {
  const CsvFile csv = CsvFile::with_header(path);
  const std::size_t frame_col = csv.require("frame", kBaselinesNeeds);
  const std::size_t time_col = csv.require("time_s", kBaselinesNeeds);
  const std::size_t baseline_col = csv.require("baseline_m", kBaselinesNeeds);
  const std::optional<std::size_t> roll_col = csv.find("roll_deg");  // optional: level without it
  FLYLOC_CHECK(direction == FlightSide::kLeft || direction == FlightSide::kRight,
               "baselines are flown sideways, left or right");
  const double sign = direction == FlightSide::kLeft ? -1.0 : 1.0;
  Telemetry telemetry;
  double previous = -std::numeric_limits<double>::infinity();
  for (const CsvRow& row : csv.rows()) {
    CameraSample s;
    s.frame = csv.integer(row, frame_col);
    s.time_s = csv.number(row, time_col);
    const double b = csv.number(row, baseline_col);
    if (b < previous) {
      throw InputError(
          path, row.line, "baseline_m",
          fmt::format("a cumulative distance cannot decrease: {} after {}", b, previous));
    }
    previous = b;
    const double roll = roll_col ? csv.number(row, *roll_col) : 0.0;
    if (std::abs(roll) >= 90) {
      throw InputError(path, row.line, "roll_deg", fmt::format("a roll of {} deg is not a flight", roll));
    }
    // Looking north, flying along x; the camera rolls with the airframe when roll_deg is given.
    s.T_world_cam = {R_world_cam_from_ypr(0, 0, deg2rad(roll)), Vec3(sign * b, 0, 0)};
    telemetry.samples.push_back(s);
    check_order(csv, row, telemetry.samples, frame_col, time_col);
  }
  return telemetry;
}

std::string baselines_to_csv(const Telemetry& telemetry) {
  // The roll column only when the camera rolls: a level flight's file stays the paper's three.
  std::vector<double> roll;
  bool rolls = false;
  for (const CameraSample& s : telemetry.samples) {
    roll.push_back(rad2deg(ypr_from_R_world_cam(s.T_world_cam.R).roll_rad));
    rolls = rolls || std::abs(roll.back()) > 1e-9;
  }
  std::string out = rolls ? "frame,time_s,baseline_m,roll_deg\n" : "frame,time_s,baseline_m\n";
  double distance = 0;
  for (std::size_t i = 0; i < telemetry.samples.size(); ++i) {
    const CameraSample& s = telemetry.samples[i];
    if (i > 0) distance += (s.T_world_cam.t - telemetry.samples[i - 1].T_world_cam.t).norm();
    out += fmt::format("{},{},{}", s.frame, s.time_s, distance);
    out += rolls ? fmt::format(",{}\n", roll[i]) : "\n";
  }
  return out;
}

void write_baselines(const std::string& path, const Telemetry& telemetry) {
  write_file_atomic(path, baselines_to_csv(telemetry));
}

}  // namespace flyloc::io
