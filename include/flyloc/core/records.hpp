#pragma once
/// Plain records shared by the simulator, the file formats and the pipeline (docs/formats.md).
#include <optional>
#include <string>
#include <vector>

#include "flyloc/core/types.hpp"

namespace flyloc {

/// Flight direction as seen from the camera (docs/simulator.md sec. 2): sideways, along -+ its
/// right vector (kLeft, kRight), or along +- the horizontal projection of its optical axis
/// (kForward, kBackward).
enum class FlightSide { kLeft, kRight, kForward, kBackward };

/// One row of a MOTChallenge detections file. id >= 1 names a target; -1 = unassociated.
struct Detection {
  int frame = 0;
  int id = -1;
  Box box;
  double confidence = 1.0;
  int source_line = 0;  ///< line in the file it was read from (0: not from a file), for messages
};

/// WGS84 point, degrees and metres above the ellipsoid.
struct Geodetic {
  double lat_deg = 0, lon_deg = 0, alt_m = 0;
};

/// What is wrong with a geodetic point, for the readers' messages: `field` names the first bad
/// member ("lat_deg", "lon_deg", "alt_m"), empty when the point is valid. Valid: finite, latitude
/// in [-90, 90], longitude in [-180, 180], altitude in [kMinAltitudeM, kMaxAltitudeM] (anything
/// else is a typo or a swapped column, and would become NaN positions).
struct GeodeticProblem {
  std::string field, message;
};
inline constexpr double kMinAltitudeM = -12000.0, kMaxAltitudeM = 100000.0;
[[nodiscard]] GeodeticProblem geodetic_problem(const Geodetic& g);

/// Camera pose at one frame, in the local ENU world frame.
struct CameraSample {
  int frame = 0;
  double time_s = 0;
  Pose3 T_world_cam;
  std::optional<double> agl_m{};  ///< height above the ground below the camera, m (optional column)
};

/// The camera poses of a flight; origin set when the world frame is tied to WGS84.
struct Telemetry {
  std::vector<CameraSample> samples;  ///< ordered by frame
  std::optional<Geodetic> origin;     ///< geodetic position of the world origin, if known

  /// The sample of a frame, or nullptr.
  [[nodiscard]] const CameraSample* find(int frame) const;
};

/// Simulator ground truth of one target at one frame (truth.csv).
struct TruthRow {
  int frame = 0;
  int id = 1;
  double time_s = 0;
  Vec3 p_world = Vec3::Zero();
  Vec3 v_world = Vec3::Zero();
};

}  // namespace flyloc
