// The upright-object methods (static, bearing-angle, ground, auto) on the paper's geometry built
// independently (support/paper_geometry.hpp): boxes of an upright object of height H standing on
// the ground, with seeded pixel noise. Tolerances are chi-square intervals of the NEES.
#include <gtest/gtest.h>

#include <random>

#include "flyloc/estimation/crlb.hpp"
#include "flyloc/estimation/estimators.hpp"
#include "support/paper_geometry.hpp"
#include "support/stats.hpp"

namespace flyloc {
namespace {

using testing::Geometry;
using testing::Profile;

const CameraModel kCam = CameraModel::paper(1280, 720, 516.49);
constexpr double kChi2Dof3P95 = 7.814727903251178;  // chi-square(3) 95 %
constexpr double kZ99 = 2.5758;  // standard normal quantile of 99.5 %

struct Upright {
  TargetState state;  // centre
  double height = 1.7;
  Vec3 accel = Vec3::Zero();  // a constant acceleration about state.time_s (the models have none)

  // A manoeuvre: before this time the target moved at this velocity instead (and reached the
  // state's line there).
  std::optional<std::pair<double, Vec3>> before;
  // Turning on the ground at this rate (rad/s, counterclockwise) through state at state.time_s.
  double turn_rate = 0;

  [[nodiscard]] Vec3 at(double t) const {
    if (before && t < before->first) return state.position_at(before->first) + (t - before->first) * before->second;
    if (turn_rate != 0) {
      // The heading at time t is turn_rate (t - t_ref) from the reference one: integrate it.
      const double w = turn_rate, d = t - state.time_s;
      const Vec2 v = state.velocity.head<2>();
      const double S = std::sin(w * d) / w, C = (1 - std::cos(w * d)) / w;
      return state.position + Vec3(S * v.x() - C * v.y(), C * v.x() + S * v.y(), 0);
    }
    const double d = t - state.time_s;
    return state.position_at(t) + 0.5 * d * d * accel;
  }
};

// Boxes of the upright segment centre +- H/2 (world up): centre column, top and bottom rows, each
// with N(0, sigma_true) noise; the observations assume sigma_assumed.
std::vector<Observation> boxes(const Geometry& g, const Upright& u, double sigma_true, double sigma_assumed,
                               std::mt19937_64& rng, std::optional<double> agl = std::nullopt) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Observation> obs;
  int frame = 1;
  for (const auto& [t, T] : testing::poses(g)) {
    const Vec3 c = u.at(t);
    const auto pc = kCam.project(T.inverse() * c);
    const auto pt = kCam.project(T.inverse() * (c + 0.5 * u.height * Vec3::UnitZ()));
    const auto pb = kCam.project(T.inverse() * (c - 0.5 * u.height * Vec3::UnitZ()));
    if (pc && pt && pb) {
      const double uc = pc->x() + sigma_true * n(rng);
      const double top = pt->y() + sigma_true * n(rng), bottom = pb->y() + sigma_true * n(rng);
      const double h = bottom - top;
      Box b{uc - 0.2 * h, top, 0.4 * h, h};
      auto o = make_observation(kCam, T, frame, t, b, sigma_assumed);
      if (o) {
        o->agl_m = agl;
        obs.push_back(*o);
      }
    }
    ++frame;
  }
  return obs;
}

// Only the pixel noise: the model the data were made with.
EstimateOptions exact_model() {
  EstimateOptions o;
  o.camera_sigma_m = 0;
  o.baseline_sigma = 0;
  o.aim_sigma_fraction = 0;
  o.speed_sigma_mps = 0;   // a static target is static
  o.velocity_change_sigma_mps = 0;  // a moving one moves at constant velocity
  return o;
}

double nees3(const Estimate& e, const Vec3& truth) {
  const Vec3 d = e.state.position - truth;
  return d.dot(e.state.covariance.topLeftCorner<3, 3>().ldlt().solve(d));
}

// The mean NEES of n answers of a 3-dof consistent estimator lies in chi2(3n)/n.
void expect_consistent(const std::vector<double>& nees) {
  ASSERT_GE(nees.size(), 20u);
  const double k = 3.0 * static_cast<double>(nees.size());
  double sum = 0;
  for (double v : nees) sum += v;
  EXPECT_GT(sum, testing::chi2_quantile(k, -kZ99)) << "mean NEES " << sum / static_cast<double>(nees.size());
  EXPECT_LT(sum, testing::chi2_quantile(k, kZ99)) << "mean NEES " << sum / static_cast<double>(nees.size());
}

Upright paper_target(const Geometry& g, double speed, double height = 1.7) {
  Upright u;
  u.state = testing::paper_target(g, 45, 15, speed, false, 21, 40);
  u.state.position.z() = 0.5 * height;  // standing on the ground (z = 0)
  u.height = height;
  return u;
}

TEST(Upright, StaticTargetKeepsTheStaticModelAndIsConsistent) {
  Geometry g;  // the paper's accelerating sideways flight
  const Upright u = paper_target(g, 0.0);
  std::mt19937_64 rng(11);
  std::vector<double> nees, nees_static;
  int kept = 0;
  const int trials = 150;
  for (int i = 0; i < trials; ++i) {
    const auto obs = boxes(g, u, 3.0, 3.0, rng);
    const Estimate a = estimate(Method::kAuto, obs, exact_model());
    ASSERT_TRUE(a.ok()) << a.message;
    kept += a.model == "static";
    if (a.model == "static") nees.push_back(nees3(a, u.state.position));
    const Estimate s = estimate(Method::kStatic, obs, exact_model());
    ASSERT_TRUE(s.ok()) << s.message;
    ASSERT_TRUE(s.size_m.has_value());
    nees_static.push_back(nees3(s, u.state.position));
  }
  // The likelihood-ratio test at 1 % rejects a true static model in 1 % of trials (binomial
  // 99.9 % bound for 150 trials: at most 6).
  EXPECT_GE(kept, trials - 6);
  expect_consistent(nees);
  expect_consistent(nees_static);
}

TEST(Upright, MovingTargetOnThePaperFlightChoosesConstantVelocityOnTheGround) {
  Geometry g;
  const Upright u = paper_target(g, 1.5);
  std::mt19937_64 rng(12);
  std::vector<double> nees;
  for (int i = 0; i < 100; ++i) {
    const Estimate a = estimate(Method::kAuto, boxes(g, u, 3.0, 3.0, rng), exact_model());
    ASSERT_TRUE(a.ok()) << a.message;
    ASSERT_EQ(a.model, "ground_constant_velocity") << a.message;
    ASSERT_TRUE(a.fit.has_value());
    nees.push_back(nees3(a, u.state.position));
  }
  expect_consistent(nees);
}

TEST(Upright, ConstantDroneSpeedWithoutACueIsUnobservableAndNamesTheCues) {
  Geometry g;
  g.profile = Profile::kConstant;
  const Upright u = paper_target(g, 1.5);
  std::mt19937_64 rng(13);
  const auto obs = boxes(g, u, 3.0, 3.0, rng);
  for (Method m : {Method::kAuto, Method::kBearingAngle, Method::kMle}) {
    const Estimate e = estimate(m, obs);
    EXPECT_EQ(e.status, Status::kUnobservable) << to_string(m) << ": " << e.message;
    if (m != Method::kMle) {
      EXPECT_NE(e.message.find("agl_m"), std::string::npos) << e.message;
      EXPECT_NE(e.message.find("size_prior_m"), std::string::npos) << e.message;
      EXPECT_EQ(e.message.find("--"), std::string::npos) << e.message;  // the library names no flags
    }
  }
}

TEST(Upright, ConstantDroneSpeedWithTheGroundIsConsistent) {
  Geometry g;
  g.profile = Profile::kConstant;
  const Upright u = paper_target(g, 1.5);
  EstimateOptions opt = exact_model();
  opt.ground_slope_sigma_rad = 0;  // the simulated ground is flat
  opt.agl_sigma_m = 0.01;
  std::mt19937_64 rng(14);
  std::vector<double> nees;
  for (int i = 0; i < 100; ++i) {
    const Estimate a = estimate(Method::kAuto, boxes(g, u, 3.0, 3.0, rng, g.height), opt);
    ASSERT_TRUE(a.ok()) << a.message;
    EXPECT_EQ(a.model, "ground_constant_velocity");
    bool ground = false;
    double total = 0;
    for (const auto& c : a.cues) {
      ground = ground || (c.cue == "ground" && c.share > 0);
      total += c.share;
    }
    EXPECT_TRUE(ground);
    EXPECT_NEAR(total, 1.0, 1e-9);
    nees.push_back(nees3(a, u.state.position));
  }
  expect_consistent(nees);
}

// On a sloped ground the target moves on the plane: v_z = s . v_xy. With the slope drawn from the
// ground cue's prior, a looking-down camera and the agl taken over that plane, the 6-D NEES of
// ground's (position, velocity) is chi-square: a model that kept v_z = 0 would claim v_z exactly.
TEST(Upright, OnASlopedGroundTheTargetMovesOnThePlane) {
  Geometry g;
  g.height = 12;
  g.pitch_deg = -30;
  EstimateOptions opt = exact_model();
  opt.ground_slope_sigma_rad = 0.05;
  opt.agl_sigma_m = 0.01;
  std::mt19937_64 rng(31);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> nees6;
  double vz_seen = 0;
  for (int i = 0; i < 60; ++i) {
    const Vec2 s(std::tan(opt.ground_slope_sigma_rad) * n(rng), std::tan(opt.ground_slope_sigma_rad) * n(rng));
    Upright u;
    u.state = testing::paper_target(g, 45, 25, 1.5, false, 21, 40);
    u.state.position.z() = 0.5 * u.height;  // its base on the plane z = s . (xy - base_xy)
    u.state.velocity.z() = s.dot(u.state.velocity.head<2>());
    const Vec2 base_xy = u.state.position.head<2>();
    std::vector<Observation> obs = boxes(g, u, 3.0, 3.0, rng, 0.0);
    ASSERT_GE(obs.size(), 20u);
    for (auto& o : obs) {
      const Vec3 c = o.camera_position();
      o.agl_m = c.z() - s.dot(c.head<2>() - base_xy);
    }
    const Estimate e = estimate(Method::kGround, obs, opt);
    ASSERT_TRUE(e.ok()) << e.message;
    const TargetState truth_at = [&] {
      TargetState t = u.state;
      t.position = u.state.position_at(e.state.time_s);
      return t;
    }();
    Vec6 d;
    d << e.state.position - truth_at.position, e.state.velocity - truth_at.velocity;
    const Eigen::LDLT<Mat6> ldlt(e.state.covariance);
    ASSERT_EQ(ldlt.info(), Eigen::Success);
    nees6.push_back(d.dot(ldlt.solve(d)));
    vz_seen += std::abs(e.state.velocity.z());
  }
  EXPECT_GT(vz_seen, 0.0);
  const double k = 6.0 * static_cast<double>(nees6.size());
  double sum = 0;
  for (const double v : nees6) sum += v;
  EXPECT_GT(sum, testing::chi2_quantile(k, -kZ99)) << "mean NEES " << sum / static_cast<double>(nees6.size());
  EXPECT_LT(sum, testing::chi2_quantile(k, kZ99)) << "mean NEES " << sum / static_cast<double>(nees6.size());
}

TEST(Upright, ConstantDroneSpeedWithASizePriorIsConsistent) {
  Geometry g;
  g.profile = Profile::kConstant;
  EstimateOptions opt = exact_model();
  opt.size_prior_m = Vec2(1.7, 0.1);
  std::mt19937_64 rng(15);
  std::normal_distribution<double> height(1.7, 0.1);
  std::vector<double> nees;
  for (int i = 0; i < 100; ++i) {
    const Upright u = paper_target(g, 1.5, height(rng));
    const Estimate a = estimate(Method::kAuto, boxes(g, u, 3.0, 3.0, rng), opt);
    ASSERT_TRUE(a.ok()) << a.message;
    nees.push_back(nees3(a, u.state.position));
  }
  expect_consistent(nees);
}

TEST(Upright, ResidualsThatRejectTheNoiseInflateTheCovariance) {
  Geometry g;
  const Upright u = paper_target(g, 1.5);
  std::mt19937_64 rng(16);
  // 6 px of noise, 2 px assumed: the noise scale is 3, estimated from ~110 residual dof to about
  // 3 / sqrt(2 * 110) = 0.2 (1 sigma).
  const Estimate a = estimate(Method::kAuto, boxes(g, u, 6.0, 2.0, rng), exact_model());
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_TRUE(a.fit && a.fit->noise_scale) << a.message;
  EXPECT_NEAR(*a.fit->noise_scale, 3.0, 0.8);
  EXPECT_LT(a.fit->p_value, 0.01);
  EXPECT_NE(a.message.find("inflated"), std::string::npos) << a.message;
}

// The aim point: the position covariance gains (aim_sigma_fraction x the object's width)^2 per
// axis. These boxes are 0.4 of their height wide and the camera is level, so depth x angular
// height is H and the width is 0.4 H: sigma_a = 0.25 x 0.4 x 1.7 m = 0.17 m.
TEST(Upright, TheAimPointAddsToThePositionCovariance) {
  Geometry g;
  const Upright u = paper_target(g, 0.0);
  std::mt19937_64 rng(18);
  const auto obs = boxes(g, u, 0.01, 0.01, rng);
  EstimateOptions with = exact_model();
  with.aim_sigma_fraction = 0.25;
  const Estimate a = estimate(Method::kStatic, obs, exact_model());
  const Estimate b = estimate(Method::kStatic, obs, with);
  ASSERT_TRUE(a.ok() && b.ok()) << a.message << " / " << b.message;
  EXPECT_EQ(a.state.position, b.state.position);
  const Mat3 added = b.state.covariance.topLeftCorner<3, 3>() - a.state.covariance.topLeftCorner<3, 3>();
  EXPECT_TRUE(added.isApprox(0.17 * 0.17 * Mat3::Identity(), 1e-3)) << added;
}

// With the ground cue the aim point's offset is horizontal only: the height comes from the ground
// under the object and H (docs/math.md §11.9).
TEST(Upright, WithTheGroundCueTheAimPointIsHorizontal) {
  Geometry g;
  const Upright u = paper_target(g, 0.0);
  std::mt19937_64 rng(18);
  const double agl = testing::poses(g).front().second.t.z() - (u.state.position.z() - 0.5 * u.height);
  const auto obs = boxes(g, u, 0.01, 0.01, rng, agl);
  EstimateOptions with = exact_model();
  with.aim_sigma_fraction = 0.25;
  const Estimate a = estimate(Method::kStatic, obs, exact_model());
  const Estimate b = estimate(Method::kStatic, obs, with);
  ASSERT_TRUE(a.ok() && b.ok()) << a.message << " / " << b.message;
  ASSERT_NE(std::find_if(b.cues.begin(), b.cues.end(), [](const CueShare& c) { return c.cue == "ground"; }),
            b.cues.end());
  EXPECT_EQ(a.state.position, b.state.position);
  const Mat3 added = b.state.covariance.topLeftCorner<3, 3>() - a.state.covariance.topLeftCorner<3, 3>();
  EXPECT_TRUE(added.isApprox(Vec3(0.17 * 0.17, 0.17 * 0.17, 0).asDiagonal().toDenseMatrix(), 1e-3)) << added;
}

// At constant camera speed w, a target moving along the flight line at u looks exactly like a
// static one at w / (w - u) of its range (math.md §11.12): the test keeps the static model and
// the answer is off along the line of sight by about u / w of the range. With u drawn from auto's
// speed prior, the static answer's covariance (the moving model's information with that prior,
// §11.13) is consistent; the static model's own is not.
TEST(Upright, AnUndetectedMotionIsInAutosStaticCovariance) {
  Geometry g;
  g.profile = Profile::kConstant;  // 2 m/s
  const double sv = 0.2;
  EstimateOptions with = exact_model();
  with.speed_sigma_mps = sv;
  std::mt19937_64 rng(19);
  std::normal_distribution<double> speed(0.0, sv);
  std::vector<double> nees, nees_own;
  int kept = 0;
  const int trials = 100;
  for (int i = 0; i < trials; ++i) {
    Upright u = paper_target(g, 0.0);
    u.state.velocity = Vec3(speed(rng), 0, 0);  // along the flight line (the camera flies to -x)
    const auto obs = boxes(g, u, 3.0, 3.0, rng);
    const Estimate a = estimate(Method::kAuto, obs, with);
    ASSERT_TRUE(a.ok()) << a.message;
    if (a.model != "static") continue;
    ++kept;
    nees.push_back(nees3(a, u.state.position));
    const Estimate own = estimate(Method::kAuto, obs, exact_model());
    ASSERT_TRUE(own.ok() && own.model == "static") << own.message;
    EXPECT_EQ(own.state.position, a.state.position);
    nees_own.push_back(nees3(own, u.state.position));
  }
  EXPECT_GE(kept, trials - 6);  // the 1 % test's binomial 99.9 % bound, as above
  expect_consistent(nees);
  double sum = 0;
  for (double v : nees_own) sum += v;
  EXPECT_GT(sum, testing::chi2_quantile(3.0 * static_cast<double>(nees_own.size()), kZ99));
}

// The same far from linear: speeds of half the camera's put the static look-alike at 2/3 to 2 times
// the range (w / (w - u)), where the moving model's likelihood along that family is nothing like
// the quadratic at the static solution. The interval is the profile of the moving model with the
// speed prior (math.md §11.14): the static answers cover the truth at 95 %, or say unobservable.
TEST(Upright, AutosStaticIntervalFollowsTheMovingLikelihood) {
  Geometry g;
  const double sv = 1.0;
  EstimateOptions with = exact_model();
  with.speed_sigma_mps = sv;
  std::mt19937_64 rng(23);
  std::normal_distribution<double> speed(0.0, sv);
  int kept = 0, covered = 0, unobservable = 0;
  const int trials = 1000;
  for (int i = 0; i < trials; ++i) {
    Upright u = paper_target(g, 0.0);
    u.state.velocity = Vec3(speed(rng), 0, 0);
    const auto obs = boxes(g, u, 3.0, 3.0, rng);
    const Estimate a = estimate(Method::kAuto, obs, with);
    if (a.status == Status::kUnobservable) {
      ++unobservable;
      continue;
    }
    ASSERT_TRUE(a.ok()) << a.message;
    if (a.model != "static") continue;
    ++kept;
    if (nees3(a, u.state.position) <= kChi2Dof3P95) ++covered;
  }
  // The paper's flight accelerates: the test rejects most of these motions, and the few it keeps
  // are the slow ones, their interval reaching along the family to where the test would reject.
  ASSERT_GE(kept, trials / 20) << unobservable << " unobservable";
  const auto [lo, hi] = testing::binomial_interval(kept, 0.95, 1e-3);
  EXPECT_GE(covered, lo) << covered << " of " << kept << " covered";
}

// A target that accelerates: auto's constant-velocity answer is off by C B a (math.md §11.15).
// With a drawn from auto's prior (a velocity change of sigma_dv over the frames' span T, per ground
// axis), the moving answer's covariance (the prior's effect added) is consistent; the model's own
// covariance is not.
TEST(Upright, AnUndetectedVelocityChangeIsInAutosMovingCovariance) {
  Geometry g;
  const double dv = 0.5;
  EstimateOptions with = exact_model();
  with.velocity_change_sigma_mps = dv;
  with.manoeuvre_windows = false;  // the allowance over all the frames, even where the fit rejects them
  with.turn_alpha = 0;  // the constant-velocity model's allowance (a lateral acceleration can pass for a turn)
  const auto poses = testing::poses(g);
  const double sa = dv / (poses.back().first - poses.front().first);
  std::mt19937_64 rng(20);
  std::normal_distribution<double> accel(0.0, sa);
  std::vector<double> nees, nees_own;
  const int trials = 100;
  for (int i = 0; i < trials; ++i) {
    Upright u = paper_target(g, 1.5);
    u.accel = Vec3(accel(rng), accel(rng), 0);
    const auto obs = boxes(g, u, 3.0, 3.0, rng);
    const Estimate a = estimate(Method::kAuto, obs, with);
    ASSERT_TRUE(a.ok()) << a.message;
    ASSERT_EQ(a.model, "ground_constant_velocity") << a.message;
    EXPECT_NE(a.message.find("velocity by 0.5 m/s (1 sigma) over the frames"), std::string::npos) << a.message;
    ASSERT_EQ(a.frames_used.size(), poses.size());  // so T is the span of the poses
    const Vec3 truth = u.at(a.state.time_s);
    nees.push_back(nees3(a, truth));
    EstimateOptions without = exact_model();
    without.manoeuvre_windows = false;
    without.turn_alpha = 0;
    const Estimate own = estimate(Method::kAuto, obs, without);
    ASSERT_TRUE(own.ok() && own.model == a.model) << own.message;
    EXPECT_EQ(own.state.position, a.state.position);
    nees_own.push_back(nees3(own, truth));
  }
  expect_consistent(nees);
  double sum = 0;
  for (double v : nees_own) sum += v;
  EXPECT_GT(sum, testing::chi2_quantile(3.0 * static_cast<double>(nees_own.size()), kZ99));
}

// A hovering camera ranges a static object from the ground alone: the depression of its base
// below the horizon, against a ground whose slope is uncertain (math.md §11.14). Far away the
// likelihood is flat toward infinity and the answer is unobservable; nearer it is skewed: the
// interval comes from the range profile, wider than the curvature's on the far side, and the
// ellipsoid's extent along the range covers the truth as often as it claims.
TEST(Upright, AFlatRangeLikelihoodGivesTheProfilesInterval) {
  Geometry g;
  g.profile = Profile::kHover;
  EstimateOptions opt = exact_model();
  opt.agl_sigma_m = 0.01;
  const double slope = opt.ground_slope_sigma_rad;  // 0.02 rad
  std::mt19937_64 rng(20);
  {
    Upright far = paper_target(g, 0.0);
    far.state.position.y() = 80.0;
    const Estimate e = estimate(Method::kStatic, boxes(g, far, 3.0, 3.0, rng, g.height), opt);
    EXPECT_EQ(e.status, Status::kUnobservable) << e.message;
    EXPECT_NE(e.message.find("not determined"), std::string::npos) << e.message;
  }
  // The ground under the object is off by N(0, (slope d)^2), the estimator's own model.
  std::normal_distribution<double> n(0.0, 1.0);
  int answered = 0, covered = 0, widened = 0;
  const int trials = 200;
  for (int i = 0; i < trials; ++i) {
    Upright u = paper_target(g, 0.0);
    const double d = 15.0;
    u.state.position.y() = d;
    u.state.position.z() = 0.5 * u.height + std::tan(slope) * d * n(rng);
    const Estimate e = estimate(Method::kStatic, boxes(g, u, 3.0, 3.0, rng, g.height), opt);
    if (!e.ok()) continue;
    ++answered;
    // The range along the line of sight, against the ellipsoid's 95 % extent there.
    const Vec3 los = (e.state.position - Vec3(0, 0, g.height)).normalized();
    const double sr = std::sqrt(los.dot(e.state.covariance.topLeftCorner<3, 3>() * los));
    covered += std::abs(los.dot(e.state.position - u.state.position)) <= std::sqrt(7.814727903251178) * sr;
    widened += e.message.find("profile") != std::string::npos;
  }
  EXPECT_GE(answered, trials / 2);  // a guard: coverage is what is tested
  // Binomial: 95 % coverage gives at least 0.95 - 3.09 sqrt(0.95 0.05 / n) of n (99.9 %).
  EXPECT_GE(covered, answered * (0.95 - 3.09 * std::sqrt(0.95 * 0.05 / answered)));
  EXPECT_GE(widened, answered / 2);
}

// upright_crlb is the bound of the model each method fits: the static and ground fits of the
// exact model are efficient, so their errors against it have a chi-square(3) NEES.
TEST(Upright, ErrorsMatchTheUprightCrlb) {
  Geometry g;
  EstimateOptions opt = exact_model();
  opt.ground_slope_sigma_rad = 0;
  opt.agl_sigma_m = 0.05;
  for (const double speed : {0.0, 1.5}) {
    const Upright u = paper_target(g, speed);
    const Method m = speed == 0 ? Method::kStatic : Method::kGround;
    std::mt19937_64 rng(21);
    const auto bound = upright_crlb(m, u.state, u.height, boxes(g, u, 3.0, 3.0, rng, g.height), opt);
    ASSERT_TRUE(bound.has_value());
    const Mat3 C = bound->topLeftCorner<3, 3>();
    std::vector<double> nees;
    for (int i = 0; i < 100; ++i) {
      const Estimate e = estimate(m, boxes(g, u, 3.0, 3.0, rng, g.height), opt);
      ASSERT_TRUE(e.ok()) << e.message;
      const Vec3 d = e.state.position - u.state.position;
      nees.push_back(d.dot(C.ldlt().solve(d)));
    }
    expect_consistent(nees);
  }
  // Not a method of the upright model; a ground bound without the height above ground.
  std::mt19937_64 rng(22);
  const Upright u = paper_target(g, 1.5);
  EXPECT_FALSE(upright_crlb(Method::kMle, u.state, u.height, boxes(g, u, 3.0, 3.0, rng, g.height)).has_value());
  EXPECT_FALSE(upright_crlb(Method::kGround, u.state, u.height, boxes(g, u, 3.0, 3.0, rng)).has_value());
}

// False detections under a robust loss: the frames whose weight falls below 0.1 are listed and
// left out of the fit test (a chi-square of the outliers would inflate the covariance by their
// size), so the answer rests on the others.
TEST(Upright, RejectedFramesAreListedAndOutOfTheFitTest) {
  Geometry g;
  const Upright u = paper_target(g, 1.5);
  EstimateOptions opt = exact_model();
  opt.loss = RobustLoss::kCauchy;
  opt.manoeuvre_windows = false;  // every frame's fit, even one its test rejects by chance
  std::mt19937_64 rng(23);
  std::vector<double> nees;
  for (int i = 0; i < 50; ++i) {
    auto obs = boxes(g, u, 3.0, 3.0, rng);
    ASSERT_GE(obs.size(), 30u);
    // Three boxes moved 200 px: false detections with the track's id.
    const std::vector<int> bad{5, 17, 29};
    for (int f : bad) {
      Observation& o = obs[static_cast<std::size_t>(f - 1)];
      ASSERT_EQ(o.frame, f);
      Box b = *o.box;
      b.left += 200;
      const Pose3 T = o.T_world_cam;
      o = *make_observation(kCam, T, o.frame, o.time_s, b, 3.0);
    }
    const Estimate a = estimate(Method::kAuto, obs, opt);
    ASSERT_TRUE(a.ok()) << a.message;
    EXPECT_EQ(a.rejected_frames, bad) << a.message;
    ASSERT_TRUE(a.fit.has_value());
    // The fit test's dof: the 37 other frames' 3 rows each, less the 6 states (position,
    // ground velocity, H; exact_model has no telemetry scale).
    EXPECT_EQ(a.fit->dof, 37 * 3 - 6) << a.message;
    nees.push_back(nees3(a, u.state.position));
  }
  // Not overconfident. (The Cauchy weights lower the inliers' information too, so the covariance
  // is conservative: the lower chi-square bound does not hold and is not asserted.)
  double sum = 0;
  for (double v : nees) sum += v;
  EXPECT_LT(sum, testing::chi2_quantile(3.0 * static_cast<double>(nees.size()), kZ99));
}

// auto's default (no loss): a fit whose residuals reject the noise because of false boxes is refit
// with a Cauchy loss, which lists them; its errors stay within 1.2x those of the same data without
// them (paired: the same noise draws). Clean fits keep the plain loss, and without the retry the
// false boxes break the answer by the same measure.
TEST(Upright, AutoRefitsARejectedFitWithARobustLoss) {
  Geometry g;
  const Upright u = paper_target(g, 1.5);
  const EstimateOptions opt = exact_model();
  EstimateOptions no_retry = opt;
  no_retry.robust_retry = false;
  std::mt19937_64 rng(29);
  double se_clean = 0, se_false = 0, se_plain = 0;
  int n = 0, clean_switched = 0, plain_ok = 0;
  const std::vector<int> bad{5, 17, 29};
  for (int i = 0; i < 50; ++i) {
    const auto clean = boxes(g, u, 3.0, 3.0, rng);
    ASSERT_GE(clean.size(), 30u);
    auto obs = clean;
    for (int f : bad) {
      Observation& o = obs[static_cast<std::size_t>(f - 1)];
      Box b = *o.box;
      b.left += 200;
      o = *make_observation(kCam, o.T_world_cam, o.frame, o.time_s, b, 3.0);
    }
    const Estimate c = estimate(Method::kAuto, clean, opt);
    const Estimate a = estimate(Method::kAuto, obs, opt);
    ASSERT_TRUE(c.ok()) << c.message;
    ASSERT_TRUE(a.ok()) << a.message;
    ASSERT_TRUE(a.fit && c.fit);
    EXPECT_EQ(a.fit->loss, "cauchy") << a.message;
    EXPECT_EQ(a.rejected_frames, bad) << a.message;
    EXPECT_NE(a.message.find("rejected as outliers"), std::string::npos) << a.message;
    if (c.fit->loss != "none") ++clean_switched;
    se_clean += (c.state.position - u.state.position).squaredNorm();
    se_false += (a.state.position - u.state.position).squaredNorm();
    ++n;
    const Estimate plain = estimate(Method::kAuto, obs, no_retry);
    if (plain.ok()) {
      ++plain_ok;
      se_plain += (plain.state.position - u.state.position).squaredNorm();
    }
  }
  // A clean fit is rejected by its test with probability test_alpha = 0.01: 4 or more of 50 has
  // probability 0.002.
  EXPECT_LE(clean_switched, 3);
  EXPECT_LE(std::sqrt(se_false / n), 1.2 * std::sqrt(se_clean / n));
  // Without the retry: most trials unanswered, or the answers beyond 1.2x the clean errors.
  EXPECT_TRUE(2 * plain_ok < n || se_plain / plain_ok > 1.44 * se_clean / n)
      << plain_ok << " of " << n << " answered without the retry";
}

// A manoeuvre: the target walks at one velocity until 3.9 s (between frames 20 and 21) and, turned
// by 90 deg, at another after. One constant velocity over all 40 frames is rejected by the fit
// test; with manoeuvre_windows auto answers from the last 20 frames, which pass, and its errors
// match its covariance there; without, the full fit's errors exceed its (inflated) covariance.
TEST(Upright, AManoeuvreIsAnsweredFromTheRecentWindowThatFits) {
  Geometry g;
  Upright u = paper_target(g, 1.5);
  const Vec3 v = u.state.velocity;
  u.before = std::pair<double, Vec3>(3.9, Vec3(-v.y(), v.x(), 0));
  EstimateOptions on = exact_model();
  on.ground_slope_sigma_rad = 0;  // the simulated ground is flat
  on.agl_sigma_m = 0.01;
  EXPECT_TRUE(on.manoeuvre_windows);  // the default
  EstimateOptions off = on;
  off.manoeuvre_windows = false;
  std::mt19937_64 rng(31);
  std::vector<double> nees, nees_off;
  int last_half = 0;
  for (int i = 0; i < 40; ++i) {
    const auto obs = boxes(g, u, 3.0, 3.0, rng, g.height);
    ASSERT_EQ(obs.size(), 40u);
    const Estimate full = estimate(Method::kAuto, obs, off);
    ASSERT_TRUE(full.fit);
    EXPECT_LT(full.fit->p_value, on.test_alpha) << full.message;
    const Estimate a = estimate(Method::kAuto, obs, on);
    ASSERT_TRUE(a.ok()) << a.message;
    // The last 20 frames, unless their fit fails its test by chance (probability test_alpha):
    // then a later window.
    EXPECT_LE(a.frames_used.size(), 20u) << a.message;
    EXPECT_EQ(a.frames_used.back(), 40);
    if (a.frames_used.size() == 20) ++last_half;
    EXPECT_NE(a.message.find("a manoeuvre"), std::string::npos) << a.message;
    nees.push_back(nees3(a, u.state.position));
    if (full.ok()) nees_off.push_back(nees3(full, u.state.position));
  }
  // 4 or more of 40 chance rejections at test_alpha = 0.01 has probability 0.0008.
  EXPECT_GE(last_half, 37);
  expect_consistent(nees);
  // Over all the frames the answers are overconfident: their summed NEES beyond chi2(3n)'s 99.5 %
  // quantile.
  ASSERT_GE(nees_off.size(), 20u);
  double sum_off = 0;
  for (double x : nees_off) sum_off += x;
  EXPECT_GT(sum_off, testing::chi2_quantile(3.0 * static_cast<double>(nees_off.size()), kZ99))
      << "mean NEES over all the frames " << sum_off / static_cast<double>(nees_off.size());
}

// A target walking a circle: the constant-velocity fit takes the turn for a straight walk at
// another range, with residuals its test accepts; with the turn rate as a state (math.md §11.16)
// auto finds it, at the bound of that model, and says so.
TEST(Upright, ATurningTargetIsAnsweredByTheTurnModel) {
  Geometry g;
  Upright u = paper_target(g, 1.5);
  u.state = testing::paper_target(g, 45, 10, 1.5, false, 21, 40);  // the curved preset's target
  u.state.position.z() = 0.5 * u.height;
  u.turn_rate = deg2rad(-20.0);  // 156 degrees over the 7.8 s flight
  // All the frames, one fit: a fit test failing by chance (probability test_alpha) would send
  // the answer to a recent window or a robust refit.
  EstimateOptions opt = exact_model();
  opt.manoeuvre_windows = false;
  opt.robust_retry = false;
  EstimateOptions straight = opt;
  straight.turn_alpha = 0;
  std::mt19937_64 rng(41);
  const auto bound = upright_crlb(Method::kAuto, u.state, u.height, boxes(g, u, 3.0, 3.0, rng), opt,
                                  u.turn_rate);
  ASSERT_TRUE(bound.has_value());
  const Mat3 C = bound->topLeftCorner<3, 3>();
  std::vector<double> nees, nees_bound, rate_z;
  int straight_covered = 0;
  const int trials = 60;
  for (int i = 0; i < trials; ++i) {
    const auto obs = boxes(g, u, 3.0, 3.0, rng);
    ASSERT_EQ(obs.size(), 40u);
    const Estimate a = estimate(Method::kAuto, obs, opt);
    ASSERT_TRUE(a.ok()) << a.message;
    ASSERT_EQ(a.model, "ground_constant_turn") << a.message;
    ASSERT_TRUE(a.turn_rate.has_value());
    EXPECT_NE(a.message.find("turn model chosen"), std::string::npos) << a.message;
    nees.push_back(nees3(a, u.state.position));
    const Vec3 d = a.state.position - u.state.position;
    nees_bound.push_back(d.dot(C.ldlt().solve(d)));
    rate_z.push_back((a.turn_rate->value_deg_s + 20.0) / a.turn_rate->sigma_deg_s);
    // Without the turn: answers whose ellipsoids miss the truth (the fit test passes them).
    const Estimate b = estimate(Method::kAuto, obs, straight);
    if (b.ok() && nees3(b, u.state.position) <= kChi2Dof3P95) ++straight_covered;
  }
  expect_consistent(nees);
  expect_consistent(nees_bound);
  // The turn rate's error in its own sigmas: chi-square(n) over the trials.
  double sum = 0;
  for (const double z : rate_z) sum += z * z;
  EXPECT_LT(sum, testing::chi2_quantile(trials, kZ99)) << "mean squared z " << sum / trials;
  EXPECT_GT(sum, testing::chi2_quantile(trials, -kZ99)) << "mean squared z " << sum / trials;
  EXPECT_LT(straight_covered, trials / 2);
}

// A target walking straight keeps the constant-velocity model: a turn is taken on strong
// evidence only (the score test at 1 %, the likelihood ratio at turn_alpha = 1e-8).
TEST(Upright, AStraightWalkDoesNotTurn) {
  Geometry g;
  const Upright u = paper_target(g, 1.5);
  EstimateOptions opt = exact_model();
  EXPECT_EQ(opt.turn_alpha, 1e-8);  // the default
  std::mt19937_64 rng(42);
  for (int i = 0; i < 100; ++i) {
    const Estimate a = estimate(Method::kAuto, boxes(g, u, 3.0, 3.0, rng), opt);
    ASSERT_TRUE(a.ok()) << a.message;
    EXPECT_EQ(a.model, "ground_constant_velocity") << a.message;
    EXPECT_FALSE(a.turn_rate.has_value());
  }
  opt.turn_alpha = -1;
  EXPECT_EQ(opt.validate().rfind("turn_alpha ", 0), 0u) << opt.validate();
}

// From a hovering camera 1.5 m up, a person 100 m away: the ground cue alone gives the range only
// to (100 / 1.5) x 0.02 rad = 1.3 times itself (the default slope sigma), so auto says
// unobservable and names the slope as what would resolve it; at 10 m the same cue answers. (1 px
// noise: the far box is 9 px tall.)
TEST(Upright, GroundLimitedByTheSlopeSaysSo) {
  Geometry g;
  g.profile = Profile::kHover;
  std::mt19937_64 rng(23);
  for (const double depth : {100.0, 10.0}) {
    Upright u;
    u.state = testing::paper_target(g, 45, depth, 0.0, false, 21, 40);
    u.state.position.z() = 0.5 * u.height;
    const Estimate e = estimate(Method::kAuto, boxes(g, u, 1.0, 1.0, rng, g.height));
    if (depth > 50) {
      EXPECT_EQ(e.status, Status::kUnobservable) << e.message;
      EXPECT_NE(e.message.find("ground_slope_sigma_rad"), std::string::npos) << e.message;
      EXPECT_EQ(e.message.find("agl_m column"), std::string::npos) << e.message;  // that cue is in use
    } else {
      EXPECT_TRUE(e.ok()) << e.message;
    }
  }
}

TEST(Upright, GroundAndBearingAngleSayWhatTheyNeed) {
  Geometry g;
  const Upright u = paper_target(g, 1.5);
  std::mt19937_64 rng(17);
  const Estimate ground = estimate(Method::kGround, boxes(g, u, 3.0, 3.0, rng));
  EXPECT_EQ(ground.status, Status::kInsufficient);
  EXPECT_NE(ground.message.find("agl_m"), std::string::npos) << ground.message;
  // Bare bearings (no boxes) have no size cue.
  auto obs = testing::observe(g, u.state, kCam, 3.0, &rng);
  const Estimate ba = estimate(Method::kBearingAngle, obs);
  EXPECT_EQ(ba.status, Status::kInsufficient);
  EXPECT_NE(ba.message.find("box"), std::string::npos) << ba.message;
}

}  // namespace
}  // namespace flyloc
