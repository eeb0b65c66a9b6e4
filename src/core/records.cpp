#include "flyloc/core/records.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace flyloc {
namespace {
std::string number_text(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}
}  // namespace

GeodeticProblem geodetic_problem(const Geodetic& g) {
  if (!(std::isfinite(g.lat_deg) && std::abs(g.lat_deg) <= 90)) {
    return {"lat_deg", "latitude " + number_text(g.lat_deg) + " deg is outside [-90, 90]"};
  }
  if (!(std::isfinite(g.lon_deg) && std::abs(g.lon_deg) <= 180)) {
    return {"lon_deg", "longitude " + number_text(g.lon_deg) + " deg is outside [-180, 180]"};
  }
  if (!(std::isfinite(g.alt_m) && g.alt_m >= kMinAltitudeM && g.alt_m <= kMaxAltitudeM)) {
    return {"alt_m", "altitude " + number_text(g.alt_m) + " m is outside [" + number_text(kMinAltitudeM) +
                         ", " + number_text(kMaxAltitudeM) + "] m"};
  }
  return {};
}


const CameraSample* Telemetry::find(int frame) const {
  auto it = std::lower_bound(samples.begin(), samples.end(), frame,
                             [](const CameraSample& s, int f) { return s.frame < f; });
  if (it != samples.end() && it->frame == frame) return &*it;
  return nullptr;
}

}  // namespace flyloc
