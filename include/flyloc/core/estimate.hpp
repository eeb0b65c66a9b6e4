#pragma once
/// What every estimator returns (a plain record, in core so that io and report read it without the
/// solvers): the target's state at a reference time, its covariance, and a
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

/// How well the final residuals agree with the assumed noise (auto, static, bearing-angle, ground).
struct FitTest {
  double chi2 = 0;     ///< sum of squared whitened residuals at the optimum
  int dof = 0;         ///< residuals minus estimated parameters
  double p_value = 1;  ///< P(chi2_dof >= chi2): small when the residuals reject the model
  /// sqrt(chi2 / dof) when the residuals rejected the assumed noise and the covariance was
  /// inflated by its square; absent otherwise.
  std::optional<double> noise_scale;
  /// The loss of the fit: "none", "huber" or "cauchy" (auto may have switched to "cauchy").
  std::string loss = "none";
};

/// One cue of the likelihood and its share of the information: tr(C I_cue), normalized over the
/// cues so that the shares sum to 1 (docs/math.md §11).
struct CueShare {
  std::string cue;   ///< "bearings", "size", "ground", "size_prior"
  double share = 0;
};

/// The physical height of the upright object, when estimated.
struct SizeEstimate {
  double value_m = 0;
  double sigma_m = 0;
};

/// The turn rate of a target turning on the ground (model "ground_constant_turn"),
/// counterclockwise seen from above.
struct TurnRateEstimate {
  double value_deg_s = 0;
  double sigma_deg_s = 0;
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
  /// The motion model the state assumes: "static", "constant_velocity",
  /// "ground_constant_velocity" (constant velocity with the base on the ground) or
  /// "ground_constant_turn" (on the ground at a constant speed and turn rate; the velocity is the
  /// one at the reference frame).
  std::string model = "constant_velocity";
  std::vector<CueShare> cues;          ///< the cues of the likelihood (empty: closed forms, linear)
  std::optional<SizeEstimate> size_m;  ///< the object's height, when the size cue was used
  std::optional<TurnRateEstimate> turn_rate;  ///< model "ground_constant_turn" only
  std::vector<int> rejected_frames;    ///< frames the robust fit left out as outliers
  std::optional<FitTest> fit;          ///< goodness of fit, for the likelihood methods
  /// true: the covariance is a first-order propagation, not checked against the errors (linear,
  /// paper, stereo, parallel); see docs/method.md.
  bool covariance_first_order = false;

  [[nodiscard]] bool ok() const { return status == Status::kOk; }
};

}  // namespace flyloc
