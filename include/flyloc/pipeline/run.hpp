#pragma once
/// One localization run as a library call (docs/architecture.md, "The run"): a run configuration
/// in (camera, pose source and sync, detections or frames with a detector, method and options), a
/// run record out (the estimates with the assumptions they rest on, the poses and detections
/// used). The CLI only maps its flags to a RunConfig and prints the record; no file I/O and no
/// printing here. Validation messages name RunConfig fields ("poses.fps must be positive"); the
/// CLI maps them to its flags.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "flyloc/core/frame.hpp"
#include "flyloc/core/records.hpp"
#include "flyloc/core/result.hpp"
#include "flyloc/core/telemetry_streams.hpp"
#include "flyloc/geometry/camera.hpp"
#include "flyloc/pipeline/localize.hpp"
#include "flyloc/pipeline/track_localize.hpp"

namespace flyloc::detection {
class Detector;
}

namespace flyloc {

/// Where the camera poses come from: exactly one of `per_frame` and `streams`.
struct PoseConfig {
  /// A pose per frame (telemetry rows, or calibrated baselines): matched to the frames by frame
  /// number (sync kFrame), or interpolated at the frame times (sync kTime).
  std::optional<Telemetry> per_frame;
  /// Position and attitude streams at their own rates, interpolated at the frame times (the
  /// detections': frame_times or fps; pixels: each frame's own time).
  std::optional<TelemetryStreams> streams;
  FrameSync sync = FrameSync::kFrame;  ///< per_frame only: streams are always matched by time
  double time_offset_s = 0;            ///< camera clock minus telemetry clock, s
  /// The detections' frame times on the camera clock, for interpolation (streams, or per_frame
  /// with sync kTime): a list, or a rate (time = first_frame_time_s + (frame - 1) / fps). Frames
  /// (pixels in) bring their own times.
  std::vector<FrameTime> frame_times;
  std::optional<double> fps;
  std::optional<double> first_frame_time_s;
  /// per_frame holds calibrated baselines flown in still air along `flight_direction`: a tail
  /// wind wind_mps stretches them by wind_mps (t - t0) (the paper's sec. 7.2).
  bool baselines = false;
  std::optional<double> wind_mps;
  Vec3 flight_direction = Vec3(-1, 0, 0);
  std::string source = "telemetry";             ///< names the poses in messages and the record
  /// What the pose source says of itself (a flight log: how the camera's attitude was made);
  /// kept in the record's assumptions.
  std::vector<std::string> notes;
  std::string frame_times_source = "frame times";
};

/// Detections from pixels: each frame detected, the boxes tracked, every confirmed track localized.
struct PixelConfig {
  FrameSource* frames = nullptr;              ///< not owned
  detection::Detector* detector = nullptr;    ///< not owned
  std::string detector_name;                  ///< for the record ("hog", "dnn", ...)
  tracking::TrackerOptions tracker;
  bool restrict_to_predictions = true;
  /// The whole frame is searched again (to find new targets) once both this many frames and this
  /// much frame time have passed since the last whole search: every 5 frames at the paper's 5 Hz,
  /// every 30 at 30 Hz (the latency for a new target stays ~1 s whatever the frame rate).
  int full_frame_every = 5;
  double full_frame_period_s = 1.0;  ///< 0: by frames only
  std::string source = "frames";              ///< the video or images, for the record
};

struct RunConfig {
  const CameraModel* camera = nullptr;  ///< not owned
  std::string camera_source = "camera";
  PoseConfig poses;
  /// Exactly one of: detections localized as they are, or pixels.
  std::optional<std::vector<Detection>> detections;
  std::string detections_source = "detections";
  std::optional<PixelConfig> pixels;
  LocalizeOptions localize;     ///< method, pixel sigma, cues, frames; `target` picks one id
  bool longest_track_only = false;  ///< pixels: localize only the longest confirmed track
  /// More inputs to list in the record's sources (e.g. a truth file the report reads).
  std::vector<RunSource> extra_sources;

  /// Empty when the configuration can run; else a sentence starting with the field's path
  /// ("poses.fps must be positive", "detections or pixels: give exactly one").
  [[nodiscard]] std::string validate() const;
  /// validate() for a RunSession (pipeline/session.hpp), which takes the inputs by push: the
  /// same checks but for pixels.frames and the frame times of interpolated detections, which
  /// the pushes bring.
  [[nodiscard]] std::string validate_session() const;
};

struct RunRecord {
  LocalizeResult result;            ///< the estimates, with result.assumptions set
  Telemetry telemetry;              ///< the pose used for each frame, by frame number
  /// The detections localized (ids = target ids): by frame, a frame's in the order given.
  std::vector<Detection> tracks;
  std::vector<Detection> raw;       ///< pixels: every detector output (id -1)
  int frames = 0;                   ///< pixels: frames processed
  int full_frame_searches = 0;      ///< pixels: frames searched whole
};

/// What the configuration assumes, as the record keeps it (run() fills result.assumptions with it).
[[nodiscard]] RunAssumptions assumptions_of(const RunConfig& config);
/// The same when poses also came from elsewhere (a RunSession's pushes): `poses_have_agl` says
/// whether any of them carried agl_m (the ground cue's "telemetry" column), besides config's.
[[nodiscard]] RunAssumptions assumptions_of(const RunConfig& config, bool poses_have_agl);

/// The pose of each frame the detections need (config.detections set), as run() matches them:
/// interpolated at the frame times, or a pose per frame (wind-corrected baselines). Throws
/// InputError as run() does.
[[nodiscard]] Telemetry detection_poses(const RunConfig& config);

/// Runs the configuration: a RunSession (pipeline/session.hpp) with every pose of the
/// configuration, fed its frames or detections in frame order and finished, so a run and a
/// session on the same inputs give the same record. Throws InputError for a configuration
/// validate() rejects (source "run configuration", the field in the message) and for bad data: a
/// frame without a pose, a frame time outside the telemetry, a box outside the image.
/// progress(done, total or 0) after each frame of pixels, if set.
[[nodiscard]] RunRecord run(const RunConfig& config, const std::function<void(int, int)>& progress = {});

}  // namespace flyloc
