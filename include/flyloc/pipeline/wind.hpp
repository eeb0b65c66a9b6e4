#pragma once
/// The paper's wind correction (sec. 7.2) for camera positions from calibrated baselines.
#include "flyloc/core/records.hpp"

namespace flyloc {

/// Baselines are calibrated in still air; a wind component w along the flight line (positive:
/// tail wind) carries the drone a further w (t_i - t_0) by image i. The paper turns this into a
/// multiplier of the distance flown, (v_i + w) / v_i with v_i = b_i / (t_i - t_0) the mean speed
/// so far: b_i' = b_i (v_i + w) / v_i = b_i + w (t_i - t_0), which is what this adds, along the
/// unit vector `along` (the flight direction). Gusts are not corrected; GPS telemetry needs no
/// correction. Requires samples sorted by time (as every reader returns them).
[[nodiscard]] Telemetry correct_baselines_for_wind(Telemetry baselines, double wind_mps,
                                                   const Vec3& along);

}  // namespace flyloc
