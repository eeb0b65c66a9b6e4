#include "flyloc/pipeline/wind.hpp"

namespace flyloc {

Telemetry correct_baselines_for_wind(Telemetry baselines, double wind_mps, const Vec3& along) {
  if (baselines.samples.empty() || wind_mps == 0) return baselines;
  const double t0 = baselines.samples.front().time_s;
  const Vec3 u = along.normalized();
  for (auto& s : baselines.samples) s.T_world_cam.t += wind_mps * (s.time_s - t0) * u;
  return baselines;
}

}  // namespace flyloc
