// The paper's wind correction of baselines (pipeline/wind.hpp).
#include "flyloc/pipeline/wind.hpp"

#include <gtest/gtest.h>

#include "flyloc/sim/scenario.hpp"

namespace flyloc {
namespace {

// For a steady wind the corrected still-air positions are the windy flight's true positions, and
// b_i + w t_i equals the paper's multiplier form b_i (v_i + w) / v_i with v_i = b_i / t_i.
TEST(pipeline_wind, CorrectsStillAirBaselinesToTheWindyFlight) {
  sim::FlightOptions calm;
  sim::FlightOptions windy = calm;
  const double w = -0.7;  // head wind
  windy.wind.steady_mps = w * sim::flight_direction(calm);
  Telemetry baselines;
  baselines.samples = sim::simulate_flight(calm);
  const auto truth = sim::simulate_flight(windy);
  const Telemetry fixed = correct_baselines_for_wind(baselines, w, sim::flight_direction(calm));
  ASSERT_EQ(fixed.samples.size(), truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_LT((fixed.samples[i].T_world_cam.t - truth[i].T_world_cam.t).norm(), 1e-12) << i;
    if (i == 0) continue;
    const double b = (baselines.samples[i].T_world_cam.t - calm.start_position).norm();
    const double t = baselines.samples[i].time_s;
    const double multiplier = (b / t + w) / (b / t);
    // Signed along the flight: a head wind stronger than the early speed carries the drone back.
    const double along = (fixed.samples[i].T_world_cam.t - calm.start_position).dot(sim::flight_direction(calm));
    EXPECT_NEAR(along, b * multiplier, 1e-12);
  }
  EXPECT_EQ(correct_baselines_for_wind(baselines, 0.0, Vec3(1, 0, 0)).samples[5].T_world_cam.t,
            baselines.samples[5].T_world_cam.t);
}

}  // namespace
}  // namespace flyloc
