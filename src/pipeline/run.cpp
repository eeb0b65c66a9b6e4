#include "flyloc/pipeline/run.hpp"

#include <cmath>
#include <fmt/format.h>
#include <map>
#include <utility>

#include "flyloc/core/check.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/estimation/estimators.hpp"
#include "flyloc/pipeline/telemetry_sync.hpp"
#include "flyloc/pipeline/wind.hpp"

namespace flyloc {
namespace {

// Detections are interpolated at their frame times when the poses are streams, or a pose per
// frame asked to sync by time.
bool interpolates_detections(const RunConfig& c) {
  return c.detections && (c.poses.streams || c.poses.sync == FrameSync::kTime);
}

std::string validate_poses(const RunConfig& c) {
  const PoseConfig& p = c.poses;
  if (p.per_frame.has_value() == p.streams.has_value()) {
    return "poses: give exactly one of per_frame and streams";
  }
  if (p.streams && p.sync == FrameSync::kFrame && c.detections) {
    return "poses.sync must be time with streams: they are interpolated at the frame times";
  }
  if (!std::isfinite(p.time_offset_s)) return "poses.time_offset_s must be finite";
  if (p.per_frame && p.sync == FrameSync::kFrame && p.time_offset_s != 0) {
    return "poses.time_offset_s needs sync time (poses matched by frame number have no clock offset)";
  }
  if (p.fps && !(*p.fps > 0 && std::isfinite(*p.fps))) {
    return "poses.fps must be a positive number of frames per second";
  }
  if (p.first_frame_time_s && !std::isfinite(*p.first_frame_time_s)) return "poses.first_frame_time_s must be finite";
  if (p.fps && !p.frame_times.empty()) return "poses.fps: give either frame_times or fps, not both";
  if (p.first_frame_time_s && !p.fps) return "poses.first_frame_time_s goes with fps";
  const bool times_given = p.fps || !p.frame_times.empty();
  if (interpolates_detections(c)) {
    if (!times_given) {
      return "poses.frame_times: interpolating the poses needs each frame's time: give frame_times or fps";
    }
  } else if (times_given) {
    return c.pixels ? "poses.frame_times: frames bring their own times"
                    : "poses.frame_times: frame times are for interpolated poses: set sync time or give streams";
  }
  if (p.baselines) {
    if (!p.per_frame) return "poses.baselines: baselines are a pose per frame (per_frame)";
    if (p.sync == FrameSync::kTime) return "poses.sync: baselines are per frame; interpolating needs telemetry";
  }
  if (p.wind_mps) {
    if (!p.baselines) {
      return "poses.wind_mps corrects calibrated baselines for the wind; measured positions already include it";
    }
    if (!std::isfinite(*p.wind_mps)) return "poses.wind_mps must be finite";
    if (!(p.flight_direction.allFinite() && p.flight_direction.norm() > 0)) {
      return "poses.flight_direction must be a finite non-zero vector";
    }
  }
  return {};
}

}  // namespace

std::string RunConfig::validate() const {
  if (!camera) return "camera must be set";
  if (detections.has_value() == pixels.has_value()) return "detections or pixels: give exactly one";
  if (auto bad = validate_poses(*this); !bad.empty()) return bad;
  if (pixels) {
    if (!pixels->frames) return "pixels.frames must be set";
    if (!pixels->detector) return "pixels.detector must be set";
    if (pixels->full_frame_every < 1) return "pixels.full_frame_every must be at least 1";
    if (auto bad = pixels->tracker.validate(); !bad.empty()) return "pixels.tracker." + bad;
  } else if (longest_track_only) {
    return "longest_track_only picks the longest track tracked in pixels; detections are localized by their ids";
  }
  if (auto bad = localize.validate(); !bad.empty()) return "localize." + bad;
  return {};
}

RunAssumptions assumptions_of(const RunConfig& c) {
  RunAssumptions a;
  const LocalizeOptions& o = c.localize;
  const EstimateOptions& e = o.estimate;
  a.method = std::string(to_string(o.method));
  a.pixel_sigma_px = o.pixel_sigma;
  a.loss = std::string(to_string(e.loss));
  a.loss_scale = e.loss_scale;
  a.max_range_sigma_ratio = e.max_range_sigma_ratio;
  a.frames = e.frames;
  a.at_frame = o.at_frame;
  const Telemetry* per_frame = c.poses.per_frame ? &*c.poses.per_frame : nullptr;
  bool column = false;
  if (per_frame) {
    for (const CameraSample& s : per_frame->samples) column = column || s.agl_m.has_value();
  } else if (c.poses.streams) {
    for (const PositionSample& s : c.poses.streams->positions) column = column || s.agl_m.has_value();
  }
  if (takes_cues(o.method)) {
    a.ground = column ? "telemetry" : o.agl_m ? "constant" : "none";
    if (!column) a.agl_m = o.agl_m;
    a.ground_slope_sigma_rad = e.ground_slope_sigma_rad;
    a.size_prior_m = e.size_prior_m;
  }
  if (o.method == Method::kAuto) {
    a.speed_sigma_mps = e.speed_sigma_mps;
    a.velocity_change_sigma_mps = e.velocity_change_sigma_mps;
    a.manoeuvre_windows = e.manoeuvre_windows;
  }
  const bool by_time = c.poses.streams || c.poses.sync == FrameSync::kTime;
  a.pose_sync = by_time ? "time" : "frame";
  a.time_offset_s = c.poses.time_offset_s;
  a.wind_mps = c.poses.wind_mps;
  if (c.pixels) a.detector = c.pixels->detector_name;
  a.pose_notes = c.poses.notes;
  a.sources.push_back({"camera", c.camera_source});
  if (c.poses.streams) {
    a.sources.push_back({"positions", c.poses.streams->position_source});
    a.sources.push_back({"attitudes", c.poses.streams->attitude_source});
  } else {
    a.sources.push_back({c.poses.baselines ? "baselines" : "telemetry", c.poses.source});
  }
  if (!c.poses.frame_times.empty()) a.sources.push_back({"frame_times", c.poses.frame_times_source});
  if (c.detections) a.sources.push_back({"detections", c.detections_source});
  if (c.pixels) a.sources.push_back({"frames", c.pixels->source});
  for (const RunSource& s : c.extra_sources) a.sources.push_back(s);
  return a;
}

namespace {

// A pose per frame as streams (each sample both a position and an attitude), to interpolate.
TelemetryStreams as_streams(const Telemetry& t, const std::string& source) {
  TelemetryStreams s;
  s.origin = t.origin;
  s.position_source = s.attitude_source = source;
  for (const CameraSample& c : t.samples) {
    s.positions.push_back({c.time_s, c.T_world_cam.t, 0, c.agl_m});
    s.attitudes.push_back({c.time_s, Quat(c.T_world_cam.R).normalized(), 0});
  }
  return s;
}

// The poses interpolated at the times of the frames that have detections (and at_frame).
Telemetry interpolated_poses(const RunConfig& c) {
  const PoseConfig& p = c.poses;
  std::map<int, std::pair<std::string, int>> needed;  // frame -> where it was asked for
  for (const Detection& d : *c.detections) needed.try_emplace(d.frame, c.detections_source, d.source_line);
  if (c.localize.at_frame) needed.try_emplace(*c.localize.at_frame, "at_frame", 0);
  std::vector<FrameTime> times;
  if (p.fps) {
    std::vector<int> frames;
    for (const auto& [frame, from] : needed) frames.push_back(frame);
    times = frame_times_from_rate(frames, *p.fps, p.first_frame_time_s.value_or(0.0));
  } else {
    std::map<int, FrameTime> listed;
    for (const FrameTime& f : p.frame_times) listed.emplace(f.frame, f);
    for (const auto& [frame, from] : needed) {
      const auto it = listed.find(frame);
      if (it == listed.end()) {
        throw InputError(from.first, from.second, from.second > 0 ? "frame" : "",
                         fmt::format("frame {} has no time in {}", frame, p.frame_times_source));
      }
      times.push_back(it->second);
    }
  }
  const TelemetryStreams streams = p.streams ? *p.streams : as_streams(*p.per_frame, p.source);
  return sync_telemetry(streams, times, p.time_offset_s, p.fps ? "fps" : p.frame_times_source);
}

// The pose per frame, wind-corrected when it holds still-air baselines.
Telemetry per_frame_poses(const PoseConfig& p) {
  if (!p.baselines || !p.wind_mps) return *p.per_frame;
  return correct_baselines_for_wind(*p.per_frame, *p.wind_mps, p.flight_direction);
}

}  // namespace

Telemetry detection_poses(const RunConfig& c) {
  if (const std::string bad = c.validate(); !bad.empty()) throw InputError("run configuration", 0, "", bad);
  FLYLOC_CHECK(c.detections.has_value(), "detection_poses needs detections");
  return interpolates_detections(c) ? interpolated_poses(c) : per_frame_poses(c.poses);
}

RunRecord run(const RunConfig& c, const std::function<void(int, int)>& progress) {
  if (const std::string bad = c.validate(); !bad.empty()) throw InputError("run configuration", 0, "", bad);
  RunRecord r;
  if (c.detections) {
    r.telemetry = detection_poses(c);
    r.tracks = *c.detections;
    r.result = localize({*c.camera, r.telemetry, r.tracks, c.detections_source}, c.localize);
  } else {
    TrackLocalizeOptions to;
    to.localize = c.localize;
    to.tracker = c.pixels->tracker;
    to.sync = c.poses.streams ? FrameSync::kTime : c.poses.sync;  // frames bring their own times
    to.time_offset_s = c.poses.time_offset_s;
    to.restrict_to_predictions = c.pixels->restrict_to_predictions;
    to.full_frame_every = c.pixels->full_frame_every;
    to.longest_track_only = c.longest_track_only;
    const Telemetry poses = c.poses.streams ? streams_as_samples(*c.poses.streams) : per_frame_poses(c.poses);
    TrackLocalizeResult t = track_and_localize(*c.pixels->frames, *c.pixels->detector, *c.camera, poses, to, progress);
    r.result = std::move(t.result);
    r.telemetry = std::move(t.telemetry);
    r.tracks = std::move(t.tracks);
    r.raw = std::move(t.raw);
    r.frames = t.frames;
    r.full_frame_searches = t.full_frame_searches;
  }
  r.result.assumptions = assumptions_of(c);
  return r;
}

}  // namespace flyloc
