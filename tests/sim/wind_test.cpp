// Wind (docs/simulator.md sec. 2.1): steady drift, gust statistics, drift = integral of velocity.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "flyloc/sim/scenario.hpp"
#include "../support/stats.hpp"

namespace flyloc::sim {
namespace {

TEST(sim_wind, CalmLeavesTheFlightUnchanged) {
  FlightOptions f;
  EXPECT_TRUE(f.wind.calm());
  for (const auto& s : simulate_flight(f)) {
    const Vec3 expect = f.start_position + flight_distance(f, s.time_s) * flight_direction(f);
    EXPECT_LT((s.T_world_cam.t - expect).norm(), 1e-12) << s.frame;
  }
}

TEST(sim_wind, SteadyWindDriftsByVelocityTimesTime) {
  FlightOptions f;
  f.wind.steady_mps = Vec3(-0.8, 0.3, 5.0);  // z is ignored: the drone holds its height
  const auto calm = simulate_flight(FlightOptions{});
  const auto windy = simulate_flight(f);
  for (std::size_t i = 0; i < windy.size(); ++i) {
    const Vec3 d = windy[i].T_world_cam.t - calm[i].T_world_cam.t;
    EXPECT_LT((d - Vec3(-0.8, 0.3, 0) * windy[i].time_s).norm(), 1e-12) << i;
    // The wind carries the drone without tilting it.
    EXPECT_LT((windy[i].T_world_cam.R - calm[i].T_world_cam.R).norm(), 1e-15);
  }
  // A tail wind along the flight (west) lengthens the 15.5 m of the paper's flight by 0.8 * 7.8 m.
  EXPECT_NEAR(-(windy.back().T_world_cam.t - windy.front().T_world_cam.t).x(), 15.5 + 0.8 * 7.8, 0.01);
}

TEST(sim_wind, DriftIsTheIntegralOfTheVelocity) {
  const WindOptions w{.steady_mps = Vec3(0.2, 0, 0), .gust_sigma_mps = 0.5, .gust_time_s = 1.0, .seed = 9};
  EXPECT_EQ(wind_drift(w, 0.0), Vec3::Zero());
  for (double t : {0.1, 1.0, 3.7, 7.8}) {
    const double h = 1e-5;
    const Vec3 numeric = (wind_drift(w, t + h) - wind_drift(w, t - h)) / (2 * h);
    EXPECT_LT((numeric - wind_velocity(w, t)).norm(), 1e-6) << t;
  }
  // Deterministic per seed, different across seeds.
  EXPECT_EQ(wind_drift(w, 2.0), wind_drift(w, 2.0));
  WindOptions other = w;
  other.seed = 10;
  EXPECT_GT((wind_drift(other, 2.0) - wind_drift(w, 2.0)).norm(), 1e-3);
}

// Over many seeds the gust velocity has variance sigma^2 per axis and autocorrelation
// exp(-tau / T). The spectral sum of 32 random-phase cosines is close to Gaussian (slightly lighter
// tails), so the Gaussian chi-square interval of the sample variance is conservative.
TEST(sim_wind, GustStatisticsMatchTheModel) {
  const double sigma = 0.4, T = 2.0;
  const int n = 2000;
  double sum_sq = 0, sum_lag = 0;
  for (int seed = 1; seed <= n; ++seed) {
    const WindOptions w{.gust_sigma_mps = sigma, .gust_time_s = T, .seed = static_cast<std::uint64_t>(seed)};
    const Vec3 a = wind_velocity(w, 3.0), b = wind_velocity(w, 3.0 + T);
    sum_sq += a.x() * a.x();
    sum_lag += a.y() * b.y();
  }
  const double ratio = sum_sq / n / (sigma * sigma);  // ~ chi2(n) / n
  EXPECT_GT(ratio, testing::chi2_quantile(n, -3.29) / n);
  EXPECT_LT(ratio, testing::chi2_quantile(n, 3.29) / n);
  // E[x y] = rho sigma^2 with var(x y) = sigma^4 (1 + rho^2) for jointly Gaussian x, y.
  const double rho = std::exp(-1.0);
  const double se = std::sqrt((1 + rho * rho) / n);
  EXPECT_NEAR(sum_lag / n / (sigma * sigma), rho, 4 * se);
}

TEST(sim_wind, Validation) {
  FlightOptions f;
  f.wind.gust_sigma_mps = -1;
  EXPECT_EQ(f.validate(), "wind.gust_sigma_mps must be a number >= 0");
  f.wind = {.gust_time_s = 0};
  EXPECT_EQ(f.validate(), "wind.gust_time_s must be a positive number");
  f.wind = {.steady_mps = Vec3(NAN, 0, 0)};
  EXPECT_EQ(f.validate(), "wind.steady_mps must be finite");
}

TEST(sim_wind, CameraPoseAtMatchesTheFrames) {
  FlightOptions f;
  f.wind = {.steady_mps = Vec3(0.5, 0, 0), .gust_sigma_mps = 0.3};
  for (const auto& s : simulate_flight(f)) {
    const CameraSample at = camera_pose_at(f, s.time_s);
    EXPECT_EQ(at.frame, s.frame);
    EXPECT_EQ(at.T_world_cam.t, s.T_world_cam.t);
    EXPECT_EQ(at.T_world_cam.R, s.T_world_cam.R);
  }
}

}  // namespace
}  // namespace flyloc::sim
