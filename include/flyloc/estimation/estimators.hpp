#pragma once
/// The estimators. All take the same observations and options and return an Estimate; the
/// model, assumptions, minimum frames and failure modes of each are in docs/method.md.
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "flyloc/estimation/estimate.hpp"
#include "flyloc/estimation/observation.hpp"

namespace flyloc {

enum class Method {
  kPaper,     ///< the paper's 4-image cubic (corrected), horizontal plane
  kStereo,    ///< stationary target, 2 frames (classical two-view)
  kParallel,  ///< target moving parallel to the flight line, 3 frames
  kLinear,    ///< all frames, pseudo-linear least squares
  kMle,       ///< all frames, maximum likelihood on the bearings, constant velocity
  kStatic,    ///< all frames, maximum likelihood, stationary target (triangulation)
  kBearingAngle,  ///< all frames, bearings + box size with the height unknown, constant velocity
  kGround,    ///< all frames, bearings + size + the ground, constant velocity on the ground
  kAuto,      ///< the model and cues the data support, chosen by a likelihood-ratio test (default)
};
[[nodiscard]] std::string_view to_string(Method m);
[[nodiscard]] std::optional<Method> parse_method(std::string_view name);
/// Names of all methods, in the order of the enum ("paper", "stereo", ...).
[[nodiscard]] std::vector<std::string> method_names();
/// Fewest frames the method accepts.
[[nodiscard]] int min_frames(Method m);
/// Whether the method is a likelihood method, which takes a robust loss (not the closed forms
/// paper, stereo, parallel, nor linear).
[[nodiscard]] bool takes_loss(Method m);
/// Whether the method uses the upright-object cues (ground, size prior): the likelihood methods
/// but mle, which uses the bearings alone.
[[nodiscard]] bool takes_cues(Method m);

enum class RobustLoss { kNone, kHuber, kCauchy };
/// "none", "huber", "cauchy" (the --loss values).
[[nodiscard]] std::string_view to_string(RobustLoss l);
[[nodiscard]] std::optional<RobustLoss> parse_loss(std::string_view name);

/// Where the state is reported. When absent: the last frame used.
struct ReferenceFrame {
  int frame = 0;
  double time_s = 0;
  Vec3 camera_position = Vec3::Zero();  ///< camera centre at that frame, for range_m
};

/// The reference at an observation: its frame, time and camera centre. estimate() reports at
/// reference_at(its last observation used) when EstimateOptions::reference is absent.
[[nodiscard]] ReferenceFrame reference_at(const Observation& o);

struct EstimateOptions {
  /// Frames to use (must be present among the observations). Empty: the method's default choice
  /// (paper: first two and last two; stereo: first and last; parallel: first, middle, last;
  /// linear and mle: all).
  std::vector<int> frames;
  std::optional<ReferenceFrame> reference;
  // mle
  int max_iterations = 50;
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale = 2.0;  ///< in units of the whitened residual (i.e. sigmas)
  // observability: the information matrix, Jacobi-scaled, must have reciprocal condition
  // number above min_rcond, and the 1-sigma range uncertainty must stay below
  // max_range_sigma_ratio * range. Otherwise the status is kUnobservable.
  double min_rcond = 1e-12;
  double max_range_sigma_ratio = 1.0;
  // cues of the upright-object likelihood (static, bearing-angle, ground, auto; docs/method.md)
  /// A prior on the object's height H, m: (mean, sigma). Absent: H is unknown.
  std::optional<Vec2> size_prior_m;
  /// 1-sigma of the ground's slope between camera and target, rad, and of the height above ground.
  double ground_slope_sigma_rad = 0.02;
  double agl_sigma_m = 0.1;
  /// 1-sigma relative error of the distances between the camera positions (the telemetry's
  /// scale: GPS noise over the baseline, visual-odometry scale drift). A nuisance state eps with
  /// this prior: camera i sits at c_ref + (1 + eps)(c_i - c_ref). 0: the telemetry's scale is exact.
  double baseline_sigma = 0.02;
  /// 1-sigma noise of each frame's camera position, m per axis (white): weighs each bearing by
  /// the target's distance as well as the pixel noise.
  double camera_sigma_m = 0.1;
  /// The box centre is on the object's visible side, not at its centre: the position covariance
  /// gains (this fraction of the object's width)^2 per axis (the horizontal ones where the ground
  /// cue gives the height). 0: the box centre is the centre.
  double aim_sigma_fraction = 0.25;
  /// Significance of the fit test: a fit's residuals reject the assumed noise (then the covariance
  /// is inflated) below this p-value.
  double test_alpha = 0.01;
  /// auto keeps the static model unless the likelihood-ratio test of the moving model's
  /// improvement has a p-value below this.
  double model_alpha = 0.01;
  /// auto's moving answer turns (a turn rate as one more state) where the score test at the
  /// constant-velocity solution has a p-value below model_alpha and the likelihood ratio one
  /// below this: a turn moves the answer along its weakest direction, the range, and near the
  /// depth ambiguity the ratio's tail is far heavier than chi-square(1)'s (docs/math.md §11.17).
  /// 0: no turn model.
  double turn_alpha = 1e-8;
  /// When auto keeps the static model, a slow motion the test could not detect still moves the
  /// answer: its covariance is the moving model's at the static solution with a prior
  /// N(0, speed_sigma_mps^2) on each velocity component. 0: the static model's own covariance.
  double speed_sigma_mps = 2.5;
  /// When auto answers with a moving model, a change of the target's velocity that model does not
  /// have (a braking car, a walker's steps) still moves the answer: its covariance adds what a
  /// constant acceleration does to it, with the prior N(0, (velocity_change_sigma_mps / T)^2) on
  /// each axis the model moves along (T: the frames' time span). 0: the moving model's own.
  double velocity_change_sigma_mps = 0.5;
  /// auto with loss kNone: where the residuals reject the plain fit, refit with a Cauchy loss
  /// (loss_scale) and report that one if it rejects frames and the rest pass the fit test.
  bool robust_retry = true;
  /// auto: where the residuals still reject one motion over all the frames (a manoeuvre), answer
  /// from the longest recent half, quarter, ... of them (at least 8 frames) whose fit passes.
  bool manoeuvre_windows = true;

  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// Runs one method on the observations of one target.
[[nodiscard]] Estimate estimate(Method method, std::span<const Observation> observations,
                                const EstimateOptions& options = {});

}  // namespace flyloc
