#pragma once
/// Multi-target tracker in image space: associates one frame's detections after another into
/// tracks (one identity per target), coasts through missed frames and rejects false positives.
/// Model, gate, cost and track life cycle: docs/tracking.md.
#include <span>
#include <string>
#include <vector>

#include "flyloc/core/records.hpp"
#include "flyloc/core/types.hpp"

namespace flyloc::tracking {

namespace detail {
struct TrackState;  // src/tracking/tracker.cpp
}  // namespace detail

/// One detection in one frame.
struct Candidate {
  Box box;  ///< pixels; a box with a non-positive or non-finite size is never associated
  double score = 1;
  std::vector<float> appearance;  ///< optional L1-normalized colour histogram (may be empty)
};

struct TrackerOptions {
  // Motion model: constant velocity on (cx, cy, log h) with piecewise-constant white
  // acceleration of these standard deviations.
  double accel_sigma_px_s2 = 300;       ///< image acceleration of the box centre
  double log_height_accel_sigma_s2 = 0.5;  ///< acceleration of log(height), 1/s^2
  // Measurement noise: centre sigma = hypot(center_sigma_px, center_sigma_per_height * h).
  double center_sigma_px = 3;
  double center_sigma_per_height = 0.01;
  double log_height_sigma = 0.04;  ///< sigma of log(height), i.e. relative height noise
  // A new track's velocity prior (zero mean).
  double initial_velocity_sigma_px_s = 500;
  double initial_log_height_rate_sigma_s = 0.5;  ///< 1/s
  double aspect_smoothing = 0.3;  ///< weight of a new width/height ratio, in (0, 1]
  double appearance_rate = 0.1;   ///< running average: weight max(1/n, rate) of the n-th histogram
  // Gate: all must hold for a pair to be feasible.
  double gate_probability = 0.999;  ///< chi-square (3 dof) gate on the Mahalanobis distance
  double min_iou = 0;              ///< 0: IoU is a cost only, not a gate
  double max_appearance_distance = 0.5;  ///< Bhattacharyya; checked when both have a histogram
  // Cost: weighted mean of d^2/gate, 1 - IoU and the Bhattacharyya distance (those available).
  double weight_mahalanobis = 1;
  double weight_iou = 0.5;
  double weight_appearance = 1;
  // Life cycle.
  int min_hits = 3;        ///< associations that confirm a tentative track...
  int confirm_window = 5;  ///< ...within this many frames from its first (>= min_hits)
  int max_misses = 5;      ///< a track is deleted when it misses more consecutive frames
  double min_start_score = 0;  ///< candidates scoring below never start a track

  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// A live track's expected box at a frame, for region-restricted detection.
struct Prediction {
  int id = 0;              ///< the track id; 0 while tentative
  bool confirmed = false;
  Box box;                 ///< predicted centre and height, smoothed aspect ratio
  Mat2 center_covariance_px2 = Mat2::Identity();  ///< innovation covariance of a detection's centre
  double min_height = 0, max_height = 0;  ///< heights a detection may have and pass the gate
};

/// Per-track summary of a confirmed track.
struct TrackSummary {
  int id = 0;
  int first_frame = 0, last_frame = 0;  ///< first and last associated frame
  int hits = 0;                         ///< associated frames
  int misses = 0;                       ///< frames in [first_frame, last_frame] without one
  bool alive = false;                   ///< not deleted yet
};

class Tracker {
 public:
  /// Precondition (FLYLOC_CHECK): options.validate() is empty.
  explicit Tracker(const TrackerOptions& options = {});
  ~Tracker();
  Tracker(const Tracker&);
  Tracker(Tracker&&) noexcept;
  Tracker& operator=(const Tracker&);
  Tracker& operator=(Tracker&&) noexcept;

  /// Feeds one frame's candidates. Returns a track id per candidate, in input order: the
  /// confirmed track it was associated with, or 0 (not associated, or its track is tentative).
  /// Frames not fed count as missed for every track. Precondition (FLYLOC_CHECK): frame and
  /// time_s strictly increase from call to call.
  std::vector<int> update(int frame, double time_s, std::span<const Candidate> candidates);

  /// Predicted boxes of the live tracks (tentative included) for a later frame, without changing
  /// the tracker; tracks that would be deleted by that frame are left out. Sorted: confirmed by
  /// id, then tentative. Precondition (FLYLOC_CHECK): frame and time_s not before the last update.
  [[nodiscard]] std::vector<Prediction> predict(int frame, double time_s) const;

  /// All confirmed tracks so far (live and deleted) as MOT detections: the measured boxes and
  /// scores of every associated frame, tentative phase included. Ids >= 1, consecutive from 1 in
  /// order of confirmation; sorted by frame, then id.
  [[nodiscard]] std::vector<Detection> confirmed_detections() const;

  /// One summary per confirmed track, by id.
  [[nodiscard]] std::vector<TrackSummary> summaries() const;

  [[nodiscard]] const TrackerOptions& options() const { return options_; }

 private:
  TrackerOptions options_;
  double gate_chi2_ = 0;
  int last_frame_ = 0;
  double last_time_s_ = 0;
  bool started_ = false;
  int next_id_ = 1;
  std::vector<detail::TrackState> live_;      ///< tentative and confirmed
  std::vector<detail::TrackState> finished_;  ///< deleted confirmed tracks
};

}  // namespace flyloc::tracking
