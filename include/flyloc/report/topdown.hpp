#pragma once
/// A top-down map (SVG) of a localization: the camera path with a mark per frame, the bearing
/// rays of the frames used, each target's estimated track and position with its 95 % uncertainty
/// ellipse, the truth when known, a scale bar and a north arrow. Deterministic for its input.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "flyloc/core/records.hpp"
#include "flyloc/pipeline/localize.hpp"

namespace flyloc::report {

struct TopDownInput {
  const Telemetry& telemetry;
  const LocalizeResult& result;
  /// Observations per target (same order as result.targets); rays are drawn for the frames used.
  std::vector<std::vector<Observation>> observations;
  std::span<const TruthRow> truth;  ///< optional
  std::string title = "flyloc: top-down view";
};

/// SVG text (ENU x to the right, north up, metres).
[[nodiscard]] std::string topdown_svg(const TopDownInput& input);

}  // namespace flyloc::report
