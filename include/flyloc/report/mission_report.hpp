#pragma once
/// The mission report (docs/mission.md, "Report"): one self-contained HTML page of a mission
/// record: the flight top-down with the target's truth and each cycle's estimate and 95 %
/// ellipse, the manoeuvres the advisor weighed, how the position covariance shrank per cycle
/// beside the error against the truth, the events, and some frames. Renders only; runs nothing.
#include <string>

#include "flyloc/mission/mission.hpp"

namespace flyloc::report {

/// The page as HTML text (deterministic for the record).
[[nodiscard]] std::string mission_report_html(const mission::MissionRecord& record, const std::string& title,
                                              const std::string& subtitle = {});

}  // namespace flyloc::report
