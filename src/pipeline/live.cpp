// A run on live poses: pipeline/live.hpp. The session does the matching; this loop only decides
// when a frame may be pushed (both streams past its time) and when to stop.
#include "flyloc/pipeline/live.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>

#include "flyloc/core/error.hpp"
#include "flyloc/pipeline/telemetry_sync.hpp"
#include "detection_times.hpp"

namespace flyloc {

std::string LiveRunOptions::validate() const {
  if (!(telemetry_timeout_s > 0 && std::isfinite(telemetry_timeout_s))) {
    return "telemetry_timeout_s must be a positive number of seconds";
  }
  if (!(max_lead_s > 0 && std::isfinite(max_lead_s))) return "max_lead_s must be a positive number of seconds";
  if (!(poll_s > 0 && poll_s <= 1)) return "poll_s must be in (0, 1] s";
  return session.validate();
}

namespace {

// The source's samples, pushed to the session once it exists, and what the loop knows of them.
class Feed {
 public:
  Feed(LivePoseSource& source, const LiveRunOptions& options) : source_(source), options_(options) {
    last_sample_at_ = source.now();
  }

  // Waits at most `timeout_s` for samples; false when the source has been silent for
  // telemetry_timeout_s.
  bool poll(double timeout_s) {
    PoseUpdate u = source_.poll(std::max(0.0, std::min(timeout_s, options_.poll_s)));
    if (!u.empty()) last_sample_at_ = source_.now();
    for (PositionSample& p : u.positions) {
      last_position_ = p.time_s;
      ++positions_;
      held_.positions.push_back(std::move(p));
    }
    for (AttitudeSample& a : u.attitudes) {
      last_attitude_ = a.time_s;
      ++attitudes_;
      held_.attitudes.push_back(std::move(a));
    }
    return source_.now() - last_sample_at_ < options_.telemetry_timeout_s;
  }
  // Everything held so far into the session, positions first (the session takes each stream in
  // its own order).
  void flush(RunSession& session, const std::function<void(const std::vector<StreamEstimate>&)>& emit) {
    for (const PositionSample& p : held_.positions) answer(session.push_position(p), emit);
    for (const AttitudeSample& a : held_.attitudes) answer(session.push_attitude(a), emit);
    held_ = {};
  }
  // Both streams reach telemetry time t.
  [[nodiscard]] bool covers(double t) const {
    return last_position_ && last_attitude_ && *last_position_ >= t && *last_attitude_ >= t;
  }
  [[nodiscard]] bool any_position() const { return positions_ > 0; }
  [[nodiscard]] int positions() const { return positions_; }
  [[nodiscard]] int attitudes() const { return attitudes_; }

  static void answer(const std::vector<StreamEstimate>& e,
                     const std::function<void(const std::vector<StreamEstimate>&)>& emit) {
    if (emit && !e.empty()) emit(e);
  }

 private:
  LivePoseSource& source_;
  const LiveRunOptions& options_;
  PoseUpdate held_;
  std::optional<double> last_position_, last_attitude_;
  double last_sample_at_ = 0;
  int positions_ = 0, attitudes_ = 0;
};

}  // namespace

RunRecord run_live(const RunConfig& config, LivePoseSource& poses, const LiveRunOptions& options,
                   const std::function<void(const std::vector<StreamEstimate>&)>& emit, LiveSummary* summary) {
  if (const std::string bad = options.validate(); !bad.empty()) throw InputError("live options", 0, "", bad);
  RunConfig c = config;
  c.poses.per_frame.reset();
  c.poses.streams = TelemetryStreams{};
  c.poses.sync = FrameSync::kTime;
  if (c.detections && c.poses.frame_times.empty() && !c.poses.fps) {
    throw InputError("run configuration", 0, "",
                     "poses.frame_times: live poses need each detection frame's time: give frame_times or fps");
  }
  if (const std::string bad = c.validate_session(); !bad.empty()) throw InputError("run configuration", 0, "", bad);
  const std::vector<FrameTime> times = c.detections ? detail::detection_times(c) : std::vector<FrameTime>{};

  // The first position gives the world origin; the session starts with it.
  Feed feed(poses, options);
  while (!feed.any_position()) {
    if (!feed.poll(options.poll_s)) {
      throw InputError(poses.name(), 0, "",
                       fmt::format("no position arrived within {:g} s", options.telemetry_timeout_s));
    }
  }
  c.poses.streams->origin = poses.origin();
  c.poses.streams->position_source = c.poses.streams->attitude_source = poses.name();
  c.poses.source = poses.name();
  RunSession session(c, options.session);
  feed.flush(session, emit);

  LiveSummary sum;
  const double offset = c.poses.time_offset_s;
  // Waits until both streams reach frame time t (camera clock); false when the telemetry stopped.
  const auto wait_for = [&](double t, int frame) {
    if (t - offset - poses.now() > options.max_lead_s) {
      throw InputError(c.pixels ? c.pixels->source : c.poses.frame_times_source, 0, "time_s",
                       fmt::format("frame {} at {:.3f} s is {:.1f} s ahead of {}'s clock ({:.3f} s now): not on "
                                   "its clock",
                                   frame, t, t - offset - poses.now(), poses.name(), poses.now()));
    }
    while (!feed.covers(t - offset)) {
      const bool alive = feed.poll(options.poll_s);
      feed.flush(session, emit);
      if (!alive) return false;
    }
    return true;
  };
  if (c.pixels) {
    while (auto f = c.pixels->frames->next()) {
      if (!wait_for(f->time_s, f->frame)) {
        sum.telemetry_stopped = true;
        break;
      }
      Feed::answer(session.push_frame(*f), emit);
      ++sum.frames_pushed;
    }
  } else {
    std::map<int, std::vector<Detection>> by_frame;
    for (const Detection& d : *config.detections) by_frame[d.frame].push_back(d);
    static const std::vector<Detection> kNone;
    for (std::size_t i = 0; i < times.size(); ++i) {
      const FrameTime& t = times[i];
      if (!wait_for(t.time_s, t.frame)) {
        sum.telemetry_stopped = true;
        sum.frames_left = static_cast<int>(times.size() - i);
        break;
      }
      const auto it = by_frame.find(t.frame);
      Feed::answer(session.push_detections(t, it == by_frame.end() ? kNone : it->second), emit);
      ++sum.frames_pushed;
    }
  }
  sum.positions = feed.positions();
  sum.attitudes = feed.attitudes();
  if (summary) *summary = sum;
  return session.finish();
}

}  // namespace flyloc
