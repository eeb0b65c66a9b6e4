#pragma once
/// A run whose camera poses arrive live (docs/cli.md, "localize --mavlink"; issue 11): a
/// RunSession fed the samples of a LivePoseSource as they come, and the frames or detections of
/// the configuration at their times on the source's clock. No file I/O, no printing.
#include <functional>
#include <vector>

#include "flyloc/core/live_poses.hpp"
#include "flyloc/pipeline/run.hpp"
#include "flyloc/pipeline/session.hpp"

namespace flyloc {

struct LiveRunOptions {
  /// The run stops when no sample arrived for this long; none at all from the start is an
  /// InputError naming the source.
  double telemetry_timeout_s = 5.0;
  /// A frame time further ahead of the source's clock than this is not on its clock: InputError.
  double max_lead_s = 60.0;
  /// The longest single wait for samples, s (how late a frame can be pushed after it is covered).
  double poll_s = 0.02;
  SessionOptions session{};  ///< session.stream: answer at every frame (emit gets them)

  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// How a live run ended.
struct LiveSummary {
  int frames_pushed = 0;  ///< frames (or detection frames) given to the session
  int frames_left = 0;    ///< detections: frames not pushed because the telemetry stopped
  bool telemetry_stopped = false;  ///< ended by telemetry_timeout_s, not by the end of the frames
  int positions = 0, attitudes = 0;  ///< samples received
};

/// Runs `config` on the poses of `poses`. config.poses.streams is replaced by the source's
/// samples (its origin: the source's, once the first position arrived); the sync is by time
/// (frame time minus poses.time_offset_s on the source's clock). The frames come from
/// config.pixels->frames (each frame's time_s on the source's clock) or are the frames of
/// config.detections at their times (poses.frame_times, or poses.fps and first_frame_time_s). A
/// frame is pushed once both streams reach its time, so no frame waits in the session; when no
/// sample comes for telemetry_timeout_s the run ends with the frames pushed so far. Every wait is
/// bounded: by telemetry_timeout_s while the source is silent, by max_lead_s for a frame ahead
/// of the clock. Each push's estimates go to `emit` (with options.session.stream). Throws
/// InputError: no position from the source within telemetry_timeout_s, a frame before the
/// samples' start or too far ahead of the clock, a detection frame without a time, and run()'s
/// errors.
[[nodiscard]] RunRecord run_live(const RunConfig& config, LivePoseSource& poses, const LiveRunOptions& options,
                                 const std::function<void(const std::vector<StreamEstimate>&)>& emit = {},
                                 LiveSummary* summary = nullptr);

}  // namespace flyloc
