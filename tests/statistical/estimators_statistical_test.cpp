// Monte Carlo checks of the estimators against theory on the paper's geometry (docs/math.md
// §7, §10): the paper profile, a target straight ahead at 10 m at frame 21 moving at 1.4 m/s at 45
// deg, left and away, evaluated at frame 40. Seeded; 400 trials per case.
#include <gtest/gtest.h>

#include <random>

#include "flyloc/estimation/crlb.hpp"
#include "flyloc/estimation/estimators.hpp"
#include "support/paper_geometry.hpp"
#include "support/stats.hpp"

namespace flyloc {
namespace {

const CameraModel kCam = CameraModel::paper(1280, 720, 516.49);
constexpr int kTrials = 400;

struct McRun {
  std::vector<Vec3> errors;    // estimate - truth, position at frame 40
  std::vector<double> nees;    // e^T P^-1 e with the estimator's own covariance
  std::vector<double> range_errors;
  int failures = 0;
};

McRun monte_carlo(Method m, double sigma_px, std::uint64_t seed, const EstimateOptions& opt = {}) {
  testing::Geometry g;
  const auto truth = testing::paper_target(g, 45, 10, 1.4, false, 21, 40);
  std::mt19937_64 rng(seed);
  McRun run;
  for (int t = 0; t < kTrials; ++t) {
    const auto obs = testing::observe(g, truth, kCam, sigma_px, &rng);
    const Estimate e = estimate(m, obs, opt);
    if (!e.ok()) {
      ++run.failures;
      continue;
    }
    const Vec3 err = e.state.position - truth.position;
    run.errors.push_back(err);
    const Mat3 P = e.state.covariance.topLeftCorner<3, 3>();
    run.nees.push_back(err.dot(P.ldlt().solve(err)));
    const Vec3 c = obs.back().camera_position();
    run.range_errors.push_back((e.state.position - c).norm() - (truth.position - c).norm());
  }
  return run;
}

Mat3 position_crlb(double sigma_px, std::vector<int> frames = {}) {
  testing::Geometry g;
  const auto truth = testing::paper_target(g, 45, 10, 1.4, false, 21, 40);
  auto obs = testing::observe(g, truth, kCam, sigma_px, nullptr);
  if (!frames.empty()) {
    std::vector<Observation> sub;
    for (int f : frames) sub.push_back(obs[f - 1]);
    obs = sub;
  }
  const auto c = crlb(truth, obs);
  EXPECT_TRUE(c.has_value());
  return c->topLeftCorner<3, 3>();
}

class MleAtTheBound : public ::testing::TestWithParam<double> {};

TEST_P(MleAtTheBound, RmseBiasAndNees) {
  const double sigma_px = GetParam();
  const McRun run = monte_carlo(Method::kMle, sigma_px, 20261214);
  const Mat3 C = position_crlb(sigma_px);
  ASSERT_EQ(run.failures, 0);
  const double n = static_cast<double>(run.errors.size());
  double sq = 0;
  Vec3 mean = Vec3::Zero();
  for (const auto& e : run.errors) {
    sq += e.squaredNorm();
    mean += e / n;
  }
  const double rmse = std::sqrt(sq / n);
  const double bound = std::sqrt(C.trace());
  // Efficient: RMSE within 15 % of the CRLB (the sampling error of an RMSE over 400 trials is
  // about 4 %; the 2-D reference of docs/math.md §10 has 1.03).
  EXPECT_NEAR(rmse / bound, 1.0, 0.15) << "RMSE " << rmse << " m, CRLB " << bound << " m";
  // Unbiased: each component's mean error below 3 sigma / sqrt(N).
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(std::abs(mean(k)), 3 * std::sqrt(C(k, k)) / std::sqrt(n)) << "component " << k;
  }
  // Consistent covariance: N * mean NEES ~ chi-square with 3N degrees of freedom.
  double nees = 0;
  for (double v : run.nees) nees += v / n;
  const double lo = testing::chi2_quantile(3 * n, -1.959964) / n;
  const double hi = testing::chi2_quantile(3 * n, 1.959964) / n;
  EXPECT_GT(nees, lo);
  EXPECT_LT(nees, hi);
}

INSTANTIATE_TEST_SUITE_P(PixelNoise, MleAtTheBound, ::testing::Values(3.0, 5.0));

// docs/math.md §5.2, §10: the pseudo-linear LS is biased towards the camera and its RMSE is about
// 2.76 x the CRLB (paper profile, 5 px). Band: +-30 % for our 3D model with pixel (not angle)
// noise, which that 2D reference does not share.
TEST(LinearBehaviour, BiasedTowardsTheCamera) {
  const McRun run = monte_carlo(Method::kLinear, 5.0, 99);
  ASSERT_EQ(run.failures, 0);
  const double n = static_cast<double>(run.errors.size());
  double sq = 0, mean_range = 0, sq_range = 0;
  for (std::size_t i = 0; i < run.errors.size(); ++i) {
    sq += run.errors[i].squaredNorm();
    mean_range += run.range_errors[i] / n;
    sq_range += run.range_errors[i] * run.range_errors[i] / n;
  }
  const double sd_range = std::sqrt(sq_range - mean_range * mean_range);
  EXPECT_LT(mean_range, -5 * sd_range / std::sqrt(n)) << "mean range error " << mean_range;
  const double ratio = std::sqrt(sq / n) / std::sqrt(position_crlb(5.0).trace());
  EXPECT_GT(ratio, 2.76 * 0.7);
  EXPECT_LT(ratio, 2.76 * 1.3);
}

// docs/math.md §3.6, §10: the exactly determined 4-image estimate has a Cauchy-like tail,
// P(err > x) ~ 2.2 m / x (paper profile, 5 px), while its median sits near the median of the
// CRLB Gaussian (1.10-1.13 x).
TEST(PaperBehaviour, CauchyTailAndMedianNearTheBound) {
  EstimateOptions raw;
  raw.max_range_sigma_ratio = 1e9;  // study the raw estimator, as the paper reports it
  const McRun run = monte_carlo(Method::kPaper, 5.0, 5, raw);
  std::vector<double> err;
  for (const auto& e : run.errors) err.push_back(e.head<2>().norm());
  const double med = testing::median(err);
  // Median of |e| for e ~ N(0, C_xy): by sampling, seeded.
  const Mat3 C = position_crlb(5.0, {1, 2, 39, 40});
  const Eigen::LLT<Mat2> llt(C.topLeftCorner<2, 2>());
  std::mt19937_64 rng(1);
  std::normal_distribution<double> z;
  std::vector<double> gauss;
  for (int i = 0; i < 20000; ++i) gauss.push_back((llt.matrixL() * Vec2(z(rng), z(rng))).norm());
  const double ratio = med / testing::median(gauss);
  EXPECT_GT(ratio, 0.9);
  EXPECT_LT(ratio, 1.4);
  // Tail: expected count beyond 50 m is N * 2.2 / 50 ~ 18 (failures, i.e. roots behind the
  // camera, are the far tail too). A Gaussian with the bound's spread would give none.
  int beyond = run.failures;
  for (double v : err) beyond += v > 50.0;
  EXPECT_GE(beyond, 7) << "median " << med;
  EXPECT_LE(beyond, 35);
}

}  // namespace
}  // namespace flyloc
