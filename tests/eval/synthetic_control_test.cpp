// The synthetic control of `flyloc eval cases` (docs/formats.md, "The synthetic control"): the
// trajectory on hand-made truths, then on KITTI dev cases read in place (their licence keeps them
// out of the repository): boxes that reproject to the trajectory, telemetry that follows the
// model of docs/math.md §11.5, determinism, and a statistical test of what holds.
#include "flyloc/eval/synthetic_control.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "flyloc/core/error.hpp"
#include "flyloc/eval/case_eval.hpp"
#include "flyloc/io/camera_file.hpp"
#include "flyloc/io/detections.hpp"
#include "flyloc/io/telemetry.hpp"
#include "support/require_installed.hpp"
#include "support/stats.hpp"

#ifndef FLYLOC_KITTI_DEV_DIR
#error "FLYLOC_KITTI_DEV_DIR must name the KITTI dev cases (set by tests/CMakeLists.txt)"
#endif

namespace flyloc::eval {
namespace {

namespace fs = std::filesystem;

const std::string kDev = FLYLOC_KITTI_DEV_DIR;
// A parked car (10 frames) and a car driving ahead of the camera at about 3.5 m/s (40 frames).
const std::string kStaticCase = "0011_Car007_f0001_n10", kMovingCase = "0011_Car000_f0001_n40";

// Ends the test when the dev set is missing: a failure in CI (CI=true), a skip elsewhere.
#define REQUIRE_KITTI_DEV()                                                                       \
  do {                                                                                            \
    if (!fs::is_directory(fs::path(kDev) / kStaticCase)) {                                        \
      const std::string why = "the KITTI dev cases are missing: " + kDev;                         \
      if (::flyloc::testing::in_ci()) GTEST_FAIL() << why << "; CI=true, where no test may skip"; \
      GTEST_SKIP() << why;                                                                        \
    }                                                                                             \
  } while (false)

// ---- the trajectory, by hand ---------------------------------------------------------------------

Telemetry three_cameras() {
  Telemetry t;
  for (int k = 0; k < 3; ++k) {
    CameraSample s;
    s.frame = 10 + k;
    s.time_s = 0.1 * k;
    s.T_world_cam.t = Vec3(0, 2.0 * k, 1.5 + 0.1 * k);
    t.samples.push_back(s);
  }
  return t;
}

io::CaseTruth three_frames(bool is_static) {
  io::CaseTruth t;
  t.is_static = is_static;
  t.dimensions_hwl_m = Vec3(1.5, 1.8, 4.0);
  // Horizontally on a line at (10, 20) m/s; z 0.3, 0, 0.6 m (mean 0.3, slope 1.5 m/s).
  const Vec3 p[] = {{5, 20, 0.3}, {6, 22, 0.0}, {7, 24, 0.6}};
  for (int k = 0; k < 3; ++k) {
    io::CaseTruthFrame f;
    f.frame = 10 + k;
    f.position = p[k];
    t.frames.push_back(f);
  }
  return t;
}

TEST(synthetic_control, StaticTruthGivesItsMeanAndNoVelocity) {
  const std::vector<int> frames{10, 11, 12};
  const ControlTrajectory t = control_trajectory(three_frames(true), three_cameras(), frames, std::nullopt);
  EXPECT_NEAR(t.time_s, 0.1, 1e-15);
  EXPECT_TRUE(t.position.isApprox(Vec3(6, 22, 0.3), 1e-15)) << t.position.transpose();
  EXPECT_EQ(t.velocity, Vec3::Zero());
  EXPECT_EQ(t.height_m, 1.5);
  EXPECT_FALSE(t.on_ground);
  EXPECT_EQ(t.at(5.0), t.position);
}

TEST(synthetic_control, MovingTruthGivesTheLeastSquaresLineOnTheGround) {
  const std::vector<int> frames{10, 11, 12};
  const ControlTrajectory t = control_trajectory(three_frames(false), three_cameras(), frames, std::nullopt);
  // Slope over t = 0, 0.1, 0.2: (p2 - p0) / 0.2 = (10, 20, 1.5); z velocity set to 0.
  EXPECT_TRUE(t.velocity.isApprox(Vec3(10, 20, 0), 1e-12)) << t.velocity.transpose();
  EXPECT_EQ(t.velocity.z(), 0.0);
  EXPECT_TRUE(t.at(0.2).isApprox(Vec3(7, 24, 0.3), 1e-12)) << t.at(0.2).transpose();

  // The ground cue: 1.2 m below the cameras' mean height (1.6 m), the centre H/2 above it.
  const ControlTrajectory g = control_trajectory(three_frames(false), three_cameras(), frames, 1.2);
  EXPECT_TRUE(g.on_ground);
  EXPECT_NEAR(g.position.z(), 1.6 - 1.2 + 0.75, 1e-12);
  EXPECT_EQ(g.velocity, t.velocity);
}

TEST(synthetic_control, ATruthWithoutDimensionsIsAnInputError) {
  io::CaseTruth truth = three_frames(true);
  truth.dimensions_hwl_m.reset();
  try {
    (void)control_trajectory(truth, three_cameras(), std::vector<int>{10}, std::nullopt, "case/truth.json");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "case/truth.json");
    EXPECT_EQ(e.field(), "dimensions_hwl_m");
  }
}

TEST(synthetic_control, StreamSeedsDependOnSeedAndName) {
  EXPECT_EQ(control_stream_seed(1, "a"), control_stream_seed(1, "a"));
  EXPECT_NE(control_stream_seed(1, "a"), control_stream_seed(2, "a"));
  EXPECT_NE(control_stream_seed(1, "a"), control_stream_seed(1, "b"));
}

// ---- on real cases ---------------------------------------------------------------------------------

struct RealCase {
  CameraModel camera;
  Telemetry telemetry;
  std::vector<Detection> detections;
  io::CaseTruth truth;
};

RealCase read_case(const std::string& name) {
  const fs::path d = fs::path(kDev) / name;
  return {io::read_camera_file((d / "camera.yaml").string()), io::read_telemetry((d / "telemetry.csv").string()),
          io::read_detections((d / "detections.csv").string()), io::read_case_truth((d / "truth.json").string())};
}

TEST(synthetic_control, RealStaticCaseStandsAndMovingCaseMovesOnTheGround) {
  REQUIRE_KITTI_DEV();
  const RealCase s = read_case(kStaticCase), m = read_case(kMovingCase);
  const ControlCase cs = make_control_case(kStaticCase, s.camera, s.telemetry, s.detections, 1, s.truth, {}, 1);
  EXPECT_EQ(cs.trajectory.velocity, Vec3::Zero());
  const ControlCase cm = make_control_case(kMovingCase, m.camera, m.telemetry, m.detections, 1, m.truth, {}, 1);
  EXPECT_EQ(cm.trajectory.velocity.z(), 0.0);
  EXPECT_GT(cm.trajectory.velocity.head<2>().norm(), 2.0);  // the truth's fit: 3.5 m/s
  // The least-squares line: its horizontal residuals sum to zero, unweighted and weighted by time
  // (the normal equations), and z is the truth's mean.
  Vec3 sum = Vec3::Zero(), sum_t = Vec3::Zero();
  double mean_z = 0;
  for (const auto& f : m.truth.frames) {
    const double t = m.telemetry.find(f.frame)->time_s;
    const Vec3 d = f.position - cm.trajectory.at(t);
    sum += d;
    sum_t += (t - cm.trajectory.time_s) * d;
    mean_z += f.position.z() / static_cast<double>(m.truth.frames.size());
  }
  EXPECT_LT(sum.head<2>().norm(), 1e-9);
  EXPECT_LT(sum_t.head<2>().norm(), 1e-9);
  EXPECT_NEAR(cm.trajectory.position.z(), mean_z, 1e-12);
}

// With the ground cue the object stands on the plane under the cameras tilted by a slope drawn
// from the estimator's prior (docs/math.md §11.6): its base on that plane at every time, its
// vertical velocity the slope's; without a slope prior, or without the ground cue, no tilt.
TEST(synthetic_control, WithTheGroundTheObjectMovesOnATiltedPlane) {
  REQUIRE_KITTI_DEV();
  const RealCase m = read_case(kMovingCase);
  LocalizeOptions o;
  o.agl_m = 1.65;
  const ControlCase cc = make_control_case(kMovingCase, m.camera, m.telemetry, m.detections, 1, m.truth, o, 1);
  ASSERT_TRUE(cc.trajectory.on_ground);
  EXPECT_GT(cc.slope.norm(), 0.0);
  // The plane under the cameras of the target's detection frames (those with telemetry).
  Vec2 centroid = Vec2::Zero();
  double ground_z = 0;
  int n = 0;
  for (const auto& d : m.detections) {
    const CameraSample* s = m.telemetry.find(d.frame);
    if (d.id != 1 || !s) continue;
    centroid += s->T_world_cam.t.head<2>();
    ground_z += s->T_world_cam.t.z() - 1.65;
    ++n;
  }
  ASSERT_GT(n, 0);
  centroid /= n;
  ground_z /= n;
  const ControlTrajectory& t = cc.trajectory;
  EXPECT_NEAR(t.velocity.z(), cc.slope.dot(t.velocity.head<2>()), 1e-12);
  for (const double dt : {-1.0, 0.0, 2.0}) {
    const Vec3 base = t.at(t.time_s + dt) - 0.5 * t.height_m * Vec3::UnitZ();
    EXPECT_NEAR(base.z(), ground_z + cc.slope.dot(base.head<2>() - centroid), 1e-9) << dt;
  }
  o.estimate.ground_slope_sigma_rad = 0;
  EXPECT_EQ(make_control_case(kMovingCase, m.camera, m.telemetry, m.detections, 1, m.truth, o, 1).slope, Vec2::Zero());
  EXPECT_EQ(make_control_case(kMovingCase, m.camera, m.telemetry, m.detections, 1, m.truth, {}, 1).slope, Vec2::Zero());
}

TEST(synthetic_control, BoxesReprojectToTheTrajectoryWithinTheNoise) {
  REQUIRE_KITTI_DEV();
  const RealCase c = read_case(kMovingCase);
  LocalizeOptions o;
  o.pixel_sigma = 0.01;
  const ControlCase cc = make_control_case(kMovingCase, c.camera, c.telemetry, c.detections, 1, c.truth, o, 7);
  EXPECT_EQ(cc.skipped_frames, 0);
  ASSERT_EQ(cc.detections.size(), c.detections.size());
  EXPECT_GT(cc.aim_sigma_m, 0.0);
  const double tol = 6 * o.pixel_sigma;  // 6 sigma per coordinate
  const Vec3 up(0, 0, 1);
  for (std::size_t i = 0; i < cc.detections.size(); ++i) {
    const Detection& d = cc.detections[i];
    SCOPED_TRACE("frame " + std::to_string(d.frame));
    EXPECT_EQ(d.frame, c.detections[i].frame);
    EXPECT_EQ(d.id, c.detections[i].id);
    EXPECT_NEAR(d.box.width / d.box.height, c.detections[i].box.width / c.detections[i].box.height, 1e-9);
    const CameraSample& s = *c.telemetry.find(d.frame);
    const Vec3 q = cc.trajectory.at(s.time_s) + cc.aim_offset;
    const Pose3 T_cam_world = s.T_world_cam.inverse();
    const Vec2 centre = *c.camera.project(T_cam_world * q);
    const Vec2 top = *c.camera.project(T_cam_world * (q + 0.5 * cc.trajectory.height_m * up));
    const Vec2 bottom = *c.camera.project(T_cam_world * (q - 0.5 * cc.trajectory.height_m * up));
    EXPECT_NEAR(d.box.center().x(), centre.x(), tol);
    EXPECT_NEAR(d.box.top, top.y(), tol);
    EXPECT_NEAR(d.box.top + d.box.height, bottom.y(), 2 * tol);
  }
  // Attitudes exact; positions noisy (camera_sigma_m = 0.1 per axis) about the scaled path.
  ASSERT_EQ(cc.telemetry.samples.size(), c.telemetry.samples.size());
  for (std::size_t i = 0; i < c.telemetry.samples.size(); ++i) {
    EXPECT_EQ(cc.telemetry.samples[i].T_world_cam.R, c.telemetry.samples[i].T_world_cam.R);
    EXPECT_LT((cc.telemetry.samples[i].T_world_cam.t - c.telemetry.samples[i].T_world_cam.t).norm(), 2.0);
  }
}

TEST(synthetic_control, TelemetryFollowsTheScaleModelAboutTheReferenceCamera) {
  REQUIRE_KITTI_DEV();
  const RealCase c = read_case(kMovingCase);
  LocalizeOptions o;
  o.estimate.camera_sigma_m = 0;  // only the scale error: true = c_ref + (1 + eps)(reported - c_ref)
  o.estimate.baseline_sigma = 0.05;
  const ControlCase cc = make_control_case(kMovingCase, c.camera, c.telemetry, c.detections, 1, c.truth, o, 3);
  EXPECT_EQ(cc.reference_frame, c.detections.back().frame);  // the last frame used
  EXPECT_NE(cc.scale_error, 0.0);
  const Vec3 ref = c.telemetry.find(cc.reference_frame)->T_world_cam.t;
  for (std::size_t i = 0; i < c.telemetry.samples.size(); ++i) {
    const Vec3 truth = c.telemetry.samples[i].T_world_cam.t, reported = cc.telemetry.samples[i].T_world_cam.t;
    EXPECT_TRUE((ref + (1 + cc.scale_error) * (reported - ref)).isApprox(truth, 1e-12)) << i;
  }
  // --at-frame moves the reference.
  o.at_frame = c.detections.front().frame;
  EXPECT_EQ(make_control_case(kMovingCase, c.camera, c.telemetry, c.detections, 1, c.truth, o, 3).reference_frame,
            c.detections.front().frame);
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

CaseEvalOptions control_options(std::uint64_t seed) {
  CaseEvalOptions o;
  o.localize.method = Method::kAuto;
  o.cases_glob = "0011_Car00*";
  o.synthetic_control = SyntheticControlOptions{.seed = seed};
  return o;
}

TEST(synthetic_control, SameSeedSameRowsOtherSeedOtherRowsAndSubsetsAgree) {
  REQUIRE_KITTI_DEV();
  const CaseEvalResult a = run_case_eval(kDev, control_options(1)), b = run_case_eval(kDev, control_options(1));
  const CaseEvalResult c = run_case_eval(kDev, control_options(2));
  ASSERT_GE(a.rows.size(), 5u);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  ASSERT_EQ(a.rows.size(), c.rows.size());
  int differ = 0;
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    SCOPED_TRACE(a.rows[i].case_name);
    EXPECT_EQ(a.rows[i].status, b.rows[i].status);
    EXPECT_TRUE(same(a.rows[i].range_m, b.rows[i].range_m));
    EXPECT_TRUE(same(a.rows[i].nees_3d, b.rows[i].nees_3d));
    EXPECT_EQ(a.rows[i].message, b.rows[i].message);
    differ += a.rows[i].message != c.rows[i].message ? 1 : 0;
  }
  EXPECT_GT(differ, 0);
  // One case alone draws what it drew among the others.
  const auto one = evaluate_case((fs::path(kDev) / a.rows[1].case_name).string(), control_options(1).localize,
                                 SyntheticControlOptions{.seed = 1});
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].message, a.rows[1].message);
  EXPECT_TRUE(same(one[0].range_m, a.rows[1].range_m));
}

TEST(synthetic_control, OutputsSayTheyAreTheControl) {
  REQUIRE_KITTI_DEV();
  CaseEvalOptions o = control_options(5);
  o.limit = 2;
  const CaseEvalResult r = run_case_eval(kDev, o);
  EXPECT_NE(to_markdown(r).find("\nSynthetic control (seed 5): "), std::string::npos) << to_markdown(r);
  const auto j = nlohmann::json::parse(to_json(r));
  EXPECT_EQ(j.at("options").at("synthetic_control").at("seed"), 5);
  EXPECT_EQ(j.at("cases")[0].at("skipped_frames"), 0);
  o.synthetic_control.reset();
  const CaseEvalResult real = run_case_eval(kDev, o);
  EXPECT_EQ(to_markdown(real).find("Synthetic control"), std::string::npos);
  const auto jr = nlohmann::json::parse(to_json(real));
  EXPECT_TRUE(jr.at("options").at("synthetic_control").is_null());
  EXPECT_FALSE(jr.at("cases")[0].contains("skipped_frames"));
}

// The test's bound, by hand: 20 fair coins land 6..14 heads with probability >= 95 %
// (P(X <= 5) = P(X >= 15) = 0.0207); 37 trials at 95 % lie in 30..37 with probability >= 99.9 %
// (P(X <= 29) = 0.0004, P(X <= 30) = 0.002).
TEST(synthetic_control_statistical, BinomialIntervalOfHandComputedCases) {
  EXPECT_EQ(flyloc::testing::binomial_interval(20, 0.5, 0.05), (std::pair<int, int>(6, 14)));
  EXPECT_EQ(flyloc::testing::binomial_interval(37, 0.95, 0.001), (std::pair<int, int>(30, 37)));
}

// What the synthetic control measures on the whole dev set (docs/formats.md, "The synthetic
// control"): static targets seen from a camera that moved >= 5 m are covered at least as often as
// a consistent estimator's 95 % ellipsoids would be, with and without the ground cue. Five seeds
// over the 37 such cases; the bounds are the binomial 99.9 % interval around 95 % and the
// chi-square interval of the mean NEES. The answered share is a regression floor, not a bound
// (the speed prior's profile leaves those ranged only along the camera's path unobservable).
TEST(synthetic_control_statistical, StaticTargetsFromAMovedCameraAreNotOverconfident) {
  REQUIRE_KITTI_DEV();
  CaseEvalOptions all;
  std::vector<std::string> cases;
  for (const auto& name : case_folders(kDev, all)) {
    const io::CaseTruth t = io::read_case_truth((fs::path(kDev) / name / "truth.json").string());
    if (t.is_static == true && t.ego_path_length_m && *t.ego_path_length_m >= 5.0) cases.push_back(name);
  }
  ASSERT_GE(cases.size(), 30u);
  for (const std::optional<double> agl : {std::optional<double>(), std::optional<double>(1.65)}) {
    SCOPED_TRACE(agl ? "with the ground cue" : "without the ground cue");
    LocalizeOptions o;
    o.method = Method::kAuto;
    o.agl_m = agl;
    std::vector<CaseRow> rows;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      for (const auto& name : cases) {
        const auto r = evaluate_case((fs::path(kDev) / name).string(), o, SyntheticControlOptions{.seed = seed});
        rows.insert(rows.end(), r.begin(), r.end());
      }
    }
    const GroupStats g = group_stats(rows).front();
    ASSERT_GE(g.ok, 100);
    const int covered = static_cast<int>(std::lround(g.coverage_3d * g.ok));
    const auto [lo, hi] = flyloc::testing::binomial_interval(g.ok, 0.95, 0.001);
    EXPECT_GE(covered, lo) << covered << " of " << g.ok << " covered; interval [" << lo << ", " << hi << "]";
    EXPECT_LE(g.nees_3d_mean, g.nees_3d_high) << "[" << g.nees_3d_low << ", " << g.nees_3d_high << "]";
    EXPECT_GE(g.answered, 0.7);
  }
}

// Every case of the dev set, moving ones included: the answers cover the model trajectory at
// least as often as 95 % ellipsoids would (the binomial 99.9 % bound), three seeds. (Their mean
// NEES is not yet inside its chi-square interval on every seed: docs/formats.md.)
TEST(synthetic_control_statistical, EveryAnswerIsCoveredAsOftenAsItsEllipsoidSays) {
  REQUIRE_KITTI_DEV();
  LocalizeOptions o;
  o.method = Method::kAuto;
  CaseEvalOptions opt;
  opt.localize = o;
  std::vector<CaseRow> rows;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    opt.synthetic_control = SyntheticControlOptions{.seed = seed};
    const CaseEvalResult r = run_case_eval(kDev, opt);
    rows.insert(rows.end(), r.rows.begin(), r.rows.end());
  }
  const GroupStats g = group_stats(rows).front();
  ASSERT_GE(g.ok, 300);
  const int covered = static_cast<int>(std::lround(g.coverage_3d * g.ok));
  const auto [lo, hi] = flyloc::testing::binomial_interval(g.ok, 0.95, 0.001);
  EXPECT_GE(covered, lo) << covered << " of " << g.ok << " covered; interval [" << lo << ", " << hi << "]";
}

}  // namespace
}  // namespace flyloc::eval
