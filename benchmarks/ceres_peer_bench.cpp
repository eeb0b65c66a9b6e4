// The peer benchmark: flyloc's mle against the same problem solved by Ceres (docs/method.md, mle).
//
// The problem is mle's (docs/math.md §6): the state s = (p, v) at the reference frame (the last),
// the residual of frame i r_i = W_i E_i^T u_i(s), u_i = (p + tau_i v - c_i) / |...|, E_i the
// measured bearing's tangent basis, W_i the whitening of its noise there; cost 1/2 sum |r_i|^2, no
// robust loss. The Ceres side is written here from the public Observation, independently of
// src/estimation, so agreement checks flyloc's cost and its convergence, not a shared helper.
// Both start from flyloc's pseudo-linear estimate (mle's own start).
//
// This file has the binary's main(): before the benchmarks it solves every problem both ways and
// exits 1 unless the solutions agree (kTargetRelDiff, kMaxRelDiff); after them it prints the CPU-time
// ratio Ceres / flyloc against the target of 10.
#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <utility>

#include "flyloc/estimation/estimators.hpp"
#include "support/paper_geometry.hpp"

namespace {

using namespace flyloc;

// The issue asks for 1e-9. Ceres's Levenberg-Marquardt does not get there on its own: it accepts a
// step only if the cost (~40: half a chi-square with 78 degrees of freedom) goes down, and in double
// precision the cost (each whitened residual W E^T u loses eps/sigma to rounding) resolves the
// weakest direction (the range, sigma ~0.5 m) only to ~1e-6 sigma, ~1e-8 of a 17 m position.
// flyloc's mle takes its last Newton step without that comparison where the cost cannot resolve
// it (docs/math.md §6.3), so it ends at the optimum to ~1e-11. The check therefore has two parts:
// flyloc against Ceres's own answer, to kMaxRelDiff (the floor of cost-compared steps, measured
// 8.1e-9 on these 64 problems; a different optimum or a stopped solve, >> 1e-6, cannot pass), and
// flyloc against the optimum that Gauss-Newton steps on Ceres's Jacobians reach from Ceres's
// answer (no cost comparison), to the 1e-9.
constexpr double kTargetRelDiff = 1e-9;
constexpr double kMaxRelDiff = 5e-8;
constexpr double kMinSpeedup = 10;

// The paper's 40-frame problem as BM_Mle has it: 3 px noise, five directions, seeded.
const std::vector<std::vector<Observation>>& paper40() {
  static const auto probs = [] {
    const CameraModel cam = CameraModel::paper(1280, 720, 516.49);
    testing::Geometry g;
    std::mt19937_64 rng(42);
    std::vector<std::vector<Observation>> out;
    const double dirs[5] = {0, 30, 45, 60, 90};
    for (int i = 0; i < 64; ++i) {
      const auto truth = testing::paper_target(g, dirs[i % 5], 10, 1.4, false, 21, 40);
      out.push_back(testing::observe(g, truth, cam, 3.0, &rng));
    }
    return out;
  }();
  return probs;
}

// One frame's bearing residual, whitened: what flyloc's mle minimizes (src/estimation/model.cpp
// defines E and W the same way; written out again here on purpose).
struct BearingResidual {
  Mat23 WEt;
  Vec3 c;
  double tau;

  static BearingResidual make(const Observation& o, double t_ref) {
    const Vec3 b = o.b_world();
    Vec3 e1 = b.cross(Vec3::UnitZ());
    if (e1.norm() < 1e-9) e1 = b.cross(Vec3::UnitX());
    e1.normalize();
    Mat32 E;
    E.col(0) = e1;
    E.col(1) = b.cross(e1).normalized();
    const Mat32 E_cam = o.T_world_cam.R.transpose() * E;
    const Mat2 S = E_cam.transpose() * o.cov_b_cam * E_cam;  // noise covariance of E^T b
    const Mat2 W = Eigen::LLT<Mat2>(S).matrixL().solve(Mat2::Identity());  // W^T W = S^-1
    return {W * E.transpose(), o.camera_position(), o.time_s - t_ref};
  }

  template <class T>
  bool operator()(const T* s, T* r) const {
    T d[3];
    for (int k = 0; k < 3; ++k) d[k] = s[k] + tau * s[3 + k] - c(k);
    const T n = ceres::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int j = 0; j < 2; ++j) r[j] = (WEt(j, 0) * d[0] + WEt(j, 1) * d[1] + WEt(j, 2) * d[2]) / n;
    return true;
  }
};

// As tight as Ceres goes: it stops on a step below 1e-14 of the state (mle stops on a step below
// 1e-10 of the state or after a Newton step whose predicted decrease is below 1e-12 of the cost).
// Tolerances of 0 only add iterations (26 instead of 21) at the same answer, as do non-monotonic
// steps (and they stop farther from the optimum, 3e-8).
ceres::Solver::Options ceres_options() {
  ceres::Solver::Options o;
  // The fastest of Ceres's dense solvers here (DENSE_QR: 98 instead of 80 us CPU per solve).
  o.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  // 1e-14 stops Ceres up to 4e-8 (relative) short of the optimum, in 9 iterations and 54 us CPU;
  // 0 leaves the parameter tolerance to stop it, within 7e-9, in up to 24 iterations.
  o.function_tolerance = 0;
  o.gradient_tolerance = 1e-14;
  o.parameter_tolerance = 1e-14;
  o.max_num_iterations = 100;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  return o;
}

// Builds the Ceres problem from the observations (as flyloc builds its own in each solve) and
// solves it from `start`.
Vec6 ceres_mle(const std::vector<Observation>& obs, const Vec6& start,
               const ceres::Solver::Options& options, ceres::Solver::Summary* summary) {
  Vec6 s = start;
  ceres::Problem problem;
  const double t_ref = obs.back().time_s;  // mle's default reference: the last frame
  for (const auto& o : obs) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<BearingResidual, 2, 6>(
                                 new BearingResidual(BearingResidual::make(o, t_ref))),
                             nullptr, s.data());
  }
  ceres::Solve(options, &problem, summary);
  return s;
}

// mle's start: the pseudo-linear estimate, which it uses when that is in front of the camera at
// every frame (else a two-ray triangulation; the check below requires the first case).
std::optional<Vec6> linear_start(const std::vector<Observation>& obs) {
  const Estimate e = estimate(Method::kLinear, obs);
  if (!e.ok()) return std::nullopt;
  Vec6 s;
  s << e.state.position, e.state.velocity;
  for (const auto& o : obs) {
    if (!(o.b_world().dot(e.state.position_at(o.time_s) - o.camera_position()) > 0)) return std::nullopt;
  }
  return s;
}

const std::vector<Vec6>& starts() {
  static const auto out = [] {
    std::vector<Vec6> v;
    for (const auto& obs : paper40()) v.push_back(linear_start(obs).value_or(Vec6::Zero()));
    return v;
  }();
  return out;
}

// The optimum to rounding: Gauss-Newton steps from x (Ceres's Jacobian), taken without the cost
// comparison that limits both solvers (see kMaxRelDiff).
Vec6 gauss_newton_polish(const std::vector<Observation>& obs, Vec6 x) {
  for (int step = 0; step < 3; ++step) {
    ceres::Problem problem;
    for (const auto& o : obs) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<BearingResidual, 2, 6>(
                                   new BearingResidual(BearingResidual::make(o, obs.back().time_s))),
                               nullptr, x.data());
    }
    std::vector<double> r;
    ceres::CRSMatrix J;
    problem.Evaluate(ceres::Problem::EvaluateOptions(), nullptr, &r, nullptr, &J);
    Eigen::MatrixXd Jd = Eigen::MatrixXd::Zero(J.num_rows, 6);
    for (int row = 0; row < J.num_rows; ++row) {
      for (int k = J.rows[row]; k < J.rows[row + 1]; ++k) Jd(row, J.cols[k]) = J.values[k];
    }
    const Eigen::Map<const Eigen::VectorXd> rv(r.data(), static_cast<Eigen::Index>(r.size()));
    x -= (Jd.transpose() * Jd).ldlt().solve(Jd.transpose() * rv);
  }
  return x;
}

// Larger of the position's and the velocity's relative difference (vector norms).
double rel_diff(const Vec6& a, const Vec6& b) {
  return std::max((a.head<3>() - b.head<3>()).norm() / b.head<3>().norm(),
                  (a.tail<3>() - b.tail<3>()).norm() / b.tail<3>().norm());
}

// Every problem solved both ways; false (and why, printed) unless all agree (kTargetRelDiff, kMaxRelDiff).
bool check_agreement() {
  const auto options = ceres_options();
  double worst = 0, worst_exact = 0;
  int ceres_iterations = 0, flyloc_iterations = 0;
  for (std::size_t i = 0; i < paper40().size(); ++i) {
    const auto& obs = paper40()[i];
    if (!linear_start(obs)) {
      std::printf("ceres peer: problem %zu: the linear estimate is no start in front of the camera\n", i);
      return false;
    }
    const Estimate e = estimate(Method::kMle, obs);
    ceres::Solver::Summary summary;
    const Vec6 c = ceres_mle(obs, starts()[i], options, &summary);
    if (!e.ok() || summary.termination_type != ceres::CONVERGENCE) {
      std::printf("ceres peer: problem %zu: flyloc %s (%s), Ceres %s\n", i, e.ok() ? "ok" : "failed",
                  e.message.c_str(), summary.BriefReport().c_str());
      return false;
    }
    Vec6 f;
    f << e.state.position, e.state.velocity;
    worst = std::max(worst, rel_diff(f, c));
    worst_exact = std::max(worst_exact, rel_diff(f, gauss_newton_polish(obs, c)));
    ceres_iterations = std::max(ceres_iterations, static_cast<int>(summary.iterations.size()) - 1);
    flyloc_iterations = std::max(flyloc_iterations, e.iterations);
  }
  const bool ok = worst <= kMaxRelDiff && worst_exact <= kTargetRelDiff;
  std::printf("ceres peer: %zu paper 40-frame problems, max relative difference flyloc mle vs the optimum "
              "by Gauss-Newton steps from Ceres's answer %.2e (issue's target %.0e: %s), vs Ceres's "
              "answer itself %.2e (fails above %.0e: %s); iterations at most %d (flyloc) and %d (Ceres)\n",
              paper40().size(), worst_exact, kTargetRelDiff, worst_exact <= kTargetRelDiff ? "met" : "FAILED",
              worst, kMaxRelDiff, worst <= kMaxRelDiff ? "ok" : "FAILED", flyloc_iterations,
              ceres_iterations);
  return ok;
}

// The public estimate(): mle with its linear start, covariance and checks, all inside the timing.
void BM_MlePaper40(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    const Estimate e = estimate(Method::kMle, paper40()[i++ % paper40().size()]);
    benchmark::DoNotOptimize(e.state.position.data());
  }
}

// Ceres builds and solves the same problem; its start is computed outside the timing (which
// favours Ceres: flyloc's time includes its start and its covariance).
void BM_CeresMlePaper40(benchmark::State& state) {
  const auto options = ceres_options();
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % paper40().size();
    ceres::Solver::Summary summary;
    const Vec6 s = ceres_mle(paper40()[k], starts()[k], options, &summary);
    benchmark::DoNotOptimize(s.data());
  }
}

BENCHMARK(BM_MlePaper40);
BENCHMARK(BM_CeresMlePaper40);

// The console report, plus the wall and CPU time per iteration of each run, for the ratio.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      if (r.run_type == Run::RT_Iteration && r.iterations > 0) {
        const double to_us = 1e6 / benchmark::GetTimeUnitMultiplier(r.time_unit);
        us_per_iteration[r.benchmark_name()] = {r.GetAdjustedRealTime() * to_us,
                                                r.GetAdjustedCPUTime() * to_us};
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, std::pair<double, double>> us_per_iteration;  ///< (wall, CPU)
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  if (!check_agreement()) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  const auto& t = reporter.us_per_iteration;
  const auto f = t.find("BM_MlePaper40"), c = t.find("BM_CeresMlePaper40");
  if (f == t.end() || c == t.end()) return 0;  // filtered out: no ratio to report
  // CPU time: on a shared machine the wall time also counts other processes' turns.
  const double ratio = c->second.second / f->second.second;
  std::printf("ceres peer: Ceres %.1f us / flyloc mle %.1f us CPU per solve = %.1fx (wall %.1f / %.1f us = "
              "%.1fx); issue's target >= %.0fx: %s\n",
              c->second.second, f->second.second, ratio, c->second.first, f->second.first,
              c->second.first / f->second.first, kMinSpeedup, ratio >= kMinSpeedup ? "met" : "NOT MET");
  // Reported, not enforced: a timing ratio on a shared machine is no pass/fail test.
  return 0;
}
