// Telemetry streams interpolated to frame times: docs/method.md, "Telemetry streams".
#include "flyloc/pipeline/telemetry_sync.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "flyloc/core/check.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/pipeline/frames.hpp"

namespace flyloc {
namespace {

// The samples a and b around t (a.time_s <= t <= b.time_s) and the weight w of b; empty outside
// the span. At a sample's own time w is 0 or 1, so the sample comes back unchanged.
template <typename Sample>
struct Bracket {
  const Sample* a = nullptr;
  const Sample* b = nullptr;
  double w = 0;
};

template <typename Sample>
std::optional<Bracket<Sample>> bracket(std::span<const Sample> s, double t) {
  if (s.empty() || !(t >= s.front().time_s && t <= s.back().time_s)) return std::nullopt;
  const auto hi = std::lower_bound(s.begin(), s.end(), t,
                                   [](const Sample& x, double v) { return x.time_s < v; });
  if (hi == s.begin()) return Bracket<Sample>{&*hi, &*hi, 0.0};
  const auto lo = hi - 1;
  return Bracket<Sample>{&*lo, &*hi, (t - lo->time_s) / (hi->time_s - lo->time_s)};
}

template <typename Sample>
void check_stream(std::span<const Sample> s, const std::string& source, const char* what) {
  if (s.size() < 2) {
    throw InputError(source, 0, "time_s",
                     fmt::format("the {} stream has {} sample{}; interpolation needs at least 2",
                                 what, s.size(), s.size() == 1 ? "" : "s"));
  }
  for (std::size_t i = 1; i < s.size(); ++i) {
    if (!(s[i].time_s > s[i - 1].time_s)) {
      throw InputError(source, s[i].source_line, "time_s",
                       fmt::format("time must increase: {} after {}", s[i].time_s, s[i - 1].time_s));
    }
  }
}

template <typename Sample>
void check_span(std::span<const Sample> s, const FrameTime& f, double t, double offset,
                const std::string& source, const char* what) {
  if (t >= s.front().time_s && t <= s.back().time_s) return;
  const std::string when =
      offset == 0 ? fmt::format("time {:.3f} s", t)
                  : fmt::format("camera time {:.3f} s, telemetry time {:.3f} s (time offset {} s)",
                                f.time_s, t, offset);
  throw InputError(source, 0, "time_s",
                   fmt::format("frame {} at {} lies outside the {} stream's span {:.3f} to {:.3f} s; "
                               "poses are interpolated, never extrapolated",
                               f.frame, when, what, s.front().time_s, s.back().time_s));
}

// The height above the ground at t, linear between the neighbouring samples; empty outside the
// span or when either of them has none.
template <typename Sample>
std::optional<double> agl_at(std::span<const Sample> s, double t) {
  const auto k = bracket(s, t);
  if (!k || !k->a->agl_m || !k->b->agl_m) return std::nullopt;
  return (1 - k->w) * *k->a->agl_m + k->w * *k->b->agl_m;
}

}  // namespace

std::vector<FrameTime> frame_times_from_rate(std::span<const int> frames, double fps,
                                             double first_frame_time_s) {
  FLYLOC_CHECK(fps > 0 && std::isfinite(fps) && std::isfinite(first_frame_time_s),
               "frame_times_from_rate needs a positive, finite fps and a finite first time");
  std::vector<FrameTime> out;
  out.reserve(frames.size());
  for (const int f : frames) out.push_back({f, first_frame_time_s + (f - 1) / fps, 0});
  return out;
}

std::optional<Vec3> position_at_time(std::span<const PositionSample> positions, double t) {
  const auto k = bracket(positions, t);
  if (!k) return std::nullopt;
  return (1 - k->w) * k->a->p_world + k->w * k->b->p_world;
}

std::optional<Quat> attitude_at_time(std::span<const AttitudeSample> attitudes, double t) {
  const auto k = bracket(attitudes, t);
  if (!k) return std::nullopt;
  // Eigen's slerp takes the shorter arc (it flips b when the dot product is negative).
  return k->a->q_world_cam.slerp(k->w, k->b->q_world_cam).normalized();
}

std::optional<double> agl_at_time(const Telemetry& telemetry, double t) {
  return agl_at(std::span<const CameraSample>(telemetry.samples), t);
}

// frames.hpp: per-frame telemetry at any time in its span, by the same rules as the streams.
std::optional<Pose3> pose_at_time(const Telemetry& telemetry, double t) {
  const auto k = bracket(std::span<const CameraSample>(telemetry.samples), t);
  if (!k) return std::nullopt;
  const Pose3 &a = k->a->T_world_cam, &b = k->b->T_world_cam;
  Pose3 T;
  T.t = (1 - k->w) * a.t + k->w * b.t;
  T.R = Quat(a.R).slerp(k->w, Quat(b.R)).normalized().toRotationMatrix();
  return T;
}

void check_telemetry_streams(const TelemetryStreams& streams) {
  check_stream(std::span<const PositionSample>(streams.positions), streams.position_source, "position");
  check_stream(std::span<const AttitudeSample>(streams.attitudes), streams.attitude_source, "attitude");
}

CameraSample sync_frame(const TelemetryStreams& streams, const FrameTime& f, double time_offset_s) {
  const std::span<const PositionSample> pos(streams.positions);
  const std::span<const AttitudeSample> att(streams.attitudes);
  const double t = f.time_s - time_offset_s;
  check_span(pos, f, t, time_offset_s, streams.position_source, "position");
  check_span(att, f, t, time_offset_s, streams.attitude_source, "attitude");
  CameraSample s;
  s.frame = f.frame;
  s.time_s = t;
  s.T_world_cam.t = *position_at_time(pos, t);
  s.T_world_cam.R = attitude_at_time(att, t)->toRotationMatrix();
  s.agl_m = agl_at(pos, t);
  return s;
}

Telemetry sync_telemetry(const TelemetryStreams& streams, std::span<const FrameTime> frames,
                         double time_offset_s, const std::string& frames_source) {
  check_telemetry_streams(streams);
  if (!std::isfinite(time_offset_s)) {
    throw InputError(frames_source, 0, "", "the time offset must be finite");
  }
  Telemetry out;
  out.origin = streams.origin;
  out.samples.reserve(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const FrameTime& f = frames[i];
    if (i > 0 && !(f.frame > frames[i - 1].frame && f.time_s > frames[i - 1].time_s)) {
      throw InputError(frames_source, f.source_line, f.frame > frames[i - 1].frame ? "time_s" : "frame",
                       fmt::format("frames and their times must increase: frame {} at {} s after "
                                   "frame {} at {} s",
                                   f.frame, f.time_s, frames[i - 1].frame, frames[i - 1].time_s));
    }
    out.samples.push_back(sync_frame(streams, f, time_offset_s));
  }
  return out;
}

}  // namespace flyloc
