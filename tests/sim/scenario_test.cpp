// Presets and option validation (docs/simulator.md sec. 6-7).
#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <functional>
#include <limits>
#include <map>

#include "flyloc/core/rotation.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(sim_presets, NamedListIsCompleteAndValid) {
  const std::vector<std::string> expected{
      "paper",      "paper-0",        "paper-30", "paper-45", "paper-60", "paper-90",
      "stationary", "constant-speed", "sine",     "curved",   "erratic",  "two-targets",
      "forward-accelerating", "descending", "false-detections"};
  EXPECT_EQ(preset_names(), expected);
  for (const auto& name : preset_names()) {
    const auto sc = preset(name);
    ASSERT_TRUE(sc) << name;
    EXPECT_EQ(sc->validate(), "") << name;
    EXPECT_EQ(sc->name, name);
    EXPECT_FALSE(sc->targets.empty()) << name;
  }
  EXPECT_FALSE(preset("paper-46"));
  EXPECT_FALSE(preset(""));
}

TEST(sim_presets, EachTargetIsMostlyInView) {
  for (const auto& name : preset_names()) {
    const auto sc = *preset(name);
    const auto out = simulate(sc);
    std::map<int, int> seen;
    for (const auto& d : out.detections) ++seen[d.id];
    for (const auto& t : sc.targets) EXPECT_GE(seen[t.id], 30) << name << " target " << t.id;
  }
}

TEST(sim_presets, Paper45TargetStaysInViewOverThe40Frames) {
  const auto sc = *preset("paper-45");
  EXPECT_EQ(sc.flight.num_frames, 40);
  EXPECT_GE(simulate(sc).detections.size(), 38u);
}

TEST(sim_presets, PaperGeometry) {
  const auto sc = *preset("paper");
  EXPECT_EQ(sc.camera.width(), 1280);
  EXPECT_EQ(sc.camera.fx(), 516.49);
  EXPECT_EQ(sc.measurement.pixel_sigma, 3.0);
  EXPECT_EQ(sc.measurement.dropout_probability, 0.0);
  EXPECT_TRUE(sc.measurement.field_of_view);
  const auto out = simulate(sc);
  // Straight ahead at 10 m depth at frame 21, at the camera's height.
  const Vec3 c21 = out.true_telemetry.find(21)->T_world_cam.t;
  const TruthRow& r21 = out.truth[20];
  ASSERT_EQ(r21.frame, 21);
  EXPECT_NEAR(r21.p_world.x(), c21.x(), 1e-12);
  EXPECT_NEAR(r21.p_world.y(), 10.0, 1e-12);
  EXPECT_NEAR(r21.p_world.z(), 1.5, 1e-12);
  EXPECT_NEAR(sc.targets[0].reference_time_s, 4.0, 1e-12);
  EXPECT_LT((r21.v_world - 1.4 * Vec3(-std::cos(kPi / 4), std::sin(kPi / 4), 0)).norm(), 1e-12);
  // docs/math.md §1: the true position at frame 40 is (-9.79, 13.76) m.
  EXPECT_NEAR(out.truth[39].p_world.x(), -9.79, 0.005);
  EXPECT_NEAR(out.truth[39].p_world.y(), 13.76, 0.005);
}

TEST(sim_presets, PaperVariants) {
  const auto toward = paper_scenario({.direction_deg = 30, .toward = true});
  EXPECT_EQ(toward.name, "paper-30-toward");
  EXPECT_LT((toward.targets[0].velocity - 1.4 * Vec3(-std::cos(kPi / 6), -0.5, 0)).norm(), 1e-12);
  const auto brief = paper_scenario({.brief_profile = true});
  EXPECT_EQ(brief.flight.max_speed_mps, 11.11);
  EXPECT_NEAR(flight_distance(brief.flight, frame_time(brief.flight, 40)), 64.9, 0.05);
  EXPECT_NEAR(brief.targets[0].position.x(), -flight_distance(brief.flight, 4.0), 1e-12);
  const auto ninety = *preset("paper-90");
  EXPECT_LT((ninety.targets[0].velocity - Vec3(0, 1.4, 0)).norm(), 1e-12);
  const auto late = paper_scenario({.depth_m = 12, .ahead_frame = 40});
  EXPECT_NEAR(late.targets[0].reference_time_s, 7.8, 1e-12);
  EXPECT_NEAR(late.targets[0].position.y(), 12.0, 1e-12);
}

TEST(sim_presets, StationaryAndOtherFlights) {
  const auto st = stationary_scenario(9.0);
  const auto rows = simulate_truth(st);
  EXPECT_EQ(st.targets[0].motion, TargetMotion::kStationary);
  EXPECT_LT((rows[0].p_world - Vec3(0, 9, 1.5)).norm(), 1e-15);
  EXPECT_EQ(rows[39].v_world, Vec3::Zero());
  EXPECT_EQ(preset("stationary")->targets[0].position.y(), 9.0);

  const auto cs = *preset("constant-speed");
  EXPECT_EQ(cs.flight.pattern, FlightPattern::kConstant);
  EXPECT_EQ(cs.flight.max_speed_mps, 2.65);
  const auto sine = *preset("sine");
  EXPECT_EQ(sine.flight.pattern, FlightPattern::kSine);
  EXPECT_NEAR(flight_distance(sine.flight, frame_time(sine.flight, 40)), 15.5, 1e-9);
  EXPECT_EQ(preset("curved")->targets[0].motion, TargetMotion::kCurved);
  EXPECT_EQ(std::abs(preset("curved")->targets[0].turn_rate_deg_s), 20.0);
  EXPECT_EQ(preset("erratic")->targets[0].motion, TargetMotion::kErratic);
  const auto two = *preset("two-targets");
  ASSERT_EQ(two.targets.size(), 2u);
  EXPECT_EQ(two.targets[0].id, 1);
  EXPECT_EQ(two.targets[1].id, 2);
  EXPECT_GT((two.targets[0].position - two.targets[1].position).norm(), 1.0);
  EXPECT_NE(two.targets[0].velocity, two.targets[1].velocity);
}

// The eval-family presets: without dropout every target is detected in every frame, and its
// noise-free box is at least 4 pixel sigmas inside the image (so no noise draw can push it out).
TEST(sim_presets, EvalFamilyTargetsAreInViewInEveryFrame) {
  for (const std::string name : {"forward-accelerating", "descending", "false-detections"}) {
    Scenario sc = *preset(name);
    ASSERT_EQ(sc.measurement.dropout_probability, 0.0) << name;
    sc.measurement.false_detection_probability = 0;  // the true boxes
    const auto out = simulate(sc);
    ASSERT_EQ(out.detections.size(), sc.targets.size() * 40) << name;
    for (int i = 0; i < 40; ++i) {
      for (std::size_t k = 0; k < sc.targets.size(); ++k) {
        const Detection& d = out.detections[static_cast<std::size_t>(i) * sc.targets.size() + k];
        EXPECT_EQ(d.frame, i + 1) << name;
        EXPECT_EQ(d.id, sc.targets[k].id) << name;
      }
    }
    const double margin = 4 * sc.measurement.pixel_sigma;
    sc.measurement.pixel_sigma = 0;
    for (const auto& d : simulate(sc).detections) {
      EXPECT_GE(d.box.left, -0.5 + margin) << name << " frame " << d.frame;
      EXPECT_GE(d.box.top, -0.5 + margin) << name << " frame " << d.frame;
      EXPECT_LE(d.box.left + d.box.width, sc.camera.width() - 0.5 - margin) << name;
      EXPECT_LE(d.box.top + d.box.height, sc.camera.height() - 0.5 - margin) << name;
    }
  }
}

TEST(sim_presets, ForwardAccelerating) {
  const auto sc = *preset("forward-accelerating");
  EXPECT_EQ(sc.flight.direction, Side::kForward);
  EXPECT_EQ(sc.flight.pattern, FlightPattern::kAccelerate);
  EXPECT_EQ(sc.flight.max_speed_mps, FlightOptions{}.max_speed_mps);  // the paper's profile
  EXPECT_EQ(sc.flight.start_position, Vec3(0, 0, 10));
  EXPECT_EQ(sc.flight.camera_pitch_deg, -10.0);
  EXPECT_EQ(sc.flight.climb_rate_mps, 0.0);
  ASSERT_EQ(sc.targets.size(), 1u);
  const auto out = simulate(sc);
  // On the ground, walking across (east) at 0.5 m/s, 30.5 m ahead at the first image, 15.0 at the
  // last, when the camera has flown the paper's 15.5 m north.
  const Vec3 c0 = out.true_telemetry.samples.front().T_world_cam.t;
  const Vec3 c39 = out.true_telemetry.samples.back().T_world_cam.t;
  EXPECT_NEAR(c39.y() - c0.y(), 15.5, 0.01);
  EXPECT_EQ(out.truth.front().p_world.z(), sc.targets[0].height_m / 2);
  EXPECT_EQ(out.truth.front().v_world, Vec3(0.5, 0, 0));
  EXPECT_NEAR(out.truth.front().p_world.y() - c0.y(), 30.5, 1e-12);
  EXPECT_NEAR(out.truth.back().p_world.y() - c39.y(), 15.0, 0.01);
}

TEST(sim_presets, Descending) {
  const auto sc = *preset("descending");
  EXPECT_EQ(sc.flight.direction, Side::kForward);
  EXPECT_EQ(sc.flight.pattern, FlightPattern::kConstant);
  EXPECT_EQ(sc.flight.max_speed_mps, 5.0);
  EXPECT_EQ(sc.flight.climb_rate_mps, -1.0);
  EXPECT_EQ(sc.flight.start_position, Vec3(0, 0, 50));
  EXPECT_EQ(sc.flight.camera_pitch_deg, -45.0);
  ASSERT_EQ(sc.targets.size(), 1u);
  EXPECT_EQ(sc.targets[0].position.z(), sc.targets[0].height_m / 2);  // on the ground
  EXPECT_NEAR(sc.targets[0].velocity.norm(), 1.4, 1e-15);
  const auto out = simulate(sc);
  EXPECT_NEAR(out.true_telemetry.samples.back().T_world_cam.t.z(), 50 - 7.8, 1e-12);
  EXPECT_NEAR(out.true_telemetry.samples.back().T_world_cam.t.y(), 5 * 7.8, 1e-12);
  // In the image centre at frame 21 (t = 4 s): (0, 20 + 46 - 0.85, 0.85).
  EXPECT_NEAR(sc.targets[0].reference_time_s, 4.0, 1e-12);
  EXPECT_LT((sc.targets[0].position - Vec3(0, 65.15, 0.85)).norm(), 1e-12);
  Scenario exact = sc;
  exact.measurement.pixel_sigma = 0;
  const Detection& d21 = simulate(exact).detections[20];
  ASSERT_EQ(d21.frame, 21);
  EXPECT_NEAR(d21.box.center().x(), sc.camera.cx(), 1e-9);
  EXPECT_NEAR(d21.box.center().y(), sc.camera.cy(), 1e-9);
}

TEST(sim_presets, FalseDetectionsIsThePaperPresetWithFalseBoxes) {
  const auto sc = *preset("false-detections");
  const auto paper = *preset("paper");
  EXPECT_EQ(sc.measurement.false_detection_probability, 0.1);
  Scenario same = sc;
  same.name = "paper";
  same.measurement.false_detection_probability = 0;
  const auto a = simulate(same), b = simulate(paper);
  ASSERT_EQ(a.detections.size(), b.detections.size());
  for (std::size_t i = 0; i < a.detections.size(); ++i) {
    EXPECT_EQ(a.detections[i].box.left, b.detections[i].box.left);
  }
  EXPECT_EQ(a.truth.back().p_world, b.truth.back().p_world);
  EXPECT_FALSE(simulate(sc).false_detections.empty());  // seed 1: 3 of the 40
}

struct BadCase {
  std::string field;  // the path the message must start with
  std::function<void(Scenario&)> spoil;
};

TEST(sim_validate, DefaultsAreValid) {
  EXPECT_EQ(Scenario{}.validate(), "");
  EXPECT_EQ(FlightOptions{}.validate(), "");
  EXPECT_EQ(TargetOptions{}.validate(), "");
  EXPECT_EQ(MeasurementOptions{}.validate(), "");
}

TEST(sim_validate, CatchesEachBadField) {
  const std::vector<BadCase> cases{
      {"camera.image_width", [](Scenario& s) { s.camera = CameraModel::paper(0, 720, 500); }},
      {"flight.num_frames", [](Scenario& s) { s.flight.num_frames = 1; }},
      {"flight.num_frames", [](Scenario& s) { s.flight.num_frames = kMaxFrames + 1; }},
      {"flight.first_frame", [](Scenario& s) { s.flight.first_frame = 0; }},
      {"flight.first_frame", [](Scenario& s) { s.flight.first_frame = INT_MAX - 5; }},
      {"flight.frame_interval_s", [](Scenario& s) { s.flight.frame_interval_s = 0; }},
      {"flight.frame_interval_s", [](Scenario& s) { s.flight.frame_interval_s = kNaN; }},
      {"flight.max_speed_mps", [](Scenario& s) { s.flight.max_speed_mps = -1; }},
      {"flight.max_speed_mps", [](Scenario& s) { s.flight.max_speed_mps = kInf; }},
      {"flight.time_constant_s", [](Scenario& s) { s.flight.time_constant_s = 0; }},
      {"flight.sine_period_s", [](Scenario& s) { s.flight.sine_period_s = -4; }},
      {"flight.start_position_m", [](Scenario& s) { s.flight.start_position.y() = kNaN; }},
      {"flight.camera_yaw_deg", [](Scenario& s) { s.flight.camera_yaw_deg = kInf; }},
      {"flight.camera_pitch_deg", [](Scenario& s) { s.flight.camera_pitch_deg = 91; }},
      {"flight.climb_rate_mps", [](Scenario& s) { s.flight.climb_rate_mps = kNaN; }},
      {"flight.climb_rate_mps", [](Scenario& s) { s.flight.climb_rate_mps = kInf; }},
      {"flight.climb_rate_mps", [](Scenario& s) { s.flight.climb_rate_mps = -0.2; }},  // 1.5 m
      {"flight.climb_rate_mps",
       [](Scenario& s) {
         s.flight.start_position.z() = -1;  // climbing out of the ground
         s.flight.climb_rate_mps = 1;
       }},
      {"targets[0].id", [](Scenario& s) { s.targets[0].id = 0; }},
      {"targets[1].id", [](Scenario& s) { s.targets.push_back(s.targets[0]); }},
      {"targets[0].position_m", [](Scenario& s) { s.targets[0].position.x() = kInf; }},
      {"targets[0].velocity_mps", [](Scenario& s) { s.targets[0].velocity.z() = kNaN; }},
      {"targets[0].reference_time_s", [](Scenario& s) { s.targets[0].reference_time_s = kNaN; }},
      {"targets[0].turn_rate_deg_s", [](Scenario& s) { s.targets[0].turn_rate_deg_s = kInf; }},
      {"targets[0].turn_start_s", [](Scenario& s) { s.targets[0].turn_start_s = kInf; }},
      {"targets[0].turn_end_s", [](Scenario& s) {
         s.targets[0].turn_start_s = 2.0;
         s.targets[0].turn_end_s = 1.0;
       }},
      {"targets[0].erratic_accel_mps2",
       [](Scenario& s) { s.targets[0].erratic_accel_mps2 = -0.1; }},
      {"targets[0].height_m", [](Scenario& s) { s.targets[0].height_m = 0; }},
      {"targets[0].width_m", [](Scenario& s) { s.targets[0].width_m = -1; }},
      {"measurement.pixel_sigma", [](Scenario& s) { s.measurement.pixel_sigma = -1; }},
      {"measurement.box_size_sigma", [](Scenario& s) { s.measurement.box_size_sigma = kNaN; }},
      {"measurement.dropout_probability",
       [](Scenario& s) { s.measurement.dropout_probability = 1.5; }},
      {"measurement.dropout_probability",
       [](Scenario& s) { s.measurement.dropout_probability = kNaN; }},
      {"measurement.false_detection_probability",
       [](Scenario& s) { s.measurement.false_detection_probability = -0.1; }},
      {"measurement.false_detection_probability",
       [](Scenario& s) { s.measurement.false_detection_probability = kNaN; }},
      {"measurement.position_noise_m", [](Scenario& s) { s.measurement.position_noise_m = -1; }},
      {"measurement.attitude_noise_deg",
       [](Scenario& s) { s.measurement.attitude_noise_deg = kInf; }},
      {"origin.lat_deg", [](Scenario& s) { s.origin = Geodetic{91, 0, 0}; }},
      {"origin.lon_deg", [](Scenario& s) { s.origin = Geodetic{0, -181, 0}; }},
      {"origin.alt_m", [](Scenario& s) { s.origin = Geodetic{0, 0, kNaN}; }},
  };
  for (const auto& c : cases) {
    Scenario sc = *preset("paper");
    c.spoil(sc);
    const std::string message = sc.validate();
    EXPECT_EQ(message.substr(0, c.field.size() + 1), c.field + " ") << message;
  }
}

TEST(sim_validate, ClimbMustKeepTheCameraAboveTheGround) {
  FlightOptions f;  // 1.5 m, last frame at 7.8 s
  f.climb_rate_mps = -1.5 / 7.8 * 0.999;
  EXPECT_EQ(f.validate(), "");
  f.climb_rate_mps = -1.5 / 7.8 * 1.001;
  EXPECT_EQ(f.validate(),
            "climb_rate_mps takes the camera to z = -0.0015 m at the last frame (t = 7.8 s): it "
            "must stay above z = 0");
  // A level flight keeps accepting any height (as before climb_rate_mps existed).
  f.climb_rate_mps = 0;
  f.start_position.z() = -2;
  EXPECT_EQ(f.validate(), "");
  f.climb_rate_mps = 0.5;
  EXPECT_EQ(f.validate(),
            "climb_rate_mps needs the camera above z = 0: start_position_m has z = -2 m");
}

}  // namespace
}  // namespace flyloc::sim
