// The mission loop at measurement level, many seeds (docs/mission.md, "Statistical checks").
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "flyloc/core/rotation.hpp"
#include "flyloc/estimation/crlb.hpp"
#include "flyloc/mission/mission.hpp"
#include "flyloc/pipeline/localize.hpp"
#include "flyloc/vehicle/sim_vehicle.hpp"
#include "support/stats.hpp"

namespace flyloc::mission {
namespace {

constexpr int kRuns = 50;
constexpr double kChi2_3_95 = 7.8147;  // 95 % quantile of chi-square(3)

MissionRecord fly(std::uint64_t seed, bool advisor, Pattern pattern = Pattern::kAccelerate) {
  vehicle::SimVehicleOptions vo;
  vo.initial_yaw_rad = kPi / 2;
  vehicle::SimVehicle v(vo);
  MissionOptions o;
  o.measurement_level = true;
  o.seed = seed;
  o.advisor = advisor;
  o.pattern = pattern;
  return run_mission(v, o, paper_world(seed));
}

// Trace of the position block of the CRLB of every observation of the mission, at the truth of
// the last frame; infinite where the information is singular (unobservable).
// last_frame > 0: only the observations up to that frame (the first burst).
double final_crlb_trace(const MissionRecord& r, int last_frame = 0) {
  const LocalizeInput in{r.camera, r.telemetry, r.detections, "detections"};
  auto obs = observations_for(in, 1, 3.0);
  if (last_frame > 0) std::erase_if(obs, [&](const Observation& o) { return o.frame > last_frame; });
  if (obs.size() < 3 || r.truth.empty()) return std::numeric_limits<double>::infinity();
  const TruthRow* t = nullptr;
  for (const auto& row : r.truth) {
    if (row.frame == obs.back().frame) t = &row;
  }
  if (!t) return std::numeric_limits<double>::infinity();
  TargetState truth;
  truth.frame = t->frame;
  truth.time_s = t->time_s;
  truth.position = t->p_world;
  truth.velocity = t->v_world;
  const auto bound = crlb(truth, obs);
  return bound ? bound->topLeftCorner<3, 3>().trace() : std::numeric_limits<double>::infinity();
}

TEST(mission_statistical, FinalEstimateLiesInsideIts95PercentEllipseAsOftenAsTheBinomialAllows) {
  int inside = 0, answered = 0;
  for (int s = 1; s <= kRuns; ++s) {
    const MissionRecord r = fly(static_cast<std::uint64_t>(s), true);
    ASSERT_EQ(r.outcome, Outcome::kCompleted) << "seed " << s << ": " << r.message;
    ASSERT_EQ(r.cycles.size(), 3U);
    ASSERT_FALSE(r.result.targets.empty()) << "seed " << s;
    const Estimate& e = r.result.targets.front().estimate;
    ASSERT_TRUE(e.ok()) << "seed " << s << ": " << e.message;
    ASSERT_TRUE(r.cycles.back().truth) << "seed " << s;
    ++answered;
    const Vec3 err = e.state.position - r.cycles.back().truth->p_world;
    const Mat3 P = e.state.covariance.topLeftCorner<3, 3>();
    if (err.dot(P.ldlt().solve(err)) <= kChi2_3_95) ++inside;
  }
  // Under an honest covariance the count is Binomial(50, 0.95); its central 99 % interval (exact
  // sums) is the tolerance.
  const auto [lo, hi] = testing::binomial_interval(kRuns, 0.95, 0.01);
  EXPECT_EQ(answered, kRuns);
  EXPECT_GE(inside, lo) << inside << " of " << kRuns << " inside; 99 % interval [" << lo << ", " << hi << "]";
  EXPECT_LE(inside, hi);
  RecordProperty("inside_95", inside);
}

TEST(mission_statistical, AdvisorBeatsAConstantSpeedPassByFiveTimesInTrace) {
  // The constant-speed pass flies the same loop with the same bursts (40 frames each, after a run-up
  // of 4 tau so the speed is within 2 % of constant). A singular information (unobservable) counts
  // as an infinite trace. Compared by the CRLB at the truth of all the mission's observations, and
  // by the estimates' own covariances; the median of the per-seed ratios must be >= 5. The
  // constant pass never gives an estimate, so it cannot follow the target and loses it after the
  // first burst; the first bursts alone (40 frames each, the target in view in both) are compared
  // too, so the ratio is not only the frames lost.
  constexpr int kPairs = 20;
  std::vector<double> crlb_ratio, cov_ratio, first_ratio;
  for (int s = 1; s <= kPairs; ++s) {
    const MissionRecord adv = fly(static_cast<std::uint64_t>(100 + s), true);
    const MissionRecord flat = fly(static_cast<std::uint64_t>(100 + s), false, Pattern::kConstant);
    ASSERT_EQ(adv.outcome, Outcome::kCompleted) << adv.message;
    ASSERT_EQ(flat.outcome, Outcome::kCompleted) << flat.message;
    crlb_ratio.push_back(final_crlb_trace(flat) / final_crlb_trace(adv));
    first_ratio.push_back(final_crlb_trace(flat, flat.cycles.front().last_frame) /
                          final_crlb_trace(adv, adv.cycles.front().last_frame));
    const auto cov_trace = [](const MissionRecord& r) {
      if (r.result.targets.empty() || !r.result.targets.front().estimate.ok())
        return std::numeric_limits<double>::infinity();
      return r.result.targets.front().estimate.state.covariance.topLeftCorner<3, 3>().trace();
    };
    cov_ratio.push_back(cov_trace(flat) / cov_trace(adv));
  }
  const double m_crlb = testing::median(crlb_ratio), m_cov = testing::median(cov_ratio);
  EXPECT_GE(m_crlb, 5.0);
  EXPECT_GE(m_cov, 5.0);
  const double m_first = testing::median(first_ratio);
  EXPECT_GE(m_first, 5.0);
  RecordProperty("median_first_burst_crlb_ratio", std::to_string(m_first));
  RecordProperty("median_crlb_ratio", std::to_string(m_crlb));
  RecordProperty("median_cov_ratio", std::to_string(m_cov));
}

}  // namespace
}  // namespace flyloc::mission
