#pragma once
/// The synthetic control of `flyloc eval cases` (docs/formats.md, "The synthetic control"): a
/// labelled case whose camera model and telemetry poses are kept and taken as the true ones, and
/// whose telemetry positions and detection boxes are replaced by draws from the upright-object
/// likelihood's own model (docs/math.md §11): a constant-velocity upright segment from the
/// case's truth, camera position noise and a telemetry scale error (§11.4, §11.5), one aim-point
/// offset per case (§11.9) and pixel noise on the box's centre column, top and bottom rows
/// (§11.3). Only the geometry is real; an estimator that is consistent under its own model
/// covers the model trajectory at its stated rate. No printing; deterministic for the seed and
/// the case's name.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "flyloc/core/records.hpp"
#include "flyloc/geometry/camera.hpp"
#include "flyloc/io/case_truth.hpp"
#include "flyloc/pipeline/localize.hpp"

namespace flyloc::eval {

/// The target of the control: an upright segment of height `height_m` whose centre moves as
/// p(t) = position + (t - time_s) velocity.
struct ControlTrajectory {
  double time_s = 0;  ///< the time `position` is given at
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();  ///< velocity.z() is 0 (control_trajectory), or the slope's (make_control_case)
  double height_m = 0;           ///< H, the truth's dimensions_hwl_m[0]
  bool on_ground = false;        ///< the centre's height was put on the ground cue's plane

  [[nodiscard]] Vec3 at(double t) const { return position + (t - time_s) * velocity; }
};

/// The trajectory of the window (the truth frames that have telemetry; their times are the
/// telemetry's). Static truth (`static: true`): the mean truth position, velocity 0. Otherwise
/// the least-squares constant-velocity line through the truth positions, its z velocity set to 0
/// (so z is the mean truth z), given at the mean time. With a ground cue (every frame of
/// `frames` has an agl: its telemetry sample's agl_m, else `agl_m`), the centre's z is
/// mean_i(c_i,z - agl_i) + H/2 over those frames (the plane of docs/math.md §11.6).
/// Throws InputError(truth_source, "dimensions_hwl_m") when the truth has no dimensions, and
/// InputError(truth_source, "frames") when no truth frame has telemetry.
[[nodiscard]] ControlTrajectory control_trajectory(const io::CaseTruth& truth, const Telemetry& telemetry,
                                                   std::span<const int> frames, std::optional<double> agl_m,
                                                   const std::string& truth_source = "truth.json");

/// One case's synthetic data.
struct ControlCase {
  ControlTrajectory trajectory;
  Telemetry telemetry;                ///< the reported telemetry: noisy, scaled positions; exact attitudes
  std::vector<Detection> detections;  ///< one synthetic box per kept frame, the target's id
  /// Frames left out: the aim point, top or bottom behind the camera or outside the image, or a
  /// box that localize() would reject (box_fits_image).
  int skipped_frames = 0;
  int reference_frame = 0;  ///< the camera the scale error is about (the estimate's reference frame)
  double scale_error = 0;   ///< eps: true arm = (1 + eps) reported arm (docs/math.md §11.5)
  double aim_sigma_m = 0;   ///< the aim point's 1-sigma per axis (docs/math.md §11.9 at the truth)
  Vec3 aim_offset = Vec3::Zero();  ///< the aim point's offset from the segment's centre, world
  Vec2 slope = Vec2::Zero();  ///< the ground's drawn slope (tan, east and north); 0 without a ground cue
};

/// The random stream of one case: std::mt19937_64 seeded with mix64(seed ^ mix64(FNV-1a of the
/// case's name)), so a case's draws do not depend on which other cases run.
[[nodiscard]] std::uint64_t control_stream_seed(std::uint64_t seed, const std::string& case_name);

/// Draws the synthetic telemetry and detections of one case, with the noise levels the
/// estimator assumes (options.pixel_sigma; options.estimate's camera_sigma_m, baseline_sigma,
/// aim_sigma_fraction). `telemetry` holds the true camera poses; `detections` are the case's
/// boxes of the target `target_id` (their frames, and each box's width/height ratio, are kept).
/// Throws InputError as control_trajectory.
[[nodiscard]] ControlCase make_control_case(const std::string& case_name, const CameraModel& camera,
                                            const Telemetry& telemetry, std::span<const Detection> detections,
                                            int target_id, const io::CaseTruth& truth, const LocalizeOptions& options,
                                            std::uint64_t seed, const std::string& truth_source = "truth.json");

}  // namespace flyloc::eval
