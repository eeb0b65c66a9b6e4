// Wind drift: docs/simulator.md sec. 2.1.
#include <cmath>

#include "flyloc/sim/scenario.hpp"
#include "random.hpp"

namespace flyloc::sim {
namespace {

struct GustMode {
  double omega;  // rad/s
  double phase;  // rad
};

// Random-phase spectral representation of a stationary Gaussian-like process with autocorrelation
// sigma^2 exp(-|tau| / T): E[cos(omega tau)] = exp(-|tau| / T) when omega is half-Cauchy with
// scale 1 / T. Same draws for velocity and drift, so the drift is exactly the velocity's integral.
template <typename Fn>
void for_each_mode(const WindOptions& w, int axis, Fn&& fn) {
  detail::Rng rng(w.seed, detail::Stream::kWind, axis);
  for (int k = 0; k < kGustModes; ++k) {
    const double u = rng.uniform();
    GustMode m;
    m.omega = std::abs(std::tan(kPi * (u - 0.5))) / w.gust_time_s;
    m.phase = 2 * kPi * rng.uniform();
    fn(m);
  }
}

double amplitude(const WindOptions& w) { return w.gust_sigma_mps * std::sqrt(2.0 / kGustModes); }

}  // namespace

std::string WindOptions::validate() const {
  if (!steady_mps.allFinite()) return "steady_mps must be finite";
  if (!(std::isfinite(gust_sigma_mps) && gust_sigma_mps >= 0)) return "gust_sigma_mps must be a number >= 0";
  if (!(std::isfinite(gust_time_s) && gust_time_s > 0)) return "gust_time_s must be a positive number";
  return {};
}

Vec3 wind_velocity(const WindOptions& w, double t) {
  Vec3 v(w.steady_mps.x(), w.steady_mps.y(), 0.0);
  if (w.gust_sigma_mps == 0) return v;
  for (int axis = 0; axis < 2; ++axis) {
    double g = 0;
    for_each_mode(w, axis, [&](const GustMode& m) { g += std::cos(m.omega * t + m.phase); });
    v[axis] += amplitude(w) * g;
  }
  return v;
}

Vec3 wind_drift(const WindOptions& w, double t) {
  Vec3 d(w.steady_mps.x() * t, w.steady_mps.y() * t, 0.0);
  if (w.gust_sigma_mps == 0 || t == 0) return d;
  for (int axis = 0; axis < 2; ++axis) {
    double g = 0;
    for_each_mode(w, axis, [&](const GustMode& m) {
      // integral_0^t cos(omega s + phase) ds = t cos(phase + x) sin(x) / x, x = omega t / 2:
      // no cancellation as omega -> 0.
      const double x = m.omega * t / 2;
      const double sinc = std::abs(x) < 1e-8 ? 1.0 : std::sin(x) / x;
      g += t * std::cos(m.phase + x) * sinc;
    });
    d[axis] += amplitude(w) * g;
  }
  return d;
}

}  // namespace flyloc::sim
