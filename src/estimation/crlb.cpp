#include "flyloc/estimation/crlb.hpp"

#include <algorithm>

#include "model.hpp"
#include "solvers.hpp"

namespace flyloc {

Mat6 fisher_information(const TargetState& state, std::span<const Observation> observations) {
  return detail::information(observations, state.vector(), state.time_s,
                             detail::MotionModel::full());
}

std::optional<Mat6> crlb(const TargetState& truth, std::span<const Observation> observations,
                         double min_rcond) {
  const Mat6 info = fisher_information(truth, observations);
  double rcond = 0;
  const auto inv = detail::inverse_with_rcond(info, &rcond);
  if (!inv || rcond < min_rcond) return std::nullopt;
  return Mat6(*inv);
}

std::optional<Mat6> upright_crlb(Method method, const TargetState& truth, double height_m,
                                 std::span<const Observation> observations, const EstimateOptions& options,
                                 double turn_rate_rad_s) {
  if (!(method == Method::kStatic || method == Method::kBearingAngle || method == Method::kGround ||
        method == Method::kAuto) ||
      observations.empty() || !(height_m > 0)) {
    return std::nullopt;
  }
  detail::Problem p;
  p.options = &options;
  p.own.assign(observations.begin(), observations.end());
  std::stable_sort(p.own.begin(), p.own.end(),
                   [](const Observation& a, const Observation& b) { return a.time_s < b.time_s; });
  p.use_own();
  p.ref = {p.obs.back().frame, p.obs.back().time_s, p.obs.back().camera_position()};
  p.prep = detail::prepare(p.obs);
  if (turn_rate_rad_s != 0 && method == Method::kAuto) {  // the turning truth at the last observation
    return detail::upright_crlb(method, p, truth.position, truth.velocity, height_m, turn_rate_rad_s);
  }
  return detail::upright_crlb(method, p, truth.position_at(p.ref.time_s), truth.velocity, height_m);
}

}  // namespace flyloc
