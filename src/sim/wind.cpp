// Wind drift: docs/simulator.md sec. 2.1.
#include <cmath>

#include "flyloc/sim/scenario.hpp"
#include "random.hpp"

namespace flyloc::sim {

std::string WindOptions::validate() const {
  if (!steady_mps.allFinite()) return "steady_mps must be finite";
  if (!(std::isfinite(gust_sigma_mps) && gust_sigma_mps >= 0)) return "gust_sigma_mps must be a number >= 0";
  if (!(std::isfinite(gust_time_s) && gust_time_s > 0)) return "gust_time_s must be a positive number";
  return {};
}

// Random-phase spectral representation of a stationary process with autocorrelation
// sigma^2 exp(-|tau| / T): E[cos(omega tau)] = exp(-|tau| / T) when omega is half-Cauchy with
// scale 1 / T. The same draws serve velocity and drift, so the drift is exactly the velocity's
// integral.
WindField::WindField(const WindOptions& w)
    : steady_(w.steady_mps.x(), w.steady_mps.y(), 0.0),
      amplitude_(w.gust_sigma_mps * std::sqrt(2.0 / kGustModes)) {
  if (w.gust_sigma_mps == 0) return;
  for (int axis = 0; axis < 2; ++axis) {
    detail::Rng rng(w.seed, detail::Stream::kWind, axis);
    for (auto& m : modes_[static_cast<std::size_t>(axis)]) {
      m.omega = std::abs(std::tan(kPi * (rng.uniform() - 0.5))) / w.gust_time_s;
      m.phase = 2 * kPi * rng.uniform();
    }
  }
}

Vec3 WindField::velocity(double t) const {
  Vec3 v = steady_;
  if (amplitude_ == 0) return v;
  for (int axis = 0; axis < 2; ++axis) {
    double g = 0;
    for (const auto& m : modes_[static_cast<std::size_t>(axis)]) g += std::cos(m.omega * t + m.phase);
    v[axis] += amplitude_ * g;
  }
  return v;
}

Vec3 WindField::drift(double t) const {
  Vec3 d = steady_ * t;
  if (amplitude_ == 0 || t == 0) return d;
  for (int axis = 0; axis < 2; ++axis) {
    double g = 0;
    for (const auto& m : modes_[static_cast<std::size_t>(axis)]) {
      // integral_0^t cos(omega s + phase) ds = t cos(phase + x) sin(x) / x, x = omega t / 2:
      // no cancellation as omega -> 0.
      const double x = m.omega * t / 2;
      const double sinc = std::abs(x) < 1e-8 ? 1.0 : std::sin(x) / x;
      g += t * std::cos(m.phase + x) * sinc;
    }
    d[axis] += amplitude_ * g;
  }
  return d;
}

Vec3 wind_velocity(const WindOptions& wind, double t) { return WindField(wind).velocity(t); }
Vec3 wind_drift(const WindOptions& wind, double t) { return WindField(wind).drift(t); }

}  // namespace flyloc::sim
