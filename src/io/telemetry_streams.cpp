// Telemetry at its own rates: position and attitude streams, and the frames file
// (docs/formats.md, "Telemetry streams").
#include <fmt/format.h>

#include <algorithm>
#include <optional>
#include <vector>

#include "flyloc/core/error.hpp"
#include "flyloc/core/rotation.hpp"
#include "flyloc/geodesy/local_frame.hpp"
#include "flyloc/io/csv.hpp"
#include "flyloc/io/telemetry.hpp"
#include "telemetry_columns.hpp"

namespace flyloc::io {
namespace {

using detail::find_all;
using detail::first_missing;
using detail::kLla;
using detail::kQuat;
using detail::kXyz;
using detail::kYpr;

constexpr const char* kPositionNeeds =
    "a position stream needs time_s and x_m,y_m,z_m or lat_deg,lon_deg,alt_m";
constexpr const char* kAttitudeNeeds =
    "an attitude stream needs time_s and qw,qx,qy,qz or yaw_deg,pitch_deg,roll_deg";
constexpr const char* kBothNeeds =
    "telemetry streams need time_s; x_m,y_m,z_m or lat_deg,lon_deg,alt_m; qw,qx,qy,qz or "
    "yaw_deg,pitch_deg,roll_deg";
constexpr const char* kFramesNeeds = "a frames file needs frame, time_s";

template <std::size_t N>
std::vector<std::size_t> as_vector(const std::array<std::size_t, N>& a) {
  return {a.begin(), a.end()};
}

// Whether the row fills the group: true when every field is set, false when every field is
// empty and a gap is allowed; throws otherwise, naming the first empty column.
bool filled(const CsvFile& csv, const CsvRow& row, const std::vector<std::size_t>& cols,
            bool gap_allowed, const char* what) {
  std::size_t empty = 0, first = cols.size();
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (row.fields[cols[i]].empty()) {
      ++empty;
      if (first == cols.size()) first = i;
    }
  }
  if (empty == 0) return true;
  std::vector<std::string> names;
  for (const std::size_t c : cols) names.push_back(csv.column_name(c));
  const std::string group = fmt::format("{}", fmt::join(names, ","));
  if (empty == cols.size() && gap_allowed) return false;
  if (empty == cols.size()) {
    throw InputError(csv.path(), row.line, names[first],
                     fmt::format("empty field: every row of {} stream needs {} (rows with gaps "
                                 "belong in one file that holds both streams)",
                                 what, group));
  }
  throw InputError(csv.path(), row.line, names[first],
                   fmt::format("empty field: give all of {} or leave them all empty (a gap)", group));
}

template <typename Sample>
void check_increasing(const CsvFile& csv, const CsvRow& row, const std::vector<Sample>& s,
                      std::size_t time_col, const char* what) {
  if (s.size() < 2 || s.back().time_s > s[s.size() - 2].time_s) return;
  throw InputError(csv.path(), row.line, csv.column_name(time_col),
                   fmt::format("time must increase within the {} stream: {} after {} (line {})", what,
                               s.back().time_s, s[s.size() - 2].time_s, s[s.size() - 2].source_line));
}

template <typename Sample>
void check_count(const CsvFile& csv, const std::vector<Sample>& s, std::size_t time_col,
                 const char* what) {
  if (s.size() >= 2) return;
  throw InputError(csv.path(), 0, csv.column_name(time_col),
                   fmt::format("the {} stream has {} sample{}; interpolation needs at least 2", what,
                               s.size(), s.size() == 1 ? "" : "s"));
}

std::string number(double v) { return fmt::format("{}", v + 0.0); }  // +0.0: no "-0"

// agl_m is written only when every position has one: the reader needs it in all or none.
bool all_agl(const TelemetryStreams& streams) {
  return !streams.positions.empty() &&
         std::all_of(streams.positions.begin(), streams.positions.end(),
                     [](const PositionSample& p) { return p.agl_m.has_value(); });
}

std::string position_fields(const PositionSample& p, const std::optional<LocalFrame>& frame, bool agl) {
  std::string s = fmt::format("{},{},{}", number(p.p_world.x()), number(p.p_world.y()),
                              number(p.p_world.z()));
  if (frame) {
    const Geodetic g = frame->to_geodetic(p.p_world);
    s += fmt::format(",{},{},{}", g.lat_deg, g.lon_deg, g.alt_m);
  }
  if (agl) {
    s += ',';  // not "," + ...: gcc 12's false -Wrestrict / -Wstringop-overflow on it
    s += number(*p.agl_m);
  }
  return s;
}

std::string attitude_fields(const AttitudeSample& a) {
  Quat q = a.q_world_cam.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // one sign for the same rotation: stable output
  const YawPitchRoll y = ypr_from_R_world_cam(q.toRotationMatrix());
  return fmt::format("{},{},{},{},{},{},{}", number(q.w()), number(q.x()), number(q.y()),
                     number(q.z()), number(rad2deg(y.yaw_rad)), number(rad2deg(y.pitch_rad)),
                     number(rad2deg(y.roll_rad)));
}

}  // namespace

TelemetryStreams read_telemetry_streams(const std::string& path, StreamContent content,
                                        const TelemetryReadOptions& options) {
  const CsvFile csv = CsvFile::with_header(path);
  const bool want_position = content != StreamContent::kAttitude;
  const bool want_attitude = content != StreamContent::kPosition;
  const bool gaps = content == StreamContent::kBoth;
  const char* needs = gaps ? kBothNeeds : want_position ? kPositionNeeds : kAttitudeNeeds;
  const std::size_t time_col = csv.require("time_s", needs);
  const auto xyz = find_all(csv, kXyz);
  const auto lla = find_all(csv, kLla);
  const auto quat = find_all(csv, kQuat);
  const auto ypr = find_all(csv, kYpr);
  // These throw, naming the missing column.
  if (want_position && !xyz && !lla) (void)csv.require(first_missing(csv, kXyz, kLla), needs);
  if (want_attitude && !quat && !ypr) (void)csv.require(first_missing(csv, kQuat, kYpr), needs);
  // agl_m (optional) belongs to the position: given with it in every row, or left empty in a gap.
  std::optional<std::size_t> agl;
  std::vector<std::size_t> pos_cols, att_cols;
  if (want_position) {
    pos_cols = as_vector(xyz ? *xyz : *lla);
    agl = csv.find(detail::kAgl);
    if (agl) pos_cols.push_back(*agl);
  }
  if (want_attitude) att_cols = quat ? as_vector(*quat) : as_vector(*ypr);

  TelemetryStreams streams;
  streams.position_source = path;
  streams.attitude_source = path;
  streams.origin = options.origin;
  std::optional<LocalFrame> frame;  // for lat/lon positions, made at the origin
  for (const CsvRow& row : csv.rows()) {
    const double t = csv.number(row, time_col);
    bool any = false;
    if (want_position && filled(csv, row, pos_cols, gaps, "a position")) {
      any = true;
      PositionSample p{t, Vec3::Zero(), row.line, std::nullopt};
      if (xyz) {
        p.p_world = detail::read_vec3(csv, row, *xyz);
      } else {
        const Geodetic g = detail::read_geodetic(csv, row, *lla);
        if (!streams.origin) streams.origin = g;
        if (!frame) frame.emplace(*streams.origin);
        p.p_world = frame->to_enu(g);
      }
      if (agl) p.agl_m = detail::read_agl(csv, row, *agl);
      streams.positions.push_back(p);
      check_increasing(csv, row, streams.positions, time_col, "position");
    }
    if (want_attitude && filled(csv, row, att_cols, gaps, "an attitude")) {
      any = true;
      AttitudeSample a{t, Quat::Identity(), row.line};
      a.q_world_cam = quat ? detail::read_quaternion(csv, row, *quat)
                           : Quat(detail::read_ypr(csv, row, *ypr)).normalized();
      streams.attitudes.push_back(a);
      check_increasing(csv, row, streams.attitudes, time_col, "attitude");
    }
    if (!any) {
      throw InputError(path, row.line, csv.column_name(pos_cols.front()),
                       "the row has neither a position nor an attitude (fill one of them)");
    }
  }
  if (want_position) check_count(csv, streams.positions, time_col, "position");
  if (want_attitude) check_count(csv, streams.attitudes, time_col, "attitude");
  return streams;
}

TelemetryStreams read_telemetry_streams(const std::string& position_path,
                                        const std::string& attitude_path,
                                        const TelemetryReadOptions& options) {
  TelemetryStreams s = read_telemetry_streams(position_path, StreamContent::kPosition, options);
  TelemetryStreams a = read_telemetry_streams(attitude_path, StreamContent::kAttitude, options);
  s.attitudes = std::move(a.attitudes);
  s.attitude_source = attitude_path;
  return s;
}

std::string position_stream_to_csv(const TelemetryStreams& streams) {
  std::optional<LocalFrame> frame;
  if (streams.origin) frame.emplace(*streams.origin);
  const bool agl = all_agl(streams);
  std::string out = frame ? "time_s,x_m,y_m,z_m,lat_deg,lon_deg,alt_m" : "time_s,x_m,y_m,z_m";
  out += agl ? ",agl_m\n" : "\n";
  for (const PositionSample& p : streams.positions) {
    out += fmt::format("{},{}\n", p.time_s, position_fields(p, frame, agl));
  }
  return out;
}

std::string attitude_stream_to_csv(const TelemetryStreams& streams) {
  std::string out = "time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg\n";
  for (const AttitudeSample& a : streams.attitudes) {
    out += fmt::format("{},{}\n", a.time_s, attitude_fields(a));
  }
  return out;
}

std::string telemetry_streams_to_csv(const TelemetryStreams& streams) {
  std::optional<LocalFrame> frame;
  if (streams.origin) frame.emplace(*streams.origin);
  const bool agl = all_agl(streams);
  std::string out = "time_s,x_m,y_m,z_m";
  if (frame) out += ",lat_deg,lon_deg,alt_m";
  if (agl) out += ",agl_m";
  out += ",qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg\n";
  std::string no_position = frame ? ",,,,," : ",,";
  if (agl) no_position += ",";
  const std::string no_attitude = ",,,,,,";
  const auto& P = streams.positions;
  const auto& A = streams.attitudes;
  std::size_t i = 0, j = 0;
  while (i < P.size() || j < A.size()) {
    const bool take_p = i < P.size() && (j == A.size() || P[i].time_s <= A[j].time_s);
    const bool take_a = j < A.size() && (i == P.size() || A[j].time_s <= P[i].time_s);
    const double t = take_p ? P[i].time_s : A[j].time_s;
    out += fmt::format("{},{},{}\n", t, take_p ? position_fields(P[i], frame, agl) : no_position,
                       take_a ? attitude_fields(A[j]) : no_attitude);
    if (take_p) ++i;
    if (take_a) ++j;
  }
  return out;
}

std::vector<FrameTime> read_frame_times(const std::string& path) {
  const CsvFile csv = CsvFile::with_header(path);
  const std::size_t frame_col = csv.require("frame", kFramesNeeds);
  const std::size_t time_col = csv.require("time_s", kFramesNeeds);
  std::vector<FrameTime> frames;
  for (const CsvRow& row : csv.rows()) {
    const FrameTime f{csv.integer(row, frame_col), csv.number(row, time_col), row.line};
    if (!frames.empty()) {
      const FrameTime& prev = frames.back();
      if (f.frame == prev.frame) {
        throw InputError(path, row.line, csv.column_name(frame_col),
                         fmt::format("duplicate frame {}", f.frame));
      }
      if (f.frame < prev.frame) {
        throw InputError(path, row.line, csv.column_name(frame_col),
                         fmt::format("frames must increase: {} after {}", f.frame, prev.frame));
      }
      if (!(f.time_s > prev.time_s)) {
        throw InputError(path, row.line, csv.column_name(time_col),
                         fmt::format("time must increase: {} after {}", f.time_s, prev.time_s));
      }
    }
    frames.push_back(f);
  }
  return frames;
}

std::string frame_times_to_csv(std::span<const FrameTime> frames) {
  std::string out = "frame,time_s\n";
  for (const FrameTime& f : frames) out += fmt::format("{},{}\n", f.frame, f.time_s + 0.0);
  return out;
}

}  // namespace flyloc::io
