#include "target_path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "flyloc/core/rotation.hpp"
#include "random.hpp"

namespace flyloc::sim::detail {
namespace {

constexpr double kErraticStep = 0.01;         // s
constexpr double kMaxErraticSteps = 1 << 20;  // bounds memory for long or far-off time spans

}  // namespace

TargetPath::TargetPath(const TargetOptions& target, std::uint64_t seed, double t_begin,
                       double t_end)
    : target_(target) {
  if (target.motion != TargetMotion::kErratic) return;
  const double t_ref = target.reference_time_s;
  const double t_lo = std::min(t_begin, t_ref), t_hi = std::max(t_end, t_ref);
  step_ = std::max(kErraticStep, (t_hi - t_lo) / kMaxErraticSteps);
  const auto n_back = static_cast<std::ptrdiff_t>(std::ceil((t_ref - t_lo) / step_));
  const auto n_fwd = static_cast<std::ptrdiff_t>(std::ceil((t_hi - t_ref) / step_));
  ref_index_ = n_back;
  const auto n = static_cast<std::size_t>(n_back + n_fwd + 2);  // +1: interpolation needs i + 1
  grid_v_.assign(n, target.velocity);
  grid_p_.assign(n, target.position);

  // Exact discretisation of the OU deviation d (zero at t_ref): d' = rho d + sigma sqrt(1-rho^2) n,
  // with the stationary std dev sigma = a T_c (the mean-reverting acceleration -d/T_c has std a).
  const double rho = std::exp(-step_ / kErraticCorrelationTime);
  const double sigma = target.erratic_accel_mps2 * kErraticCorrelationTime;
  const double kick = sigma * std::sqrt(1 - rho * rho);
  Rng rng(seed, Stream::kMotion, target.id);
  const auto ref = static_cast<std::size_t>(ref_index_);
  Vec3 d = Vec3::Zero();
  for (std::size_t i = ref + 1; i < n; ++i) {  // forward first, then backward: the draw order
    d = rho * d + kick * Vec3(rng.normal(), rng.normal(), 0.0);  // horizontal: stays on the ground
    grid_v_[i] = target.velocity + d;
    grid_p_[i] = grid_p_[i - 1] + step_ / 2 * (grid_v_[i - 1] + grid_v_[i]);
  }
  d.setZero();
  for (std::size_t i = ref; i-- > 0;) {
    d = rho * d + kick * Vec3(rng.normal(), rng.normal(), 0.0);
    grid_v_[i] = target.velocity + d;
    grid_p_[i] = grid_p_[i + 1] - step_ / 2 * (grid_v_[i] + grid_v_[i + 1]);
  }
}

TargetState TargetPath::at(double t) const {
  const double dt = t - target_.reference_time_s;
  switch (target_.motion) {
    case TargetMotion::kStationary: return {target_.position, Vec3::Zero()};
    case TargetMotion::kLinear: return {target_.position + dt * target_.velocity, target_.velocity};
    case TargetMotion::kCurved: return curved_at(t);
    case TargetMotion::kErratic: return erratic_at(t);
  }
  return {};
}

// The heading turns at w while turn_start <= t <= turn_end and is held outside: v(t) = Rz(phi(t))
// v0 with phi(t) = w (clip(t) - clip(t_ref)). On a turning stretch [a, b] the displacement is
// Rz(phi(a)) (b - a) [[A, -B], [B, A]] v0, with A = sin(th)/th, B = (1 - cos th)/th, th = w (b - a);
// on a straight one Rz(phi(a)) (b - a) v0.
TargetState TargetPath::curved_at(double t) const {
  const double w = deg2rad(target_.turn_rate_deg_s);
  const double t0 = target_.turn_start_s.value_or(-std::numeric_limits<double>::infinity());
  const double t1 = target_.turn_end_s.value_or(std::numeric_limits<double>::infinity());
  const double tr = target_.reference_time_s;
  const auto clip = [&](double x) { return std::clamp(x, t0, t1); };
  const Vec3& v0 = target_.velocity;
  const auto heading = [&](double x) { return w * (clip(x) - clip(tr)); };
  // Displacement over [a, b], a <= b, split where the turn starts and ends.
  const auto displacement = [&](double a, double b) {
    Vec2 d = Vec2::Zero();
    const double cuts[4] = {a, std::clamp(t0, a, b), std::clamp(t1, a, b), b};
    for (int k = 0; k < 3; ++k) {
      const double lo = cuts[k], hi = cuts[k + 1];
      if (!(hi > lo)) continue;
      const double mid = 0.5 * (lo + hi);
      const bool turning = mid >= t0 && mid <= t1;
      Vec2 local = v0.head<2>();
      if (turning) {
        const double th = w * (hi - lo);
        const double A = th == 0.0 ? 1.0 : std::sin(th) / th;
        const double B = th == 0.0 ? 0.0 : 2 * std::pow(std::sin(th / 2), 2) / th;
        local = Vec2(A * v0.x() - B * v0.y(), B * v0.x() + A * v0.y());
      }
      d += (hi - lo) * (Eigen::Rotation2Dd(heading(lo)) * local);
    }
    return d;
  };
  const Vec2 dxy = t >= tr ? displacement(tr, t) : Vec2(-displacement(t, tr));
  const Vec2 vxy = Eigen::Rotation2Dd(heading(t)) * v0.head<2>();
  return {target_.position + Vec3(dxy.x(), dxy.y(), (t - tr) * v0.z()), Vec3(vxy.x(), vxy.y(), v0.z())};
}

// Velocity linear between grid points, so position (its integral) is piecewise quadratic and
// agrees with the grid's trapezoid sums: continuous everywhere.
TargetState TargetPath::erratic_at(double t) const {
  const double x = (t - target_.reference_time_s) / step_ + static_cast<double>(ref_index_);
  const double last = static_cast<double>(grid_v_.size() - 2);
  const auto i = static_cast<std::size_t>(std::clamp(std::floor(x), 0.0, last));
  const double delta = t - (target_.reference_time_s +
                            (static_cast<double>(i) - static_cast<double>(ref_index_)) * step_);
  const Vec3 slope = (grid_v_[i + 1] - grid_v_[i]) / step_;
  return {grid_p_[i] + delta * grid_v_[i] + delta * delta / 2 * slope,
          grid_v_[i] + delta * slope};
}

}  // namespace flyloc::sim::detail
