// Detections and reported telemetry (docs/simulator.md sec. 4-5).
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "flyloc/core/rotation.hpp"
#include "flyloc/sim/scenario.hpp"
#include "../support/stats.hpp"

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

// A level camera (stabilised: the airframe's tilt does not reach it).
TEST(sim_measurements, BoxSizeIsFocalLengthTimesSizeOverDepth) {
  Scenario sc = *preset("paper-45");
  sc.flight.stabilised = true;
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

// A pitched camera foreshortens the upright object: the box's height is the image distance of
// its top and bottom, not f H / z, and its centre is still the centre's image.
TEST(sim_measurements, APitchedCameraSeesTheHeightOfTheObjectsEnds) {
  Scenario sc = *preset("descending");
  sc.measurement.pixel_sigma = 0;
  const auto out = simulate(sc);
  ASSERT_FALSE(out.detections.empty());
  const double H = sc.targets[0].height_m;
  for (const auto& d : out.detections) {
    const auto& truth = out.truth[static_cast<std::size_t>(d.frame - 1)];
    const Pose3 T = out.true_telemetry.find(d.frame)->T_world_cam.inverse();
    const auto top = sc.camera.project(T * (truth.p_world + Vec3(0, 0, H / 2)));
    const auto bottom = sc.camera.project(T * (truth.p_world - Vec3(0, 0, H / 2)));
    const auto centre = sc.camera.project(T * truth.p_world);
    ASSERT_TRUE(top && bottom && centre);
    EXPECT_NEAR(d.box.height, bottom->y() - top->y(), 1e-9);
    EXPECT_LT(d.box.height, 0.9 * sc.camera.fy() * H / (T * truth.p_world).z());  // 45 deg down
    EXPECT_NEAR(d.box.center().x(), centre->x(), 1e-9);
    EXPECT_NEAR(d.box.center().y(), centre->y(), 1e-9);
  }
}

// edge_noise: the top and bottom rows get independent noise of pixel_sigma each.
TEST(sim_measurements, EdgeNoiseIsIndependentOnTopAndBottom) {
  Scenario sc = hover(3000);
  sc.flight.stabilised = true;
  sc.measurement.pixel_sigma = 2.0;
  sc.measurement.edge_noise = true;
  const auto out = simulate(sc);
  Scenario exact = sc;
  exact.measurement.pixel_sigma = 0;
  const auto exact_out = simulate(exact);
  ASSERT_FALSE(exact_out.detections.empty());
  const Detection& e = exact_out.detections.front();
  std::vector<double> rt, rb, ru;
  for (const auto& d : out.detections) {
    rt.push_back(d.box.top - e.box.top);
    rb.push_back(d.box.top + d.box.height - (e.box.top + e.box.height));
    ru.push_back(d.box.center().x() - e.box.center().x());
  }
  ASSERT_EQ(rt.size(), 3000u);
  expect_sd(rt, 2.0, "top");
  expect_sd(rb, 2.0, "bottom");
  expect_sd(ru, 2.0, "column");
  double cross = 0;
  for (std::size_t i = 0; i < rt.size(); ++i) cross += rt[i] * rb[i];
  // The correlation of independent draws: |r| < 3.29 / sqrt(n) at 99.9 %.
  EXPECT_LT(std::abs(cross / (4.0 * static_cast<double>(rt.size()))), 3.29 / std::sqrt(3000.0));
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

bool box_inside(const CameraModel& cam, const Box& b) {
  return b.left >= -0.5 && b.top >= -0.5 && b.left + b.width <= cam.width() - 0.5 &&
         b.top + b.height <= cam.height() - 0.5;
}

// A noisy two-target flight, with or without false detections.
Scenario noisy_two_targets(double false_probability) {
  Scenario sc = *preset("two-targets");
  sc.flight.num_frames = 400;
  sc.flight.frame_interval_s = 0.02;
  sc.measurement = {.pixel_sigma = 2, .box_size_sigma = 0.05, .dropout_probability = 0.2,
                    .false_detection_probability = false_probability,
                    .position_noise_m = 0.1, .attitude_noise_deg = 0.2};
  return sc;
}

void expect_same(const std::vector<Detection>& a, const std::vector<Detection>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].frame, b[i].frame);
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].box.left, b[i].box.left);
    EXPECT_EQ(a[i].box.top, b[i].box.top);
    EXPECT_EQ(a[i].box.width, b[i].box.width);
    EXPECT_EQ(a[i].box.height, b[i].box.height);
  }
}

TEST(sim_false_detections, ProbabilityZeroChangesNothing) {
  Scenario without = noisy_two_targets(0.0);
  without.measurement = {.pixel_sigma = 2, .box_size_sigma = 0.05, .dropout_probability = 0.2,
                         .position_noise_m = 0.1, .attitude_noise_deg = 0.2};  // field not set
  const auto a = simulate(without), b = simulate(noisy_two_targets(0.0));
  EXPECT_TRUE(a.false_detections.empty());
  EXPECT_TRUE(b.false_detections.empty());
  expect_same(a.detections, b.detections);
  ASSERT_EQ(a.telemetry.samples.size(), b.telemetry.samples.size());
  for (std::size_t i = 0; i < a.telemetry.samples.size(); ++i) {
    EXPECT_EQ(a.telemetry.samples[i].T_world_cam.t, b.telemetry.samples[i].T_world_cam.t);
  }
}

TEST(sim_false_detections, ListMatchesTheBoxesThatMoved) {
  const Scenario sc = noisy_two_targets(0.1);
  const auto clean = simulate(noisy_two_targets(0.0));
  const auto out = simulate(sc);
  // Same detections (frame, id, size): only the replaced ones moved, and the list says which.
  ASSERT_EQ(out.detections.size(), clean.detections.size());
  ASSERT_GT(out.false_detections.size(), 20u);
  std::vector<std::pair<int, int>> moved;
  for (std::size_t i = 0; i < out.detections.size(); ++i) {
    const Detection& d = out.detections[i];
    const Detection& c = clean.detections[i];
    ASSERT_EQ(d.frame, c.frame);
    ASSERT_EQ(d.id, c.id);
    EXPECT_EQ(d.box.width, c.box.width);
    EXPECT_EQ(d.box.height, c.box.height);
    EXPECT_EQ(d.confidence, 1.0);
    if (d.box.left != c.box.left || d.box.top != c.box.top) {
      moved.emplace_back(d.frame, d.id);
      EXPECT_TRUE(box_inside(sc.camera, d.box)) << d.frame << " " << d.id;
    }
  }
  EXPECT_EQ(out.false_detections, moved);  // sorted by frame then id, like the detections
  // The false boxes' own stream leaves every other draw as it was.
  for (std::size_t i = 0; i < out.telemetry.samples.size(); ++i) {
    EXPECT_EQ(out.telemetry.samples[i].T_world_cam.R, clean.telemetry.samples[i].T_world_cam.R);
  }
}

TEST(sim_false_detections, FractionIsBinomialAndPositionsCoverTheImage) {
  Scenario sc = hover(5000);
  sc.measurement.false_detection_probability = 0.1;
  const auto out = simulate(sc);
  ASSERT_EQ(out.detections.size(), 5000u);
  const auto [lo, hi] = testing::binomial_interval(5000, 0.1, 0.001);  // two-sided 99.9 %
  const int k = static_cast<int>(out.false_detections.size());
  EXPECT_GE(k, lo);
  EXPECT_LE(k, hi);
  EXPECT_GT(lo, 400);  // the interval is about 500 +- 70
  EXPECT_LT(hi, 600);
  // Their placement is uniform: u = (left + 0.5) / (width - w) and the same for top are U(0, 1),
  // mean 1/2 with standard error 1 / sqrt(12 k) (99.9 %: 3.29 of them), reaching both ends.
  std::map<int, const Detection*> by_frame;
  for (const auto& d : out.detections) by_frame[d.frame] = &d;
  for (const bool horizontal : {true, false}) {
    double sum = 0, lowest = 1, highest = 0;
    for (const auto& [frame, id] : out.false_detections) {
      const Box& b = by_frame.at(frame)->box;
      const double u = horizontal ? (b.left + 0.5) / (sc.camera.width() - b.width)
                                  : (b.top + 0.5) / (sc.camera.height() - b.height);
      ASSERT_GE(u, 0.0);
      ASSERT_LT(u, 1.0);
      sum += u;
      lowest = std::min(lowest, u);
      highest = std::max(highest, u);
    }
    EXPECT_NEAR(sum / k, 0.5, 3.29 / std::sqrt(12.0 * k)) << horizontal;
    EXPECT_LT(lowest, 0.05);  // P(no u below 0.05 in ~500) = 0.95^500, about 1e-11
    EXPECT_GT(highest, 0.95);
  }
}

TEST(sim_false_detections, ABoxLargerThanTheImageCoversIt) {
  // Without the field-of-view cut, a target 0.5 m ahead has a box 1756 px high: its false boxes
  // cover the image vertically and lie inside it horizontally.
  Scenario sc = stationary_scenario(0.5);
  sc.flight.pattern = FlightPattern::kHover;
  sc.measurement = {.pixel_sigma = 0, .false_detection_probability = 1.0, .field_of_view = false};
  const auto out = simulate(sc);
  ASSERT_EQ(out.false_detections.size(), 40u);
  for (const auto& d : out.detections) {
    EXPECT_GT(d.box.height, sc.camera.height());
    EXPECT_LE(d.box.top, -0.5);
    EXPECT_GE(d.box.top + d.box.height, sc.camera.height() - 0.5);
    EXPECT_GE(d.box.left, -0.5);
    EXPECT_LE(d.box.left + d.box.width, sc.camera.width() - 0.5);
  }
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
