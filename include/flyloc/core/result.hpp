#pragma once
/// The result of a localization run as plain records (result JSON flyloc.localization/1,
/// docs/formats.md): what io writes and reads back and report renders, without the pipeline.
#include <optional>
#include <string>
#include <vector>

#include "flyloc/core/estimate.hpp"
#include "flyloc/core/records.hpp"

namespace flyloc {

/// The pixel noise a run assumes unless told otherwise, px (and a result without assumptions is
/// read as having assumed).
inline constexpr double kDefaultPixelSigmaPx = 3.0;

struct TargetResult {
  int id = -1;
  Estimate estimate;
  std::optional<Geodetic> geodetic;  ///< estimate's position in WGS84, when the origin is known
  int detections = 0;                ///< detections of this id that had telemetry
};

/// One input of a run: its role ("camera", "telemetry", "detections", "video", ...) and where it
/// came from (a file name, a stream URL, "simulated").
struct RunSource {
  std::string role, name;
};

/// What a run assumed, kept with its result (result JSON "assumptions"): enough to read, draw and
/// check the result without the command line that made it. Written by the pipeline's run().
struct RunAssumptions {
  std::string method;               ///< the estimator ("auto", "mle", ...)
  double pixel_sigma_px = kDefaultPixelSigmaPx;  ///< pixel noise the covariance assumes
  std::string loss = "none";        ///< robust loss asked for
  double loss_scale = 2.0;          ///< sigmas
  double max_range_sigma_ratio = 1.0;
  std::vector<int> frames{};          ///< frames asked for (empty: the method's choice)
  std::optional<int> at_frame{};      ///< reference frame asked for
  /// The ground cue: "none", "constant" (agl_m for every frame) or "telemetry" (its agl_m column).
  std::string ground = "none";
  std::optional<double> agl_m{};      ///< the constant, when ground == "constant"
  double ground_slope_sigma_rad = 0.02;  ///< meaningful with a ground cue
  std::optional<Vec2> size_prior_m{}; ///< (mean, sigma) of the object's height prior
  /// auto only: the undetected-motion allowances and the manoeuvre windows.
  std::optional<double> speed_sigma_mps{}, velocity_change_sigma_mps{};
  std::optional<bool> manoeuvre_windows{};
  /// How poses were matched to frames: "frame" (by frame number) or "time" (interpolated at the
  /// frame times, telemetry time = frame time - time_offset_s).
  std::string pose_sync = "frame";
  double time_offset_s = 0;
  /// Tail wind along the flight line that corrected calibrated baselines, m/s (baselines only).
  std::optional<double> wind_mps{};
  /// Detections from pixels: the detector ("hog", "haar", "dnn", "mot"); empty for a detections
  /// file localized as it is.
  std::string detector{};
  std::vector<RunSource> sources{};
  /// What the pose source says of itself: for a flight log, how the camera's attitude was made
  /// and what its reader noted ("camera attitude: gimbal (earth)").
  std::vector<std::string> pose_notes{};
};

struct LocalizeResult {
  std::vector<TargetResult> targets;  ///< ordered by id
  std::optional<Geodetic> origin;
  std::optional<RunAssumptions> assumptions;  ///< absent in results written before it existed
};

/// A target's answer at a frame of a stream (pipeline/stream.hpp; estimate lines flyloc.estimate/1):
/// the batch estimate of its window, at that frame.
struct StreamEstimate {
  int frame = 0;
  double time_s = 0;
  int id = -1;
  Estimate estimate;     ///< state at (frame, time_s), range_m from that frame's camera
  int observations = 0;  ///< the frames in the window the estimate was solved on
};

}  // namespace flyloc
