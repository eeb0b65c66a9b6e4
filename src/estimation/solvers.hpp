#pragma once
// Internal: the selected problem handed to each solver, and what a solver returns.
#include <charconv>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "flyloc/estimation/estimators.hpp"
#include "model.hpp"

namespace flyloc::detail {

struct Problem {
  /// The frames the method uses, sorted by time: the caller's own where they come in order and
  /// all are used (no copy), else `own`.
  std::span<const Observation> obs;
  std::vector<Observation> own;  ///< obs's storage where the frames had to be sorted or picked
  std::vector<Prepared> prep;    ///< prepare(obs); empty for the upright methods until they need it
  ReferenceFrame ref;            ///< where the state is reported
  const EstimateOptions* options = nullptr;

  Problem() = default;
  Problem(Problem&&) = default;  // (a vector's move keeps its buffer: obs stays valid)
  Problem& operator=(Problem&&) = default;
  // A copy would point into the original's storage: view() says so.
  Problem(const Problem&) = delete;
  Problem& operator=(const Problem&) = delete;
  /// The same frames, reference and preparation, as a view valid while this problem lives.
  [[nodiscard]] Problem view() const {
    Problem q;
    q.obs = obs;
    q.prep = prep;
    q.ref = ref;
    q.options = options;
    return q;
  }
  /// Takes `own` as the frames.
  void use_own() { obs = own; }
};

struct Solution {
  Status status = Status::kFailed;
  std::string message;               ///< why, when not ok; a note on the path taken when ok
  Vec6 s = Vec6::Zero();             ///< (position, velocity) at ref.time_s
  MotionModel model;                 ///< what the method assumed (for the covariance)
  std::optional<MatS> cov_theta;     ///< the method's own covariance, if not inverse information
  std::vector<double> weights;       ///< robust weights per observation (empty: all 1)
  /// information(obs, s, ..., weights, prep) when the solver has it already (mle: its last H).
  std::optional<MatS> information;
  int iterations = 0;
  double cost = 0;
  /// false: the method has its own validity test (the paper's: in front at the last frame), so
  /// the back-extrapolated track is not required to be in front at every frame.
  bool require_in_front_everywhere = true;
};

/// Appends v as printf's "%.{precision}f" (fixed) or "%.{precision}g" (general) would: to_chars
/// (Ryu), where fmt's fixed-precision path costs as much as a closed-form solve.
inline void append_number(std::string* out, double v, std::chars_format format, int precision) {
  char buf[48];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, format, precision);
  if (r.ec == std::errc()) {
    out->append(buf, r.ptr);
  } else {  // (a fixed number beyond 1e40 or so)
    out->append(format == std::chars_format::fixed ? fmt::format("{:.{}f}", v, precision)
                                                   : fmt::format("{:.{}g}", v, precision));
  }
}

[[nodiscard]] Solution solve_linear(const Problem& p);
[[nodiscard]] Solution solve_mle(const Problem& p);
/// How many times, in this process, solve_mle's prediction of its last step failed and it took
/// the Hessian instead (docs/math.md §6.3): for the tests of that path.
[[nodiscard]] long mle_failed_predictions();
[[nodiscard]] Solution solve_paper(const Problem& p);
[[nodiscard]] Solution solve_stereo(const Problem& p);
[[nodiscard]] Solution solve_parallel(const Problem& p);
/// static, bearing-angle, ground and auto: the upright-object likelihood (upright.cpp), which
/// reports its own Estimate (it has states and checks the 6-state Solution does not).
[[nodiscard]] Estimate solve_upright(Method method, const Problem& p);
/// The inverse Fisher information of (position, velocity) at p.ref of the model an upright-object
/// method fits, at the true centre `pos`, velocity `vel` and height `height_m` (the nuisances at
/// their prior means); auto: the static model when vel is zero, else its moving one (turning at
/// turn_rate, rad/s, where that is not zero and there are boxes).
[[nodiscard]] std::optional<Mat6> upright_crlb(Method method, const Problem& p, const Vec3& pos, const Vec3& vel,
                                               double height_m, double turn_rate = 0);

}  // namespace flyloc::detail
