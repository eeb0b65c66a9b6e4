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
  kMle,       ///< all frames, maximum likelihood on the bearings (default)
};
[[nodiscard]] std::string_view to_string(Method m);
[[nodiscard]] std::optional<Method> parse_method(std::string_view name);
/// Names of all methods, in the order of the enum ("paper", "stereo", ...).
[[nodiscard]] std::vector<std::string> method_names();
/// Fewest frames the method accepts.
[[nodiscard]] int min_frames(Method m);

enum class RobustLoss { kNone, kHuber, kCauchy };

/// Where the state is reported. When absent: the last frame used.
struct ReferenceFrame {
  int frame = 0;
  double time_s = 0;
  Vec3 camera_position = Vec3::Zero();  ///< camera centre at that frame, for range_m
};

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

  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// Runs one method on the observations of one target.
[[nodiscard]] Estimate estimate(Method method, std::span<const Observation> observations,
                                const EstimateOptions& options = {});

}  // namespace flyloc
