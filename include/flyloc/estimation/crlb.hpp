#pragma once
/// Fisher information and the Cramer-Rao bound of the constant-velocity bearing model
/// (docs/method.md, "Likelihood"). The residual of frame n is the predicted unit direction
/// projected on the tangent plane of the measured bearing; its noise comes from cov_b_cam.
#include <span>

#include "flyloc/core/types.hpp"
#include "flyloc/estimation/estimate.hpp"
#include "flyloc/estimation/estimators.hpp"
#include "flyloc/estimation/observation.hpp"

namespace flyloc {

/// Fisher information of (position, velocity) at state.time_s, evaluated at `state`,
/// using the poses, times and noise of `observations` (their measured bearings are not used:
/// the tangent planes are those of the predicted bearings).
[[nodiscard]] Mat6 fisher_information(const TargetState& state,
                                      std::span<const Observation> observations);

/// CRLB = inverse Fisher information; empty if the information is singular
/// (Jacobi-scaled reciprocal condition number, from the eigenvalues, below min_rcond).
[[nodiscard]] std::optional<Mat6> crlb(const TargetState& truth,
                                       std::span<const Observation> observations,
                                       double min_rcond = 1e-12);

/// CRLB of (position, velocity) at the last observation's time for the model that an
/// upright-object method fits (docs/math.md §11): `static` (the static model), `bearing-angle`
/// (3D constant velocity, size), `ground` (constant velocity on the ground, size, ground), `auto`
/// (static when truth.velocity is zero, else constant velocity on the ground with boxes, in 3D
/// without), each with the cues `options` and the observations support (boxes: size; agl: ground;
/// a size prior). `truth` is the object's centre at truth.time_s, `height_m` its height. The
/// nuisances (telemetry scale, ground slope) are at their prior means and marginalised. Empty
/// for another method, an observation behind the camera, or a singular information.
/// turn_rate_rad_s != 0 (auto with boxes and a moving truth; ignored for the other methods): the
/// bound of the turning model ("ground_constant_turn"), truth.velocity the velocity at the last
/// observation's time and truth.position the centre there.
[[nodiscard]] std::optional<Mat6> upright_crlb(Method method, const TargetState& truth, double height_m,
                                               std::span<const Observation> observations,
                                               const EstimateOptions& options = {}, double turn_rate_rad_s = 0);

}  // namespace flyloc
