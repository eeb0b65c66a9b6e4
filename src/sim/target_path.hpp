#pragma once
// Position and velocity of one target over time (docs/simulator.md sec. 3).
#include <cstdint>
#include <vector>

#include "flyloc/sim/scenario.hpp"

namespace flyloc::sim::detail {

struct TargetState {
  Vec3 p = Vec3::Zero();
  Vec3 v = Vec3::Zero();
};

class TargetPath {
 public:
  // A kErratic path is drawn on a grid that covers [t_begin, t_end] and the reference time.
  TargetPath(const TargetOptions& target, std::uint64_t seed, double t_begin, double t_end);

  [[nodiscard]] TargetState at(double t) const;

 private:
  [[nodiscard]] TargetState curved_at(double t) const;
  [[nodiscard]] TargetState erratic_at(double t) const;

  TargetOptions target_;
  // kErratic only: velocity and position at t_ref + (i - ref_index_) * step_.
  double step_ = 0.0;
  std::ptrdiff_t ref_index_ = 0;
  std::vector<Vec3> grid_v_, grid_p_;
};

}  // namespace flyloc::sim::detail
