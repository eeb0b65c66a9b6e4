#pragma once
/// Localizing while the frames arrive (issue 11): each target is re-solved on a sliding window of
/// its most recent frames with the batch estimator, so the stream has exactly the batch's models,
/// cues, observability statuses and honesty (docs/method.md, "Streaming"). No file I/O, no
/// printing.
#include <functional>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "flyloc/estimation/estimators.hpp"
#include "flyloc/pipeline/localize.hpp"

namespace flyloc {

/// The default window: a target's 200 most recent frames (40 s at the paper's 5 Hz, 6.7 s at
/// 30 Hz). Longer than any stretch over which one constant-velocity motion is a fair model of a
/// person or a car, so the window rarely decides the answer (auto's manoeuvre windows answer from
/// a recent part of it when the motion changed); short enough that one solve stays within about
/// 2 ms (its cost grows about linearly with its frames: docs/method.md, "Streaming").
inline constexpr int kStreamWindowFrames = 200;

struct StreamOptions {
  Method method = Method::kAuto;
  /// The estimator's options, as for the batch. `frames` and `reference` must be empty: the
  /// window chooses the frames, and every answer is given at the frame just pushed.
  EstimateOptions estimate;
  /// A target's frames beyond its most recent max_window_frames leave its window (>= the
  /// method's min_frames).
  int max_window_frames = kStreamWindowFrames;
  /// A target is re-solved at every solve_every-th of its frames (its frame k when k is a
  /// multiple of solve_every); push() answers only for the targets it solved. 1: every frame.
  int solve_every = 1;

  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// One target's observation in a pushed frame.
struct TargetObservation {
  int id = -1;
  Observation observation;
};

/// Keeps each target's window and re-solves it as frames are pushed.
class StreamLocalizer {
 public:
  /// Requires options.validate() to be empty (checked: aborts otherwise; callers validate).
  explicit StreamLocalizer(StreamOptions options);

  /// Adds one frame's observations (at most one per id; each observation's frame and time are
  /// `frame` and `time_s`), then re-solves every target observed in it that is due
  /// (solve_every), in the order given. Frames and their times must increase from push to push;
  /// a frame may observe no target. Breaking these is a programmer error (checked: aborts), so a
  /// caller with external input validates it first (stream_localize does).
  /// An observation that observation_problem() rejects is not added to the window: its target's
  /// answer at this frame is `failed` with that problem, as estimate() would say.
  [[nodiscard]] std::vector<StreamEstimate> push(int frame, double time_s,
                                                 std::span<const TargetObservation> observations);

  /// Adds a target's observations from before its first push, oldest first, without solving:
  /// for a target known only later (a tracker confirms a track after a few frames, and its
  /// tentative frames are then the target's). The id must not have been observed yet; frames and
  /// times must increase and not pass the last frame pushed or added (checked: aborts). The next
  /// push must come after them. Observations that observation_problem() rejects are left out, as
  /// push() leaves them out; all count towards solve_every.
  void add_earlier(int id, std::span<const Observation> observations);

  /// Ids observed so far, ascending.
  [[nodiscard]] std::vector<int> targets() const;
  /// A target's window, oldest first (empty for an id never observed).
  [[nodiscard]] std::span<const Observation> window(int id) const;
  [[nodiscard]] const StreamOptions& options() const { return options_; }

 private:
  struct Track {
    std::vector<Observation> window;
    long long seen = 0;  // frames of this target pushed so far, accepted or not
  };
  StreamOptions options_;
  std::map<int, Track> tracks_;
  bool any_frame_ = false;
  int last_frame_ = 0;
  double last_time_s_ = 0;
};

/// The stream of a detections file: localize()'s configuration and a window.
struct StreamLocalizeOptions {
  /// method (auto by default, as StreamOptions), estimate, pixel_sigma, agl_m and target as for
  /// localize(); `at_frame` must be absent and `estimate.frames` empty (each answer is at its own
  /// frame, on its window).
  LocalizeOptions localize = [] {
    LocalizeOptions o;
    o.method = Method::kAuto;
    return o;
  }();
  int max_window_frames = kStreamWindowFrames;  ///< StreamOptions::max_window_frames
  int solve_every = 1;                          ///< StreamOptions::solve_every

  /// The localizer's options: localize.method and localize.estimate with the window.
  [[nodiscard]] StreamOptions stream() const;
  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// Replays detections + telemetry as a stream: the observations are those of localize()
/// (observations_for, every id or options.localize.target), pushed frame by frame in increasing
/// frame order; `emit` gets every StreamEstimate as push() returns it (by frame, then by id).
/// All input is checked before the first emit: throws InputError as localize() (a detection
/// whose frame has no telemetry, a box outside the image, no detections of `target`, invalid
/// options), so a caller that writes the estimates writes nothing partial. While a target's
/// window holds all its frames, its estimate at its last frame is localize()'s, bit for bit.
void stream_localize(const LocalizeInput& input, const StreamLocalizeOptions& options,
                     const std::function<void(const StreamEstimate&)>& emit);

}  // namespace flyloc
