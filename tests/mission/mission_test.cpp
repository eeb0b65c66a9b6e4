// The mission loop's pieces (include/flyloc/mission/mission.hpp, docs/mission.md).
#include "flyloc/mission/mission.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "flyloc/core/rotation.hpp"
#include "flyloc/estimation/crlb.hpp"
#include "flyloc/vehicle/sim_vehicle.hpp"

namespace flyloc::mission {
namespace {

vehicle::SimVehicleOptions north() {
  vehicle::SimVehicleOptions o;
  o.initial_yaw_rad = kPi / 2;  // the paper world's target is north of the take-off point
  return o;
}

MissionOptions measurement(std::uint64_t seed) {
  MissionOptions o;
  o.measurement_level = true;
  o.seed = seed;
  return o;
}

TEST(mission_options, DefaultsAreValidAndMessagesNameTheField) {
  EXPECT_EQ(MissionOptions{}.validate(), "");
  const auto starts = [](const std::string& s, const std::string& field) { return s.rfind(field + " ", 0) == 0; };
  MissionOptions o;
  o.cycles = 0;
  EXPECT_TRUE(starts(o.validate(), "cycles")) << o.validate();
  o = {};
  o.frame_interval_s = 0.2;
  o.control_interval_s = 0.03;  // 0.2 / 0.03 is not whole
  EXPECT_TRUE(starts(o.validate(), "control_interval_s")) << o.validate();
  o = {};
  o.limits.max_altitude_m = 1.0;  // below the take-off altitude
  EXPECT_TRUE(starts(o.validate(), "takeoff_altitude_m")) << o.validate();
  o = {};
  o.limits.geofence_center = Vec2(500, 0);  // home outside the fence
  EXPECT_TRUE(starts(o.validate(), "limits.geofence_radius_m")) << o.validate();
  o = {};
  o.pixel_sigma = -1;
  EXPECT_TRUE(starts(o.validate(), "pixel_sigma")) << o.validate();
  o = {};
  o.limits.max_distance_m = NAN;
  EXPECT_TRUE(starts(o.validate(), "limits.max_distance_m")) << o.validate();
}

TEST(mission_planner, PatternSetpointsFollowThePaper) {
  const MissionOptions o;
  const Vec3 dir(-1, 0, 0);
  // Accelerate: a step v_max from the first frame on, nothing before.
  EXPECT_EQ(pattern_setpoint(o, Pattern::kAccelerate, -0.1, dir), Vec3::Zero());
  EXPECT_LT((pattern_setpoint(o, Pattern::kAccelerate, 3.0, dir) - o.pattern_speed_mps * dir).norm(), 1e-12);
  // Constant: the step starts constant_runup_s before the first frame.
  EXPECT_LT((pattern_setpoint(o, Pattern::kConstant, -o.constant_runup_s + 0.01, dir) - o.pattern_speed_mps * dir)
                .norm(), 1e-12);
  // Sine: s + tau ds/dt with s = v/2 (1 - cos w t); at t = T/4, s = v/2 and ds/dt = v w / 2.
  const double w = 2 * kPi / o.sine_period_s, t = o.sine_period_s / 4;
  const double expected = o.pattern_speed_mps / 2 * (1 + o.vehicle_tau_s * w);
  EXPECT_NEAR(pattern_setpoint(o, Pattern::kSine, t, dir).x(), -expected, 1e-12);
}

TEST(mission_planner, PredictedAccelerateBurstIsTheFirstOrderResponse) {
  // From hover, s(t) = v (t - tau (1 - exp(-t/tau))): the flight model's kAccelerate.
  const MissionOptions o;
  TargetState guess;
  guess.position = Vec3(0, 10, 1.5);
  const auto poses = predict_burst(o, {Pattern::kAccelerate, FlightSide::kLeft}, Vec3(0, 0, 1.5), 0, guess, 1);
  ASSERT_EQ(poses.size(), 40U);
  EXPECT_EQ(poses.front().T_world_cam.t, Vec3(0, 0, 1.5));  // frame 1 before any translation
  const double tau = o.vehicle_tau_s, v = o.pattern_speed_mps;
  for (const auto& s : poses) {
    const double t = s.time_s, dist = v * (t - tau * (1 - std::exp(-t / tau)));
    // Left of a line of sight pointing north is west.
    EXPECT_NEAR(s.T_world_cam.t.x(), -dist, 1e-9) << s.frame;
    EXPECT_NEAR(s.T_world_cam.t.y(), 0, 1e-12);
  }
  EXPECT_NEAR(-poses.back().T_world_cam.t.x(), 15.5, 0.1);  // the paper's 15.5 m
}

TEST(mission_advisor, PicksTheSmallestPredictedBoundAndRejectsTheConstantPass) {
  const MissionOptions o;
  const CameraModel cam = CameraModel::paper(1280, 720, 516.49);
  TargetState guess;
  guess.position = Vec3(0, 10, 1.5);
  guess.velocity = Vec3(-1, 1, 0);
  const auto scores = score_candidates(o, cam, advisor_candidates(), Vec3(0, 0, 1.5), 0, guess, {});
  ASSERT_EQ(scores.size(), 6U);
  double best = INFINITY;
  for (const auto& s : scores) {
    best = std::min(best, s.position_trace_m2);
    // Each score is the trace of crlb() of the predicted burst, recomputed here.
    std::vector<Observation> obs;
    for (const auto& p : predict_burst(o, s.manoeuvre, Vec3(0, 0, 1.5), 0, guess, 1 << 20)) {
      const auto px = cam.project(p.T_world_cam.inverse() * guess.position_at(p.time_s));
      ASSERT_TRUE(px);
      obs.push_back(*make_observation(cam, p.T_world_cam, p.frame, p.time_s, *px, o.pixel_sigma));
    }
    TargetState at = guess;
    at.time_s = obs.back().time_s;
    at.position = guess.position_at(at.time_s);
    const auto bound = crlb(at, obs);
    if (s.manoeuvre.pattern == Pattern::kConstant) {
      // Nearly constant speed after 4 tau of run-up: at best weakly observable (checked below).
      if (bound) {
        const double tr = bound->topLeftCorner<3, 3>().trace();
        EXPECT_NEAR(s.position_trace_m2, tr, 1e-9 * tr) << s.manoeuvre.name();
      }
    } else {
      ASSERT_TRUE(bound) << s.manoeuvre.name();
      const double tr = bound->topLeftCorner<3, 3>().trace();
      EXPECT_NEAR(s.position_trace_m2, tr, 1e-9 * tr);
    }
  }
  // What the loop picks: the minimum; it is an accelerating pattern.
  const auto it = std::min_element(scores.begin(), scores.end(),
                                   [](const auto& a, const auto& b) { return a.position_trace_m2 < b.position_trace_m2; });
  EXPECT_EQ(it->position_trace_m2, best);
  EXPECT_NE(it->manoeuvre.pattern, Pattern::kConstant);
  for (const auto& s : scores) {
    if (s.manoeuvre.pattern == Pattern::kConstant) {
      EXPECT_GT(s.position_trace_m2, 10 * best);
    }
  }
}

TEST(mission_safety, LimitsRemoveTheOutwardPart) {
  SafetyLimits L;
  L.max_altitude_m = 10;
  L.max_distance_m = 50;
  L.geofence_center = Vec2(0, 100);
  L.geofence_radius_m = 120;
  L.lookahead_s = 2;
  vehicle::VehicleState s;
  s.p_world = Vec3(0, 0, 5);
  // Well inside: unchanged.
  auto r = apply_limits(s, {Vec3(1, 2, 0.5), 0.3}, L);
  EXPECT_EQ(r.limit, "");
  EXPECT_EQ(r.setpoint.v_world, Vec3(1, 2, 0.5));
  EXPECT_EQ(r.setpoint.yaw_rad, 0.3);
  // Climbing toward the ceiling: the stopping point (z + 2 vz) crosses it, so no more climb.
  s.p_world = Vec3(0, 0, 9);
  s.v_world = Vec3(0, 0, 1);
  r = apply_limits(s, {Vec3(1, 0, 1), {}}, L);
  EXPECT_EQ(r.limit, "max_altitude_m");
  EXPECT_EQ(r.setpoint.v_world, Vec3(1, 0, 0));
  // Above the ceiling: descend.
  s.p_world = Vec3(0, 0, 11);
  r = apply_limits(s, {Vec3::Zero(), {}}, L);
  EXPECT_LE(r.setpoint.v_world.z(), -1.0);
  EXPECT_EQ(r.breach, "");
  s.p_world.z() = 16;  // past the ceiling by more than breach_margin_m
  EXPECT_EQ(apply_limits(s, {Vec3::Zero(), {}}, L).breach, "max_altitude_m");
  // Near the distance limit, flying out (west): the radial part goes; the tangential stays.
  s = {};
  s.p_world = Vec3(-48, 0, 5);
  s.v_world = Vec3(-2, 0, 0);
  r = apply_limits(s, {Vec3(-3, 1, 0), {}}, L);
  EXPECT_EQ(r.limit, "max_distance_m");
  EXPECT_NEAR(r.setpoint.v_world.x(), 0, 1e-12);
  EXPECT_NEAR(r.setpoint.v_world.y(), 1, 1e-12);
  // Flying back in is left alone.
  r = apply_limits(s, {Vec3(3, 0, 0), {}}, L);
  EXPECT_EQ(r.setpoint.v_world, Vec3(3, 0, 0));
  // The geofence (centre (0, 100), radius 120): at (0, -19) flying south crosses it.
  s = {};
  s.p_world = Vec3(0, -19, 5);
  s.v_world = Vec3(0, -1, 0);
  r = apply_limits(s, {Vec3(0, -2, 0), {}}, L);
  EXPECT_EQ(r.limit, "geofence_radius_m");
  EXPECT_NEAR(r.setpoint.v_world.y(), 0, 1e-12);
  // Past the fence: pushed back in at 1 m/s.
  s.p_world = Vec3(0, -22, 5);
  s.v_world = Vec3::Zero();
  r = apply_limits(s, {Vec3::Zero(), {}}, L);
  EXPECT_NEAR(r.setpoint.v_world.y(), 1.0, 1e-12);
}

// A square 20 m on a side about home, as a polygon, and the hand-computed cases of the fence.
std::vector<Vec2> square(double half) { return {{-half, -half}, {half, -half}, {half, half}, {-half, half}}; }

TEST(mission_safety, PolygonFenceRemovesTheOutwardPartLikeTheCircle) {
  EXPECT_TRUE(inside_polygon(square(10), Vec2(9, 9)));
  EXPECT_FALSE(inside_polygon(square(10), Vec2(11, 0)));
  const std::vector<Vec2> ell{{-10, -10}, {10, -10}, {10, 0}, {0, 0}, {0, 10}, {-10, 10}};  // an L
  EXPECT_TRUE(inside_polygon(ell, Vec2(-5, 5)));
  EXPECT_FALSE(inside_polygon(ell, Vec2(5, 5)));  // the notch
  EXPECT_EQ(polygon_problem(square(10)), "");
  EXPECT_EQ(polygon_problem(ell, Vec2(-1, -1)), "");
  EXPECT_NE(polygon_problem({{0, 0}, {1, 0}}), "");                                   // 2 vertices
  EXPECT_NE(polygon_problem({{-1, -1}, {1, 1}, {1, -1}, {-1, 1}}).find("cross"), std::string::npos);  // a bow tie
  EXPECT_NE(polygon_problem({{5, 5}, {6, 5}, {6, 6}}).find("take-off"), std::string::npos);
  EXPECT_NE(polygon_problem({{-1, 0}, {0, 0}, {1, 0}}).find("area"), std::string::npos);
  MissionOptions o;
  o.limits.geofence_polygons = {FencePolygon{{{5, 5}, {6, 5}, {6, 6}}, {}}};
  EXPECT_EQ(o.validate().rfind("limits.geofence_polygons: ", 0), 0u) << o.validate();

  SafetyLimits L;
  L.geofence_polygons = {FencePolygon{square(10), {}}};
  L.lookahead_s = 2;
  vehicle::VehicleState s;
  s.p_world = Vec3(8, 0, 5);
  s.v_world = Vec3(2, 0, 0);  // stops at x = 12: past the east edge, whose outward normal is +x
  auto r = apply_limits(s, {Vec3(3, 1, 0), {}}, L);
  EXPECT_EQ(r.limit, "geofence_polygons");
  EXPECT_NEAR(r.setpoint.v_world.x(), 0, 1e-12);
  EXPECT_NEAR(r.setpoint.v_world.y(), 1, 1e-12);  // along the edge stays
  r = apply_limits(s, {Vec3(-3, 0, 0), {}}, L);  // flying back in: left alone
  EXPECT_EQ(r.limit, "");
  EXPECT_EQ(r.setpoint.v_world, Vec3(-3, 0, 0));
  // Into the L's notch from inside: its inner edge y = 0 (outward +y for the east arm) stops it.
  L.geofence_polygons = {FencePolygon{ell, {}}};
  s.p_world = Vec3(5, -2, 5);
  s.v_world = Vec3(0, 2, 0);  // stops at (5, 2), in the notch
  r = apply_limits(s, {Vec3(0, 2, 0), {}}, L);
  EXPECT_EQ(r.limit, "geofence_polygons");
  EXPECT_NEAR(r.setpoint.v_world.y(), 0, 1e-12);
  // Past the fence: pushed back at 1 m/s toward the nearest edge; far past it, a breach.
  L.geofence_polygons = {FencePolygon{square(10), {}}};
  s.p_world = Vec3(12, 0, 5);
  s.v_world = Vec3::Zero();
  r = apply_limits(s, {Vec3::Zero(), {}}, L);
  EXPECT_NEAR(r.setpoint.v_world.x(), -1.0, 1e-12);
  EXPECT_EQ(r.breach, "");
  s.p_world = Vec3(16, 0, 5);  // 6 m past, more than breach_margin_m (5)
  EXPECT_EQ(apply_limits(s, {Vec3::Zero(), {}}, L).breach, "geofence_polygons");
}

// A square 40 m on a side with a 4 m square hole 6 m east of home, and a second square 10 m on a
// side 30 m east: the worked cases of a fence with a hole and two polygons.
std::vector<FencePolygon> holed_and_second() {
  const std::vector<Vec2> hole{{4, -2}, {8, -2}, {8, 2}, {4, 2}};
  const std::vector<Vec2> second{{25, -5}, {35, -5}, {35, 5}, {25, 5}};
  return {FencePolygon{square(20), {hole}}, FencePolygon{second, {}}};
}

TEST(mission_safety, FenceWithAHoleAndTwoPolygons) {
  const auto fence = holed_and_second();
  EXPECT_EQ(fence_problem(fence), "");
  EXPECT_TRUE(inside_fence(fence, Vec2(0, 0)));
  EXPECT_FALSE(inside_fence(fence, Vec2(6, 0)));    // in the hole
  EXPECT_TRUE(inside_fence(fence, Vec2(30, 0)));    // in the second polygon
  EXPECT_FALSE(inside_fence(fence, Vec2(22.5, 0)));  // between the polygons
  EXPECT_FALSE(inside_fence(fence, Vec2(0, 25)));   // outside both

  // A stopping point in the hole: its outward part (+x, into the hole through its west edge x = 4)
  // is removed, as at an outer edge; the part along the edge stays.
  SafetyLimits L;
  L.geofence_polygons = fence;
  L.lookahead_s = 2;
  vehicle::VehicleState s;
  s.p_world = Vec3(2, 0, 5);
  s.v_world = Vec3(1.5, 0, 0);  // stops at x = 5, in the hole, 1 m past its west edge x = 4
  auto r = apply_limits(s, {Vec3(3, 1, 0), {}}, L);
  EXPECT_EQ(r.limit, "geofence_polygons");
  EXPECT_NEAR(r.setpoint.v_world.x(), 0, 1e-12);
  EXPECT_NEAR(r.setpoint.v_world.y(), 1, 1e-12);
  r = apply_limits(s, {Vec3(-3, 0, 0), {}}, L);  // away from the hole: left alone
  EXPECT_EQ(r.limit, "");
  // In the hole: pushed out at 1 m/s through the nearest edge (x = 4, 0.5 m away), no breach.
  s.p_world = Vec3(4.5, 0, 5);
  s.v_world = Vec3::Zero();
  r = apply_limits(s, {Vec3::Zero(), {}}, L);
  EXPECT_EQ(r.limit, "geofence_polygons");
  EXPECT_NEAR(r.setpoint.v_world.x(), -1, 1e-12);
  EXPECT_EQ(r.breach, "");
  // Between the polygons, 2 m from the first's east edge (x = 20) and 3 m from the second's west
  // edge (x = 25): pushed back toward the nearer, west ...
  s.p_world = Vec3(22, 0, 5);
  r = apply_limits(s, {Vec3::Zero(), {}}, L);
  EXPECT_NEAR(r.setpoint.v_world.x(), -1, 1e-12);
  // ... and 1 m from the second's west edge, 4 m from the first: pushed east.
  s.p_world = Vec3(24, 0, 5);
  r = apply_limits(s, {Vec3::Zero(), {}}, L);
  EXPECT_NEAR(r.setpoint.v_world.x(), 1, 1e-12);
  // Flying from the first polygon toward the second across the gap is limited at the first's edge.
  s.p_world = Vec3(18, 0, 5);
  s.v_world = Vec3(2, 0, 0);  // stops at 22: in the gap
  r = apply_limits(s, {Vec3(2, 0, 0), {}}, L);
  EXPECT_EQ(r.limit, "geofence_polygons");
  EXPECT_NEAR(r.setpoint.v_world.x(), 0, 1e-12);
  // Inside the second polygon everything is allowed as in the first.
  s.p_world = Vec3(30, 0, 5);
  s.v_world = Vec3(1, 0, 0);
  EXPECT_EQ(apply_limits(s, {Vec3(1, 0, 0), {}}, L).limit, "");

  // Validation: take-off in the hole, a hole crossing its outer ring, a hole outside, nested holes.
  auto bad = fence;
  bad[0].holes[0] = {{-2, -2}, {2, -2}, {2, 2}, {-2, 2}};
  EXPECT_NE(fence_problem(bad).find("take-off"), std::string::npos) << fence_problem(bad);
  bad = fence;
  bad[0].holes[0] = {{15, -2}, {25, -2}, {25, 2}, {15, 2}};
  int ring = -1;
  EXPECT_NE(fence_polygon_problem(bad[0], &ring).find("meets the outer ring"), std::string::npos);
  EXPECT_EQ(ring, 1);
  EXPECT_EQ(fence_problem(bad).rfind("polygon 0 ring 1: ", 0), 0U) << fence_problem(bad);
  bad[0].holes[0] = {{25, -2}, {28, -2}, {28, 2}, {25, 2}};
  EXPECT_NE(fence_polygon_problem(bad[0]).find("outside its outer ring"), std::string::npos);
  bad = fence;
  bad[0].holes.push_back({{5, -1}, {7, -1}, {7, 1}, {5, 1}});
  EXPECT_NE(fence_polygon_problem(bad[0], &ring).find("nested"), std::string::npos);
  EXPECT_EQ(ring, 2);
  bad = fence;
  bad[1].outer = {{25, -5}, {35, 5}, {35, -5}, {25, 5}};  // a bow tie
  EXPECT_EQ(fence_problem(bad).rfind("polygon 1 ring 0: ", 0), 0U) << fence_problem(bad);
  MissionOptions o;
  o.limits.geofence_polygons = fence;
  EXPECT_EQ(o.validate(), "");
}

// A hole the first burst would fly into: the burst is limited at the hole's edge and the vehicle
// stays out of it (the same `limit` outcome the circle gives).
TEST(mission_loop, ABurstThatWouldCrossIntoAHoleIsLimited) {
  const auto fly = [](const std::vector<FencePolygon>& fence) {
    vehicle::SimVehicle sim(north());
    MissionOptions o = measurement(1);
    o.cycles = 1;
    o.limits.geofence_polygons = fence;
    return run_mission(sim, o, paper_world(1));
  };
  const MissionRecord none = fly({});
  // Where the unfenced burst goes: a hole across its path, 3 m past its start.
  std::vector<Vec2> burst;
  for (const auto& row : none.log) {
    if (row.phase == Phase::kBurst) burst.push_back(row.p_world.head<2>());
  }
  ASSERT_FALSE(burst.empty());
  const Vec2 start = burst.front(), end = burst.back();
  const Vec2 dir = (end - start).normalized(), side(-dir.y(), dir.x());
  ASSERT_GT((end - start).norm(), 8.0);
  const Vec2 c = start + 6.0 * dir;  // the hole's centre, its near edge 3 m along the path
  std::vector<Vec2> hole;
  for (const Vec2& k : {Vec2(-3, -3), Vec2(3, -3), Vec2(3, 3), Vec2(-3, 3)}) hole.push_back(c + k.x() * dir + k.y() * side);
  const MissionRecord holed = fly({FencePolygon{square(100), {hole}}});
  bool limited = false;
  for (const auto& e : holed.events) limited |= e.kind == "limit" && e.message.find("limits.geofence_polygons") != std::string::npos;
  EXPECT_TRUE(limited);
  // Never more than a few centimetres in: the limit acts at the step the stopping point enters,
  // so the vehicle may stop a step's travel past the edge; never 0.5 m in.
  std::vector<Vec2> deep;
  for (const Vec2& k : {Vec2(-2.5, -2.5), Vec2(2.5, -2.5), Vec2(2.5, 2.5), Vec2(-2.5, 2.5)}) deep.push_back(c + k.x() * dir + k.y() * side);
  for (const auto& row : holed.log) EXPECT_FALSE(inside_polygon(deep, row.p_world.head<2>())) << row.time_s;
  EXPECT_EQ(holed.outcome, Outcome::kCompleted) << holed.message;
}

// A fence the first burst would cross: the polygon ends the mission as the circle of the same
// reach does (the same outcome), limiting the setpoints, and the vehicle stays inside it.
TEST(mission_loop, PolygonFenceTheBurstWouldCrossLimitsItAsTheCircleDoes) {
  const auto fly = [](const std::function<void(SafetyLimits&)>& set) {
    vehicle::SimVehicle sim(north());
    MissionOptions o = measurement(1);
    o.cycles = 1;
    set(o.limits);
    return run_mission(sim, o, paper_world(1));
  };
  const MissionRecord circle = fly([](SafetyLimits& L) { L.geofence_radius_m = 6; });
  const MissionRecord polygon = fly([](SafetyLimits& L) { L.geofence_polygons = {FencePolygon{square(6), {}}}; });
  const MissionRecord none = fly([](SafetyLimits&) {});
  const auto limited_by = [](const MissionRecord& r, const std::string& field) {
    for (const auto& e : r.events) {
      if (e.kind == "limit" && e.message.find(field) != std::string::npos) return true;
    }
    return false;
  };
  double reach = 0;  // how far the unfenced burst flies from home
  for (const auto& row : none.log) reach = std::max(reach, row.p_world.head<2>().norm());
  ASSERT_GT(reach, 6 * std::sqrt(2.0));  // so both fences are crossed
  EXPECT_FALSE(limited_by(none, "geofence"));
  EXPECT_TRUE(limited_by(circle, "limits.geofence_radius_m"));
  EXPECT_TRUE(limited_by(polygon, "limits.geofence_polygons"));
  EXPECT_EQ(polygon.outcome, circle.outcome) << polygon.message << " / " << circle.message;
  for (const auto& row : polygon.log) {
    EXPECT_LT(row.p_world.head<2>().cwiseAbs().maxCoeff(), 6 + SafetyLimits{}.breach_margin_m) << row.time_s;
  }
}

// A SimVehicle that cuts its link (or raises the operator's stop) at a vehicle time, and counts
// the setpoints it is sent afterwards.
class CuttingVehicle final : public vehicle::Vehicle {
 public:
  CuttingVehicle(vehicle::SimVehicle& v, double at, std::atomic<bool>* stop = nullptr) : v_(v), at_(at), stop_(stop) {}
  [[nodiscard]] vehicle::VehicleState state() const override { return v_.state(); }
  [[nodiscard]] double now() const override { return v_.now(); }
  bool wait_until(double t) override {
    if (!cut_ && t >= at_) {
      v_.wait_until(at_);
      cut_ = true;
      if (stop_) {
        stop_->store(true);
      } else {
        v_.cut_link();
      }
    }
    return v_.wait_until(t);
  }
  vehicle::CommandResult arm() override { return v_.arm(); }
  vehicle::CommandResult takeoff(double a) override { return v_.takeoff(a); }
  vehicle::CommandResult set_velocity(const vehicle::VelocitySetpoint& s) override {
    if (cut_) last_after_cut_ = v_.now(), ++after_cut_;
    return v_.set_velocity(s);
  }
  vehicle::CommandResult hold() override { return v_.hold(); }
  vehicle::CommandResult land() override { return v_.land(); }
  vehicle::CommandResult stop(vehicle::Failsafe f) override {
    stop_calls_.push_back(v_.now());
    return v_.stop(f);
  }
  [[nodiscard]] bool link_ok() const override { return v_.link_ok(); }

  int after_cut_ = 0;
  double last_after_cut_ = -1;
  std::vector<double> stop_calls_;

 private:
  vehicle::SimVehicle& v_;
  double at_;
  std::atomic<bool>* stop_;
  bool cut_ = false;
};

TEST(mission_failsafe, CutLinkStopsCommandsWithinOneSecondAndTheVehicleLands) {
  auto vo = north();
  vo.link_loss_failsafe = vehicle::Failsafe::kLand;
  vehicle::SimVehicle sim(vo);
  const double cut = 9.03;  // during the first burst
  CuttingVehicle v(sim, cut);
  MissionOptions o = measurement(3);
  o.failsafe = vehicle::Failsafe::kLand;
  o.failsafe_observe_s = 20;
  const MissionRecord r = run_mission(v, o, paper_world(3));
  EXPECT_EQ(r.outcome, Outcome::kFailsafe) << r.message;
  EXPECT_LE(v.after_cut_, 1);  // at most the setpoint of the step the cut fell in
  if (v.after_cut_ > 0) {
    EXPECT_LT(v.last_after_cut_ - cut, 1.0);
  }
  ASSERT_FALSE(v.stop_calls_.empty());
  EXPECT_LT(v.stop_calls_.front() - cut, 1.0);
  bool logged = false;
  for (const auto& e : r.events) {
    if (e.kind == "failsafe") {
      logged = true;
      EXPECT_LT(e.time_s - cut, 1.0);
    }
  }
  EXPECT_TRUE(logged);
  // The vehicle lands on its own: the log, watched after the failsafe, ends on the ground.
  ASSERT_FALSE(r.log.empty());
  EXPECT_FALSE(r.log.back().in_air);
}

TEST(mission_failsafe, OperatorStopHoldsWithinOneSecond) {
  vehicle::SimVehicle sim(north());
  std::atomic<bool> stop{false};
  const double at = 6.0;
  CuttingVehicle v(sim, at, &stop);
  MissionOptions o = measurement(4);
  o.failsafe = vehicle::Failsafe::kHold;
  o.failsafe_observe_s = 3;
  const MissionRecord r = run_mission(v, o, paper_world(4), {}, &stop);
  EXPECT_EQ(r.outcome, Outcome::kFailsafe);
  EXPECT_EQ(r.message, "operator stop");
  EXPECT_LE(v.after_cut_, 1);
  ASSERT_FALSE(v.stop_calls_.empty());
  EXPECT_LT(v.stop_calls_.front() - at, 1.0);
  EXPECT_TRUE(r.log.back().in_air);  // holding, not landing
}

TEST(mission_loop, MeasurementLevelMissionFliesThreeCyclesAndLands) {
  vehicle::SimVehicle sim(north());
  const MissionRecord r = run_mission(sim, measurement(1), paper_world(1));
  ASSERT_EQ(r.outcome, Outcome::kCompleted) << r.message;
  ASSERT_EQ(r.cycles.size(), 3U);
  for (const auto& c : r.cycles) {
    EXPECT_EQ(c.last_frame - c.first_frame + 1, 40);
    EXPECT_EQ(c.candidates.size(), 6U);
    ASSERT_FALSE(c.record.result.targets.empty());
    EXPECT_TRUE(c.record.result.targets.front().estimate.ok()) << c.record.result.targets.front().estimate.message;
    EXPECT_TRUE(c.truth.has_value());
  }
  EXPECT_EQ(r.telemetry.samples.size(), 120U);
  EXPECT_EQ(r.truth.size(), 120U);
  EXPECT_FALSE(r.log.back().in_air);
  EXPECT_FALSE(r.events.empty());
  // The covariance shrinks from cycle to cycle (each localizes every burst so far).
  double prev = INFINITY;
  for (const auto& c : r.cycles) {
    const double tr = c.record.result.targets.front().estimate.state.covariance.topLeftCorner<3, 3>().trace();
    EXPECT_LT(tr, prev);
    prev = tr;
  }
  // The target stays in the limits' world: the vehicle never left the distance circle.
  for (const auto& row : r.log) EXPECT_LT(row.p_world.head<2>().norm(), MissionOptions{}.limits.max_distance_m + 5);
}

}  // namespace
}  // namespace flyloc::mission

namespace flyloc::mission {
namespace {

// The camera worker (docs/mission.md, "The simulated camera") changes where the frames are
// rendered and detected, not what comes of them: on the deterministic SimVehicle the record
// with the worker is the synchronous one, field by field (a short burst keeps it quick).
TEST(mission_loop, CameraWorkerGivesTheSynchronousRecord) {
  const auto fly = [](bool worker) {
    vehicle::SimVehicle sim(north());
    MissionOptions o;
    o.seed = 2;
    o.cycles = 1;
    o.burst_frames = 16;
    o.camera_worker = worker;
    return run_mission(sim, o, paper_world(2));
  };
  const MissionRecord a = fly(false), b = fly(true);
  ASSERT_EQ(a.outcome, Outcome::kCompleted) << a.message;
  EXPECT_EQ(b.outcome, a.outcome);
  EXPECT_EQ(b.message, a.message);
  ASSERT_GT(a.detections.size(), 8U);  // the target was seen: the comparison is not of nothing
  ASSERT_EQ(b.detections.size(), a.detections.size());
  for (std::size_t i = 0; i < a.detections.size(); ++i) {
    EXPECT_EQ(b.detections[i].frame, a.detections[i].frame);
    EXPECT_EQ(b.detections[i].box.left, a.detections[i].box.left);
    EXPECT_EQ(b.detections[i].box.top, a.detections[i].box.top);
    EXPECT_EQ(b.detections[i].box.width, a.detections[i].box.width);
    EXPECT_EQ(b.detections[i].confidence, a.detections[i].confidence);
  }
  ASSERT_EQ(b.log.size(), a.log.size());
  for (std::size_t i = 0; i < a.log.size(); ++i) EXPECT_EQ(b.log[i].p_world, a.log[i].p_world) << i;
  ASSERT_EQ(b.events.size(), a.events.size());
  for (std::size_t i = 0; i < a.events.size(); ++i) EXPECT_EQ(b.events[i].message, a.events[i].message);
  ASSERT_EQ(b.cycles.size(), 1U);
  const CycleRecord &ca = a.cycles[0], &cb = b.cycles[0];
  ASSERT_TRUE(ca.burst && cb.burst);
  EXPECT_EQ(cb.burst->tracks.size(), ca.burst->tracks.size());
  ASSERT_EQ(cb.sample_frames.size(), 3U);
  ASSERT_EQ(ca.sample_frames.size(), 3U);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(cb.sample_frames[i].frame, ca.sample_frames[i].frame);
    EXPECT_TRUE(cb.sample_frames[i].image.data == ca.sample_frames[i].image.data);
  }
  ASSERT_EQ(cb.record.result.targets.size(), ca.record.result.targets.size());
  ASSERT_FALSE(ca.record.result.targets.empty());
  const Estimate &ea = ca.record.result.targets[0].estimate, &eb = cb.record.result.targets[0].estimate;
  EXPECT_EQ(eb.status, ea.status);
  EXPECT_EQ(eb.state.position, ea.state.position);
  EXPECT_EQ(eb.state.covariance, ea.state.covariance);
}

}  // namespace
}  // namespace flyloc::mission

namespace flyloc::mission {
namespace {

// A vehicle that never says it touched down (no landed state, no disarm): the landing is bounded
// by land_timeout_s and the mission ends aborted with a message that says so, sending nothing
// more (no hold that would stop the landing).
class NeverReportsLanded final : public vehicle::Vehicle {
 public:
  explicit NeverReportsLanded(vehicle::SimVehicle& v) : v_(v) {}
  [[nodiscard]] vehicle::VehicleState state() const override {
    vehicle::VehicleState s = v_.state();
    s.landed = vehicle::Landed::kNo;
    return s;
  }
  [[nodiscard]] double now() const override { return v_.now(); }
  bool wait_until(double t) override { return v_.wait_until(t); }
  vehicle::CommandResult arm() override { return v_.arm(); }
  vehicle::CommandResult takeoff(double a) override { return v_.takeoff(a); }
  vehicle::CommandResult set_velocity(const vehicle::VelocitySetpoint& s) override { return v_.set_velocity(s); }
  vehicle::CommandResult hold() override {
    ++holds_;
    return v_.hold();
  }
  vehicle::CommandResult land() override {
    land_at_ = v_.now();
    return v_.land();
  }
  vehicle::CommandResult stop(vehicle::Failsafe f) override { return v_.stop(f); }
  [[nodiscard]] bool link_ok() const override { return v_.link_ok(); }
  int holds_ = 0;
  double land_at_ = -1;

 private:
  vehicle::SimVehicle& v_;
};

TEST(mission_loop, NoTouchDownReportedEndsTheMissionAtTheLandTimeout) {
  vehicle::SimVehicle sim(north());
  NeverReportsLanded v(sim);
  MissionOptions o = measurement(1);
  o.cycles = 1;
  o.land_timeout_s = 5;
  const MissionRecord r = run_mission(v, o, paper_world(1));
  EXPECT_EQ(r.outcome, Outcome::kAborted);
  EXPECT_NE(r.message.find("land_timeout_s"), std::string::npos) << r.message;
  EXPECT_EQ(v.holds_, 0);
  ASSERT_GT(v.land_at_, 0);
  EXPECT_NEAR(r.log.back().time_s - v.land_at_, 5.0, 0.06);  // a control step past the timeout
  for (const auto& e : r.events) EXPECT_NE(e.kind, "landed");
  // The same mission on the plain vehicle reports the touch-down and completes.
  vehicle::SimVehicle plain(north());
  const MissionRecord ok = run_mission(plain, o, paper_world(1));
  EXPECT_EQ(ok.outcome, Outcome::kCompleted) << ok.message;
  EXPECT_EQ(ok.events.back().kind, "landed");
  EXPECT_FALSE(ok.log.back().in_air);
}

}  // namespace
}  // namespace flyloc::mission
