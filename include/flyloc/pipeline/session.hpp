#pragma once
/// One run frame by frame (docs/architecture.md, "The run"; issue 11): a RunConfig in, poses,
/// frames or detections pushed as they arrive, each push answering with the estimates that frame
/// produced, and finish() giving the run's record. run() is this session fed from the
/// configuration's inputs and finished, so the batch, `localize --stream` and the mission loop
/// share one path: the same pose matching, the same detector and tracker steps, the same
/// estimator. No file I/O, no printing.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "flyloc/pipeline/run.hpp"
#include "flyloc/pipeline/stream.hpp"

namespace flyloc {

/// How many frames a session holds while the poses do not yet cover them (about 2 s at 30 Hz,
/// 13 s at 5 Hz). A frame waits with its image, so the bound keeps a pose source that stalls from
/// growing memory without limit.
inline constexpr int kMaxWaitingFrames = 64;

struct SessionOptions {
  /// Answer at every frame (the StreamLocalizer's sliding-window re-solve of the batch
  /// estimator, docs/method.md, "Streaming"). false: the pushes only collect and finish()
  /// answers once (what run() does; no per-frame solves).
  bool stream = true;
  int max_window_frames = kStreamWindowFrames;  ///< StreamOptions::max_window_frames
  int solve_every = 1;                          ///< StreamOptions::solve_every
  /// Frames a session holds until the poses cover them; one more is an InputError.
  int max_waiting_frames = kMaxWaitingFrames;

  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// A run that takes its inputs one frame at a time.
///
/// Poses: the session starts with the configuration's (config.poses.per_frame or .streams, which
/// may be empty) and takes more with push_pose / push_position / push_attitude, in increasing
/// time (and frame) order. Frames and detections: pushed in increasing frame order. A frame waits,
/// at most max_waiting_frames of them in push order, until the poses determine its pose:
/// - matched by frame number (sync frame): a pose of its frame number, or one of a later frame
///   (then it has none);
/// - interpolated (sync time, or streams): a pose at or after its time in each stream (time =
///   the frame's time minus poses.time_offset_s); interpolated, never extrapolated.
/// After close_poses() (no more poses will come; finish() and run() close them) a frame is posed
/// at once or is an InputError. A frame the poses have passed without covering (a frame number
/// they skipped, a time before their start) is an InputError too, with run()'s message: the
/// session never drops a frame silently, so its record is the batch's.
///
/// Every push returns the estimates of the frames it posed (none while its frame waits), by frame
/// and then id: with options.stream each target observed in a posed frame is re-solved on its
/// window, so a line has no number before the data determine one (`insufficient` before the
/// method's fewest frames). From pixels the targets are the tracker's confirmed tracks: a track
/// confirmed at frame k brings its earlier (tentative) frames into its window, and answers from
/// k on. While a target's window holds all its frames its answer at its last frame is the batch
/// answer of finish() for it, bit for bit.
///
/// Errors: bad data throw InputError as run() does (a frame without a pose, outside the poses'
/// span, a box outside the image, times that do not increase); calling a push that the
/// configuration has no use for (push_frame without pixels, push_position without streams) or
/// any push after finish() is a programmer error (FLYLOC_CHECK).
class RunSession {
 public:
  /// Throws InputError("run configuration", 0, "", sentence) when config.validate_session() or
  /// options.validate() is not empty, or, with options.stream, when localize.at_frame or
  /// localize.estimate.frames is set (each answer is at its own frame, on its window). The
  /// camera and the detector (config.pixels->detector) must outlive the session; frames and
  /// detections come by push (config.pixels->frames and the contents of config.detections are
  /// run()'s, which pushes them).
  explicit RunSession(const RunConfig& config, SessionOptions options = {});
  ~RunSession();
  RunSession(const RunSession&) = delete;
  RunSession& operator=(const RunSession&) = delete;

  /// A camera pose: one per frame (poses.per_frame; its frame number matters with sync frame),
  /// or, with poses.streams, both a position and an attitude at its time.
  std::vector<StreamEstimate> push_pose(const CameraSample& pose);
  /// A sample of the position or the attitude stream (poses.streams only).
  std::vector<StreamEstimate> push_position(const PositionSample& position);
  std::vector<StreamEstimate> push_attitude(const AttitudeSample& attitude);
  /// No more poses: a waiting frame is posed now or is an InputError (run()'s message).
  std::vector<StreamEstimate> close_poses();

  /// One frame of pixels (config.pixels): detected and tracked when its pose is known, exactly as
  /// run() does (the whole frame every pixels.full_frame_every frames and full_frame_period_s,
  /// the tracker's predicted regions in between). Throws InputError at once for a size other than the camera's.
  std::vector<StreamEstimate> push_frame(const Frame& frame);
  /// The detections of one frame (config.detections; each one's frame must be time.frame; none is
  /// a frame posed but not observed, e.g. localize.at_frame's). time: the frame's capture time
  /// on the camera clock with its line in a frames file, for interpolated poses; ignored when
  /// poses are matched by frame number (the pose's time is the frame's).
  std::vector<StreamEstimate> push_detections(const FrameTime& time, std::span<const Detection> detections);

  /// Closes the poses and answers once over everything pushed: the record run() gives for the
  /// same inputs. The session takes nothing after it.
  [[nodiscard]] RunRecord finish();

  /// The poses of the frames posed so far, by frame (matched by frame number with detections:
  /// every pose given, as localize() looks frames up in them).
  [[nodiscard]] const Telemetry& poses() const;
  [[nodiscard]] int frames_posed() const;  ///< frames pushed and posed so far
  [[nodiscard]] int frames_waiting() const;
  [[nodiscard]] const RunConfig& config() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace flyloc
