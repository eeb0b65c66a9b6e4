#pragma once
/// The main job without the files: detections + telemetry + camera -> one Estimate per target.
/// No file I/O, no printing; bad input throws flyloc::InputError naming `detections_source`.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "flyloc/core/records.hpp"
#include "flyloc/core/result.hpp"
#include "flyloc/estimation/estimators.hpp"
#include "flyloc/geometry/camera.hpp"

namespace flyloc {

/// A detection box must lie in the camera's image, up to this fraction of the image's size past a
/// border (boxes clipped at the edge); localize() rejects any other box as bad input.
inline constexpr double kBoxMarginFraction = 0.02;

/// True when localize() accepts the box: a finite positive width and height, and inside the
/// image up to kBoxMarginFraction past each border (pixel centres 0..width-1 +- 0.5).
[[nodiscard]] bool box_fits_image(const CameraModel& camera, const Box& box);

struct LocalizeOptions {
  Method method = Method::kMle;
  EstimateOptions estimate;     ///< frames, robust loss, observability thresholds
  double pixel_sigma = kDefaultPixelSigmaPx;  ///< pixel noise the covariance assumes, px
  std::optional<int> at_frame;  ///< report the state at this frame (default: last frame used)
  std::optional<int> target;    ///< only this id (default: every id)
  /// The camera's height above the ground below it, m, for every frame (the ground cue); a
  /// telemetry sample's own agl_m takes precedence. Absent: only the telemetry's, if any.
  std::optional<double> agl_m;

  [[nodiscard]] std::string validate() const;
};

struct LocalizeInput {
  const CameraModel& camera;
  const Telemetry& telemetry;
  std::span<const Detection> detections;
  std::string detections_source = "detections";  ///< file name for messages
};

/// Groups detections by id, turns them into observations and runs the method on each target.
/// Throws InputError for a detection whose frame has no telemetry, or invalid options.
[[nodiscard]] LocalizeResult localize(const LocalizeInput& input, const LocalizeOptions& options);

/// Observations of one target id from its detections (several detections of id -1 in one frame:
/// the most confident is kept). Each one's agl_m is its telemetry sample's, else `agl_m`.
/// Throws InputError as localize().
[[nodiscard]] std::vector<Observation> observations_for(const LocalizeInput& input, int id,
                                                        double pixel_sigma,
                                                        std::optional<double> agl_m = std::nullopt);

}  // namespace flyloc
