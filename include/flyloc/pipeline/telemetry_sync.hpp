#pragma once
/// Telemetry at its own rates: a position stream (GPS, 5-10 Hz) and an attitude stream (50 Hz),
/// each on the telemetry clock, interpolated to the frame times of the camera clock. Positions
/// are interpolated linearly, orientations by slerp (pose_at_time's rules); the frame time t_cam
/// maps to the telemetry clock as t = t_cam - time_offset_s (the offset is the camera clock
/// minus the telemetry clock). Model and error bounds: docs/method.md, "Telemetry streams".
/// No file I/O: io/telemetry.hpp reads the streams and the frame times.
#include <optional>
#include <span>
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

/// Frame times from a constant rate: time_s = first_frame_time_s + (frame - 1) / fps for each
/// frame (MOTChallenge frames start at 1). Requires fps > 0 and finite values (FLYLOC_CHECK).
[[nodiscard]] std::vector<FrameTime> frame_times_from_rate(std::span<const int> frames, double fps,
                                                           double first_frame_time_s = 0);

/// Position at telemetry time t, linear between the neighbouring samples; empty outside the
/// stream's span [first, last] (both ends included). Requires increasing times.
[[nodiscard]] std::optional<Vec3> position_at_time(std::span<const PositionSample> positions, double t);
/// Orientation at telemetry time t, slerp between the neighbouring samples (shorter arc); empty
/// outside the span.
[[nodiscard]] std::optional<Quat> attitude_at_time(std::span<const AttitudeSample> attitudes, double t);

/// One CameraSample per frame, in the order given (frames must increase strictly, and so must
/// their times): its pose interpolated at t = time_s - time_offset_s (and agl_m linearly, when
/// both neighbouring positions have one), and time_s = t (the
/// telemetry clock, so results and the streams share one clock). The result's origin is the
/// streams'. Throws InputError (source: the stream's file, field time_s) when a frame's t lies
/// outside either stream's span, naming the frame, its time and the span; and for a stream with
/// fewer than 2 samples or times that do not increase, or frames (times) that do not increase
/// (source: the frames' file when source_line is set, else "frame times").
[[nodiscard]] Telemetry sync_telemetry(const TelemetryStreams& streams,
                                       std::span<const FrameTime> frames, double time_offset_s,
                                       const std::string& frames_source = "frame times");

}  // namespace flyloc
