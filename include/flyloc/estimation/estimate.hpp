#pragma once
/// What every estimator returns: the target's state at a reference time, its covariance, and a
/// status that says whether the data support a number at all (docs/method.md).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "flyloc/core/types.hpp"

namespace flyloc {

enum class Status {
  kOk,            ///< a state with an honest covariance
  kUnobservable,  ///< the geometry cannot determine the state (e.g. constant drone velocity)
  kInsufficient,  ///< fewer usable frames than the method needs
  kFailed,        ///< a numerical failure (no convergence, invalid root, non-finite result)
};
[[nodiscard]] std::string_view to_string(Status s);

/// Constant-velocity target state at a reference time: p(t) = position + velocity (t - time_s).
struct TargetState {
  int frame = 0;        ///< reference frame
  double time_s = 0;    ///< reference time
  Vec3 position = Vec3::Zero();   ///< p_world_target at time_s, m
  Vec3 velocity = Vec3::Zero();   ///< v_world_target, m/s
  Mat6 covariance = Mat6::Zero(); ///< of (position, velocity); m^2, m^2/s, m^2/s^2

  [[nodiscard]] Vec3 position_at(double t) const { return position + velocity * (t - time_s); }
  [[nodiscard]] Vec6 vector() const {
    Vec6 s;
    s << position, velocity;
    return s;
  }
};

struct Estimate {
  Status status = Status::kFailed;
  std::string message;     ///< always set; safe to show a user
  std::string method;      ///< "paper", "stereo", "parallel", "linear", "mle"
  TargetState state;       ///< meaningful only when status == kOk
  double range_m = 0;      ///< |position - camera position at the reference frame|
  std::vector<int> frames_used;
  int iterations = 0;      ///< iterative methods; 0 otherwise
  double cost = 0;         ///< final 0.5 * sum of squared whitened residuals (mle), else 0

  [[nodiscard]] bool ok() const { return status == Status::kOk; }
};

}  // namespace flyloc
