#pragma once
/// Telemetry at its own rates, as plain records: a position stream and an attitude stream on the
/// telemetry clock, and the frames' capture times on the camera clock (docs/formats.md,
/// "Telemetry streams"). pipeline/telemetry_sync.hpp interpolates them to frame times.
#include <optional>
#include <string>
#include <vector>

#include "flyloc/core/records.hpp"

namespace flyloc {

struct PositionSample {
  double time_s = 0;             ///< telemetry clock, s
  Vec3 p_world = Vec3::Zero();   ///< camera centre, ENU m
  int source_line = 0;           ///< line in the file it was read from (0: not from a file)
  std::optional<double> agl_m{}; ///< height above the ground below the camera, m (optional column)
};

struct AttitudeSample {
  double time_s = 0;                     ///< telemetry clock, s
  Quat q_world_cam = Quat::Identity();   ///< unit quaternion of R_world_cam
  int source_line = 0;
};

/// The two streams of a flight. Each must hold at least 2 samples with strictly increasing times
/// for sync_telemetry; they need not share times or rates.
struct TelemetryStreams {
  std::vector<PositionSample> positions;
  std::vector<AttitudeSample> attitudes;
  std::optional<Geodetic> origin;               ///< geodetic position of the world origin
  std::string position_source = "positions";   ///< file names for messages
  std::string attitude_source = "attitudes";
};

/// Capture time of a frame on the camera clock.
struct FrameTime {
  int frame = 0;
  double time_s = 0;
  int source_line = 0;  ///< line of the frames file (0: not from a file)
};

}  // namespace flyloc
