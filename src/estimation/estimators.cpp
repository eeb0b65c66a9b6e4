// Dispatch: frame selection, the reference frame, and the checks every method's answer must pass
// before it is reported as a number (observability, range uncertainty, in front of the camera).
#include "flyloc/estimation/estimators.hpp"
#include "flyloc/estimation/metrics.hpp"
#include "flyloc/core/check.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/compile.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "solvers.hpp"

namespace flyloc {


namespace {
constexpr std::array<std::string_view, 9> kMethodNames{
    "paper", "stereo", "parallel", "linear", "mle", "static", "bearing-angle", "ground", "auto"};
constexpr std::array<std::string_view, 3> kLossNames{"none", "huber", "cauchy"};
}  // namespace

std::string_view to_string(RobustLoss l) { return kLossNames[static_cast<std::size_t>(l)]; }

std::optional<RobustLoss> parse_loss(std::string_view name) {
  for (std::size_t i = 0; i < kLossNames.size(); ++i) {
    if (kLossNames[i] == name) return static_cast<RobustLoss>(i);
  }
  return std::nullopt;
}

std::string_view to_string(Method m) { return kMethodNames[static_cast<std::size_t>(m)]; }

std::optional<Method> parse_method(std::string_view name) {
  for (std::size_t i = 0; i < kMethodNames.size(); ++i) {
    if (kMethodNames[i] == name) return static_cast<Method>(i);
  }
  return std::nullopt;
}

std::vector<std::string> method_names() { return {kMethodNames.begin(), kMethodNames.end()}; }

bool takes_loss(Method m) {
  return m != Method::kPaper && m != Method::kStereo && m != Method::kParallel && m != Method::kLinear;
}

bool takes_cues(Method m) { return takes_loss(m) && m != Method::kMle; }

int min_frames(Method m) {
  switch (m) {
    case Method::kPaper: return 4;
    case Method::kStereo: return 2;
    case Method::kParallel: return 3;
    case Method::kLinear:
    case Method::kMle: return 4;
    case Method::kStatic: return 2;
    case Method::kBearingAngle:
    case Method::kGround:
    case Method::kAuto: return 3;
  }
  return 4;
}

std::string EstimateOptions::validate() const {
  if (max_iterations < 1) return "max_iterations must be at least 1";
  if (!(loss_scale > 0) || !std::isfinite(loss_scale)) return "loss_scale must be a positive number";
  if (!(min_rcond >= 0 && min_rcond < 1)) return "min_rcond must be in [0, 1)";
  if (!(max_range_sigma_ratio > 0) || !std::isfinite(max_range_sigma_ratio)) {
    return "max_range_sigma_ratio must be a positive number";
  }
  if (size_prior_m && !((*size_prior_m)(0) > 0 && (*size_prior_m)(1) > 0 && size_prior_m->allFinite())) {
    return "size_prior_m must be a positive mean and a positive sigma";
  }
  const auto nonneg = [](double v) { return v >= 0 && std::isfinite(v); };
  if (!nonneg(ground_slope_sigma_rad) || !(ground_slope_sigma_rad < 0.8)) {
    return "ground_slope_sigma_rad must be in [0, 0.8)";
  }
  if (!nonneg(agl_sigma_m)) return "agl_sigma_m must be a number >= 0";
  if (!nonneg(baseline_sigma) || !(baseline_sigma < 1)) return "baseline_sigma must be in [0, 1)";
  if (!nonneg(camera_sigma_m)) return "camera_sigma_m must be a number >= 0";
  if (!nonneg(aim_sigma_fraction) || !(aim_sigma_fraction <= 1)) return "aim_sigma_fraction must be in [0, 1]";
  if (!(test_alpha > 0 && test_alpha < 1)) return "test_alpha must be in (0, 1)";
  if (!(model_alpha > 0 && model_alpha < 1)) return "model_alpha must be in (0, 1)";
  if (!(turn_alpha >= 0 && turn_alpha < 1)) return "turn_alpha must be in [0, 1) (0: no turn model)";
  if (!nonneg(speed_sigma_mps)) return "speed_sigma_mps must be a number >= 0";
  if (!nonneg(velocity_change_sigma_mps)) return "velocity_change_sigma_mps must be a number >= 0";
  for (std::size_t i = 0; i < frames.size(); ++i) {
    for (std::size_t j = i + 1; j < frames.size(); ++j) {
      if (frames[i] == frames[j]) return fmt::format("frames lists frame {} twice", frames[i]);
    }
  }
  return {};
}

namespace {

using detail::Problem;
using detail::Solution;

bool upright(Method m) {
  return m == Method::kStatic || m == Method::kBearingAngle || m == Method::kGround || m == Method::kAuto;
}

// Exactly this many frames for the closed forms; at least this many for the others.
bool exact_count(Method m) { return m == Method::kPaper || m == Method::kStereo || m == Method::kParallel; }

// The frames a closed form (exact_count) takes by default, of n sorted by time (at most 4: kept
// off the heap).
struct Selection {
  std::array<std::size_t, 4> index{};
  std::size_t size = 0;
};
Selection default_selection(Method m, std::size_t n) {
  if (m == Method::kStereo) return {{0, n - 1}, 2};  // the longest baseline
  if (m == Method::kParallel) return {{0, (n - 1) / 2, n - 1}, 3};
  FLYLOC_CHECK(m == Method::kPaper, "the all-frames methods take every frame");
  return {{0, 1, n - 2, n - 1}, 4};  // first two and last two (paper sec. 4)
}

// True if the camera centres of the frames lie on one constant-velocity line, to `tol` times the
// distance flown (plus 1e-9 m).
bool constant_camera_velocity(std::span<const Observation> obs, double tol = 1e-3) {
  if (obs.size() < 3) return true;
  // Least-squares line c0 + v (t - tm) through the camera centres, by sums taken from the first
  // frame (one pass).
  const double t0 = obs.front().time_s;
  const Vec3& c0 = obs.front().camera_position();
  double st = 0, stt = 0, scc = 0;
  Vec3 sc = Vec3::Zero(), stc = Vec3::Zero();
  for (const auto& o : obs) {
    const double dt = o.time_s - t0;
    const Vec3 dc = o.camera_position() - c0;
    st += dt;
    stt += dt * dt;
    sc += dc;
    stc += dt * dc;
    scc += dc.squaredNorm();
  }
  const auto n = static_cast<double>(obs.size());
  const double tm = st / n;
  const Vec3 cm = sc / n;
  const double Stt = stt - st * tm;
  const Vec3 Stc = stc - tm * sc;
  const Vec3 v = Stc / Stt;
  const double extent = (obs.back().camera_position() - c0).norm();
  const double thr = tol * extent + 1e-9;
  // The line's residual sum of squares: where it exceeds 3 n thr^2 (and a bound on its rounding),
  // some frame's largest coordinate residual exceeds thr, and the worst need not be found.
  const double rss = (scc - cm.dot(sc)) - v.dot(Stc);
  if (rss > 3 * n * thr * thr + 1e-12 * scc) return false;
  double worst = 0;
  for (const auto& o : obs) {
    worst = std::max(worst, (cm + v * (o.time_s - t0 - tm) - (o.camera_position() - c0)).cwiseAbs().maxCoeff());
  }
  return worst <= thr;
}

// Whether the bearings could fix the range anywhere along the last ray: the information of the
// method's model at points 3 to 300 m along it (at rest) is regular there with a range 1-sigma
// within max_range_sigma_ratio of the range. A camera flying along the line of sight sees every
// point of that line on one bearing, so no range passes (math.md sec. 8.2).
bool bearings_can_fix_range(const Problem& p, const detail::MotionModel& model) {
  const Observation& last = p.obs.back();
  for (const double r : {3.0, 10.0, 30.0, 100.0, 300.0}) {
    Vec6 s;
    s << last.camera_position() + r * last.b_world(), Vec3::Zero();
    double rc = 0;
    // (inverse_above: the same verdict as the eigenvalues', without them where a bound decides.)
    const auto inv = detail::inverse_above(detail::information(p.obs, s, p.ref.time_s, model), p.options->min_rcond, &rc);
    if (!inv) continue;
    TargetState st;
    st.position = s.head<3>();
    const Mat6 cov = model.G * *inv * model.G.transpose();
    st.covariance = 0.5 * (cov + cov.transpose());
    const double range = (st.position - p.ref.camera_position).norm();
    if (range_sigma(st, p.ref.camera_position) <= p.options->max_range_sigma_ratio * range) return true;
  }
  return false;
}

Estimate finalize(Method method, const Problem& p, Solution sol) {
  Estimate e;
  e.method = std::string(to_string(method));
  e.frames_used.reserve(p.obs.size());
  for (const auto& o : p.obs) e.frames_used.push_back(o.frame);
  e.state.frame = p.ref.frame;
  e.state.time_s = p.ref.time_s;
  e.iterations = sol.iterations;
  e.cost = sol.cost;
  e.model = sol.model.dof() == 3 ? "static" : "constant_velocity";
  e.covariance_first_order = method != Method::kMle;
  e.status = sol.status;
  // A solve that failed on data that cannot fix the range: the geometry is the answer.
  const auto unfixable = [&](const std::string& why) {
    if (bearings_can_fix_range(p, method == Method::kStereo ? detail::MotionModel::stationary()
                                                            : detail::MotionModel::full())) {
      return false;
    }
    e.status = Status::kUnobservable;
    e.message = fmt::format("the bearings do not determine the range anywhere from 3 to 300 m along the last "
                            "ray (the camera moves along the line of sight); the size of the boxes under an "
                            "accelerating camera (methods bearing-angle and auto), the camera's height above "
                            "the ground or a prior on the object's size would ({})",
                            why);
    return true;
  };
  if (sol.status == Status::kFailed && unfixable(sol.message)) return e;
  if (sol.status != Status::kOk) {
    e.message = std::move(sol.message);
    if (sol.status == Status::kUnobservable && constant_camera_velocity(p.obs)) {
      e.message += "; the camera moved at constant velocity over these frames, which leaves the "
                   "depth ambiguous (paper sec. 3.4): the drone must accelerate";
    }
    return e;
  }
  if (!sol.s.allFinite()) {
    e.status = Status::kFailed;
    e.message = "the solution is not finite";
    return e;
  }
  const auto& opt = *p.options;
  std::optional<detail::MatS> computed;
  if (!sol.information) computed = detail::information(p.obs, sol.s, p.ref.time_s, sol.model, sol.weights, p.prep);
  const detail::MatS& info = sol.information ? *sol.information : *computed;
  double rc = 0;
  const auto info_inv = detail::inverse_above(info, opt.min_rcond, &rc);
  if (!info_inv) {
    e.status = Status::kUnobservable;
    e.message = fmt::format("the bearings do not determine the state (information matrix "
                            "reciprocal condition {:.1e})",
                            rc);
    if (constant_camera_velocity(p.obs)) {
      e.message += ": the camera moved at constant velocity over these frames, which leaves the "
                   "depth ambiguous (paper sec. 3.4); the drone must accelerate";
    }
    return e;
  }
  const detail::MatS& cov_theta = sol.cov_theta ? *sol.cov_theta : *info_inv;
  // (The full model's G is the identity: the dynamic-size product costs more than the rest.)
  const Mat6 cov = sol.model.identity() ? Mat6(cov_theta) : Mat6(sol.model.G * cov_theta * sol.model.G.transpose());
  e.state.position = sol.s.head<3>();
  e.state.velocity = sol.s.tail<3>();
  e.state.covariance = 0.5 * (cov + cov.transpose());
  const Vec3 los = e.state.position - p.ref.camera_position;
  e.range_m = los.norm();
  const double sigma_r = range_sigma(e.state, p.ref.camera_position);
  if (!(sigma_r <= opt.max_range_sigma_ratio * e.range_m)) {
    e.status = Status::kUnobservable;
    e.message = fmt::format("the range is not determined: 1-sigma {:.3g} m at {:.3g} m", sigma_r,
                            e.range_m);
    return e;
  }
  for (std::size_t i = 0; i < p.obs.size(); ++i) {
    const Observation& o = p.obs[i];
    if (!sol.require_in_front_everywhere && o.frame != p.obs.back().frame) continue;
    const Vec3 d = e.state.position_at(o.time_s) - o.camera_position();
    // (The methods that come here have their frames prepared: prep[i].b is o.b_world().)
    if (!(p.prep[i].b.dot(d) > 0)) {
      const std::string why = fmt::format("the solution lies behind the camera at frame {}", o.frame);
      if (unfixable(why)) return e;
      e.status = Status::kFailed;
      e.message = why;
      return e;
    }
  }
  // "{} frames; range {:.2f} m +- {:.2f} m (1 sigma); {}", assembled by hand: every ok answer
  // formats it, and fmt's fixed-precision numbers cost more than a closed-form solve.
  e.message.reserve(48 + sol.message.size());
  e.message += std::to_string(p.obs.size());
  e.message += " frames; range ";
  detail::append_number(&e.message, e.range_m, std::chars_format::fixed, 2);
  e.message += " m +- ";
  detail::append_number(&e.message, sigma_r, std::chars_format::fixed, 2);
  e.message += " m (1 sigma); ";
  e.message += sol.message;
  return e;
}

}  // namespace

ReferenceFrame reference_at(const Observation& o) { return {o.frame, o.time_s, o.camera_position()}; }

Estimate estimate(Method method, std::span<const Observation> observations,
                  const EstimateOptions& options) {
  Estimate e;
  e.method = std::string(to_string(method));
  if (const auto bad = options.validate(); !bad.empty()) {
    e.status = Status::kFailed;
    e.message = "invalid options: " + bad;
    return e;
  }
  // Non-finite input would otherwise end as a geometric diagnosis ("constant velocity"). Each
  // frame's validity, two at a time (the full checks only where the quick one fails), then whether
  // the frames come in time order already, as they usually do.
  for (std::size_t i = 0; i < observations.size(); i += 2) {
    const std::size_t last = std::min(i + 2, observations.size());
    if (last == i + 2 && detail::plainly_valid_pair(observations[i], observations[i + 1])) continue;
    for (std::size_t k = i; k < last; ++k) {
      if (const auto bad = observation_problem(observations[k]); !bad.empty()) {
        e.status = Status::kFailed;
        e.message = fmt::format("invalid input at frame {}: {}", observations[k].frame, bad);
        return e;
      }
    }
  }
  bool in_order = true;
  std::size_t same_frame = 0;  // in order: the first frame whose number repeats the one before
  for (std::size_t i = 1; i < observations.size(); ++i) {
    if (!(observations[i - 1].time_s < observations[i].time_s)) in_order = false;
    if (same_frame == 0 && observations[i - 1].frame == observations[i].frame) same_frame = i;
  }
  // Out of order: sorted through pointers (stable, so that equal times keep their order).
  std::vector<const Observation*> sorted;
  if (!in_order) {
    sorted.resize(observations.size());
    for (std::size_t i = 0; i < sorted.size(); ++i) sorted[i] = &observations[i];
    std::stable_sort(sorted.begin(), sorted.end(),
                     [](const Observation* a, const Observation* b) { return a->time_s < b->time_s; });
  }
  const auto at = [&](std::size_t i) -> const Observation& { return in_order ? observations[i] : *sorted[i]; };
  const std::size_t count = observations.size();
  // (In order, the times increase: only a repeated number can fail, found above.)
  for (std::size_t i = in_order ? (same_frame ? same_frame : count) : 1; i < count; ++i) {
    if (at(i).frame == at(i - 1).frame || !(at(i).time_s > at(i - 1).time_s)) {
      e.status = Status::kFailed;
      e.message = fmt::format("frames {} and {} have the same time or number", at(i - 1).frame, at(i).frame);
      return e;
    }
  }

  Problem p;
  p.options = &options;
  const auto need = static_cast<std::size_t>(min_frames(method));
  if (!options.frames.empty()) {
    for (int f : options.frames) {
      std::size_t i = 0;
      while (i < count && at(i).frame != f) ++i;
      if (i == count) {
        e.status = Status::kInsufficient;
        e.message = fmt::format("frame {} was asked for but the target was not seen in it", f);
        return e;
      }
      p.own.push_back(at(i));
    }
    std::sort(p.own.begin(), p.own.end(),
              [](const Observation& a, const Observation& b) { return a.time_s < b.time_s; });
    p.use_own();
    if (exact_count(method) && p.obs.size() != need) {
      e.status = Status::kInsufficient;
      e.message = fmt::format("{} uses exactly {} frames; {} were given", to_string(method), need,
                              p.obs.size());
      return e;
    }
  } else if (count >= need) {
    if (exact_count(method)) {
      const Selection sel = default_selection(method, count);
      p.own.reserve(sel.size);
      for (std::size_t k = 0; k < sel.size; ++k) p.own.push_back(at(sel.index[k]));
      p.use_own();
    } else if (in_order) {
      p.obs = observations;
    } else {
      p.own.reserve(count);
      for (std::size_t i = 0; i < count; ++i) p.own.push_back(at(i));
      p.use_own();
    }
  }
  if (p.obs.size() < need) {
    e.status = Status::kInsufficient;
    e.message = fmt::format("{} needs at least {} frames; the target was seen in {}",
                            to_string(method), need, options.frames.empty() ? count : p.obs.size());
    for (const auto& o : p.obs) e.frames_used.push_back(o.frame);
    return e;
  }
  if (options.reference) {
    p.ref = *options.reference;
  } else {
    p.ref = reference_at(p.obs.back());
  }

  // (The upright methods prepare the frames only where they need the linear solution.)
  if (upright(method)) return detail::solve_upright(method, p);
  p.prep = detail::prepare(p.obs);
  // Paper sec. 3.4: a camera at constant velocity sees a moving target's whole family of scaled
  // trajectories C(t) + k (P(t) - C(t)) identically, whatever the data (docs/math.md §8.1).
  if (method != Method::kStereo && constant_camera_velocity(p.obs, 1e-9)) {
    e.status = Status::kUnobservable;
    e.message = "the camera moved at constant velocity over these frames, which leaves the depth "
                "of a moving target ambiguous (paper sec. 3.4): the drone must accelerate";
    for (const auto& o : p.obs) e.frames_used.push_back(o.frame);
    e.state.frame = p.ref.frame;
    e.state.time_s = p.ref.time_s;
    return e;
  }

  Solution sol;
  switch (method) {
    case Method::kPaper: sol = detail::solve_paper(p); break;
    case Method::kStereo: sol = detail::solve_stereo(p); break;
    case Method::kParallel: sol = detail::solve_parallel(p); break;
    case Method::kLinear: sol = detail::solve_linear(p); break;
    case Method::kMle: sol = detail::solve_mle(p); break;
    default: break;  // upright methods returned above
  }
  return finalize(method, p, std::move(sol));
}

}  // namespace flyloc
