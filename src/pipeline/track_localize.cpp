#include "flyloc/pipeline/track_localize.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>

#include "flyloc/core/error.hpp"
#include "flyloc/detection/appearance.hpp"
#include "flyloc/detection/detector.hpp"

namespace flyloc {

std::string TrackLocalizeOptions::validate() const {
  if (auto bad = localize.validate(); !bad.empty()) return bad;
  if (auto bad = tracker.validate(); !bad.empty()) return "tracker: " + bad;
  if (full_frame_every < 1) return "full_frame_every must be at least 1";
  return {};
}

TrackLocalizeResult track_and_localize(FrameSource& frames, detection::Detector& detector,
                                       const CameraModel& camera, const Telemetry& telemetry,
                                       const TrackLocalizeOptions& opt,
                                       const std::function<void(int, int)>& progress) {
  if (const auto bad = opt.validate(); !bad.empty()) throw InputError(bad);
  TrackLocalizeResult out;
  out.telemetry.origin = telemetry.origin;
  tracking::Tracker tracker(opt.tracker);
  const int total = frames.count().value_or(0);
  int since_full = opt.full_frame_every;  // the first frame is searched whole
  while (auto f = frames.next()) {
    if (f->image.width != camera.width() || f->image.height != camera.height()) {
      throw InputError(fmt::format("frame {}", f->frame), 0, "",
                       fmt::format("the image is {}x{} but the camera file says {}x{}", f->image.width,
                                   f->image.height, camera.width(), camera.height()));
    }
    CameraSample pose;
    pose.frame = f->frame;
    if (opt.sync == FrameSync::kFrame) {
      const CameraSample* s = telemetry.find(f->frame);
      if (!s) throw InputError("telemetry", 0, "frame", fmt::format("frame {} has no telemetry row", f->frame));
      pose = *s;
    } else {
      const double t = f->time_s - opt.time_offset_s;  // camera minus telemetry clock
      const auto T = pose_at_time(telemetry, t);
      if (!T) {
        throw InputError("telemetry", 0, "time_s",
                         fmt::format("frame {} at t = {:.3f} s lies outside the telemetry's time span", f->frame, t));
      }
      pose.time_s = t;
      pose.T_world_cam = *T;
      pose.agl_m = agl_at_time(telemetry, t);
    }
    // The tracker needs frames and times that increase; a source or telemetry that does not
    // deliver them is an input error here, never the tracker's internal check.
    if (!std::isfinite(pose.time_s)) {
      throw InputError("telemetry", 0, "time_s", fmt::format("frame {} has no finite time", pose.frame));
    }
    if (!out.telemetry.samples.empty()) {
      const CameraSample& prev = out.telemetry.samples.back();
      if (!(pose.frame > prev.frame) || !(pose.time_s > prev.time_s)) {
        throw InputError(opt.sync == FrameSync::kFrame ? "telemetry" : "frames", 0,
                         opt.sync == FrameSync::kFrame ? "time_s" : "",
                         fmt::format("frame {} at t = {:.3f} s does not come after frame {} at t = {:.3f} s: "
                                     "frames and their times must increase",
                                     pose.frame, pose.time_s, prev.frame, prev.time_s));
      }
    }
    out.telemetry.samples.push_back(pose);

    const cv::Mat img(f->image.height, f->image.width, CV_8UC3, f->image.data.data());
    std::vector<detection::ScoredBox> boxes;
    const auto predictions = tracker.predict(pose.frame, pose.time_s);
    const bool have_confirmed =
        std::any_of(predictions.begin(), predictions.end(), [](const auto& p) { return p.confirmed; });
    if (opt.restrict_to_predictions && have_confirmed && since_full < opt.full_frame_every) {
      std::vector<detection::SearchRegion> regions;
      for (const auto& p : predictions) {
        // Three box sizes around the prediction: room for its uncertainty and the image motion.
        const Box& b = p.box;
        regions.push_back({{b.left - b.width * 1.5, b.top - b.height * 0.5, b.width * 4, b.height * 2},
                           p.min_height, p.max_height});
      }
      boxes = detector.detect(img, pose.frame, regions);
      ++since_full;
    } else {
      boxes = detector.detect(img, pose.frame);
      ++out.full_frame_searches;
      since_full = 1;
    }
    std::vector<tracking::Candidate> cands;
    for (const auto& b : boxes) {
      cands.push_back({b.box, b.score, detection::colour_histogram(img, b.box)});
      out.raw.push_back({pose.frame, -1, b.box, b.score, 0});
    }
    (void)tracker.update(pose.frame, pose.time_s, cands);
    ++out.frames;
    if (progress) progress(out.frames, total);
  }
  std::sort(out.telemetry.samples.begin(), out.telemetry.samples.end(),
            [](const CameraSample& a, const CameraSample& b) { return a.frame < b.frame; });
  out.tracks = tracker.confirmed_detections();

  LocalizeOptions lo = opt.localize;
  if (opt.longest_track_only && !lo.target) {
    std::map<int, int> hits;
    for (const auto& d : out.tracks) ++hits[d.id];
    int best = 0, most = -1;
    for (const auto& [id, n] : hits) {
      if (n > most) best = id, most = n;
    }
    if (most > 0) lo.target = best;
  }
  if (!out.tracks.empty()) {
    out.result = localize({camera, out.telemetry, out.tracks, "tracks"}, lo);
  } else {
    out.result.origin = telemetry.origin;
  }
  return out;
}

}  // namespace flyloc
