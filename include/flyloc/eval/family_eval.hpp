#pragma once
/// `flyloc eval families`: every method side by side on families of simulated flights (constant
/// drone speed with and without a cue, box-size noise, false detections, a turning target, forward
/// accelerating flight, a descending pitched camera), each with the Cramer-Rao bound of the model
/// the method fits. The families' geometry: docs/simulator.md, "Evaluation families"; the command:
/// docs/cli.md, "eval families".
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "flyloc/estimation/estimators.hpp"

namespace flyloc::eval {

/// Names of the families, in the order they are run and reported.
[[nodiscard]] std::vector<std::string> family_names();

struct FamilyEvalOptions {
  /// Families to run, by name (family_names()); empty: all of them, in their order.
  std::vector<std::string> families;
  int trials = 100;
  std::uint64_t seed = 1;
  double pixel_sigma = 3.0;  ///< detection noise of the simulation and of the estimators' model, px
  /// The options every method starts from (a family adds its size prior). The agl families draw
  /// each trial's ground slope and agl error from this one's ground_slope_sigma_rad and
  /// agl_sigma_m.
  EstimateOptions estimate;
  /// Threads the trials run on; 0: every core (std::thread::hardware_concurrency). The
  /// result is the same, bit for bit, for any count.
  int threads = 0;
  /// Called after each trial of each family with (done, total), done counting the trials
  /// finished; for a progress bar. With several threads it is called from them, one call at a time.
  std::function<void(int, int)> progress;

  /// Empty when valid; else a sentence that starts with the field ("families has no family
  /// 'x'; the families are ...").
  [[nodiscard]] std::string validate() const;
};

/// For the robust rows of the false-detections family: the frames the fits left out.
struct RejectionStats {
  double rejected_mean = 0;  ///< mean count of rejected_frames over the answered trials
  int false_frames = 0;      ///< false boxes among the observations, over the answered trials
  int false_rejected = 0;    ///< of those, the ones the fit rejected
};

/// One method on one family.
struct MethodStats {
  std::string method;  ///< a Method name, or "<method>+cauchy" (robust loss Cauchy)
  int trials = 0;
  int ok = 0;            ///< answered
  int unobservable = 0;
  int insufficient = 0;
  int failed = 0;
  double rmse_m = 0;              ///< 3D position at the reference frame, over the answered trials; NaN if none
  double range_err_median = 0;    ///< median |range - true range| / true range, fraction
  double coverage95 = 0;          ///< share of the answered trials whose 95 % ellipsoid covers the truth
  double nees_mean = 0;           ///< mean 3D position NEES over the answered trials (inf: see below)
  int nees_infinite = 0;          ///< answered trials whose position covariance is not positive definite
  /// sqrt(trace) of the position block of the CRLB of the model the method fits, averaged over
  /// the trials whose information is regular (NaN when none is); crlb_regular counts those.
  double crlb_m = 0;
  int crlb_regular = 0;
  std::optional<RejectionStats> rejections;  ///< false-detections family, mle and auto rows
  /// The paired comparison with auto (plain loss): the trials both answered, and the RMSE of
  /// this method and of auto over them (NaN when there are none).
  int shared_with_auto = 0;
  double rmse_shared_m = 0;
  double auto_rmse_shared_m = 0;
};

struct FamilyRow {
  std::string name;
  std::string description;  ///< one line: the scenario and the cue
  bool agl = false;         ///< the camera's height above the ground is given (ground method run)
  std::optional<double> size_prior_mean_m, size_prior_sigma_m;
  std::vector<MethodStats> methods;
};

struct FamilyEvalResult {
  FamilyEvalOptions options;  ///< with families filled in (all of them when none were asked for)
  std::vector<FamilyRow> families;
};

/// Deterministic for the options: a trial's data depend on (seed, family name, trial) only, and
/// every method of a trial sees the same data; the trials are summed in trial order, so `threads`
/// changes nothing but the time. Throws nothing for valid options (except what `progress` throws).
[[nodiscard]] FamilyEvalResult run_family_eval(const FamilyEvalOptions& options);

/// Markdown table: one row per family and method.
[[nodiscard]] std::string to_markdown(const FamilyEvalResult& result);
/// The same as JSON ("schema": "flyloc.eval.families/1").
[[nodiscard]] std::string to_json(const FamilyEvalResult& result);

}  // namespace flyloc::eval
