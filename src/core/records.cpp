#include "flyloc/core/records.hpp"

#include <algorithm>

namespace flyloc {

const CameraSample* Telemetry::find(int frame) const {
  auto it = std::lower_bound(samples.begin(), samples.end(), frame,
                             [](const CameraSample& s, int f) { return s.frame < f; });
  if (it != samples.end() && it->frame == frame) return &*it;
  return nullptr;
}

}  // namespace flyloc
