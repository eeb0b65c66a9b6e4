#include "flyloc/pipeline/stream.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <utility>

#include "flyloc/core/check.hpp"
#include "flyloc/core/error.hpp"

namespace flyloc {

std::string StreamOptions::validate() const {
  if (!estimate.frames.empty()) {
    return "estimate.frames must be empty: the stream solves each target on its window's frames";
  }
  if (estimate.reference) {
    return "estimate.reference must be absent: every answer is at the frame just pushed";
  }
  if (max_window_frames < min_frames(method)) {
    return fmt::format("max_window_frames must be at least {}, the fewest frames {} accepts", min_frames(method),
                       to_string(method));
  }
  if (solve_every < 1) return "solve_every must be at least 1";
  if (auto bad = estimate.validate(); !bad.empty()) return "estimate." + bad;
  return {};
}

StreamLocalizer::StreamLocalizer(StreamOptions options) : options_(std::move(options)) {
  FLYLOC_CHECK(options_.validate().empty(), "StreamLocalizer needs valid options (StreamOptions::validate)");
}

std::vector<StreamEstimate> StreamLocalizer::push(int frame, double time_s,
                                                  std::span<const TargetObservation> observations) {
  FLYLOC_CHECK(std::isfinite(time_s), "a pushed frame's time must be finite");
  FLYLOC_CHECK(!any_frame_ || (frame > last_frame_ && time_s > last_time_s_),
               "pushed frames and their times must increase");
  any_frame_ = true;
  last_frame_ = frame;
  last_time_s_ = time_s;
  for (std::size_t i = 0; i < observations.size(); ++i) {
    FLYLOC_CHECK(observations[i].observation.frame == frame && observations[i].observation.time_s == time_s,
                 "a pushed observation must be of the frame pushed");
    for (std::size_t k = 0; k < i; ++k) {
      FLYLOC_CHECK(observations[k].id != observations[i].id, "at most one observation per id in a frame");
    }
  }

  std::vector<StreamEstimate> out;
  for (const TargetObservation& to : observations) {
    Track& track = tracks_[to.id];
    ++track.seen;
    StreamEstimate se{frame, time_s, to.id, {}, 0};
    if (const auto bad = observation_problem(to.observation); !bad.empty()) {
      // Not kept: one bad frame would otherwise fail every answer while it is in the window.
      se.estimate.status = Status::kFailed;
      se.estimate.method = std::string(to_string(options_.method));
      se.estimate.message = fmt::format("invalid input at frame {}: {}", frame, bad);
      se.observations = static_cast<int>(track.window.size());
      out.push_back(std::move(se));
      continue;
    }
    track.window.push_back(to.observation);
    const auto excess = static_cast<std::ptrdiff_t>(track.window.size()) - options_.max_window_frames;
    if (excess > 0) track.window.erase(track.window.begin(), track.window.begin() + excess);
    if (track.seen % options_.solve_every != 0) continue;
    EstimateOptions est = options_.estimate;
    est.reference = reference_at(to.observation);
    se.estimate = estimate(options_.method, track.window, est);
    se.observations = static_cast<int>(track.window.size());
    out.push_back(std::move(se));
  }
  return out;
}

void StreamLocalizer::add_earlier(int id, std::span<const Observation> observations) {
  FLYLOC_CHECK(!tracks_.contains(id), "add_earlier is for a target not observed yet");
  if (observations.empty()) return;
  for (std::size_t i = 1; i < observations.size(); ++i) {
    FLYLOC_CHECK(observations[i].frame > observations[i - 1].frame &&
                     observations[i].time_s > observations[i - 1].time_s,
                 "earlier observations must be in increasing frame and time order");
  }
  FLYLOC_CHECK(std::isfinite(observations.back().time_s), "an earlier observation's time must be finite");
  FLYLOC_CHECK(!any_frame_ || (observations.back().frame <= last_frame_ && observations.back().time_s <= last_time_s_),
               "earlier observations must not pass the last frame pushed");
  Track& track = tracks_[id];
  for (const Observation& o : observations) {
    ++track.seen;
    if (observation_problem(o).empty()) track.window.push_back(o);
  }
  const auto excess = static_cast<std::ptrdiff_t>(track.window.size()) - options_.max_window_frames;
  if (excess > 0) track.window.erase(track.window.begin(), track.window.begin() + excess);
  if (!any_frame_) {
    // The next push must come after them.
    any_frame_ = true;
    last_frame_ = observations.back().frame;
    last_time_s_ = observations.back().time_s;
  }
}

std::vector<int> StreamLocalizer::targets() const {
  std::vector<int> ids;
  for (const auto& [id, track] : tracks_) ids.push_back(id);
  return ids;
}

std::span<const Observation> StreamLocalizer::window(int id) const {
  const auto it = tracks_.find(id);
  if (it == tracks_.end()) return {};
  return it->second.window;
}

StreamOptions StreamLocalizeOptions::stream() const {
  return {.method = localize.method,
          .estimate = localize.estimate,
          .max_window_frames = max_window_frames,
          .solve_every = solve_every};
}

std::string StreamLocalizeOptions::validate() const {
  if (auto bad = localize.validate(); !bad.empty()) return bad;
  if (localize.at_frame) return "at_frame must be absent: every answer of a stream is at its own frame";
  if (!localize.estimate.frames.empty()) {
    return "frames must be empty: the stream solves each target on its window's frames";
  }
  return stream().validate();
}

void stream_localize(const LocalizeInput& in, const StreamLocalizeOptions& options,
                     const std::function<void(const StreamEstimate&)>& emit) {
  if (const auto bad = options.validate(); !bad.empty()) throw InputError(bad);
  std::vector<int> ids;
  for (const auto& d : in.detections) ids.push_back(d.id);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  if (const auto& target = options.localize.target) {
    if (!std::binary_search(ids.begin(), ids.end(), *target)) {
      throw InputError("", 0, "target", fmt::format("no detections of target {}", *target));
    }
    ids = {*target};
  }
  // Every observation first (localize()'s own, with its input errors), then the frames in order.
  std::map<int, std::vector<TargetObservation>> frames;
  for (int id : ids) {
    for (Observation& o : observations_for(in, id, options.localize.pixel_sigma, options.localize.agl_m)) {
      const int frame = o.frame;
      frames[frame].push_back({id, std::move(o)});
    }
  }
  // The telemetry readers give increasing times; a Telemetry built otherwise is input too.
  const std::vector<TargetObservation>* previous = nullptr;
  for (const auto& [frame, obs] : frames) {
    const double t = obs.front().observation.time_s;
    if (!std::isfinite(t)) {
      throw InputError("telemetry", 0, "time_s", fmt::format("frame {} has no finite time", frame));
    }
    if (previous && !(t > previous->front().observation.time_s)) {
      throw InputError("telemetry", 0, "time_s",
                       fmt::format("frame {} at t = {} s does not come after frame {} at t = {} s: frames and "
                                   "their times must increase",
                                   frame, t, previous->front().observation.frame,
                                   previous->front().observation.time_s));
    }
    previous = &obs;
  }
  StreamLocalizer stream(options.stream());
  for (const auto& [frame, obs] : frames) {
    for (const StreamEstimate& e : stream.push(frame, obs.front().observation.time_s, obs)) emit(e);
  }
}

}  // namespace flyloc
