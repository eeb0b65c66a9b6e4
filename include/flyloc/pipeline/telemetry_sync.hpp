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
#include "flyloc/core/telemetry_streams.hpp"

namespace flyloc {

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

/// The checks sync_telemetry makes of the streams before any frame: each has at least 2 samples
/// and increasing times. Throws InputError as sync_telemetry.
void check_telemetry_streams(const TelemetryStreams& streams);

/// One frame's pose from streams that check_telemetry_streams accepts, as sync_telemetry gives
/// it (frame by frame, for poses that arrive while the frames do: pipeline/session.hpp). Throws
/// InputError as sync_telemetry for a time outside either stream's span.
[[nodiscard]] CameraSample sync_frame(const TelemetryStreams& streams, const FrameTime& frame,
                                      double time_offset_s);

}  // namespace flyloc
