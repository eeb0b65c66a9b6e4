// One run frame by frame: pipeline/session.hpp. run() (run.cpp) is this session fed from the
// configuration, so every rule here is the batch's too.
#include "flyloc/pipeline/session.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <fmt/format.h>
#include <map>
#include <utility>

#include "flyloc/core/check.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/detection/appearance.hpp"
#include "flyloc/detection/detector.hpp"
#include "flyloc/pipeline/frames.hpp"
#include "flyloc/pipeline/telemetry_sync.hpp"
#include "flyloc/pipeline/wind.hpp"

namespace flyloc {

std::string SessionOptions::validate() const {
  if (max_window_frames < 1) return "max_window_frames must be at least 1";
  if (solve_every < 1) return "solve_every must be at least 1";
  if (max_waiting_frames < 1) return "max_waiting_frames must be at least 1";
  return {};
}

namespace {

// How a frame is posed.
enum class PoseKind {
  kByFrame,   // per_frame, sync frame: the sample of its frame number
  kPerFrameAtTime,  // pixels, per_frame, sync time: pose_at_time of the samples
  kStreams,   // streams; or detections, per_frame, sync time (the samples as streams)
};

PositionSample position_of(const CameraSample& c) { return {c.time_s, c.T_world_cam.t, 0, c.agl_m}; }
AttitudeSample attitude_of(const CameraSample& c) { return {c.time_s, Quat(c.T_world_cam.R).normalized(), 0}; }

// A pose per frame as streams (each sample both a position and an attitude), to interpolate.
TelemetryStreams as_streams(const Telemetry& t, const std::string& source) {
  TelemetryStreams s;
  s.origin = t.origin;
  s.position_source = s.attitude_source = source;
  for (const CameraSample& c : t.samples) {
    s.positions.push_back(position_of(c));
    s.attitudes.push_back(attitude_of(c));
  }
  return s;
}

// A frame pushed and not yet posed.
struct Waiting {
  FrameTime time;  // frame number and time (camera clock) with its frames-file line
  // Pixels: the caller's frame while it is posed at once, a copy while it waits.
  const Frame* borrowed = nullptr;
  std::optional<Frame> owned;
  std::vector<Detection> detections;

  [[nodiscard]] const Frame& frame() const { return owned ? *owned : *borrowed; }
};

}  // namespace

struct RunSession::State {
  RunConfig config;  // detections' contents and pixels.frames unused: they come by push
  SessionOptions options;
  PoseKind kind = PoseKind::kByFrame;
  bool pixels = false;
  Telemetry per_frame;       // kByFrame (wind-corrected baselines), kPerFrameAtTime
  TelemetryStreams streams;  // kStreams
  bool pushed_agl = false;   // a pose pushed after construction carried agl_m (the assumptions)
  std::optional<double> first_pose_time;  // baselines: the wind correction's t0
  bool closed = false;
  bool finished = false;
  std::deque<Waiting> waiting;
  std::optional<FrameTime> last_pushed;  // the last frame pushed (posed or waiting)

  Telemetry posed;                  // the pose of each frame posed, in order
  std::vector<Detection> detections;  // detections: every one pushed
  // Pixels.
  std::optional<tracking::Tracker> tracker;
  std::vector<Detection> raw;
  int full_frame_searches = 0;
  int since_full = 0;
  double last_full_time_s = -std::numeric_limits<double>::infinity();
  // Streaming.
  std::optional<StreamLocalizer> stream;
  std::optional<std::pair<int, double>> last_streamed;  // the last frame given to the stream, its time

  int frames_posed = 0;

  [[nodiscard]] std::string frames_source() const {
    return config.poses.fps ? "fps" : config.poses.frame_times_source;
  }

  // --- poses ---------------------------------------------------------------------------------

  void add_pose(CameraSample c) {
    if (config.poses.baselines && config.poses.wind_mps && *config.poses.wind_mps != 0) {
      // correct_baselines_for_wind, one sample at a time: t0 is the first sample's time.
      if (!first_pose_time) first_pose_time = c.time_s;
      const Vec3 u = config.poses.flight_direction.normalized();
      c.T_world_cam.t += *config.poses.wind_mps * (c.time_s - *first_pose_time) * u;
    }
    if (kind == PoseKind::kStreams) {
      streams.positions.push_back(position_of(c));
      streams.attitudes.push_back(attitude_of(c));
    } else {
      per_frame.samples.push_back(c);
    }
  }

  // The streams' count and order, checked once as sync_telemetry checks them before any frame
  // (pushed samples are checked as they come): when closed, or once each has 2 samples.
  bool seed_checked = false;

  // Whether the frame can be posed now (its pose, or its error from pose_of), or must wait.
  [[nodiscard]] bool can_pose(const Waiting& w) const {
    if (closed) return true;
    const double t = w.time.time_s - config.poses.time_offset_s;
    if (kind != PoseKind::kByFrame && !std::isfinite(t)) return true;  // never covered: its error now
    switch (kind) {
      case PoseKind::kByFrame:
        // Frames without a row wait until a later frame's row says there is none.
        return !per_frame.samples.empty() && per_frame.samples.back().frame >= w.time.frame;
      case PoseKind::kPerFrameAtTime:
        return !per_frame.samples.empty() && t <= per_frame.samples.back().time_s;  // before the first: its error
      case PoseKind::kStreams: {
        const auto& p = streams.positions;
        const auto& a = streams.attitudes;
        if (!p.empty() && t < p.front().time_s) return true;  // never covered: its error now
        if (!a.empty() && t < a.front().time_s) return true;
        return p.size() >= 2 && a.size() >= 2 && t <= p.back().time_s && t <= a.back().time_s;
      }
    }
    return false;
  }

  // The pose of a frame that can be posed, or its InputError (run()'s messages).
  [[nodiscard]] CameraSample pose_of(const Waiting& w) const {
    const int frame = w.time.frame;
    CameraSample pose;
    pose.frame = frame;
    switch (kind) {
      case PoseKind::kByFrame: {
        const CameraSample* s = per_frame.find(frame);
        if (!s) throw InputError("telemetry", 0, "frame", fmt::format("frame {} has no telemetry row", frame));
        pose = *s;
        break;
      }
      case PoseKind::kPerFrameAtTime: {
        const double t = w.time.time_s - config.poses.time_offset_s;  // camera minus telemetry clock
        const auto T = pose_at_time(per_frame, t);
        if (!T) {
          throw InputError("telemetry", 0, "time_s",
                           fmt::format("frame {} at t = {:.3f} s lies outside the telemetry's time span", frame, t));
        }
        pose.time_s = t;
        pose.T_world_cam = *T;
        pose.agl_m = agl_at_time(per_frame, t);
        break;
      }
      case PoseKind::kStreams:
        pose = sync_frame(streams, w.time, config.poses.time_offset_s);
        break;
    }
    return pose;
  }

  void check_pushed_time(double time_s, std::optional<double> last, const std::string& source, int line) const {
    if (!std::isfinite(time_s)) throw InputError(source, line, "time_s", "the time must be finite");
    if (last && !(time_s > *last)) {
      throw InputError(source, line, "time_s", fmt::format("time must increase: {} after {}", time_s, *last));
    }
  }

  // --- frames --------------------------------------------------------------------------------

  std::vector<StreamEstimate> pose_waiting() {
    std::vector<StreamEstimate> out;
    if (kind == PoseKind::kStreams && !seed_checked) {
      if (!closed && (streams.positions.size() < 2 || streams.attitudes.size() < 2)) return out;
      check_telemetry_streams(streams);
      seed_checked = true;
    }
    while (!waiting.empty() && can_pose(waiting.front())) {
      Waiting w = std::move(waiting.front());
      waiting.pop_front();
      auto e = pixels ? pose_pixels(w) : pose_detections(w);
      ++frames_posed;
      out.insert(out.end(), std::make_move_iterator(e.begin()), std::make_move_iterator(e.end()));
    }
    return out;
  }

  std::vector<StreamEstimate> push(Waiting w) {
    FLYLOC_CHECK(!finished, "a RunSession takes nothing after finish()");
    last_pushed = w.time;
    if (waiting.empty() && (kind != PoseKind::kStreams || seed_checked) && can_pose(w)) {
      // Posed at once (the batch's case): no copy of the frame.
      auto out = pixels ? pose_pixels(w) : pose_detections(w);
      ++frames_posed;
      return out;
    }
    if (waiting.size() >= static_cast<std::size_t>(options.max_waiting_frames)) {
      throw InputError(pixels ? config.pixels->source : config.detections_source, 0, "",
                       fmt::format("frame {}: {} frames wait for poses that have not come (at most {} are held)",
                                   w.time.frame, waiting.size(), options.max_waiting_frames));
    }
    if (w.borrowed) w.owned = *w.borrowed;
    w.borrowed = nullptr;
    waiting.push_back(std::move(w));
    return pose_waiting();
  }

  // One frame of pixels, posed: detected, tracked and, streaming, localized.
  std::vector<StreamEstimate> pose_pixels(const Waiting& w) {
    const Frame& f = w.frame();
    const CameraSample pose = pose_of(w);
    // The tracker needs frames and times that increase; a source or telemetry that does not
    // deliver them is an input error here, never the tracker's internal check.
    const bool by_frame = kind == PoseKind::kByFrame;
    if (!std::isfinite(pose.time_s)) {
      throw InputError("telemetry", 0, "time_s", fmt::format("frame {} has no finite time", pose.frame));
    }
    if (!posed.samples.empty()) {
      const CameraSample& prev = posed.samples.back();
      if (!(pose.frame > prev.frame) || !(pose.time_s > prev.time_s)) {
        throw InputError(by_frame ? "telemetry" : "frames", 0, by_frame ? "time_s" : "",
                         fmt::format("frame {} at t = {:.3f} s does not come after frame {} at t = {:.3f} s: "
                                     "frames and their times must increase",
                                     pose.frame, pose.time_s, prev.frame, prev.time_s));
      }
    }
    posed.samples.push_back(pose);

    const PixelConfig& px = *config.pixels;
    // The detectors read the pixels only; cv::Mat has no const view.
    const cv::Mat img(f.image.height, f.image.width, CV_8UC3, const_cast<std::uint8_t*>(f.image.data.data()));
    std::vector<detection::ScoredBox> boxes;
    const auto predictions = tracker->predict(pose.frame, pose.time_s);
    const bool have_confirmed =
        std::any_of(predictions.begin(), predictions.end(), [](const auto& p) { return p.confirmed; });
    // (The 1 ms: frame times, often stamped to the millisecond, that fall short of the period.)
    const bool due = since_full >= px.full_frame_every &&
                     pose.time_s - last_full_time_s >= px.full_frame_period_s - 1e-3;
    if (px.restrict_to_predictions && have_confirmed && !due) {
      std::vector<detection::SearchRegion> regions;
      for (const auto& p : predictions) {
        // Three box sizes around the prediction: room for its uncertainty and the image motion.
        const Box& b = p.box;
        regions.push_back({{b.left - b.width * 1.5, b.top - b.height * 0.5, b.width * 4, b.height * 2},
                           p.min_height, p.max_height});
      }
      boxes = px.detector->detect(img, pose.frame, regions);
      ++since_full;
    } else {
      boxes = px.detector->detect(img, pose.frame);
      ++full_frame_searches;
      since_full = 1;
      last_full_time_s = pose.time_s;
    }
    std::vector<tracking::Candidate> cands;
    for (const auto& b : boxes) {
      cands.push_back({b.box, b.score, detection::colour_histogram(img, b.box)});
      raw.push_back({pose.frame, -1, b.box, b.score, 0});
    }
    const std::vector<int> ids = tracker->update(pose.frame, pose.time_s, cands);
    if (!stream) return {};

    // Each confirmed track seen in this frame; one confirmed here brings its tentative frames.
    std::vector<Detection> seen;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (ids[i] > 0) seen.push_back({pose.frame, ids[i], boxes[i].box, boxes[i].score, 0});
    }
    std::vector<Detection> all;  // the confirmed tracks so far, when a new one needs its history
    for (const Detection& d : seen) {
      if (config.localize.target && *config.localize.target != d.id) continue;
      if (std::binary_search(streamed_ids.begin(), streamed_ids.end(), d.id)) continue;
      if (all.empty()) all = tracker->confirmed_detections();
      std::vector<Detection> earlier;
      for (const Detection& h : all) {
        if (h.id == d.id && h.frame < pose.frame) earlier.push_back(h);
      }
      stream->add_earlier(d.id, observations_for({*config.camera, posed, earlier, "tracks"}, d.id,
                                                 config.localize.pixel_sigma, config.localize.agl_m));
      streamed_ids.insert(std::upper_bound(streamed_ids.begin(), streamed_ids.end(), d.id), d.id);
    }
    Telemetry one;
    one.samples.push_back(pose);
    return stream_frame(one, seen, "tracks", pose.time_s);
  }
  std::vector<int> streamed_ids;  // targets given to the stream, ascending

  // One frame of detections, posed: kept and, streaming, localized.
  std::vector<StreamEstimate> pose_detections(const Waiting& w) {
    if (kind == PoseKind::kByFrame) {
      // Matched by frame number when localized (localize()'s lookup, its messages naming the
      // detection's line); every pose given is the record's.
      detections.insert(detections.end(), w.detections.begin(), w.detections.end());
      if (!stream) return {};
      return stream_frame(per_frame, w.detections, config.detections_source, std::nullopt);
    }
    posed.samples.push_back(pose_of(w));
    detections.insert(detections.end(), w.detections.begin(), w.detections.end());
    if (!stream) return {};
    Telemetry one;
    one.samples.push_back(posed.samples.back());
    return stream_frame(one, w.detections, config.detections_source, std::nullopt);
  }

  // A posed frame's observations (observations_for, with the poses in `telemetry`: one per id,
  // ascending; config.localize.target's only) to the stream, and its answers. `time_s`: the
  // frame's time, to push a frame without observations (pixels: a later track's tentative frames
  // may be in it); without it such a frame is not pushed.
  std::vector<StreamEstimate> stream_frame(const Telemetry& telemetry, std::span<const Detection> dets,
                                           const std::string& source, std::optional<double> time_s) {
    std::vector<int> ids;
    for (const Detection& d : dets) {
      if (!config.localize.target || *config.localize.target == d.id) ids.push_back(d.id);
    }
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    std::vector<TargetObservation> obs;
    for (const int id : ids) {
      for (Observation& o : observations_for({*config.camera, telemetry, dets, source}, id,
                                             config.localize.pixel_sigma, config.localize.agl_m)) {
        obs.push_back({id, std::move(o)});
      }
    }
    if (obs.empty() && !time_s) return {};
    const int frame = obs.empty() ? telemetry.samples.front().frame : obs.front().observation.frame;
    const double t = obs.empty() ? *time_s : obs.front().observation.time_s;
    // The readers give increasing times; poses built otherwise are input too (stream_localize's
    // messages).
    if (!std::isfinite(t)) {
      throw InputError("telemetry", 0, "time_s", fmt::format("frame {} has no finite time", frame));
    }
    if (last_streamed && !(t > last_streamed->second)) {
      throw InputError("telemetry", 0, "time_s",
                       fmt::format("frame {} at t = {} s does not come after frame {} at t = {} s: frames and "
                                   "their times must increase",
                                   frame, t, last_streamed->first, last_streamed->second));
    }
    last_streamed = {frame, t};
    return stream->push(frame, t, obs);
  }
};

RunSession::RunSession(const RunConfig& config, SessionOptions options) : s_(std::make_unique<State>()) {
  if (std::string bad = config.validate_session(); !bad.empty()) throw InputError("run configuration", 0, "", bad);
  if (std::string bad = options.validate(); !bad.empty()) {
    throw InputError("run configuration", 0, "", "session." + bad);
  }
  State& s = *s_;
  s.config = config;
  if (s.config.detections) s.config.detections->clear();  // they come by push
  s.options = options;
  s.pixels = config.pixels.has_value();
  const PoseConfig& p = config.poses;
  if (p.streams) {
    s.kind = PoseKind::kStreams;
    s.streams = *p.streams;
  } else if (p.sync == FrameSync::kFrame) {
    s.kind = PoseKind::kByFrame;
    s.per_frame = (p.baselines && p.wind_mps)
                      ? correct_baselines_for_wind(*p.per_frame, *p.wind_mps, p.flight_direction)
                      : *p.per_frame;
    if (!p.per_frame->samples.empty()) s.first_pose_time = p.per_frame->samples.front().time_s;
  } else if (s.pixels) {
    s.kind = PoseKind::kPerFrameAtTime;
    s.per_frame = *p.per_frame;
  } else {
    s.kind = PoseKind::kStreams;
    s.streams = as_streams(*p.per_frame, p.source);
  }
  s.posed.origin = s.kind == PoseKind::kStreams ? s.streams.origin : s.per_frame.origin;
  if (s.pixels) {
    s.tracker.emplace(config.pixels->tracker);
    s.since_full = config.pixels->full_frame_every;  // the first frame is searched whole
  }
  if (options.stream) {
    if (config.localize.at_frame) {
      throw InputError("run configuration", 0, "",
                       "localize.at_frame must be absent when streaming: every answer is at its own frame");
    }
    const StreamOptions so{.method = config.localize.method,
                           .estimate = config.localize.estimate,
                           .max_window_frames = options.max_window_frames,
                           .solve_every = options.solve_every};
    if (std::string bad = so.validate(); !bad.empty()) {
      throw InputError("run configuration", 0, "",
                       bad.rfind("estimate.", 0) == 0 ? "localize." + bad : "session." + bad);
    }
    s.stream.emplace(so);
  }
}

RunSession::~RunSession() = default;

std::vector<StreamEstimate> RunSession::push_pose(const CameraSample& pose) {
  State& s = *s_;
  FLYLOC_CHECK(!s.finished, "a RunSession takes nothing after finish()");
  FLYLOC_CHECK(!s.closed, "push_pose after close_poses()");
  const std::string& source = s.config.poses.streams ? s.streams.position_source : s.config.poses.source;
  std::optional<double> last;
  if (s.kind == PoseKind::kStreams) {
    if (!s.streams.positions.empty()) last = s.streams.positions.back().time_s;
    if (!s.streams.attitudes.empty()) last = std::max(last.value_or(-INFINITY), s.streams.attitudes.back().time_s);
  } else if (!s.per_frame.samples.empty()) {
    last = s.per_frame.samples.back().time_s;
  }
  s.check_pushed_time(pose.time_s, last, source, 0);
  const auto& given = s.per_frame.samples;
  if (s.kind == PoseKind::kByFrame && !given.empty() && !(pose.frame > given.back().frame)) {
    throw InputError(source, 0, "frame",
                     fmt::format("frame {} after frame {}: poses must come in frame order", pose.frame,
                                 given.back().frame));
  }
  if (!(pose.T_world_cam.t.allFinite() && pose.T_world_cam.R.allFinite())) {
    throw InputError(source, 0, "", fmt::format("the pose of frame {} is not finite", pose.frame));
  }
  s.pushed_agl = s.pushed_agl || pose.agl_m.has_value();
  s.add_pose(pose);
  return s.pose_waiting();
}

std::vector<StreamEstimate> RunSession::push_position(const PositionSample& position) {
  State& s = *s_;
  FLYLOC_CHECK(!s.finished, "a RunSession takes nothing after finish()");
  FLYLOC_CHECK(!s.closed, "push_position after close_poses()");
  FLYLOC_CHECK(s.config.poses.streams.has_value(), "push_position needs poses.streams");
  auto& v = s.streams.positions;
  s.check_pushed_time(position.time_s, v.empty() ? std::nullopt : std::optional(v.back().time_s),
                      s.streams.position_source, position.source_line);
  if (!position.p_world.allFinite()) {
    throw InputError(s.streams.position_source, position.source_line, "", "the position is not finite");
  }
  s.pushed_agl = s.pushed_agl || position.agl_m.has_value();
  v.push_back(position);
  return s.pose_waiting();
}

std::vector<StreamEstimate> RunSession::push_attitude(const AttitudeSample& attitude) {
  State& s = *s_;
  FLYLOC_CHECK(!s.finished, "a RunSession takes nothing after finish()");
  FLYLOC_CHECK(!s.closed, "push_attitude after close_poses()");
  FLYLOC_CHECK(s.config.poses.streams.has_value(), "push_attitude needs poses.streams");
  auto& v = s.streams.attitudes;
  s.check_pushed_time(attitude.time_s, v.empty() ? std::nullopt : std::optional(v.back().time_s),
                      s.streams.attitude_source, attitude.source_line);
  if (!(attitude.q_world_cam.coeffs().allFinite() && std::abs(attitude.q_world_cam.norm() - 1) < 1e-6)) {
    throw InputError(s.streams.attitude_source, attitude.source_line, "", "the attitude is not a unit quaternion");
  }
  v.push_back(attitude);
  return s.pose_waiting();
}

std::vector<StreamEstimate> RunSession::close_poses() {
  State& s = *s_;
  FLYLOC_CHECK(!s.finished, "a RunSession takes nothing after finish()");
  s.closed = true;
  return s.pose_waiting();
}

std::vector<StreamEstimate> RunSession::push_frame(const Frame& f) {
  State& s = *s_;
  FLYLOC_CHECK(s.pixels, "push_frame needs config.pixels");
  const CameraModel& camera = *s.config.camera;
  if (f.image.width != camera.width() || f.image.height != camera.height()) {
    throw InputError(fmt::format("frame {}", f.frame), 0, "",
                     fmt::format("the image is {}x{} but the camera file says {}x{}", f.image.width, f.image.height,
                                 camera.width(), camera.height()));
  }
  return s.push({{f.frame, f.time_s, 0}, &f, std::nullopt, {}});
}

std::vector<StreamEstimate> RunSession::push_detections(const FrameTime& time, std::span<const Detection> dets) {
  State& s = *s_;
  FLYLOC_CHECK(!s.pixels, "push_detections needs config.detections");
  for (const Detection& d : dets) FLYLOC_CHECK(d.frame == time.frame, "pushed detections must be of the frame pushed");
  if (s.last_pushed) {
    const FrameTime& prev = *s.last_pushed;
    const bool by_time = s.kind != PoseKind::kByFrame;
    if (!(time.frame > prev.frame) || (by_time && !(time.time_s > prev.time_s))) {
      if (by_time) {
        // sync_telemetry's message.
        throw InputError(s.frames_source(), time.source_line, time.frame > prev.frame ? "time_s" : "frame",
                         fmt::format("frames and their times must increase: frame {} at {} s after frame {} at {} s",
                                     time.frame, time.time_s, prev.frame, prev.time_s));
      }
      throw InputError(s.config.detections_source, dets.empty() ? 0 : dets.front().source_line, "frame",
                       fmt::format("frame {} after frame {}: frames must increase", time.frame, prev.frame));
    }
  }
  return s.push({time, nullptr, std::nullopt, std::vector<Detection>(dets.begin(), dets.end())});
}

RunRecord RunSession::finish() {
  State& s = *s_;
  FLYLOC_CHECK(!s.finished, "finish() once");
  (void)close_poses();
  s.finished = true;
  const RunConfig& c = s.config;
  RunRecord r;
  if (!s.pixels) {
    r.telemetry = s.kind == PoseKind::kByFrame ? std::move(s.per_frame) : std::move(s.posed);
    r.tracks = std::move(s.detections);
    r.result = localize({*c.camera, r.telemetry, r.tracks, c.detections_source}, c.localize);
  } else {
    r.telemetry = std::move(s.posed);
    std::sort(r.telemetry.samples.begin(), r.telemetry.samples.end(),
              [](const CameraSample& a, const CameraSample& b) { return a.frame < b.frame; });
    r.tracks = s.tracker->confirmed_detections();
    r.raw = std::move(s.raw);
    r.frames = static_cast<int>(r.telemetry.samples.size());
    r.full_frame_searches = s.full_frame_searches;
    LocalizeOptions lo = c.localize;
    if (c.longest_track_only && !lo.target) {
      std::map<int, int> hits;
      for (const auto& d : r.tracks) ++hits[d.id];
      int best = 0, most = -1;
      for (const auto& [id, n] : hits) {
        if (n > most) best = id, most = n;
      }
      if (most > 0) lo.target = best;
    }
    if (!r.tracks.empty()) {
      r.result = localize({*c.camera, r.telemetry, r.tracks, "tracks"}, lo);
    } else {
      r.result.origin = r.telemetry.origin;
    }
  }
  r.result.assumptions = assumptions_of(c, s.pushed_agl);  // the configuration's poses and the pushed
  return r;
}

const Telemetry& RunSession::poses() const {
  return (!s_->pixels && s_->kind == PoseKind::kByFrame) ? s_->per_frame : s_->posed;
}
int RunSession::frames_posed() const { return s_->frames_posed; }
int RunSession::frames_waiting() const { return static_cast<int>(s_->waiting.size()); }
const RunConfig& RunSession::config() const { return s_->config; }

}  // namespace flyloc
