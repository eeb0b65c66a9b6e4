#include "flyloc/pipeline/frames.hpp"

#include <algorithm>

namespace flyloc {

std::optional<Pose3> pose_at_time(const Telemetry& telemetry, double t) {
  const auto& s = telemetry.samples;
  if (s.empty() || t < s.front().time_s || t > s.back().time_s) return std::nullopt;
  auto hi = std::lower_bound(s.begin(), s.end(), t,
                             [](const CameraSample& a, double v) { return a.time_s < v; });
  if (hi == s.begin()) return hi->T_world_cam;
  const auto lo = hi - 1;
  const double w = (t - lo->time_s) / (hi->time_s - lo->time_s);
  Pose3 T;
  T.t = (1 - w) * lo->T_world_cam.t + w * hi->T_world_cam.t;
  const Quat qa(lo->T_world_cam.R), qb(hi->T_world_cam.R);
  T.R = qa.slerp(w, qb).toRotationMatrix();
  return T;
}

}  // namespace flyloc
