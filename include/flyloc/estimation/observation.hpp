#pragma once
/// The one observation type every estimator consumes: a bearing of one target from a known camera
/// pose at a known time, with its noise and the detection box it came from (for size cues).
#include <optional>
#include <string>
#include <span>
#include <vector>

#include "flyloc/core/types.hpp"
#include "flyloc/geometry/camera.hpp"

namespace flyloc {

/// A detection box seen as an upright object: undistorted normalized image coordinates
/// (x/z, y/z in the camera frame) of the box centre and of the top and bottom edges at the centre
/// column, each with the same 1-sigma (pixel noise / focal length).
struct BoxRays {
  Vec2 center = Vec2::Zero();
  double top_y = 0;
  double bottom_y = 0;
  double sigma = 0;
};

struct Observation {
  int frame = 0;        ///< frame number (telemetry/detections)
  double time_s = 0;    ///< capture time, s
  Pose3 T_world_cam;    ///< camera pose at time_s
  Vec3 b_cam = Vec3::UnitZ();          ///< unit bearing of the target, camera frame
  Mat3 cov_b_cam = Mat3::Zero();       ///< covariance of b_cam (rank 2, rad^2 on its tangent plane)
  Vec2 pixel = Vec2::Zero();           ///< image point the bearing came from (box centre), px
  std::optional<Box> box;              ///< detection box, px
  double confidence = 1.0;
  std::optional<BoxRays> box_rays;     ///< set with the box when its edges undistort
  std::optional<double> agl_m;         ///< camera height above the ground below it, m (ground cue)

  [[nodiscard]] Vec3 b_world() const { return T_world_cam.R * b_cam; }
  [[nodiscard]] const Vec3& camera_position() const { return T_world_cam.t; }
};

/// What makes an observation unusable, empty when none: a non-finite time, camera position,
/// rotation, bearing or covariance, a rotation that is not orthonormal, a bearing that is not a
/// unit vector. estimate() answers `failed` with this message instead of solving.
[[nodiscard]] std::string observation_problem(const Observation& o);

/// Builds an observation from a pixel: bearing and its covariance for isotropic pixel noise.
/// Empty if the pixel cannot be undistorted.
[[nodiscard]] std::optional<Observation> make_observation(const CameraModel& camera,
                                                          const Pose3& T_world_cam, int frame,
                                                          double time_s, const Vec2& pixel,
                                                          double sigma_px);

/// Same, from a detection box (its centre is the image point; the box is kept).
[[nodiscard]] std::optional<Observation> make_observation(const CameraModel& camera,
                                                          const Pose3& T_world_cam, int frame,
                                                          double time_s, const Box& box,
                                                          double sigma_px);

}  // namespace flyloc
