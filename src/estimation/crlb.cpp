#include "flyloc/estimation/crlb.hpp"

#include "model.hpp"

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

}  // namespace flyloc
