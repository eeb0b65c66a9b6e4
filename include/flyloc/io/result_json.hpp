#pragma once
/// The localization result file, schema "flyloc.localization/1" (docs/formats.md).
#include <string>

#include "flyloc/core/result.hpp"

namespace flyloc::io {

inline constexpr const char* kResultSchema = "flyloc.localization/1";

/// The result as JSON text (deterministic: no version, no timestamps). A target whose status is
/// not ok has null position, velocity, covariances and range, and no lat/lon/alt.
[[nodiscard]] std::string result_to_json(const LocalizeResult& result);

void write_result_file(const std::string& path, const LocalizeResult& result);

/// Reads a result file back (for later tools). Keys added since the first version (state_cov,
/// iterations, cost, detections, model, cues, size_m, rejected_frames, fit,
/// covariance_first_order) may be absent. Throws InputError naming the file and key path.
[[nodiscard]] LocalizeResult read_result_file(const std::string& path);
/// The same for result JSON text; `source` names it in errors.
[[nodiscard]] LocalizeResult parse_result(const std::string& text, const std::string& source);

}  // namespace flyloc::io
