#pragma once
/// `flyloc eval paper`: the paper's evaluation (Sec. 6) as a seeded Monte Carlo on the simulator:
/// per direction of motion the paper's depth-error metric and the position error of `paper`,
/// `linear` and `mle` against the CRLB, and the stationary comparison of Tables 7-8.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace flyloc::eval {

struct PaperEvalOptions {
  int trials = 200;
  std::uint64_t seed = 1;
  double pixel_sigma = 5.0;
  std::vector<double> directions_deg{0, 30, 45, 60, 90};
  double depth_m = 10.0;   ///< straight ahead at frame 21
  double speed_mps = 1.4;
  bool brief_profile = false;
  std::vector<double> stationary_depths_m{2.75, 5.5, 7.25, 9.0};
  /// Wind rows (paper sec. 7.2): a steady tail wind along the flight line plus gusts.
  double wind_mps = 1.0;
  double gust_sigma_mps = 0.1;
  /// Threads the trials run on; 0: every core (std::thread::hardware_concurrency). The
  /// result is the same, bit for bit, for any count.
  int threads = 0;
  /// Called after each trial with (done, total), done counting the trials finished; for a
  /// progress bar. With several threads it is called from them, one call at a time.
  std::function<void(int, int)> progress;

  [[nodiscard]] std::string validate() const;
};

/// Distribution summary of one method's errors over the trials that returned a number.
struct ErrorStats {
  std::string method;
  int trials = 0;
  int returned = 0;  ///< trials with status ok
  int flagged = 0;   ///< of those, 1-sigma range uncertainty above the range (default gate)
  double depth_err_median = 0, depth_err_p90 = 0;  ///< the paper's metric, fraction
  double pos_err_median = 0, pos_err_p90 = 0;      ///< horizontal, m
};

/// The paper's published figures for one direction (Tables 2, 4, 5: medians of 3 trials).
struct Published {
  double depth_err_median = 0;  ///< fraction
  double pos_err_median = 0;    ///< m
};

struct DirectionRow {
  double direction_deg = 0;
  std::vector<ErrorStats> methods;  ///< paper, linear, mle
  ErrorStats mle_roll_ignored;      ///< mle fed telemetry whose camera roll is set to zero
  /// mle under wind (options.wind_mps tail wind + gusts), camera positions from still-air
  /// baselines without and with the --wind-mps correction, and from GPS (the true positions).
  std::vector<ErrorStats> wind;
  double crlb_all_m = 0;    ///< sqrt(trace) of the horizontal position CRLB, all frames in view
  double crlb_paper_m = 0;  ///< same for the paper's 4 frames
  std::optional<Published> published;
};

struct StationaryCell {
  std::string method;
  double depth_median_m = 0;  ///< median measured depth Z'
  double error_median = 0;    ///< median |Z' - Z| / Z
  int returned = 0;
  std::optional<double> published_depth_m, published_error;  ///< Tables 7-8
};

struct StationaryRow {
  double depth_m = 0;
  std::vector<StationaryCell> cells;  ///< classical 1 m, marker 15 m, ours (stereo), ours (mle)
};

struct PaperEvalResult {
  PaperEvalOptions options;
  std::vector<DirectionRow> directions;
  std::vector<StationaryRow> stationary;
};

/// Deterministic for the options (seed included): each trial draws from its own stream, seeded
/// from (seed, row, trial), and the trials are summed in trial order, so `threads` changes nothing
/// but the time. Throws nothing for valid options (except what `progress` throws).
[[nodiscard]] PaperEvalResult run_paper_eval(const PaperEvalOptions& options);

/// Markdown tables with the paper's published figures beside ours.
[[nodiscard]] std::string to_markdown(const PaperEvalResult& result);
/// The same as JSON ("schema": "flyloc.eval.paper/1").
[[nodiscard]] std::string to_json(const PaperEvalResult& result);

}  // namespace flyloc::eval
