#pragma once
/// Poses at frame times (the frame records themselves: core/frame.hpp).
#include <optional>
#include <vector>

#include "flyloc/core/frame.hpp"
#include "flyloc/core/records.hpp"

namespace flyloc {

/// Camera pose at time t from telemetry samples: position linear, orientation slerp between the
/// two neighbouring samples. Empty if t is outside the telemetry's time span.
[[nodiscard]] std::optional<Pose3> pose_at_time(const Telemetry& telemetry, double t);
/// The camera's height above the ground at time t, linear between the two neighbouring samples;
/// empty outside the span or when either sample has no agl_m.
[[nodiscard]] std::optional<double> agl_at_time(const Telemetry& telemetry, double t);

}  // namespace flyloc
