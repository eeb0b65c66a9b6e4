// The evaluations give the same result for any thread count: each trial draws from its own
// stream and the trials are summed in trial order (docs/cli.md, "eval paper", --threads).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "flyloc/eval/case_eval.hpp"
#include "flyloc/eval/family_eval.hpp"
#include "flyloc/eval/paper_eval.hpp"

namespace flyloc::eval {
namespace {

// Every number of the results goes into the JSON at full precision (nlohmann writes the
// shortest text that reads back as the same double), so equal text is equal bits.
PaperEvalOptions small_paper(int threads) {
  PaperEvalOptions o;
  o.trials = 5;
  o.seed = 7;
  o.directions_deg = {0, 45};
  o.stationary_depths_m = {5.5};
  o.threads = threads;
  return o;
}

TEST(EvalThreads, PaperIsTheSameForAnyThreadCount) {
  const PaperEvalResult one = run_paper_eval(small_paper(1));
  const std::string json = to_json(one);
  for (const int threads : {2, 3, 0}) {
    const PaperEvalResult many = run_paper_eval(small_paper(threads));
    EXPECT_EQ(to_json(many), json) << threads << " threads";
    EXPECT_EQ(to_markdown(many), to_markdown(one)) << threads << " threads";
  }
  // Bit for bit in the structs too, not only after formatting.
  const PaperEvalResult two = run_paper_eval(small_paper(2));
  ASSERT_EQ(two.directions.size(), one.directions.size());
  for (std::size_t d = 0; d < one.directions.size(); ++d) {
    ASSERT_EQ(two.directions[d].methods.size(), one.directions[d].methods.size());
    for (std::size_t m = 0; m < one.directions[d].methods.size(); ++m) {
      const ErrorStats &a = one.directions[d].methods[m], &b = two.directions[d].methods[m];
      EXPECT_EQ(a.returned, b.returned);
      EXPECT_EQ(a.flagged, b.flagged);
      EXPECT_EQ(a.depth_err_median, b.depth_err_median);
      EXPECT_EQ(a.depth_err_p90, b.depth_err_p90);
      EXPECT_EQ(a.pos_err_median, b.pos_err_median);
      EXPECT_EQ(a.pos_err_p90, b.pos_err_p90);
    }
  }
  ASSERT_EQ(two.stationary.size(), 1u);
  for (std::size_t k = 0; k < one.stationary[0].cells.size(); ++k) {
    EXPECT_EQ(two.stationary[0].cells[k].depth_median_m, one.stationary[0].cells[k].depth_median_m);
    EXPECT_EQ(two.stationary[0].cells[k].returned, one.stationary[0].cells[k].returned);
  }
}

TEST(EvalThreads, ProgressCountsEveryTrialOnceInOrder) {
  for (const int threads : {1, 3}) {
    PaperEvalOptions o = small_paper(threads);
    std::vector<int> done;
    int last_total = 0;
    o.progress = [&](int d, int total) {  // one call at a time: no lock needed here
      done.push_back(d);
      last_total = total;
    };
    (void)run_paper_eval(o);
    const int total = o.trials * 3;  // two directions and one stationary depth
    EXPECT_EQ(last_total, total);
    ASSERT_EQ(done.size(), static_cast<std::size_t>(total)) << threads;
    for (int i = 0; i < total; ++i) EXPECT_EQ(done[static_cast<std::size_t>(i)], i + 1) << threads;
  }
}

FamilyEvalOptions small_families(int threads) {
  FamilyEvalOptions o;
  // Cover the per-trial draws: the size prior's height, the ground's slope and agl error, and
  // the false boxes' rejection counts.
  o.families = {"constant-speed-size-prior", "false-detections", "descending-p45-a20"};
  o.trials = 4;
  o.seed = 3;
  o.threads = threads;
  return o;
}

TEST(EvalThreads, FamiliesAreTheSameForAnyThreadCount) {
  const FamilyEvalResult one = run_family_eval(small_families(1));
  const std::string json = to_json(one);
  for (const int threads : {2, 3}) {
    const FamilyEvalResult many = run_family_eval(small_families(threads));
    EXPECT_EQ(to_json(many), json) << threads << " threads";
    ASSERT_EQ(many.families.size(), one.families.size());
    for (std::size_t f = 0; f < one.families.size(); ++f) {
      ASSERT_EQ(many.families[f].methods.size(), one.families[f].methods.size());
      for (std::size_t m = 0; m < one.families[f].methods.size(); ++m) {
        const MethodStats &a = one.families[f].methods[m], &b = many.families[f].methods[m];
        EXPECT_EQ(a.ok, b.ok);
        // NaN where nothing answered: compare the bits' meaning, NaN equal to NaN.
        const auto same = [](double x, double y) { return (std::isnan(x) && std::isnan(y)) || x == y; };
        EXPECT_TRUE(same(a.rmse_m, b.rmse_m)) << a.method;
        EXPECT_TRUE(same(a.nees_mean, b.nees_mean)) << a.method;
        EXPECT_TRUE(same(a.crlb_m, b.crlb_m)) << a.method;
        EXPECT_TRUE(same(a.rmse_shared_m, b.rmse_shared_m)) << a.method;
      }
    }
  }
}

TEST(EvalThreads, NegativeThreadsAreInvalid) {
  PaperEvalOptions p;
  p.threads = -1;
  EXPECT_EQ(p.validate().rfind("threads ", 0), 0u) << p.validate();
  FamilyEvalOptions f;
  f.threads = -1;
  EXPECT_EQ(f.validate().rfind("threads ", 0), 0u) << f.validate();
  CaseEvalOptions c;
  c.threads = -1;
  EXPECT_EQ(c.validate().rfind("threads ", 0), 0u) << c.validate();
  p.threads = 0;
  EXPECT_EQ(p.validate(), "");
}

TEST(EvalThreads, CasesAreTheSameForAnyThreadCount) {
  for (const bool control : {false, true}) {
    CaseEvalOptions o;
    o.limit = 6;
    if (control) o.synthetic_control = SyntheticControlOptions{.seed = 5};
    o.threads = 1;
    const std::string one = to_json(run_case_eval(FLYLOC_KITTI_DEV_DIR, o));
    o.threads = 3;
    EXPECT_EQ(to_json(run_case_eval(FLYLOC_KITTI_DEV_DIR, o)), one) << (control ? "control" : "cases");
  }
}

}  // namespace
}  // namespace flyloc::eval
