#include <gtest/gtest.h>

#include <algorithm>
#include <fmt/format.h>
#include <limits>
#include <random>
#include <unsupported/Eigen/Polynomials>

#include "../../src/estimation/model.hpp"
#include "../../src/estimation/solvers.hpp"
#include "flyloc/estimation/crlb.hpp"
#include "flyloc/estimation/estimators.hpp"
#include "flyloc/estimation/metrics.hpp"
#include "support/paper_geometry.hpp"

namespace flyloc {
namespace {

using testing::Geometry;
using testing::Profile;

const CameraModel kCam = CameraModel::paper(1280, 720, 516.49);

// --- An independent implementation of the corrected 4-image equations (docs/math.md §3.3):
// b(a) = N(a)/D(a) per frame triple, P(a) = N1 D2 - N2 D1, real roots by a companion matrix,
// the spurious roots a = J and a = K discarded. Horizontal plane, camera n at (-s_n, 0).
struct PaperInput {
  std::array<double, 4> s, m, t;
};
std::optional<Vec2> independent_paper(const PaperInput& in) {
  auto triple = [&](int p, int q, int r, Eigen::Vector3d* N, Eigen::Vector2d* D) {
    const double al = in.t[q] - in.t[p], be = in.t[r] - in.t[q], ga = al + be;
    const double mp = in.m[p], mq = in.m[q], mr = in.m[r];
    const double sp = in.s[p], sq = in.s[q], sr = in.s[r];
    // coefficients of a^0, a^1, a^2
    (*N)(2) = be * mp * sp - ga * mq * sq + al * mr * sr;
    (*N)(1) = -(be * mp * sp * (mq + mr) - ga * mq * sq * (mp + mr) + al * mr * sr * (mp + mq));
    (*N)(0) = mp * mq * mr * (be * sp - ga * sq + al * sr);
    (*D)(1) = be * mp - ga * mq + al * mr;
    (*D)(0) = al * mp * mq - ga * mp * mr + be * mq * mr;
  };
  Eigen::Vector3d N1, N2;
  Eigen::Vector2d D1, D2;
  triple(0, 1, 2, &N1, &D1);
  triple(1, 2, 3, &N2, &D2);
  Eigen::Vector4d P = Eigen::Vector4d::Zero();  // N1*D2 - N2*D1
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j) P(i + j) += N1(i) * D2(j) - N2(i) * D1(j);
  Eigen::PolynomialSolver<double, 3> solver(P);
  std::vector<double> roots;
  solver.realRoots(roots);
  const double J = in.m[1], K = in.m[2];
  for (double a : roots) {
    if (std::abs(a - J) < 1e-6 * (1 + std::abs(J)) || std::abs(a - K) < 1e-6 * (1 + std::abs(K)))
      continue;
    const double b = (N1(2) * a * a + N1(1) * a + N1(0)) / (D1(1) * a + D1(0));
    const double x4 = (b - in.m[3] * in.s[3]) / (in.m[3] - a);
    return Vec2(x4, a * x4 + b);
  }
  return std::nullopt;
}

PaperInput paper_input(const std::vector<Observation>& obs, std::array<int, 4> frames) {
  PaperInput in;
  for (int k = 0; k < 4; ++k) {
    const Observation& o = obs[frames[k]];
    const Vec3 b = o.b_world();
    in.m[k] = b.y() / b.x();  // cot(theta): theta from +y (north), positive to +x (east)
    in.s[k] = -(o.camera_position().x() - obs[frames[0]].camera_position().x());
    in.t[k] = o.time_s;
  }
  return in;
}

double max_error(const Estimate& e, const TargetState& truth) {
  return std::max((e.state.position - truth.position).cwiseAbs().maxCoeff(),
                  (e.state.velocity - truth.velocity).cwiseAbs().maxCoeff());
}

// Noiseless grid (docs/math.md §3.5: 90 deg and p = 0 too): every direction 0-90, toward and away,
// depths 5-20 m, speeds 0.5-2 m/s, the target dead centre (p = 0) at one of the frames used.
TEST(Estimators, NoiselessGridRecoversTruth) {
  Geometry g;
  int cases = 0, singular = 0;
  for (double phi : {0.0, 30.0, 45.0, 60.0, 90.0})
    for (bool toward : {false, true})
      for (double depth : {5.0, 10.0, 20.0})
        for (double speed : {0.5, 1.0, 1.4, 2.0})
          for (int ahead : {1, 2, 21, 39, 40}) {
            const auto truth = testing::paper_target(g, phi, depth, speed, toward, ahead, 40);
            const auto obs = testing::observe(g, truth, kCam, 3.0, nullptr);
            if (obs.size() != 40) continue;  // the target passed behind the camera
            bool near = false;  // keep the target more than 1 m in front throughout
            for (const auto& o : obs) {
              near |= (truth.position_at(o.time_s) - o.camera_position()).y() < 1.0;
            }
            if (near) continue;
            ++cases;
            EstimateOptions exact;  // exactness here; the plausibility check is tested apart
            exact.max_range_sigma_ratio = 1e9;
            for (Method m : {Method::kPaper, Method::kLinear, Method::kMle}) {
              const Estimate e = estimate(m, obs, exact);
              ASSERT_TRUE(e.ok()) << to_string(m) << " phi " << phi << " depth " << depth
                                  << " ahead " << ahead << ": " << e.message;
              EXPECT_LT(max_error(e, truth), 1e-6)
                  << to_string(m) << " phi " << phi << " toward " << toward << " depth " << depth
                  << " speed " << speed << " ahead " << ahead << ": " << e.message;
            }
            // Paper's method on the 1,2,18,19 subset too (ref frame 19 -> report at 40).
            EstimateOptions o;
            o.frames = {1, 2, 18, 19};
            o.reference = ReferenceFrame{40, obs.back().time_s, obs.back().camera_position()};
            o.max_range_sigma_ratio = 1e9;  // exactness here; plausibility is tested elsewhere
            const Estimate e = estimate(Method::kPaper, obs, o);
            if (e.status == Status::kUnobservable) {
              // Only where the bound itself says these four frames cannot determine the state
              // (the unobservable surfaces of docs/math.md §8.2).
              std::vector<Observation> sub{obs[0], obs[1], obs[17], obs[18]};
              EXPECT_FALSE(crlb(truth, sub).has_value()) << e.message;
              ++singular;
              continue;
            }
            ASSERT_TRUE(e.ok()) << e.message << " phi " << phi << " toward " << toward << " depth "
                                << depth << " speed " << speed << " ahead " << ahead;
            EXPECT_LT(max_error(e, truth), 1e-6) << "1,2,18,19 phi " << phi << " ahead " << ahead;
          }
  EXPECT_GT(cases, 300);
  EXPECT_LT(singular, cases / 50);
}

TEST(Estimators, StereoAndParallelNoiseless) {
  Geometry g;
  for (double depth : {2.75, 5.5, 7.25, 9.0, 20.0}) {
    for (int ahead : {1, 20, 40}) {
      const auto still = testing::paper_target(g, 0, depth, 0.0, false, ahead, 40);
      const auto obs = testing::observe(g, still, kCam, 3.0, nullptr);
      const Estimate e = estimate(Method::kStereo, obs);
      ASSERT_TRUE(e.ok()) << e.message;
      EXPECT_LT(max_error(e, still), 1e-6) << depth;
      // Classical formula, done by hand: y = R (s_b - s_a) / (p_b - p_a).
      const Vec3 ca = obs.front().camera_position(), cb = obs.back().camera_position();
      const double pa = obs.front().pixel.x() - kCam.cx(), pb = obs.back().pixel.x() - kCam.cx();
      const double y = 516.49 * ((-cb.x()) - (-ca.x())) / (pb - pa);
      EXPECT_NEAR(e.state.position.y(), y, 1e-9 * depth);
    }
    for (double speed : {0.5, 1.4, 2.0}) {
      for (bool same_way : {true, false}) {
        const auto par = testing::paper_target(g, same_way ? 0.0 : 180.0, depth, speed, false, 21, 40);
        const auto obs = testing::observe(g, par, kCam, 3.0, nullptr);
        if (obs.size() < 3) continue;
        const Estimate e = estimate(Method::kParallel, obs);
        ASSERT_TRUE(e.ok()) << e.message;
        EXPECT_LT(max_error(e, par), 1e-6) << depth << " " << speed;
      }
    }
  }
}

TEST(Estimators, PaperAgreesWithIndependentCubic) {
  Geometry g;
  std::mt19937_64 rng(7);
  int compared = 0;
  for (double phi : {0.0, 30.0, 45.0, 60.0, 80.0}) {
    for (double depth : {5.0, 10.0, 20.0}) {
      for (int trial = 0; trial < 5; ++trial) {
        const auto truth = testing::paper_target(g, phi, depth, 1.4, false, 21, 40);
        // First noiseless, then noisy: the two implementations must agree on the same input.
        const auto obs = testing::observe(g, truth, kCam, 3.0, trial == 0 ? nullptr : &rng);
        if (obs.size() != 40) continue;
        const auto ref = independent_paper(paper_input(obs, {0, 1, 38, 39}));
        const Estimate e = estimate(Method::kPaper, obs);
        if (!ref || !e.ok()) continue;  // noise may push a root behind the camera
        EXPECT_LT((e.state.position.head<2>() - *ref).norm(), 1e-7 * (1 + ref->norm()))
            << "phi " << phi << " depth " << depth << " trial " << trial;
        if (trial == 0) {
          EXPECT_LT((*ref - truth.position.head<2>()).norm(), 1e-6);
        }
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 45);
}

TEST(Estimators, GeneralPosesAnyDirection) {
  // Camera heading 37 deg, pitched down 10 deg, rolled 5 deg, climbing; target climbing too.
  Geometry g;
  g.yaw_deg = 37;
  g.pitch_deg = -10;
  g.roll_deg = 5;
  g.climb_mps = 0.3;
  g.height = 8.0;
  auto truth = testing::paper_target(g, 45, 12, 1.4, false, 21, 40);
  truth.velocity.z() = 0.2;
  truth.position.z() = 3.0;
  const auto obs = testing::observe(g, truth, kCam, 3.0, nullptr);
  ASSERT_EQ(obs.size(), 40u);
  for (Method m : {Method::kPaper, Method::kLinear, Method::kMle}) {
    const Estimate e = estimate(m, obs);
    ASSERT_TRUE(e.ok()) << to_string(m) << ": " << e.message;
    EXPECT_LT(max_error(e, truth), 1e-6) << to_string(m);
  }
}

TEST(Estimators, ConstantDroneVelocityIsUnobservable) {
  Geometry g;
  g.profile = Profile::kConstant;
  const auto truth = testing::paper_target(g, 45, 10, 1.4, false, 21, 40);
  std::mt19937_64 rng(3);
  for (bool noisy : {false, true}) {
    const auto obs = testing::observe(g, truth, kCam, 3.0, noisy ? &rng : nullptr);
    for (Method m : {Method::kPaper, Method::kLinear, Method::kMle, Method::kParallel}) {
      const Estimate e = estimate(m, obs);
      EXPECT_EQ(e.status, Status::kUnobservable)
          << to_string(m) << (noisy ? " noisy" : " noiseless") << ": " << e.message;
      EXPECT_NE(e.message.find("constant velocity"), std::string::npos) << e.message;
    }
  }
  // A stationary target is fine at constant speed: that is plain stereo.
  const auto still = testing::paper_target(g, 0, 9, 0.0, false, 21, 40);
  const Estimate e = estimate(Method::kStereo, testing::observe(g, still, kCam, 3.0, nullptr));
  EXPECT_TRUE(e.ok()) << e.message;
  EXPECT_LT(max_error(e, still), 1e-6);
}

// A camera accelerating straight at a target that walks away along the same line: every bearing
// is the optical axis, so no range fits better than another. The bearing-only methods say
// unobservable (with the cues that would resolve it), whatever the noise does to their solves.
TEST(Estimators, FlyingAlongTheLineOfSightIsUnobservable) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  int line_of_sight = 0;  // answers that say why
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Observation> obs;
    for (int n = 1; n <= 40; ++n) {
      const double t = (n - 1) * 0.2;
      Pose3 T;
      T.R = R_world_cam_from_ypr(0, 0, 0);  // looking north, level
      T.t = Vec3(0, testing::flown(Profile::kPaper, t), 1.5);
      const Vec3 target(0, 27 + 0.5 * t, 1.5);
      const auto px = kCam.project(T.inverse() * target);
      ASSERT_TRUE(px);
      const auto o = make_observation(kCam, T, n, t, *px + 3.0 * Vec2(noise(rng), noise(rng)), 3.0);
      ASSERT_TRUE(o);
      obs.push_back(*o);
    }
    ASSERT_GT(obs.back().camera_position().y(), 10.0);
    for (Method m : {Method::kPaper, Method::kLinear, Method::kMle, Method::kStereo, Method::kParallel}) {
      const Estimate e = estimate(m, obs);
      if (e.status == Status::kOk) {
        // An answer is allowed only with a range interval that says so.
        EXPECT_GT(range_sigma(e.state, obs.back().camera_position()), 0.3 * e.range_m) << to_string(m);
        continue;
      }
      EXPECT_EQ(e.status, Status::kUnobservable) << to_string(m) << ": " << e.message;
      if (e.status == Status::kUnobservable && e.message.find("line of sight") != std::string::npos) {
        EXPECT_NE(e.message.find("the camera's height above the ground"), std::string::npos) << e.message;
        ++line_of_sight;
      }
    }
  }
  EXPECT_GT(line_of_sight, 0) << "no solve failed here: the geometry diagnosis is not exercised";
}

TEST(Estimators, TooFewFramesIsInsufficient) {
  Geometry g;
  g.frames = 3;
  const auto truth = testing::paper_target(g, 45, 10, 1.4, false, 2, 3);
  const auto obs = testing::observe(g, truth, kCam, 3.0, nullptr);
  ASSERT_EQ(obs.size(), 3u);
  for (Method m : {Method::kPaper, Method::kLinear, Method::kMle}) {
    EXPECT_EQ(estimate(m, obs).status, Status::kInsufficient) << to_string(m);
  }
  EXPECT_EQ(estimate(Method::kStereo, std::span(obs).first(1)).status, Status::kInsufficient);
  EXPECT_EQ(estimate(Method::kParallel, std::span(obs).first(2)).status, Status::kInsufficient);
  EXPECT_EQ(estimate(Method::kMle, std::span<const Observation>()).status, Status::kInsufficient);
}

TEST(Estimators, FramesAndReferenceOptions) {
  Geometry g;
  const auto truth = testing::paper_target(g, 30, 10, 1.4, false, 21, 40);
  const auto obs = testing::observe(g, truth, kCam, 3.0, nullptr);
  EstimateOptions o;
  o.frames = {5, 41};
  EXPECT_EQ(estimate(Method::kStereo, obs, o).status, Status::kInsufficient);
  o.frames = {1, 2, 3};
  EXPECT_EQ(estimate(Method::kPaper, obs, o).status, Status::kInsufficient);
  o.frames = {1, 2, 2, 3};
  EXPECT_EQ(estimate(Method::kPaper, obs, o).status, Status::kFailed);  // invalid options
  o.frames = {1, 10, 20, 30};
  o.reference = ReferenceFrame{21, obs[20].time_s, obs[20].camera_position()};
  for (Method m : {Method::kPaper, Method::kLinear, Method::kMle}) {
    const Estimate e = estimate(m, obs, o);
    ASSERT_TRUE(e.ok()) << e.message;
    EXPECT_EQ(e.state.frame, 21);
    EXPECT_EQ(e.frames_used, (std::vector<int>{1, 10, 20, 30}));
    EXPECT_LT((e.state.position - truth.position_at(obs[20].time_s)).norm(), 1e-6);
    EXPECT_NEAR(e.range_m, (truth.position_at(obs[20].time_s) - obs[20].camera_position()).norm(), 1e-6);
  }
}

// The frames may come in any order: estimate sorts them by time (and takes the caller's own
// frames, uncopied, where they are in order already); a repeated time is an input error either way.
TEST(Estimators, TheFramesMayComeInAnyOrder) {
  Geometry g;
  const auto truth = testing::paper_target(g, 30, 10, 1.4, false, 21, 40);
  std::mt19937_64 rng(5);
  const auto obs = testing::observe(g, truth, kCam, 3.0, &rng);
  auto shuffled = obs;
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  ASSERT_NE(shuffled.front().frame, obs.front().frame);
  EstimateOptions picked;
  picked.frames = {30, 1, 20, 10};
  for (Method m : {Method::kPaper, Method::kStereo, Method::kParallel, Method::kLinear, Method::kMle,
                   Method::kStatic, Method::kAuto}) {
    const Estimate a = estimate(m, obs), b = estimate(m, shuffled);
    EXPECT_EQ(a.status, b.status) << to_string(m);
    EXPECT_EQ(a.state.position, b.state.position) << to_string(m);  // the same frames, the same arithmetic
    EXPECT_EQ(a.state.covariance, b.state.covariance) << to_string(m);
    EXPECT_EQ(a.frames_used, b.frames_used) << to_string(m);
    EXPECT_EQ(a.message, b.message) << to_string(m);
    if (m == Method::kPaper || m == Method::kLinear || m == Method::kMle) {
      const Estimate c = estimate(m, obs, picked), d = estimate(m, shuffled, picked);
      ASSERT_TRUE(c.ok()) << c.message;
      EXPECT_EQ(c.state.position, d.state.position) << to_string(m);
      EXPECT_EQ(d.frames_used, (std::vector<int>{1, 10, 20, 30}));
    }
  }
  auto repeated = obs;
  repeated[7].time_s = repeated[6].time_s;  // in order, one time twice
  auto repeated_shuffled = repeated;
  std::shuffle(repeated_shuffled.begin(), repeated_shuffled.end(), rng);
  for (const auto* input : {&repeated, &repeated_shuffled}) {
    const Estimate e = estimate(Method::kMle, *input);
    EXPECT_EQ(e.status, Status::kFailed);
    // (In the input's order where the times tie: a stable sort.)
    const bool named = e.message.find("frames 7 and 8 have the same time or number") != std::string::npos ||
                       e.message.find("frames 8 and 7 have the same time or number") != std::string::npos;
    EXPECT_TRUE(named) << e.message;
  }
}

// mle ends at the optimum of its cost, not one step short of it: at its answer a Gauss-Newton step
// on the same whitened residuals (residual(), the measured bearings' bases) moves it by less than
// 1e-10 of the state (docs/math.md §6.3: the last step is taken from a point evaluated for the
// information, by the Hessian of the step before; skipping that step would leave ~1e-9).
void expect_mle_at_optimum(const std::vector<Observation>& obs, const std::string& what) {
  const Estimate e = estimate(Method::kMle, obs);
  ASSERT_TRUE(e.ok()) << what << ": " << e.message;
  Vec6 s;
  s << e.state.position, e.state.velocity;
  const auto prep = detail::prepare(obs);
  Mat6 N = Mat6::Zero();
  Vec6 grad = Vec6::Zero();
  for (std::size_t i = 0; i < obs.size(); ++i) {
    Vec2 r;
    detail::Mat26 J;
    ASSERT_TRUE(detail::residual(obs[i], prep[i].E, prep[i].W, s, e.state.time_s, &r, &J));
    N += J.transpose() * J;
    grad += J.transpose() * r;
  }
  const Vec6 step = N.ldlt().solve(grad);
  EXPECT_LT(step.norm(), 1e-10 * (1 + s.norm())) << what;
}

TEST(Estimators, MleEndsAtTheOptimum) {
  const Geometry g;
  std::mt19937_64 rng(44);
  for (int k = 0; k < 20; ++k) {
    const double dir = 22.5 * (k % 5);
    const auto truth = testing::paper_target(g, dir, 10, 1.4, false, 21, 40);
    expect_mle_at_optimum(testing::observe(g, truth, kCam, 3.0, &rng),
                          fmt::format("{} (direction {} deg)", k, dir));
  }
}

// Where Newton's convergence does not predict the last step (a failed prediction, in a few
// percent of the paper's 45 deg problems at 1 px), mle takes the Hessian there and goes on; its
// answer is still the optimum. The seeded problems reach that path (counted), so that it is
// tested.
TEST(Estimators, MleEndsAtTheOptimumWhereItsLastStepPredictionFails) {
  const Geometry g;
  std::mt19937_64 rng(45);
  const long before = detail::mle_failed_predictions();
  const auto truth = testing::paper_target(g, 45, 10, 1.4, false, 21, 40);
  for (int k = 0; k < 400; ++k) {
    expect_mle_at_optimum(testing::observe(g, truth, kCam, 1.0, &rng), fmt::format("{} (1 px)", k));
  }
  EXPECT_GT(detail::mle_failed_predictions() - before, 0);
}

TEST(Model, ResidualJacobianMatchesNumeric) {
  Geometry g;
  g.yaw_deg = 20;
  g.roll_deg = 7;
  const auto truth = testing::paper_target(g, 45, 10, 1.4, false, 21, 40);
  std::mt19937_64 rng(11);
  const auto obs = testing::observe(g, truth, kCam, 3.0, &rng);
  Vec6 s = truth.vector();
  s += Vec6(0.3, -0.2, 0.1, 0.05, 0.02, -0.03);
  for (const auto& o : obs) {
    const Mat32 E = detail::tangent_basis(o.b_world());
    const Mat2 W = detail::whitening(o, E);
    detail::Mat26 J;
    Vec2 r;
    ASSERT_TRUE(detail::residual(o, E, W, s, truth.time_s, &r, &J));
    for (int k = 0; k < 6; ++k) {
      const double h = 1e-6;
      Vec6 sp = s, sm = s;
      sp(k) += h;
      sm(k) -= h;
      Vec2 rp, rm;
      detail::residual(o, E, W, sp, truth.time_s, &rp, nullptr);
      detail::residual(o, E, W, sm, truth.time_s, &rm, nullptr);
      const Vec2 num = (rp - rm) / (2 * h);
      EXPECT_LT((num - J.col(k)).norm(), 1e-6 * (1 + J.col(k).norm())) << "column " << k;
    }
  }
}

// mle's per-frame derivatives (bearing_derivatives) against central differences of the cost
// |r|^2 / 2 and of its gradient, and its Gauss-Newton block against J^T J of residual().
TEST(Model, BearingDerivativesMatchNumeric) {
  Geometry g;
  g.yaw_deg = 20;
  g.roll_deg = 7;
  const auto truth = testing::paper_target(g, 45, 10, 1.4, false, 21, 40);
  std::mt19937_64 rng(12);
  const auto obs = testing::observe(g, truth, kCam, 3.0, &rng);
  ASSERT_FALSE(obs.empty());
  const auto prep = detail::prepare(obs);
  // Near the truth (small residuals) and 1 m off it (large ones).
  for (const Vec3& offset : {Vec3(0.01, -0.02, 0.005), Vec3(0.6, -0.5, 0.4)}) {
    for (std::size_t i = 0; i < obs.size(); i += 3) {
      const detail::BearingTerm f = detail::bearing_term(obs[i], prep[i], truth.time_s);
      const Vec3 d = truth.position_at(obs[i].time_s) + offset - f.c;
      const auto cost = [&](const Vec3& x) {
        double r2 = 0;
        Vec3 gr;
        detail::Sym3 M;
        EXPECT_TRUE(detail::bearing_derivatives(f, x, false, &r2, &gr, &M));
        return 0.5 * r2;
      };
      double r2 = 0;
      Vec3 grad;
      detail::Sym3 gn, hess;
      ASSERT_TRUE(detail::bearing_derivatives(f, d, false, &r2, &grad, &gn));
      ASSERT_TRUE(detail::bearing_derivatives(f, d, true, &r2, &grad, &hess));
      // |r|^2 and J^T J as residual() has them.
      Vec6 s = Vec6::Zero();
      s.head<3>() = d + obs[i].camera_position();
      Vec2 r;
      detail::Mat26 J;
      ASSERT_TRUE(detail::residual(obs[i], prep[i].E, prep[i].W, s, obs[i].time_s, &r, &J));
      EXPECT_NEAR(r2, r.squaredNorm(), 1e-9 * (1 + r.squaredNorm()));
      const Mat3 JtJ = J.leftCols<3>().transpose() * J.leftCols<3>();
      EXPECT_LT((detail::to_mat3(gn) - JtJ).norm(), 1e-9 * JtJ.norm());
      const double h = 1e-5 * d.norm();
      for (int k = 0; k < 3; ++k) {
        Vec3 dp = d, dm = d;
        dp(k) += h;
        dm(k) -= h;
        const double num = (cost(dp) - cost(dm)) / (2 * h);
        EXPECT_NEAR(grad(k), num, 1e-6 * (1 + grad.norm())) << "gradient " << k;
        double r2p, r2m;
        Vec3 gp, gm;
        detail::Sym3 Mp, Mm;
        ASSERT_TRUE(detail::bearing_derivatives(f, dp, false, &r2p, &gp, &Mp));
        ASSERT_TRUE(detail::bearing_derivatives(f, dm, false, &r2m, &gm, &Mm));
        const Vec3 col = (gp - gm) / (2 * h);
        EXPECT_LT((col - detail::to_mat3(hess).col(k)).norm(), 1e-5 * (1 + detail::to_mat3(hess).norm()))
            << "Hessian column " << k;
      }
    }
  }
  double r2;
  Vec3 grad;
  detail::Sym3 M;
  EXPECT_FALSE(detail::bearing_derivatives(detail::bearing_term(obs[0], prep[0], 0), Vec3::Zero(), true,
                                           &r2, &grad, &M));
}

TEST(Model, TangentBasisIsOrthonormalAndHorizontalFirst) {
  for (const Vec3& b : {Vec3(0, 1, 0), Vec3(0.3, 0.9, -0.2).normalized(), Vec3(0, 0, -1),
                        Vec3(1e-12, 0, 1).normalized()}) {
    const Mat32 E = detail::tangent_basis(b);
    EXPECT_LT((E.transpose() * E - Mat2::Identity()).norm(), 1e-12);
    EXPECT_LT((E.transpose() * b).norm(), 1e-12);
    if (std::abs(b.z()) < 0.99) {
      EXPECT_NEAR(E(2, 0), 0.0, 1e-12);
    }
  }
}

// prepare (two frames at a time on the SIMD lanes) gives what the one-frame formulas give:
// tangent_basis, whitening and the quadratic form Q = E W^T W E^T, for any bearing (straight up or
// down too: the other tangent) and a noise-free one (floored), paired with either and alone.
TEST(Model, PreparedFramesMatchTheOneFrameFormulas) {
  Geometry g;
  g.yaw_deg = 25;
  const auto truth = testing::paper_target(g, 60, 12, 1.4, false, 21, 40);
  auto obs = testing::observe(g, truth, kCam, 3.0, nullptr);
  ASSERT_GE(obs.size(), 9u);
  obs.resize(9);  // odd: the last frame alone
  // Frame 2 looks straight down (and frame 8, the unpaired one, straight up); frame 5 has no noise.
  for (const int i : {2, 8}) {
    const Vec3 bc = obs[i].T_world_cam.R.transpose() * Vec3(0, 0, i == 2 ? -1 : 1);
    obs[i].b_cam = bc;
    obs[i].cov_b_cam = 1e-6 * (Mat3::Identity() - bc * bc.transpose());  // 1 mrad on its tangent plane
  }
  obs[5].cov_b_cam.setZero();
  const auto prep = detail::prepare(obs);
  ASSERT_EQ(prep.size(), obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const Vec3 b = obs[i].b_world();
    const Mat32 E = detail::tangent_basis(b);
    const Mat2 W = detail::whitening(obs[i], E);
    const Mat3 Q = E * W.transpose() * W * E.transpose();
    // The one-frame forms share the formula, so check them against what they mean as well: E an
    // orthonormal basis of the plane perpendicular to b, W^T W the inverse of the noise
    // covariance E^T R C R^T E (but where it is zero and floored).
    EXPECT_LT((E.transpose() * E - Mat2::Identity()).norm(), 1e-12) << i;
    EXPECT_LT((E.transpose() * b).norm(), 1e-12) << i;
    const Mat3& R = obs[i].T_world_cam.R;
    const Mat2 S = E.transpose() * R * obs[i].cov_b_cam * R.transpose() * E;
    if (i != 5) {
      EXPECT_LT((W.transpose() * W * S - Mat2::Identity()).norm(), 1e-9) << i;
    }
    EXPECT_EQ(W(0, 1), 0.0) << i;
    const detail::Prepared& f = prep[i];
    EXPECT_LT((f.b - b).norm(), 1e-15) << i;
    EXPECT_LT((f.E - E).norm(), 1e-14) << i;
    EXPECT_LT((f.W - W).norm(), 1e-12 * W.norm()) << i;
    EXPECT_LT((detail::to_mat3(f.Q) - Q).norm(), 1e-12 * Q.norm()) << i;
    // The rows' scales: 1 / sigma of each tangent component, (W^T W)^-1 the noise covariance.
    const Mat2 Sw = (W.transpose() * W).inverse();
    EXPECT_NEAR(f.row_w(0), 1 / std::sqrt(Sw(0, 0)), 1e-9 * f.row_w(0)) << i;
    EXPECT_NEAR(f.row_w(1), 1 / std::sqrt(Sw(1, 1)), 1e-9 * f.row_w(1)) << i;
  }
  EXPECT_NEAR(prep[5].W(0, 0), 1e9, 1);  // the floor: 1 nrad
}

// Random symmetric positive definite 6x6 systems of reciprocal conditions ~1 to ~1e-12, with
// Eigen's LDLT of each, for the fixed-size kernels below.
template <class Fn>
void for_random_spd(std::uint64_t seed, Fn&& fn) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Mat6 B;
    for (int i = 0; i < 36; ++i) B(i) = n(rng);
    B.col(trial % 6) *= std::pow(10.0, -2.0 * (trial % 4));
    const Mat6 A = B * B.transpose() + 1e-12 * Mat6::Identity();
    const Vec6 rhs = Vec6::NullaryExpr([&] { return n(rng); });
    fn(trial, A, rhs, Eigen::LDLT<Mat6>(A));
  }
}

// The unrolled LDL^T (fixed-size inverses) inverts as Eigen's LDLT does, to rounding times the
// condition, and refuses what is not positive definite, a NaN pivot included.
TEST(Model, UnrolledLdltMatchesEigen) {
  for_random_spd(9, [](int trial, const Mat6& A, const Vec6&, const Eigen::LDLT<Mat6>& ref) {
    Mat6 inv;
    ASSERT_TRUE(detail::ldlt_inverse<6>(A, &inv)) << trial;
    const Mat6 inv_ref = ref.solve(Mat6::Identity());
    EXPECT_LT((inv - inv_ref).norm(), 1e-13 / ref.rcond() * inv_ref.norm()) << trial;
  });
  Mat6 indefinite = Mat6::Identity();
  indefinite(3, 3) = -1;
  Mat6 inv;
  EXPECT_FALSE(detail::ldlt_inverse<6>(indefinite, &inv));
  Mat6 singular = Mat6::Identity();
  singular(5, 5) = 0;
  EXPECT_FALSE(detail::ldlt_inverse<6>(singular, &inv));
  Mat6 nan = Mat6::Identity();
  nan(2, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(detail::ldlt_inverse<6>(nan, &inv));
}

// mle's steps by 3x3 blocks (cofactor inverses of the leading block and its Schur complement)
// solve as Eigen's LDLT does, to rounding times the condition, and refuse what is not positive
// definite, the leading block or the complement.
TEST(Model, BlockSolveMatchesEigen) {
  for_random_spd(10, [](int trial, const Mat6& A, const Vec6& rhs, const Eigen::LDLT<Mat6>& ref) {
    Vec6 x;
    ASSERT_TRUE(detail::block_solve6(A, rhs, &x)) << trial;
    const Vec6 x_ref = ref.solve(rhs);
    EXPECT_LT((x - x_ref).norm(), 1e-13 / ref.rcond() * x_ref.norm()) << trial;
    // The inverse by the same blocks (the covariances' kernel): A^-1 e_j is the solve of e_j.
    Mat6 inv;
    ASSERT_TRUE(detail::block_inverse6(A, &inv)) << trial;
    const Mat6 inv_ref = ref.solve(Mat6::Identity());
    EXPECT_LT((inv - inv_ref).norm(), 1e-13 / ref.rcond() * inv_ref.norm()) << trial;
    EXPECT_EQ(inv, inv.transpose()) << trial;
  });
  Vec6 x;
  Mat6 inv;
  for (const int k : {1, 4}) {  // indefinite in the leading block, then only in the complement
    Mat6 indefinite = Mat6::Identity();
    indefinite(k, k) = -1;
    EXPECT_FALSE(detail::block_solve6(indefinite, Vec6::Ones(), &x)) << k;
    EXPECT_FALSE(detail::block_inverse6(indefinite, &inv)) << k;
  }
  Mat6 coupled = Mat6::Identity();  // positive blocks, but [[1, 2], [2, 1]] couples them
  coupled(0, 3) = coupled(3, 0) = 2;
  EXPECT_FALSE(detail::block_solve6(coupled, Vec6::Ones(), &x));
  EXPECT_FALSE(detail::block_inverse6(coupled, &inv));
  Mat6 singular = Mat6::Identity();
  singular(5, 5) = 0;
  EXPECT_FALSE(detail::block_solve6(singular, Vec6::Ones(), &x));
  EXPECT_FALSE(detail::block_inverse6(singular, &inv));
  // A NaN passes, as in Eigen's LLT; the answer is not finite (mle then damps; the covariance's
  // rcond bound rejects it).
  Mat6 nan = Mat6::Identity();
  nan(2, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(detail::block_solve6(nan, Vec6::Ones(), &x));
  EXPECT_FALSE(x.allFinite());
  EXPECT_TRUE(detail::block_inverse6(nan, &inv));
  EXPECT_FALSE(inv.allFinite());
}

TEST(Crlb, MatchesPaperMathTable) {
  Geometry g;
  const auto truth40 = testing::paper_target(g, 45, 10, 1.4, false, 21, 40);
  auto obs = testing::observe(g, truth40, kCam, 5.0, nullptr);
  ASSERT_EQ(obs.size(), 40u);
  const double sigma = 5.0 / 516.49;
  for (auto& o : obs) o.cov_b_cam = sigma * sigma * (Mat3::Identity() - o.b_cam * o.b_cam.transpose());
  auto bound = [&](std::vector<int> frames, int at) {
    std::vector<Observation> sub;
    for (int f : frames) sub.push_back(obs[f - 1]);
    TargetState s = truth40;
    s.time_s = obs[at - 1].time_s;
    s.position = truth40.position_at(s.time_s);
    const auto c = crlb(s, sub);
    EXPECT_TRUE(c.has_value());
    return c ? std::sqrt((*c)(0, 0) + (*c)(1, 1)) : 0.0;
  };
  std::vector<int> all(40), first19(19);
  for (int i = 0; i < 40; ++i) all[i] = i + 1;
  for (int i = 0; i < 19; ++i) first19[i] = i + 1;
  // Published to 2-3 significant figures: 1% tolerance (plus half a unit in the last digit).
  EXPECT_NEAR(bound(all, 40), 0.47, 0.006);
  EXPECT_NEAR(bound({1, 2, 39, 40}, 40), 6.54, 0.07);
  EXPECT_NEAR(bound(all, 19), 0.48, 0.006);
  EXPECT_NEAR(bound(first19, 19), 0.59, 0.007);
  EXPECT_NEAR(bound({1, 2, 18, 19}, 19), 3.85, 0.04);
}

}  // namespace
}  // namespace flyloc

// An exactly singular information (here a null direction e1 - e2, as at constant camera
// velocity) has no inverse: LDLT pivots a zero, or a rounding-level value of either sign, and its
// solve would zero that direction instead of failing. Its reciprocal condition must say so.
TEST(ScaledInverse, ASingularInformationHasNoInverse) {
  std::mt19937_64 rng(31);
  std::normal_distribution<double> n(0.0, 1.0);
  int returned = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix<double, 6, 5> B;
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 5; ++j) B(i, j) = n(rng);
    }
    // Rows 0 and 1 equal: B^T (e0 - e1) = 0 exactly, so A (e0 - e1) = 0.
    B.row(1) = B.row(0);
    const flyloc::detail::MatS A = B * B.transpose();
    double rc = 1;
    const auto inv = flyloc::detail::inverse_with_rcond(A, &rc);
    returned += inv.has_value() && rc >= 1e-12;
    // The fast path's bound must not accept it either.
    double rc_fast = 1;
    returned += flyloc::detail::inverse_above(A, 1e-12, &rc_fast).has_value();
  }
  EXPECT_EQ(returned, 0);
}

// inverse_above (the bound first, the eigenvalues only where it does not settle the test) gives
// inverse_with_rcond's inverse and verdict, on random matrices from well to badly conditioned.
TEST(ScaledInverse, TheBoundedTestAgreesWithTheEigenvalues) {
  std::mt19937_64 rng(32);
  std::normal_distribution<double> n(0.0, 1.0);
  int fast = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::Matrix<double, 6, 6> B;
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) B(i, j) = n(rng);
    }
    // Condition from ~1 to ~1e-16: one direction shrunk.
    B.col(0) *= std::pow(10.0, -8.0 * (trial % 3));
    const flyloc::detail::MatS A = B * B.transpose() + 1e-3 * flyloc::Mat6::Identity() * (trial % 2);
    double rc = 0, rc_fast = 0;
    const auto inv = flyloc::detail::inverse_with_rcond(A, &rc);
    for (const double min_rcond : {1e-12, 1e-6}) {
      const auto inv_fast = flyloc::detail::inverse_above(A, min_rcond, &rc_fast);
      const bool passes = inv.has_value() && rc >= min_rcond;
      ASSERT_EQ(inv_fast.has_value(), passes) << "trial " << trial << " rcond " << rc;
      if (passes) {
        EXPECT_EQ(*inv_fast, *inv);  // the same LDLT: bit-identical
        EXPECT_LE(rc_fast, rc * (1 + 1e-9));
        fast += rc_fast != rc;
      }
    }
  }
  EXPECT_GT(fast, 0);  // the bound did settle some
}
