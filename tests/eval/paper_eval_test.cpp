// The wind rows of `eval paper` (paper sec. 7.2).
#include "flyloc/eval/paper_eval.hpp"

#include <gtest/gtest.h>

namespace flyloc::eval {
namespace {

PaperEvalOptions small(double wind, double gust) {
  PaperEvalOptions o;
  o.trials = 20;
  o.directions_deg = {0, 45};
  o.stationary_depths_m = {};
  o.wind_mps = wind;
  o.gust_sigma_mps = gust;
  return o;
}

// Steady wind only: the correction b + w t is exact, so the corrected baselines are the true
// positions and every estimate equals the GPS one; uncorrected, the baselines are short by
// w t (7.8 m at the last image for 1 m/s), which no estimator can undo.
TEST(eval_wind, SteadyWindCorrectionIsExact) {
  const auto r = run_paper_eval(small(1.0, 0.0));
  ASSERT_EQ(r.directions.size(), 2u);
  for (const auto& d : r.directions) {
    ASSERT_EQ(d.wind.size(), 3u);
    const auto &raw = d.wind[0], &fixed = d.wind[1], &gps = d.wind[2];
    EXPECT_EQ(fixed.returned, gps.returned);
    EXPECT_NEAR(fixed.pos_err_median, gps.pos_err_median, 1e-9) << d.direction_deg;
    EXPECT_NEAR(fixed.pos_err_p90, gps.pos_err_p90, 1e-9) << d.direction_deg;
    EXPECT_GT(raw.pos_err_median, 3 * gps.pos_err_median) << d.direction_deg;
  }
}

// Calm air: the three rows coincide (nothing to correct).
TEST(eval_wind, CalmAirRowsCoincide) {
  const auto r = run_paper_eval(small(0.0, 0.0));
  for (const auto& d : r.directions) {
    EXPECT_NEAR(d.wind[0].pos_err_median, d.wind[2].pos_err_median, 1e-9);
    EXPECT_NEAR(d.wind[1].pos_err_median, d.wind[2].pos_err_median, 1e-9);
  }
}

// Gusts are not in the correction: corrected is worse than GPS but much better than nothing.
TEST(eval_wind, GustsRemainAfterTheCorrection) {
  const auto r = run_paper_eval(small(1.0, 0.2));
  for (const auto& d : r.directions) {
    EXPECT_GT(d.wind[1].pos_err_median, d.wind[2].pos_err_median) << d.direction_deg;
    EXPECT_LT(d.wind[1].pos_err_median, d.wind[0].pos_err_median) << d.direction_deg;
  }
  const std::string md = to_markdown(r);
  EXPECT_NE(md.find("## Wind: 1.0 m/s tail wind"), std::string::npos);
  EXPECT_NE(to_json(r).find("\"wind_mps\": 1.0"), std::string::npos);
}

}  // namespace
}  // namespace flyloc::eval
