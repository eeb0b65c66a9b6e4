#pragma once
/// From pixels to positions: frames -> detector -> tracker -> one estimate per confirmed track.
/// No file I/O and no printing (frames come from a FrameSource; io/ opens videos and images).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "flyloc/pipeline/frames.hpp"
#include "flyloc/pipeline/localize.hpp"
#include "flyloc/tracking/tracker.hpp"

namespace flyloc::detection {
class Detector;
}

namespace flyloc {

enum class FrameSync {
  kFrame,  ///< a frame's telemetry row has the same frame number
  kTime,   ///< the pose at the frame's time - time_offset_s, interpolated (pose_at_time)
};

struct TrackLocalizeOptions {
  LocalizeOptions localize;  ///< method, pixel sigma, frames, ...; `target`: see below
  tracking::TrackerOptions tracker;
  FrameSync sync = FrameSync::kFrame;
  double time_offset_s = 0;  ///< camera clock minus telemetry clock: telemetry t = frame t - offset
  /// Search only the tracker's predicted regions at their expected sizes once a track is
  /// confirmed; the whole frame again, to find new targets, once `full_frame_every` frames and
  /// `full_frame_period_s` of frame time have passed since the last whole search.
  bool restrict_to_predictions = true;
  int full_frame_every = 5;
  double full_frame_period_s = 1.0;  ///< 0: by frames only
  /// Report only the longest track (--target auto). localize.target picks one id instead.
  bool longest_track_only = false;

  [[nodiscard]] std::string validate() const;
};

struct TrackLocalizeResult {
  LocalizeResult result;          ///< one per confirmed track (or the one picked)
  std::vector<Detection> raw;     ///< every detection, id -1 (what the detector returned)
  std::vector<Detection> tracks;  ///< confirmed tracks' detections, ids from 1
  Telemetry telemetry;            ///< the pose used for each frame, by frame number
  int frames = 0;                 ///< frames processed
  int full_frame_searches = 0;    ///< frames searched whole (the rest: predicted regions only)
};

/// Runs the whole chain. progress(done, total or 0) after each frame, if set. Throws InputError
/// for a frame without a pose ("frame N has no telemetry row" / outside the telemetry's time
/// span) or whose size differs from the camera file's.
[[nodiscard]] TrackLocalizeResult track_and_localize(
    FrameSource& frames, detection::Detector& detector, const CameraModel& camera,
    const Telemetry& telemetry, const TrackLocalizeOptions& options,
    const std::function<void(int, int)>& progress = {});

}  // namespace flyloc
