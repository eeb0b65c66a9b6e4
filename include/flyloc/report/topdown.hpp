#pragma once
/// A top-down map (SVG) of a localization: the camera path with a mark per frame, the bearing
/// rays of the frames used, each target's estimated track and position with its 95 % uncertainty
/// ellipse, the truth when known, a metre grid, a scale bar, a north arrow and a legend.
/// Deterministic for its input. Elements carry classes (camera, ray, estimate, ellipse95, truth,
/// legend, ...) and camera marks and rays `data-frame`, for the HTML report's CSS and hover.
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
  /// Other estimates of the same targets (e.g. the paper's method beside mle): position and
  /// ellipse only, hollow marker, dashed ellipse.
  std::span<const TargetResult> alternatives = {};
  /// Also draw the rays of observed frames that the estimate did not use, hidden (class
  /// ray-other, visibility hidden) so that the report can show them on hover.
  bool hidden_rays = false;
  double width_px = 900;
};

/// SVG text (ENU x to the right, north up, metres).
[[nodiscard]] std::string topdown_svg(const TopDownInput& input);

/// The truth id that describes target `target_id`: the same id when the truth has it, else the
/// only id in the truth (a tracker numbers its tracks independently of the simulator), else -1.
[[nodiscard]] int truth_id_for(int target_id, std::span<const TruthRow> truth);

/// The truth row of `id` at `frame`, or nullptr.
[[nodiscard]] const TruthRow* truth_at(std::span<const TruthRow> truth, int id, int frame);

}  // namespace flyloc::report
