// Detections and reported telemetry (docs/simulator.md sec. 4-5).
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "flyloc/core/rotation.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::sim {
namespace {

// Two-sided 99.9 % bounds of chi-square with k degrees of freedom (Wilson-Hilferty; k >= 100).
std::pair<double, double> chi2_bounds(double k) {
  const auto q = [k](double z) {
    return k * std::pow(1 - 2 / (9 * k) + z * std::sqrt(2 / (9 * k)), 3);
  };
  return {q(-3.2905), q(3.2905)};
}

void expect_sd(const std::vector<double>& residuals, double sigma, const char* what) {
  double sum2 = 0.0;
  for (double r : residuals) sum2 += r * r;
  const auto [lo, hi] = chi2_bounds(static_cast<double>(residuals.size()));
  EXPECT_GT(sum2 / (sigma * sigma), lo) << what;
  EXPECT_LT(sum2 / (sigma * sigma), hi) << what;
}

// A hovering camera with one stationary target straight ahead: visible in every frame.
Scenario hover(int frames) {
  Scenario sc = stationary_scenario(8.0);
  sc.flight.pattern = FlightPattern::kHover;
  sc.flight.num_frames = frames;
  return sc;
}

Vec3 p_cam(const SimulationOutput& out, int frame, const Vec3& p_world) {
  return out.true_telemetry.find(frame)->T_world_cam.inverse() * p_world;
}

TEST(sim_measurements, NoiselessCentreReprojectsToTheTarget) {
  for (bool distorted : {false, true}) {
    Scenario sc = *preset("two-targets");
    sc.measurement.pixel_sigma = 0;
    sc.measurement.field_of_view = false;
    if (distorted) {
      sc.camera = CameraModel(1280, 720, 520, 515, 630, 370, {-0.1, 0.02, 1e-3, -5e-4, 0});
    }
    const auto out = simulate(sc);
    ASSERT_EQ(out.detections.size(), 80u);
    std::map<std::pair<int, int>, Vec3> truth;
    for (const auto& r : out.truth) truth[{r.frame, r.id}] = r.p_world;
    for (const auto& d : out.detections) {
      const auto b = sc.camera.bearing(d.box.center());
      ASSERT_TRUE(b);
      const Vec3 expected = p_cam(out, d.frame, truth.at({d.frame, d.id})).normalized();
      EXPECT_LT(b->cross(expected).norm(), distorted ? 1e-8 : 1e-9) << d.frame;
      EXPECT_GT(b->dot(expected), 0.0);
    }
  }
}

TEST(sim_measurements, BoxSizeIsFocalLengthTimesSizeOverDepth) {
  Scenario sc = *preset("paper-45");
  sc.camera = CameraModel(1280, 720, 600, 500, 639.5, 359.5);
  sc.targets[0].width_m = 0.5;
  sc.targets[0].height_m = 1.8;
  const auto out = simulate(sc);
  ASSERT_FALSE(out.detections.empty());
  for (const auto& d : out.detections) {
    const auto& truth = out.truth[static_cast<std::size_t>(d.frame - 1)];
    const double z = p_cam(out, d.frame, truth.p_world).z();
    EXPECT_NEAR(d.box.width, 600 * 0.5 / z, 1e-9);
    EXPECT_NEAR(d.box.height, 500 * 1.8 / z, 1e-9);
    EXPECT_EQ(d.id, 1);
    EXPECT_EQ(d.confidence, 1.0);
  }
}

TEST(sim_measurements, BoxSizeNoiseIsRelative) {
  Scenario sc = hover(2000);
  sc.measurement.box_size_sigma = 0.1;
  const auto out = simulate(sc);
  const double z = 8.0;
  std::vector<double> rw, rh;
  for (const auto& d : out.detections) {
    rw.push_back(d.box.width / (sc.camera.fx() * 0.6 / z) - 1);
    rh.push_back(d.box.height / (sc.camera.fy() * 1.7 / z) - 1);
  }
  ASSERT_EQ(rw.size(), 2000u);
  expect_sd(rw, 0.1, "width");
  expect_sd(rh, 0.1, "height");
}

TEST(sim_measurements, PixelNoiseStatistics) {
  Scenario sc = hover(3000);
  sc.measurement.pixel_sigma = 2.5;
  const auto out = simulate(sc);
  const Vec2 centre = *sc.camera.project(Vec3(0, 0, 8));
  std::vector<double> ru, rv;
  for (const auto& d : out.detections) {
    ru.push_back(d.box.center().x() - centre.x());
    rv.push_back(d.box.center().y() - centre.y());
  }
  ASSERT_EQ(ru.size(), 3000u);
  expect_sd(ru, 2.5, "u");
  expect_sd(rv, 2.5, "v");
}

TEST(sim_measurements, FieldOfViewDropsBoxesNotEntirelyInTheImage) {
  Scenario sc = hover(2);
  sc.measurement.pixel_sigma = 0;
  // Centre inside the image, box crossing the right edge; then far outside; then behind.
  const double half_width_px = sc.camera.fx() * 0.6 / 8.0 / 2;
  const double u_edge = sc.camera.width() - 0.5 - half_width_px / 2;  // box sticks out by half
  const double x_edge = (u_edge - sc.camera.cx()) * 8.0 / sc.camera.fx();
  sc.targets = {{.id = 1, .motion = TargetMotion::kStationary, .position = Vec3(x_edge, 8, 1.5)},
                {.id = 2, .motion = TargetMotion::kStationary, .position = Vec3(30, 8, 1.5)},
                {.id = 3, .motion = TargetMotion::kStationary, .position = Vec3(0, -8, 1.5)},
                {.id = 4, .motion = TargetMotion::kStationary, .position = Vec3(0, 8, 1.5)}};
  auto out = simulate(sc);
  ASSERT_EQ(out.detections.size(), 2u);
  EXPECT_EQ(out.detections[0].id, 4);
  EXPECT_TRUE(sc.camera.in_image(*sc.camera.project(p_cam(out, 1, sc.targets[0].position))));

  sc.measurement.field_of_view = false;
  out = simulate(sc);
  ASSERT_EQ(out.detections.size(), 6u);  // ids 1, 2, 4 in both frames; 3 is behind the camera
  for (const auto& d : out.detections) EXPECT_NE(d.id, 3);
}

TEST(sim_measurements, DropoutFractionIsBinomial) {
  Scenario sc = hover(4000);
  sc.measurement.dropout_probability = 0.3;
  const auto out = simulate(sc);
  const double n = 4000, p = 0.3;
  const double kept = static_cast<double>(out.detections.size());
  EXPECT_NEAR(kept, n * (1 - p), 4 * std::sqrt(n * p * (1 - p)));
  sc.measurement.dropout_probability = 1.0;
  EXPECT_TRUE(simulate(sc).detections.empty());
}

TEST(sim_measurements, SortedByFrameThenId) {
  Scenario sc = *preset("two-targets");
  sc.targets = {sc.targets[1], sc.targets[0]};  // order in the scenario does not matter
  const auto out = simulate(sc);
  ASSERT_GT(out.detections.size(), 60u);
  for (std::size_t i = 1; i < out.detections.size(); ++i) {
    const auto& a = out.detections[i - 1];
    const auto& b = out.detections[i];
    EXPECT_TRUE(a.frame < b.frame || (a.frame == b.frame && a.id < b.id));
  }
}

TEST(sim_determinism, SameSeedSameOutputOtherSeedOther) {
  Scenario sc = *preset("erratic");
  sc.measurement = {.pixel_sigma = 2, .box_size_sigma = 0.05, .dropout_probability = 0.1,
                    .position_noise_m = 0.2, .attitude_noise_deg = 0.5};
  const auto a = simulate(sc), b = simulate(sc);
  ASSERT_EQ(a.detections.size(), b.detections.size());
  for (std::size_t i = 0; i < a.detections.size(); ++i) {
    EXPECT_EQ(a.detections[i].frame, b.detections[i].frame);
    EXPECT_EQ(a.detections[i].box.left, b.detections[i].box.left);
    EXPECT_EQ(a.detections[i].box.height, b.detections[i].box.height);
  }
  for (std::size_t i = 0; i < a.telemetry.samples.size(); ++i) {
    EXPECT_EQ(a.telemetry.samples[i].T_world_cam.t, b.telemetry.samples[i].T_world_cam.t);
    EXPECT_EQ(a.telemetry.samples[i].T_world_cam.R, b.telemetry.samples[i].T_world_cam.R);
  }
  sc.seed = 2;
  const auto c = simulate(sc);
  EXPECT_NE(a.detections[0].box.left, c.detections[0].box.left);
  EXPECT_NE(a.telemetry.samples[0].T_world_cam.t, c.telemetry.samples[0].T_world_cam.t);
  EXPECT_NE(a.truth[39].p_world, c.truth[39].p_world);  // erratic: the path depends on the seed
}

TEST(sim_determinism, AddingATargetKeepsTheOthersNoise) {
  Scenario sc = *preset("paper-45");
  sc.measurement.position_noise_m = 0.1;
  const auto alone = simulate(sc);
  sc.targets.push_back(preset("two-targets")->targets[1]);
  const auto both = simulate(sc);
  std::vector<Detection> first;
  for (const auto& d : both.detections) {
    if (d.id == 1) first.push_back(d);
  }
  ASSERT_EQ(first.size(), alone.detections.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(first[i].box.left, alone.detections[i].box.left);
    EXPECT_EQ(first[i].box.top, alone.detections[i].box.top);
  }
  EXPECT_EQ(both.telemetry.samples[3].T_world_cam.t, alone.telemetry.samples[3].T_world_cam.t);
}

TEST(sim_telemetry, NoiseFreeReportsTheTruthAndCopiesTheOrigin) {
  Scenario sc = *preset("paper");
  sc.origin = Geodetic{36.37, 127.36, 80.0};
  const auto out = simulate(sc);
  ASSERT_EQ(out.telemetry.samples.size(), 40u);
  for (std::size_t i = 0; i < 40; ++i) {
    EXPECT_EQ(out.telemetry.samples[i].T_world_cam.t, out.true_telemetry.samples[i].T_world_cam.t);
    EXPECT_EQ(out.telemetry.samples[i].T_world_cam.R, out.true_telemetry.samples[i].T_world_cam.R);
    EXPECT_EQ(out.telemetry.samples[i].frame, static_cast<int>(i) + 1);
  }
  ASSERT_TRUE(out.telemetry.origin && out.true_telemetry.origin);
  EXPECT_EQ(out.telemetry.origin->lat_deg, 36.37);
  EXPECT_EQ(out.true_telemetry.origin->alt_m, 80.0);
  EXPECT_EQ(out.camera.fx(), sc.camera.fx());
}

TEST(sim_telemetry, PoseNoiseStatistics) {
  Scenario sc = hover(2000);
  sc.measurement.position_noise_m = 0.3;
  sc.measurement.attitude_noise_deg = 1.5;
  const auto out = simulate(sc);
  std::vector<double> dp, dw;
  for (std::size_t i = 0; i < out.telemetry.samples.size(); ++i) {
    const Pose3& rep = out.telemetry.samples[i].T_world_cam;
    const Pose3& tru = out.true_telemetry.samples[i].T_world_cam;
    const Eigen::AngleAxisd err(Mat3(tru.R.transpose() * rep.R));  // R_rep = R_true Exp(w)
    const Vec3 w = err.angle() * err.axis();
    for (int k = 0; k < 3; ++k) {
      dp.push_back(rep.t[k] - tru.t[k]);
      dw.push_back(w[k]);
    }
  }
  expect_sd(dp, 0.3, "position");
  expect_sd(dw, deg2rad(1.5), "attitude");
}

}  // namespace
}  // namespace flyloc::sim
