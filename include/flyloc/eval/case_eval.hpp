#pragma once
/// `flyloc eval cases DIR`: localization on a folder of labelled cases (docs/formats.md,
/// "Labelled cases (eval cases)"), each estimate compared with the case's truth at the
/// estimate's reference frame, and the answers summarised by group: answered share, relative
/// range error, position error, coverage of the 95 % ellipsoids and ellipses, and the mean NEES
/// with its chi-square interval. With the synthetic control (synthetic_control.hpp), the same on
/// data drawn from the estimator's own model on each case's geometry. No printing; bad external
/// input throws InputError.
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "flyloc/estimation/estimate.hpp"
#include "flyloc/pipeline/localize.hpp"

namespace flyloc::eval {

/// The 95 % points of chi-square with 3 and 2 degrees of freedom: a consistent estimator's
/// 3D NEES (2D, horizontal) is below them in 95 % of the answers.
inline constexpr double kChi2Dof3P95 = 7.814727903251178;
inline constexpr double kChi2Dof2P95 = 5.991464547107979;

/// The p-quantile of chi-square with `dof` degrees of freedom (Boost.Math, exact). dof > 0,
/// 0 < p < 1.
[[nodiscard]] double chi_square_quantile(double dof, double p);

/// The synthetic control (docs/formats.md, "The synthetic control"): each case's telemetry
/// positions and boxes drawn from the estimator's model (make_control_case), scored against the
/// model trajectory instead of the truth.
struct SyntheticControlOptions {
  std::uint64_t seed = 1;
};

struct CaseEvalOptions {
  LocalizeOptions localize;      ///< passed to localize() for every case
  std::string cases_glob;        ///< fnmatch(3) pattern on the case folders' names; empty: all
  std::optional<int> limit;      ///< at most this many cases (the first in name order)
  double moved_threshold_m = 5.0;  ///< the "static, camera moved >= ..." group
  std::optional<SyntheticControlOptions> synthetic_control;  ///< absent: the cases' own data
  /// Threads the cases run on; 0: every core (std::thread::hardware_concurrency). The result
  /// is the same, bit for bit, for any count.
  int threads = 0;
  /// Called after each case with (done, total), done counting the cases finished; for a
  /// progress bar. With several threads it is called from them, one call at a time.
  std::function<void(int, int)> progress;

  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// A case's labels, from its truth.json (absent ones stay absent).
struct CaseLabels {
  std::optional<std::string> object_class, pool;
  std::optional<bool> is_static, manoeuvre;
  std::optional<int> window_frames;
  std::optional<double> ego_path_length_m;
};

/// One target of one case against its truth.
struct CaseRow {
  std::string case_name;  ///< the folder's name
  int target_id = 0;
  CaseLabels labels;
  Status status = Status::kFailed;
  std::string method, model, message;
  int frame = 0;            ///< the estimate's reference frame (the truth is taken there)
  int detections = 0;
  double true_range_m = NAN;  ///< |truth - camera| at `frame`, camera from the telemetry
  // Only for answers (status ok); NaN otherwise.
  double range_m = NAN;
  double range_error_rel = NAN;     ///< |range_m - true_range_m| / true_range_m
  double position_error_m = NAN;    ///< |p - p_true|
  double horizontal_error_m = NAN;  ///< |(p - p_true)_xy|
  double nees_3d = NAN;  ///< d^T C^-1 d, C the 3x3 position covariance; +inf if C is singular
  double nees_h = NAN;   ///< the same with the horizontal 2x2 block
  bool covered95_3d = false;  ///< nees_3d <= kChi2Dof3P95
  bool covered95_h = false;   ///< nees_h <= kChi2Dof2P95
  /// Synthetic control only: the case's frames whose synthetic box was behind the camera or not
  /// inside the image, left out.
  int skipped_frames = 0;

  [[nodiscard]] bool ok() const { return status == Status::kOk; }
};

/// A case whose files could not be read (or whose truth does not cover the estimate).
struct CaseInputError {
  std::string case_name;
  std::string source, field;  ///< the file and key (InputError::source/field)
  std::string message;        ///< InputError::what()
};

/// The answers of one group of rows.
struct GroupStats {
  std::string name;  ///< "all", "static", "moving", "pool: moving_cyclist", "window: 10 frames", ...
  int cases = 0;     ///< rows (targets) in the group; input errors not included
  int ok = 0, unobservable = 0, insufficient = 0, failed = 0;
  double answered = NAN;  ///< ok / cases
  double range_error_rel_median = NAN, range_error_rel_p90 = NAN;
  double position_error_median_m = NAN;
  double coverage_3d = NAN, coverage_h = NAN;  ///< share of the answers covered at 95 %
  /// Mean NEES of the answers, and the 95 % interval a consistent estimator's mean of that many
  /// would lie in: [chi2_{kN}(0.025), chi2_{kN}(0.975)] / N for k = 3 (2 horizontal).
  double nees_3d_mean = NAN, nees_3d_low = NAN, nees_3d_high = NAN;
  double nees_h_mean = NAN, nees_h_low = NAN, nees_h_high = NAN;
};

struct CaseEvalResult {
  std::string dir;
  CaseEvalOptions options;              ///< progress is dropped
  std::vector<std::string> case_names;  ///< the cases run, in order
  std::vector<CaseRow> rows;            ///< in case order, then target id
  std::vector<CaseInputError> input_errors;
  std::vector<GroupStats> groups;  ///< "all" first; empty groups left out
};

/// Folders of `dir` that are cases (hold camera.yaml, telemetry.csv, detections.csv or
/// truth.json), matching options.cases_glob, in name order, at most options.limit. Throws
/// InputError(dir, ...) when `dir` is not a readable folder.
[[nodiscard]] std::vector<std::string> case_folders(const std::string& dir, const CaseEvalOptions& options);

/// One case: reads its four files, localizes, compares with the truth. Throws InputError for
/// bad input (its files, or a truth without the estimate's reference frame). With `control`:
/// localizes the case's synthetic data (make_control_case) and compares with its trajectory;
/// also throws InputError when the truth lacks dimensions_hwl_m or no synthetic box is in view.
[[nodiscard]] std::vector<CaseRow> evaluate_case(const std::string& folder, const LocalizeOptions& options,
                                                 const std::optional<SyntheticControlOptions>& control = std::nullopt);

/// The summary of rows by the groups above (in that order).
[[nodiscard]] std::vector<GroupStats> group_stats(const std::vector<CaseRow>& rows,
                                                  double moved_threshold_m = 5.0);

/// Every case of `dir`; a case that throws InputError is listed in input_errors, the others
/// give rows (in case order, whatever the thread count). Throws InputError for invalid options, a missing or unreadable `dir`, or one
/// without a case (matching the glob).
[[nodiscard]] CaseEvalResult run_case_eval(const std::string& dir, const CaseEvalOptions& options);

/// Markdown: a header line (and one naming the synthetic control), the group table, the input
/// errors.
[[nodiscard]] std::string to_markdown(const CaseEvalResult& result);
/// JSON ("schema": "flyloc.eval.cases/1"): options (with "synthetic_control": {"seed": N} or
/// null), groups, cases (rows), input errors.
[[nodiscard]] std::string to_json(const CaseEvalResult& result);

}  // namespace flyloc::eval
