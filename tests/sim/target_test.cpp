// Target motion (docs/simulator.md sec. 3), through simulate_truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "flyloc/core/rotation.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::sim {
namespace {

// One target observed densely: frames every `dt` seconds for `duration` seconds.
Scenario dense(const TargetOptions& target, double dt, double duration) {
  Scenario sc;
  sc.flight.frame_interval_s = dt;
  sc.flight.num_frames = static_cast<int>(std::lround(duration / dt)) + 1;
  sc.targets = {target};
  return sc;
}

TEST(sim_targets, LinearAndStationary) {
  TargetOptions t{.id = 3, .position = Vec3(1, 2, 3), .velocity = Vec3(0.5, -1, 0.25),
                  .reference_time_s = 1.0};
  Scenario sc;
  sc.targets = {t};
  t.id = 4;
  t.motion = TargetMotion::kStationary;
  sc.targets.push_back(t);
  const auto rows = simulate_truth(sc);
  ASSERT_EQ(rows.size(), 80u);
  for (std::size_t i = 0; i < rows.size(); i += 2) {
    const TruthRow& lin = rows[i];
    const TruthRow& fixed = rows[i + 1];
    EXPECT_EQ(lin.id, 3);
    EXPECT_EQ(fixed.id, 4);
    EXPECT_EQ(lin.frame, fixed.frame);
    EXPECT_LT((lin.p_world - (t.position + (lin.time_s - 1.0) * t.velocity)).norm(), 1e-12);
    EXPECT_EQ(lin.v_world, t.velocity);
    EXPECT_EQ(fixed.p_world, t.position);
    EXPECT_EQ(fixed.v_world, Vec3::Zero());
  }
}

TEST(sim_targets, TruthIsSortedByFrameThenId) {
  Scenario sc;
  sc.targets = {{.id = 9}, {.id = 2}, {.id = 5}};
  const auto rows = simulate_truth(sc);
  ASSERT_EQ(rows.size(), 120u);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_TRUE(rows[i - 1].frame < rows[i].frame ||
                (rows[i - 1].frame == rows[i].frame && rows[i - 1].id < rows[i].id));
  }
}

// Along dense truth rows of a curved target: constant speed and v_z, the heading turned from v0
// by turned(t), and the position the integral of the velocity (central differences, O(dt^2); at
// a time where corner(t), where the acceleration jumps by |w v|, off by about |w v| dt / 4).
template <class Turned, class Corner>
void expect_turning(const std::vector<TruthRow>& rows, const Vec3& v0, double w, double dt, Turned turned,
                    Corner corner) {
  for (std::size_t i = 1; i + 1 < rows.size(); ++i) {
    const TruthRow& r = rows[i];
    EXPECT_NEAR(r.v_world.norm(), v0.norm(), 1e-12);
    EXPECT_DOUBLE_EQ(r.v_world.z(), v0.z());
    const double heading = std::atan2(r.v_world.y(), r.v_world.x()) - std::atan2(v0.y(), v0.x());
    EXPECT_NEAR(std::remainder(heading - turned(r.time_s), 2 * kPi), 0.0, 1e-12) << r.time_s;
    const Vec3 rate = (rows[i + 1].p_world - rows[i - 1].p_world) / (2 * dt);
    EXPECT_LT((rate - r.v_world).norm(), corner(r.time_s) ? std::abs(w) * v0.norm() * dt / 2 : 1e-6) << r.time_s;
  }
}

TEST(sim_targets, CurvedKeepsSpeedAndTurnsAtTheTurnRate) {
  const TargetOptions t{.motion = TargetMotion::kCurved, .position = Vec3(0, 10, 1),
                        .velocity = Vec3(-1.2, 0.5, 0.1), .reference_time_s = 2.0,
                        .turn_rate_deg_s = 20.0};
  const double dt = 0.001;
  const auto rows = simulate_truth(dense(t, dt, 8.0));
  const double w = deg2rad(t.turn_rate_deg_s);
  const Vec3 v0 = t.velocity;
  // Heading turned by w (t - t_ref) counter-clockwise; no corner.
  expect_turning(rows, v0, w, dt, [&](double time) { return w * (time - 2.0); }, [](double) { return false; });
  const TruthRow& at_ref = rows[2000];  // t = 2 s
  EXPECT_LT((at_ref.p_world - t.position).norm(), 1e-12);
  // Horizontal path is a circle of radius |v_h| / w.
  const Vec2 vh(v0.x(), v0.y());
  const Vec2 centre = Vec2(t.position.x(), t.position.y()) + Vec2(-vh.y(), vh.x()) / w;
  for (const auto& r : rows) {
    EXPECT_NEAR((Vec2(r.p_world.x(), r.p_world.y()) - centre).norm(), vh.norm() / w, 1e-9);
  }
}

// A turn from 3 to 5 s (reference 4 s): the heading turned by w (t - 4) inside and held outside
// (straight before and after), the position the integral of the velocity across the corners.
TEST(sim_targets, ATurnWindowTurnsOnlyInsideIt) {
  TargetOptions t{.motion = TargetMotion::kCurved, .position = Vec3(0, 10, 1),
                  .velocity = Vec3(-1.2, 0.5, 0.1), .reference_time_s = 4.0, .turn_rate_deg_s = -45.0};
  t.turn_start_s = 3.0;
  t.turn_end_s = 5.0;
  const double dt = 0.001;
  const auto rows = simulate_truth(dense(t, dt, 8.0));
  const double w = deg2rad(t.turn_rate_deg_s);
  expect_turning(
      rows, t.velocity, w, dt, [&](double time) { return w * (std::clamp(time, 3.0, 5.0) - 4.0); },
      [&](double time) { return std::abs(time - 3.0) < 1.5 * dt || std::abs(time - 5.0) < 1.5 * dt; });
  EXPECT_LT((rows[4000].p_world - t.position).norm(), 1e-12);  // t = 4 s
}

TEST(sim_targets, CurvedWithoutTurnIsLinear) {
  const TargetOptions t{.motion = TargetMotion::kCurved, .position = Vec3(1, 2, 3),
                        .velocity = Vec3(1, 1, 0), .reference_time_s = 3.0};
  for (const auto& r : simulate_truth(dense(t, 0.2, 7.8))) {
    EXPECT_LT((r.p_world - (t.position + (r.time_s - 3.0) * t.velocity)).norm(), 1e-12);
  }
}

TEST(sim_targets, ErraticDiffersFromLinearButIsContinuous) {
  TargetOptions t{.motion = TargetMotion::kErratic, .position = Vec3(0, 10, 1.5),
                  .velocity = Vec3(-1, 1, 0), .reference_time_s = 4.0};
  const double dt = 0.001;
  const auto rows = simulate_truth(dense(t, dt, 8.0));
  double max_off = 0.0, max_jump = 0.0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TruthRow& r = rows[i];
    max_off = std::max(max_off, (r.p_world - (t.position + (r.time_s - 4.0) * t.velocity)).norm());
    EXPECT_DOUBLE_EQ(r.v_world.z(), 0.0);
    if (i + 1 < rows.size()) {
      // Velocity is piecewise linear and position its integral: no jumps in either.
      max_jump = std::max(max_jump, (rows[i + 1].v_world - r.v_world).norm());
      const Vec3 mean_v = (rows[i + 1].v_world + r.v_world) / 2;
      EXPECT_LT((rows[i + 1].p_world - r.p_world - dt * mean_v).norm(), 1e-4) << r.time_s;
    }
  }
  EXPECT_GT(max_off, 0.2);
  EXPECT_LT(max_jump, 0.1);  // a 10 ms step moves the deviation by ~0.1 m/s sd; 1 ms by a tenth
  const TruthRow& at_ref = rows[4000];
  EXPECT_LT((at_ref.p_world - t.position).norm(), 1e-9);
  EXPECT_LT((at_ref.v_world - t.velocity).norm(), 1e-9);

  t.erratic_accel_mps2 = 0.0;  // no noise: exactly the linear target
  for (const auto& r : simulate_truth(dense(t, 0.2, 8.0))) {
    EXPECT_LT((r.p_world - (t.position + (r.time_s - 4.0) * t.velocity)).norm(), 1e-9);
  }
}

TEST(sim_targets, ErraticDeviationHasTheDocumentedScale) {
  // Far from t_ref the deviation is stationary: sd = erratic_accel * T_c per horizontal axis.
  // 300 independent targets (ids), 600 samples, chi-square 99.9 % bounds (Wilson-Hilferty).
  Scenario sc;
  sc.flight.num_frames = 2;
  sc.flight.frame_interval_s = 30.0;  // second frame at 15 T_c: correlation e^-15
  for (int id = 1; id <= 300; ++id) {
    sc.targets.push_back({.id = id, .motion = TargetMotion::kErratic, .velocity = Vec3(1, 0, 0),
                          .erratic_accel_mps2 = 0.4});
  }
  double sum2 = 0.0;
  int n = 0;
  for (const auto& r : simulate_truth(sc)) {
    if (r.frame != 2) continue;
    sum2 += std::pow(r.v_world.x() - 1.0, 2) + std::pow(r.v_world.y(), 2);
    n += 2;
  }
  const double k = n, z = 3.2905;
  const auto chi2 = [&](double zz) {
    return k * std::pow(1 - 2 / (9 * k) + zz * std::sqrt(2 / (9 * k)), 3);
  };
  const double sigma = 0.4 * kErraticCorrelationTime;
  EXPECT_GT(sum2 / (sigma * sigma), chi2(-z));
  EXPECT_LT(sum2 / (sigma * sigma), chi2(z));
}

TEST(sim_targets, ErraticPathDependsOnlyOnSeedAndId) {
  Scenario sc =
      dense({.id = 7, .motion = TargetMotion::kErratic, .velocity = Vec3(1, 0, 0)}, 0.2, 8.0);
  const auto alone = simulate_truth(sc);
  sc.targets.insert(sc.targets.begin(), {.id = 3, .motion = TargetMotion::kErratic});
  const auto with_other = simulate_truth(sc);
  for (std::size_t i = 0; i < alone.size(); ++i) {
    EXPECT_EQ(alone[i].p_world, with_other[2 * i + 1].p_world);
  }
  sc.seed = 2;
  EXPECT_NE(simulate_truth(sc).back().p_world, with_other.back().p_world);
}

}  // namespace
}  // namespace flyloc::sim
