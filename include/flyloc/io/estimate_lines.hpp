#pragma once
/// Estimate lines, schema "flyloc.estimate/1" (docs/formats.md): one JSON object per line, one
/// line per frame per target, as `localize --stream` writes them while the frames arrive.
#include <string>
#include <string_view>
#include <vector>

#include "flyloc/core/result.hpp"

namespace flyloc::io {

inline constexpr const char* kEstimateSchema = "flyloc.estimate/1";

/// One line, '\n' at its end and none inside: schema, frame, time_s, id, status; when the status
/// is ok position, velocity and covariance (6x6 of (position, velocity), rows); then message,
/// method, model and range_m (both ok only) and observations. Numbers in shortest round-trip
/// form.
[[nodiscard]] std::string estimate_line_json(const StreamEstimate& estimate);

/// One line back (without its '\n'; a trailing '\r' is ignored). Throws InputError(source, line,
/// key, ...) for invalid JSON, another schema, a missing or mistyped key, or a position,
/// velocity, covariance, model or range_m given with a status other than ok. Keys not listed are
/// ignored; message, method, model, range_m and observations may be absent.
[[nodiscard]] StreamEstimate parse_estimate_line(std::string_view line, const std::string& source = "",
                                                 int line_number = 0);

/// Every line of a file (blank lines only at its end). Throws InputError as
/// parse_estimate_line, naming the file and line, or for a missing or unreadable file.
[[nodiscard]] std::vector<StreamEstimate> read_estimate_lines(const std::string& path);

}  // namespace flyloc::io
