#pragma once
// The flight-log samples of single MAVLink messages, shared by the tlog reader (tlog.cpp) and the
// live receiver (live.cpp) so that a file and a link read the same message the same way
// (docs/formats.md, "MAVLink tlog"; docs/cli.md, "localize --mavlink"). Private to flightlog.
#include <optional>
#include <string>
#include <variant>

#include "flyloc/core/flight_log.hpp"
#include "flyloc/mavlink/frame.hpp"
#include "flyloc/mavlink/messages.hpp"

namespace flyloc::flightlog::detail {

/// The messages a MAVLink pose source reads.
using PoseMessage = std::variant<mavlink::GlobalPositionInt, mavlink::Attitude, mavlink::AttitudeQuaternion,
                                 mavlink::GimbalDeviceAttitudeStatus, mavlink::MountStatus>;

/// The frame as one of them, or nothing for any other message (or one that does not decode).
[[nodiscard]] std::optional<PoseMessage> pose_message(const mavlink::Frame& frame);

[[nodiscard]] bool is_attitude(const PoseMessage& m);
[[nodiscard]] bool is_gimbal(const PoseMessage& m);
/// time_boot_ms of the message (0 for MOUNT_STATUS, which has none).
[[nodiscard]] std::uint32_t time_boot_ms(const PoseMessage& m);

/// One message's sample at time t_s on the log's time axis, or why it is skipped (the
/// FlightLog::skipped reason: "no_fix" for a position without a fix, "bad_value" for one that is
/// not a place or a rotation). `index` is the record number for LogPlace.
struct Sample {
  std::variant<std::monostate, LogPosition, LogAttitude, LogGimbal> value;
  std::string skipped;  ///< empty when value holds a sample
};
[[nodiscard]] Sample sample_of(const PoseMessage& m, double t_s, std::int64_t index,
                               GimbalReference mount_status_reference);

/// Appends the sample to the log (flight_log.hpp's append), or counts why it was skipped. True
/// when it was appended.
bool add(FlightLog& log, Sample sample);

}  // namespace flyloc::flightlog::detail
