#include "flyloc/pipeline/run.hpp"

#include <cmath>
#include <fmt/format.h>
#include <map>
#include <utility>

#include "flyloc/core/check.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/estimation/estimators.hpp"
#include "flyloc/pipeline/session.hpp"
#include "flyloc/pipeline/telemetry_sync.hpp"
#include "detection_times.hpp"

namespace flyloc {
namespace {

// Detections are interpolated at their frame times when the poses are streams, or a pose per
// frame asked to sync by time.
bool interpolates_detections(const RunConfig& c) {
  return c.detections && (c.poses.streams || c.poses.sync == FrameSync::kTime);
}

// batch: run()'s inputs are in the configuration (frames to read, frame times); a session takes
// them by push.
std::string validate_poses(const RunConfig& c, bool batch) {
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
    if (batch && !times_given) {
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

std::string validate_config(const RunConfig& c, bool batch) {
  if (!c.camera) return "camera must be set";
  if (c.detections.has_value() == c.pixels.has_value()) return "detections or pixels: give exactly one";
  if (auto bad = validate_poses(c, batch); !bad.empty()) return bad;
  if (const auto& pixels = c.pixels) {
    if (batch && !pixels->frames) return "pixels.frames must be set";
    if (!pixels->detector) return "pixels.detector must be set";
    if (pixels->full_frame_every < 1) return "pixels.full_frame_every must be at least 1";
    if (!(pixels->full_frame_period_s >= 0 && std::isfinite(pixels->full_frame_period_s))) {
      return "pixels.full_frame_period_s must be a number >= 0";
    }
    if (auto bad = pixels->tracker.validate(); !bad.empty()) return "pixels.tracker." + bad;
  } else if (c.longest_track_only) {
    return "longest_track_only picks the longest track tracked in pixels; detections are localized by their ids";
  }
  if (auto bad = c.localize.validate(); !bad.empty()) return "localize." + bad;
  return {};
}

}  // namespace

std::string RunConfig::validate() const { return validate_config(*this, true); }
std::string RunConfig::validate_session() const { return validate_config(*this, false); }

RunAssumptions assumptions_of(const RunConfig& c) { return assumptions_of(c, false); }

RunAssumptions assumptions_of(const RunConfig& c, bool poses_have_agl) {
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
  bool column = poses_have_agl;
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

std::vector<FrameTime> detail::detection_times(const RunConfig& c) {
  const PoseConfig& p = c.poses;
  std::map<int, std::pair<std::string, int>> needed;  // frame -> where it was asked for
  for (const Detection& d : *c.detections) needed.try_emplace(d.frame, c.detections_source, d.source_line);
  if (c.localize.at_frame) needed.try_emplace(*c.localize.at_frame, "", 0);  // no file: the at_frame field
  if (p.fps) {
    std::vector<int> frames;
    for (const auto& [frame, from] : needed) frames.push_back(frame);
    return frame_times_from_rate(frames, *p.fps, p.first_frame_time_s.value_or(0.0));
  }
  std::map<int, FrameTime> listed;
  for (const FrameTime& f : p.frame_times) listed.emplace(f.frame, f);
  std::vector<FrameTime> times;
  for (const auto& [frame, from] : needed) {
    const auto it = listed.find(frame);
    if (it == listed.end()) {
      throw InputError(from.first, from.second, from.second > 0 ? "frame" : from.first.empty() ? "at_frame" : "",
                       fmt::format("frame {} has no time in {}", frame, p.frame_times_source));
    }
    times.push_back(it->second);
  }
  return times;
}

namespace {

// Pushes the configuration's inputs into a session whose poses are all there (closed): the
// detections frame by frame (at their frame times when interpolated, with at_frame's frame), or
// every frame of the source. The frame times are looked up first, then the streams checked, then
// the frames posed in order: the order run() has always reported bad input in.
void push_inputs(RunSession& session, const RunConfig& c, const std::function<void(int, int)>& progress) {
  if (c.pixels) {
    (void)session.close_poses();
    FrameSource& frames = *c.pixels->frames;
    const int total = frames.count().value_or(0);
    while (auto f = frames.next()) {
      (void)session.push_frame(*f);
      if (progress) progress(session.frames_posed(), total);
    }
    return;
  }
  std::map<int, std::vector<Detection>> by_frame;
  for (const Detection& d : *c.detections) by_frame[d.frame].push_back(d);
  if (!interpolates_detections(c)) {
    (void)session.close_poses();
    for (const auto& [frame, dets] : by_frame) (void)session.push_detections({frame, 0, 0}, dets);
    return;
  }
  const std::vector<FrameTime> times = detail::detection_times(c);
  (void)session.close_poses();
  static const std::vector<Detection> kNone;
  for (const FrameTime& t : times) {
    const auto it = by_frame.find(t.frame);
    (void)session.push_detections(t, it == by_frame.end() ? kNone : it->second);
  }
}

}  // namespace

Telemetry detection_poses(const RunConfig& c) {
  if (const std::string bad = c.validate(); !bad.empty()) throw InputError("run configuration", 0, "", bad);
  FLYLOC_CHECK(c.detections.has_value(), "detection_poses needs detections");
  RunSession session(c, {.stream = false});
  push_inputs(session, c, {});
  return session.poses();
}

RunRecord run(const RunConfig& c, const std::function<void(int, int)>& progress) {
  if (const std::string bad = c.validate(); !bad.empty()) throw InputError("run configuration", 0, "", bad);
  RunSession session(c, {.stream = false});
  push_inputs(session, c, progress);
  return session.finish();
}

}  // namespace flyloc
