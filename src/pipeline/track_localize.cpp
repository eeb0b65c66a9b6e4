#include "flyloc/pipeline/track_localize.hpp"

#include <cmath>
#include <utility>

#include "flyloc/core/error.hpp"
#include "flyloc/pipeline/run.hpp"

namespace flyloc {

std::string TrackLocalizeOptions::validate() const {
  if (auto bad = localize.validate(); !bad.empty()) return bad;
  if (auto bad = tracker.validate(); !bad.empty()) return "tracker: " + bad;
  if (full_frame_every < 1) return "full_frame_every must be at least 1";
  if (!(full_frame_period_s >= 0 && std::isfinite(full_frame_period_s))) {
    return "full_frame_period_s must be a number >= 0";
  }
  return {};
}

// The pixels run of run() (pipeline/session.hpp), kept for its callers.
TrackLocalizeResult track_and_localize(FrameSource& frames, detection::Detector& detector,
                                       const CameraModel& camera, const Telemetry& telemetry,
                                       const TrackLocalizeOptions& opt,
                                       const std::function<void(int, int)>& progress) {
  if (const auto bad = opt.validate(); !bad.empty()) throw InputError(bad);
  RunConfig c;
  c.camera = &camera;
  c.poses.per_frame = telemetry;
  c.poses.sync = opt.sync;
  if (opt.sync == FrameSync::kTime) c.poses.time_offset_s = opt.time_offset_s;  // frame sync: no clock
  PixelConfig px;
  px.frames = &frames;
  px.detector = &detector;
  px.tracker = opt.tracker;
  px.restrict_to_predictions = opt.restrict_to_predictions;
  px.full_frame_every = opt.full_frame_every;
  px.full_frame_period_s = opt.full_frame_period_s;
  c.pixels = px;
  c.localize = opt.localize;
  c.longest_track_only = opt.longest_track_only;
  RunRecord r = run(c, progress);
  TrackLocalizeResult out;
  out.result = std::move(r.result);
  out.raw = std::move(r.raw);
  out.tracks = std::move(r.tracks);
  out.telemetry = std::move(r.telemetry);
  out.frames = r.frames;
  out.full_frame_searches = r.full_frame_searches;
  return out;
}

}  // namespace flyloc
