// Monte Carlo checks of the streaming localizer (pipeline/stream.hpp, issue 11) on the paper's
// flight (sim::paper_scenario: 45 deg, 10 m, 1.4 m/s, 40 frames at 5 Hz, 3 px), seeded runs:
//  - its answer at the last frame is as good as the batch auto answer (RMSE within 1.5x);
//  - its answers while the frames arrive are honest: the NEES of its ok answers at frames 20, 30
//    and 40 lies in the two-sided 99 % chi-square interval of their count.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <vector>

#include "flyloc/pipeline/stream.hpp"
#include "flyloc/sim/scenario.hpp"
#include "support/stats.hpp"

namespace flyloc {
namespace {

constexpr int kRuns = 150;
constexpr double kZ99 = 2.5758;  // standard normal quantile of 99.5 %
constexpr std::uint64_t kSeed = 20261111;

// The paper's flight with the upright model's own noise: top and bottom rows each with the pixel
// noise (measurement.edge_noise), so that the size cue's assumed noise is the simulated one.
sim::SimulationOutput paper_run(int run) {
  sim::Scenario sc = sim::paper_scenario({});
  sc.measurement.pixel_sigma = 3.0;
  sc.measurement.edge_noise = true;
  sc.seed = kSeed + static_cast<std::uint64_t>(run);
  return sim::simulate(sc);
}

// Only the pixel noise, the model the simulator draws from: no camera position noise, scale
// error or aim offset, and a target that keeps its velocity (as tests/estimation/upright_test.cpp).
// speed_sigma_mps stays: the target moves, and where auto answers with the static model (the fit
// test rejects one motion over all the frames in about 1 % of runs by chance, and the manoeuvre
// window that passes keeps the static model), that answer's covariance must allow the motion the
// model test could not see (docs/method.md, "Honest uncertainty"). Without it 2 of these 150 runs
// have a static answer at frame 40 with NEES above 450.
EstimateOptions exact_model() {
  EstimateOptions o;
  o.camera_sigma_m = 0;
  o.baseline_sigma = 0;
  o.aim_sigma_fraction = 0;
  o.velocity_change_sigma_mps = 0;
  return o;
}

Vec3 truth_at(const sim::SimulationOutput& out, int id, int frame) {
  for (const TruthRow& t : out.truth) {
    if (t.id == id && t.frame == frame) return t.p_world;
  }
  ADD_FAILURE() << "no truth of target " << id << " at frame " << frame;
  return Vec3::Constant(NAN);
}

double nees3(const Estimate& e, const Vec3& truth) {
  const Vec3 d = e.state.position - truth;
  return d.dot(e.state.covariance.topLeftCorner<3, 3>().ldlt().solve(d));
}

TEST(StreamStatistical, LastFrameWithinOneAndAHalfOfTheBatchAutoRmse) {
  double stream_sq = 0, batch_sq = 0;
  int both = 0;
  for (int run = 0; run < kRuns; ++run) {
    const auto out = paper_run(run);
    const LocalizeInput in{out.camera, out.telemetry, out.detections, "sim"};
    std::map<int, StreamEstimate> last;
    stream_localize(in, {}, [&](const StreamEstimate& e) { last.insert_or_assign(e.id, e); });
    LocalizeOptions auto_batch;
    auto_batch.method = Method::kAuto;
    const LocalizeResult batch = localize(in, auto_batch);
    ASSERT_EQ(batch.targets.size(), 1u);
    const Estimate& b = batch.targets[0].estimate;
    const Estimate& s = last.at(batch.targets[0].id).estimate;
    ASSERT_EQ(s.state.frame, b.state.frame);
    if (!b.ok() || !s.ok()) continue;
    const Vec3 truth = truth_at(out, batch.targets[0].id, b.state.frame);
    stream_sq += (s.state.position - truth).squaredNorm();
    batch_sq += (b.state.position - truth).squaredNorm();
    ++both;
  }
  ASSERT_GE(both, kRuns * 9 / 10) << "the paper's flight is answered";
  const double stream_rmse = std::sqrt(stream_sq / both), batch_rmse = std::sqrt(batch_sq / both);
  EXPECT_LE(stream_rmse, 1.5 * batch_rmse) << "stream " << stream_rmse << " m, batch " << batch_rmse << " m";
  RecordProperty("stream_rmse_m", std::to_string(stream_rmse));
  RecordProperty("batch_rmse_m", std::to_string(batch_rmse));
}

constexpr std::array kFrames{20, 30, 40};

// The NEES of the stream's ok answers at kFrames over the runs (each frame: asked kRuns times).
std::map<int, std::vector<double>> nees_at(const StreamLocalizeOptions& o) {
  std::map<int, std::vector<double>> nees;
  std::map<int, int> asked;
  for (int run = 0; run < kRuns; ++run) {
    const auto out = paper_run(run);
    stream_localize({out.camera, out.telemetry, out.detections, "sim"}, o, [&](const StreamEstimate& e) {
      for (int f : kFrames) {
        if (e.frame != f) continue;
        ++asked[f];
        if (e.estimate.ok()) nees[f].push_back(nees3(e.estimate, truth_at(out, e.id, f)));
      }
    });
  }
  for (int f : kFrames) EXPECT_EQ(asked[f], kRuns) << "frame " << f;
  return nees;
}

TEST(StreamStatistical, NeesWhileTheFramesArriveIsInItsChiSquareInterval) {
  StreamLocalizeOptions o;
  o.localize.estimate = exact_model();
  const auto nees = nees_at(o);
  for (int f : kFrames) {
    const auto& v = nees.at(f);
    // Most runs answer: the data determine the state by frame 20 of the paper's flight.
    ASSERT_GE(v.size(), static_cast<std::size_t>(kRuns * 8 / 10)) << "frame " << f;
    // The sum of n NEES of a consistent 3-dof estimate is chi-square with 3n dof.
    double sum = 0;
    for (double x : v) sum += x;
    const double k = 3.0 * static_cast<double>(v.size());
    const double mean = sum / static_cast<double>(v.size());
    EXPECT_GT(sum, testing::chi2_quantile(k, -kZ99)) << "frame " << f << ": mean NEES " << mean;
    EXPECT_LT(sum, testing::chi2_quantile(k, kZ99)) << "frame " << f << ": mean NEES " << mean;
    RecordProperty("mean_nees_frame_" + std::to_string(f), std::to_string(mean));
    RecordProperty("answered_frame_" + std::to_string(f), static_cast<int>(v.size()));
  }
}

// With the default options (what `localize --stream` runs) the covariance also allows for the
// camera noise, the telemetry's scale error, the aim point and a velocity change, none of which
// the simulator has: the answers must not be overconfident (the sum below the upper bound).
TEST(StreamStatistical, DefaultOptionsAreNotOverconfident) {
  const auto nees = nees_at({});
  for (int f : kFrames) {
    const auto& v = nees.at(f);
    ASSERT_GE(v.size(), static_cast<std::size_t>(kRuns * 8 / 10)) << "frame " << f;
    double sum = 0;
    for (double x : v) sum += x;
    EXPECT_LT(sum, testing::chi2_quantile(3.0 * static_cast<double>(v.size()), kZ99))
        << "frame " << f << ": mean NEES " << sum / static_cast<double>(v.size());
    RecordProperty("default_mean_nees_frame_" + std::to_string(f), std::to_string(sum / static_cast<double>(v.size())));
    RecordProperty("default_answered_frame_" + std::to_string(f), static_cast<int>(v.size()));
  }
}

}  // namespace
}  // namespace flyloc
