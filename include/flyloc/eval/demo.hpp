#pragma once
/// The demo (flyloc demo; docs/cli.md): the paper's scenario at measurement level or rendered to
/// pixels, detected, tracked and localized, each estimate beside the truth and the Cramér-Rao
/// bound of the frames it used. The CLI prints and writes what these return.
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "flyloc/core/frame.hpp"
#include "flyloc/core/result.hpp"
#include "flyloc/estimation/estimators.hpp"
#include "flyloc/pipeline/run.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::eval {

/// One row of the demo's table: an estimate against the truth at its reference frame.
struct DemoRow {
  std::string method;
  Status status = Status::kFailed;
  int frame = 0;
  std::string message;
  /// Set when the estimate is ok and the truth is known at its frame.
  struct Versus {
    Vec3 estimate = Vec3::Zero(), truth = Vec3::Zero();
    double depth_error = 0;         ///< the paper's metric, a fraction (estimation/metrics.hpp)
    double horizontal_error_m = 0;
    /// sqrt of the trace of the horizontal position bound of the frames used; absent where the
    /// information is singular.
    std::optional<double> crlb_horizontal_m;
  };
  std::optional<Versus> versus{};
};

/// The row of `estimate`, against the truth of `truth_id`; `first_camera` is the camera at the
/// first image (the paper's depth is measured from it), `observations` the target's (the rows
/// use those of the frames the estimate used).
[[nodiscard]] DemoRow demo_row(const Estimate& estimate, std::span<const TruthRow> truth, int truth_id,
                               const Vec3& first_camera, std::span<const Observation> observations);

/// Detections scored against the true boxes: a detection matches a true box of its frame at IoU
/// >= min_iou, one to one, greedily in the true boxes' order.
struct DetectionScore {
  double recall = 0;     ///< matched / true boxes (0 without true boxes)
  double precision = 0;  ///< matched / detections (0 without detections)
};
[[nodiscard]] DetectionScore score_detections(std::span<const Detection> detections,
                                              std::span<const Detection> true_boxes, double min_iou = 0.5);

struct MeasurementDemo {
  std::vector<LocalizeResult> results;  ///< one per method, in the order asked
  std::vector<DemoRow> rows;
};
/// Each method on target 1 of a simulated flight's detections.
[[nodiscard]] MeasurementDemo measurement_demo(const sim::SimulationOutput& sim, std::span<const Method> methods,
                                               double pixel_sigma);

struct RenderedDemo {
  sim::Scenario scenario;          ///< the scenario with its targets on the ground (rendered)
  sim::SimulationOutput sim;
  std::vector<Frame> frames;       ///< rendered, 1280x720
  std::vector<Detection> true_boxes;
  RunRecord record;                ///< HOG, tracking, the longest track localized (mle)
  LocalizeResult paper;            ///< the paper's method on the same track
  DetectionScore score;            ///< of every HOG detection against the true boxes
  std::vector<Observation> observations;  ///< of the track localized
  std::vector<DemoRow> rows;       ///< paper, then the pipeline's method (empty: no track)
};
/// Renders `base` (targets put on the ground), detects with HOG (60-px people), tracks and
/// localizes. progress(stage, done, total) with stage "render" or "detect, track".
[[nodiscard]] RenderedDemo rendered_demo(
    const sim::Scenario& base, double pixel_sigma,
    const std::function<void(const std::string&, int, int)>& progress = {});

}  // namespace flyloc::eval
