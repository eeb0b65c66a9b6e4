// `eval families`: determinism, option checks, and what theory says of the families
// (docs/cli.md, "eval families"; docs/simulator.md, "Evaluation families").
#include "flyloc/eval/family_eval.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <fmt/format.h>
#include <vector>

#include "support/stats.hpp"

namespace flyloc::eval {
namespace {

constexpr double kZ99 = 2.5758;  // standard normal quantile of 99.5 %

FamilyEvalOptions small(std::vector<std::string> families, int trials) {
  FamilyEvalOptions o;
  o.families = std::move(families);
  o.trials = trials;
  o.seed = 7;
  return o;
}

const MethodStats& row(const FamilyEvalResult& r, const std::string& family, const std::string& method) {
  for (const auto& f : r.families) {
    if (f.name != family) continue;
    for (const auto& m : f.methods) {
      if (m.method == method) return m;
    }
  }
  ADD_FAILURE() << family << " / " << method << " missing";
  static const MethodStats none;
  return none;
}

TEST(eval_families, NamesAreTheIssuesFamiliesAndTheDescendingGrid) {
  const auto names = family_names();
  const std::vector<std::string> first{"constant-speed",   "constant-speed-ground", "constant-speed-size-prior",
                                       "box-noise",        "false-detections",      "turn",
                                       "turn-once",        "forward-accelerating",  "forward-line-of-sight",
                                       "descending"};
  ASSERT_EQ(names.size(), first.size() + 9);
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + 10), first);
  EXPECT_EQ(names[10], "descending-p30-a20");
  EXPECT_EQ(names.back(), "descending-p60-a100");
}

TEST(eval_families, InvalidOptionsAreRejectedNamingTheField) {
  FamilyEvalOptions o;
  EXPECT_EQ(o.validate(), "");
  o.trials = 0;
  EXPECT_EQ(o.validate().rfind("trials ", 0), 0u) << o.validate();
  o = {};
  o.pixel_sigma = 0;
  EXPECT_EQ(o.validate().rfind("pixel_sigma ", 0), 0u) << o.validate();
  o.pixel_sigma = NAN;
  EXPECT_EQ(o.validate().rfind("pixel_sigma ", 0), 0u) << o.validate();
  o = {};
  o.families = {"turn", "spiral"};
  const std::string why = o.validate();
  EXPECT_EQ(why.rfind("families ", 0), 0u) << why;
  EXPECT_NE(why.find("'spiral'"), std::string::npos) << why;
  for (const auto& n : family_names()) EXPECT_NE(why.find(n), std::string::npos) << n;
}

// Same seed, same numbers; a family's numbers do not depend on the other families run with it.
TEST(eval_families, DeterministicAndIndependentOfTheOtherFamilies) {
  const auto a = run_family_eval(small({"box-noise", "turn"}, 3));
  const auto b = run_family_eval(small({"box-noise", "turn"}, 3));
  EXPECT_EQ(to_json(a), to_json(b));
  EXPECT_EQ(to_markdown(a), to_markdown(b));
  const auto alone = run_family_eval(small({"turn"}, 3));
  ASSERT_EQ(alone.families.size(), 1u);
  ASSERT_EQ(a.families.size(), 2u);
  ASSERT_EQ(alone.families[0].methods.size(), a.families[1].methods.size());
  for (std::size_t m = 0; m < alone.families[0].methods.size(); ++m) {
    const auto &x = alone.families[0].methods[m], &y = a.families[1].methods[m];
    EXPECT_EQ(x.ok, y.ok) << x.method;
    if (x.ok) {
      EXPECT_EQ(x.rmse_m, y.rmse_m) << x.method;
    }
  }
  auto other = small({"box-noise", "turn"}, 3);
  other.seed = 8;
  EXPECT_NE(to_json(run_family_eval(other)), to_json(a));
}

// Every family, all methods, and the counts add up; ground only where agl is given; the robust rows
// and their rejection counts only on false-detections.
TEST(eval_families, EveryFamilyHasItsMethodsAndCountsAddUp) {
  int progress_calls = 0, last_total = 0;
  auto o = small({}, 2);
  o.progress = [&](int done, int total) {
    ++progress_calls;
    last_total = total;
    EXPECT_EQ(done, progress_calls);
  };
  const auto r = run_family_eval(o);
  EXPECT_EQ(r.options.families, family_names());
  ASSERT_EQ(r.families.size(), family_names().size());
  EXPECT_EQ(progress_calls, 2 * static_cast<int>(family_names().size()));
  EXPECT_EQ(last_total, progress_calls);
  for (const auto& f : r.families) {
    std::vector<std::string> methods;
    for (const auto& m : f.methods) {
      methods.push_back(m.method);
      EXPECT_EQ(m.trials, 2);
      EXPECT_EQ(m.ok + m.unobservable + m.insufficient + m.failed, m.trials) << f.name << " " << m.method;
      EXPECT_EQ(m.rejections.has_value(), f.name == "false-detections" && m.method != "paper" &&
                                              m.method != "linear" && m.method != "static" &&
                                              m.method != "bearing-angle")
          << f.name << " " << m.method;
      if (m.ok) {
        EXPECT_TRUE(std::isfinite(m.rmse_m)) << f.name << " " << m.method;
        EXPECT_GE(m.coverage95, 0.0);
        EXPECT_LE(m.coverage95, 1.0);
      }
    }
    // The paired comparison with auto: over the trials both answered, which are as many as the
    // counts allow; where each answered every trial, the plain RMSEs.
    const MethodStats& au = row(r, f.name, "auto");
    for (const auto& m : f.methods) {
      EXPECT_LE(m.shared_with_auto, std::min(m.ok, au.ok)) << f.name << " " << m.method;
      EXPECT_GE(m.shared_with_auto, m.ok + au.ok - m.trials) << f.name << " " << m.method;
      EXPECT_EQ(std::isfinite(m.rmse_shared_m), m.shared_with_auto > 0) << f.name << " " << m.method;
      if (m.ok == m.trials && au.ok == m.trials) {
        EXPECT_DOUBLE_EQ(m.rmse_shared_m, m.rmse_m) << f.name << " " << m.method;
        EXPECT_DOUBLE_EQ(m.auto_rmse_shared_m, au.rmse_m) << f.name << " " << m.method;
      }
    }
    std::vector<std::string> expected{"paper", "linear", "mle", "static", "bearing-angle"};
    if (f.agl) expected.push_back("ground");
    expected.push_back("auto");
    if (f.name == "false-detections") {
      expected.push_back("mle+cauchy");
      expected.push_back("auto+cauchy");
    }
    EXPECT_EQ(methods, expected) << f.name;
    EXPECT_EQ(f.agl, f.name == "constant-speed-ground" || f.name.rfind("descending-", 0) == 0) << f.name;
  }
}

// Constant drone velocity and no cue: every trajectory C(t) + k (P(t) - C(t)) gives the same
// bearings (math.md §8.1), and an unknown-height box only scales with it. So the constant-velocity
// methods never answer, and their bounds are singular. auto neither: its static answer carries
// the moving model's information with the speed prior, whose range is then the prior's alone.
// (static answers: a stationary target is triangulable at constant speed, but this one moves.)
TEST(eval_families, ConstantSpeedWithoutACueIsUnobservable) {
  const auto r = run_family_eval(small({"constant-speed"}, 6));
  for (const char* m : {"paper", "linear", "mle", "bearing-angle", "auto"}) {
    const auto& s = row(r, "constant-speed", m);
    EXPECT_EQ(s.ok, 0) << m;
    EXPECT_EQ(s.unobservable, s.trials) << m;
  }
  for (const char* m : {"linear", "mle", "bearing-angle"}) {
    EXPECT_EQ(row(r, "constant-speed", m).crlb_regular, 0) << m;
    EXPECT_TRUE(std::isnan(row(r, "constant-speed", m).crlb_m)) << m;
  }
}

// The issue's thresholds for constant drone speed with a cue (auto: >= 95 % answered at a median
// depth error <= 3 % with the ground, <= 7 % with a size prior), and the bound: the simulated
// world has none of the ground slope, camera noise and aim offset the model's bound allows for,
// so the errors stay below it.
TEST(eval_families, CuesMakeConstantSpeedObservable) {
  const auto r = run_family_eval(small({"constant-speed-ground", "constant-speed-size-prior"}, 6));
  const auto& ground = row(r, "constant-speed-ground", "ground");
  EXPECT_EQ(ground.ok, ground.trials);
  ASSERT_GT(ground.crlb_regular, 0);
  EXPECT_LT(ground.rmse_m, ground.crlb_m);
  const auto& ground_auto = row(r, "constant-speed-ground", "auto");
  EXPECT_EQ(ground_auto.ok, ground_auto.trials);
  EXPECT_LE(ground_auto.range_err_median, 0.03);
  EXPECT_EQ(row(r, "constant-speed-ground", "mle").ok, 0);
  const auto& prior = row(r, "constant-speed-size-prior", "auto");
  EXPECT_EQ(prior.ok, prior.trials);
  EXPECT_LE(prior.range_err_median, 0.07);
  EXPECT_EQ(row(r, "constant-speed-size-prior", "mle").ok, 0);
}

// A turning target: the constant-velocity models fit the turn at another range with residuals
// they accept; auto's turn model (math.md §11.17) answers every trial, far closer than every other
// method on the same trials, and on the constant turn at the turn model's bound, with ellipsoids
// that cover the truth.
TEST(eval_families, AutoFollowsATurn) {
  const auto r = run_family_eval(small({"turn", "turn-once"}, 20));
  for (const char* family : {"turn", "turn-once"}) {
    const auto& au = row(r, family, "auto");
    EXPECT_EQ(au.ok, au.trials) << family;
    for (const auto& f : r.families) {
      if (f.name != family) continue;
      for (const auto& m : f.methods) {
        if (m.method == "auto" || m.shared_with_auto == 0) continue;
        EXPECT_LE(m.auto_rmse_shared_m, 1.05 * m.rmse_shared_m) << family << " " << m.method;
      }
    }
    // Not overconfident: covered at least the binomial 99.9 % interval's low end at 95 %.
    const int lo = testing::binomial_interval(au.ok, 0.95, 0.001).first;
    EXPECT_GE(std::lround(au.coverage95 * au.ok), lo) << family;
  }
  const auto& turn = row(r, "turn", "auto");
  ASSERT_EQ(turn.crlb_regular, turn.trials);
  EXPECT_LE(turn.rmse_m, 1.25 * turn.crlb_m);
}

// Flying straight at the target: every bearing is the optical axis, so the bearing-only methods
// are unobservable (not failed), while the boxes' growth under the camera's acceleration fixes
// the range for bearing-angle, at or below its bound.
TEST(eval_families, AlongTheLineOfSightOnlyTheBoxesFixTheRange) {
  const auto r = run_family_eval(small({"forward-line-of-sight"}, 30));
  for (const char* m : {"paper", "linear", "mle"}) {
    const auto& s = row(r, "forward-line-of-sight", m);
    EXPECT_EQ(s.unobservable, s.trials) << m;
  }
  const auto& ba = row(r, "forward-line-of-sight", "bearing-angle");
  EXPECT_EQ(ba.failed, 0);
  // Its range bound is about half the range: some trials' likelihood stays flat to infinity.
  EXPECT_GE(2 * ba.ok, ba.trials);
  ASSERT_EQ(ba.crlb_regular, ba.trials);
  EXPECT_LE(ba.rmse_m, 1.25 * ba.crlb_m);
  // Not overconfident: its covered count at least the binomial 99.9 % interval's low end at 95 %.
  const int lo = testing::binomial_interval(ba.ok, 0.95, 0.001).first;
  EXPECT_GE(ba.coverage95 * ba.ok, lo - 1e-9);
}

// A robust loss keeps auto at its bound through 10 % false boxes and lists them, by default too
// (auto refits a fit its residuals reject); plain mle breaks on the same data.
TEST(eval_families, CauchyLossResistsFalseDetections) {
  const auto r = run_family_eval(small({"false-detections"}, 6));
  const auto& plain = row(r, "false-detections", "mle");
  const auto& by_default = row(r, "false-detections", "auto");
  EXPECT_EQ(by_default.ok, by_default.trials);
  EXPECT_LT(by_default.rmse_m, by_default.crlb_m);
  ASSERT_TRUE(by_default.rejections);
  EXPECT_GT(by_default.rejections->false_rejected, 0);
  const auto& robust = row(r, "false-detections", "auto+cauchy");
  EXPECT_EQ(robust.ok, robust.trials);
  ASSERT_GT(robust.crlb_regular, 0);
  EXPECT_LT(robust.rmse_m, robust.crlb_m);
  if (plain.ok) {
    EXPECT_GT(plain.rmse_m, robust.rmse_m);
  }
  ASSERT_TRUE(robust.rejections);
  EXPECT_GT(robust.rejections->false_rejected, 0);
  EXPECT_GE(robust.rejections->false_frames, robust.rejections->false_rejected);
}

// The agl families draw each trial's ground slope and agl error from the ground cue's priors; with
// the estimator's other nuisances off (the simulator has no camera noise, scale error or aim
// offset), ground's errors are a draw of its covariance: the mean NEES of each cell of the
// descending grid (pitch 30-60 deg, 20-100 m) lies in chi2(3n)/n.
TEST(eval_families, GroundsErrorsMatchItsCovarianceOnTheDescendingGrid) {
  FamilyEvalOptions o = small({}, 60);
  for (const double pitch : {30, 45, 60}) {
    for (const double alt : {20, 50, 100}) o.families.push_back(fmt::format("descending-p{:.0f}-a{:.0f}", pitch, alt));
  }
  o.estimate.camera_sigma_m = 0;
  o.estimate.baseline_sigma = 0;
  o.estimate.aim_sigma_fraction = 0;
  o.estimate.velocity_change_sigma_mps = 0;
  const auto r = run_family_eval(o);
  for (const auto& name : o.families) {
    const auto& g = row(r, name, "ground");
    ASSERT_EQ(g.ok, g.trials) << name;
    EXPECT_EQ(g.nees_infinite, 0) << name;
    const double k = 3.0 * g.ok;
    EXPECT_GT(g.nees_mean * g.ok, testing::chi2_quantile(k, -kZ99)) << name << " mean NEES " << g.nees_mean;
    EXPECT_LT(g.nees_mean * g.ok, testing::chi2_quantile(k, kZ99)) << name << " mean NEES " << g.nees_mean;
  }
}

// constant-speed-ground: a flat ground and an exact agl, and the estimator told so; with its other
// nuisances off, as above, ground's and auto's errors are a draw of their covariances (mean NEES in
// chi2(3n)/n) and the table's bound is the one they reach.
TEST(eval_families, ConstantSpeedGroundIsAtItsBound) {
  FamilyEvalOptions o = small({"constant-speed-ground"}, 60);
  o.estimate.camera_sigma_m = 0;
  o.estimate.baseline_sigma = 0;
  o.estimate.aim_sigma_fraction = 0;
  o.estimate.velocity_change_sigma_mps = 0;
  const auto r = run_family_eval(o);
  for (const char* m : {"ground", "auto"}) {
    const auto& g = row(r, "constant-speed-ground", m);
    ASSERT_EQ(g.ok, g.trials) << m;
    EXPECT_EQ(g.nees_infinite, 0) << m;
    const double k = 3.0 * g.ok;
    EXPECT_GT(g.nees_mean * g.ok, testing::chi2_quantile(k, -kZ99)) << m << " mean NEES " << g.nees_mean;
    EXPECT_LT(g.nees_mean * g.ok, testing::chi2_quantile(k, kZ99)) << m << " mean NEES " << g.nees_mean;
  }
}

TEST(eval_families, JsonHasTheSchema) {
  const auto r = run_family_eval(small({"descending-p45-a50"}, 2));
  const std::string j = to_json(r);
  EXPECT_NE(j.find("\"schema\": \"flyloc.eval.families/1\""), std::string::npos);
  EXPECT_NE(j.find("\"descending-p45-a50\""), std::string::npos);
  const std::string md = to_markdown(r);
  EXPECT_NE(md.find("| descending-p45-a50 | ground |"), std::string::npos) << md;
  EXPECT_NE(md.find("| descending-p45-a50 | ground | 2 |"), std::string::npos) << md;  // the paired table
  EXPECT_NE(j.find("\"auto_rmse_shared_m\""), std::string::npos);
}

}  // namespace
}  // namespace flyloc::eval
