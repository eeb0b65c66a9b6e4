// The report of `flyloc eval cases` from a hand-made result: the plots, bars and tables are there,
// markup is escaped, and non-finite values do not leak into the SVG.
#include <gtest/gtest.h>

#include "flyloc/eval/case_eval.hpp"
#include "flyloc/report/html.hpp"
#include "report/report_test_util.hpp"

namespace flyloc::report {
namespace {

using test::count;

eval::CaseEvalResult hand_made() {
  eval::CaseEvalResult r;
  r.dir = "cases<&>";
  r.options.localize.method = Method::kMle;
  r.case_names = {"a", "b", "c", "d"};
  const struct {
    const char* pool;
    Status status;
    double err, nees;
  } spec[] = {{"parked", Status::kOk, 0.02, 1.0},
              {"parked", Status::kOk, 0.0, INFINITY},  // a zero error and a singular covariance
              {"walking", Status::kOk, 0.3, 20.0},
              {"walking", Status::kUnobservable, NAN, NAN}};
  for (int i = 0; i < 4; ++i) {
    eval::CaseRow row;
    row.case_name = r.case_names[i];
    row.target_id = 1;
    row.labels.pool = spec[i].pool;
    row.labels.is_static = i < 2;
    row.status = spec[i].status;
    row.message = "<msg>";
    row.true_range_m = 10.0 + 5 * i;
    row.range_error_rel = spec[i].err;
    row.position_error_m = 10 * spec[i].err;
    row.nees_3d = row.nees_h = spec[i].nees;
    row.covered95_3d = spec[i].nees <= eval::kChi2Dof3P95;
    row.covered95_h = spec[i].nees <= eval::kChi2Dof2P95;
    r.rows.push_back(row);
  }
  r.input_errors.push_back({"e", "e/truth.json", "frames[0].position_m", "e/truth.json: 'frames[0].position_m': is missing"});
  r.groups = eval::group_stats(r.rows);
  return r;
}

TEST(case_eval_report, HasThePlotsBarsAndTables) {
  const std::string html = case_eval_report_html(hand_made());
  EXPECT_EQ(count(html, "class='plot cases-range-error'"), 1u);
  EXPECT_EQ(count(html, "class='bars cases-coverage'"), 1u);
  EXPECT_EQ(count(html, "class='bars cases-status'"), 1u);
  EXPECT_EQ(count(html, "<table class='cases-groups'>"), 1u);
  EXPECT_EQ(count(html, "<table class='cases-rows'>"), 1u);
  EXPECT_EQ(count(html, "<table class='cases-errors'>"), 1u);
  // The three answers are points: parked covered (2 incl. the zero error, drawn at the floor)...
  EXPECT_NE(html.find("data-name='parked, 95 % covers'"), std::string::npos);
  EXPECT_NE(html.find("data-name='parked, 95 % misses'"), std::string::npos);  // the singular one
  EXPECT_NE(html.find("data-name='walking, 95 % misses'"), std::string::npos);
  EXPECT_EQ(html.find("data-name='walking, 95 % covers'"), std::string::npos);
  // Groups all, static, moving, pool: parked, pool: walking: one coverage row each.
  EXPECT_NE(html.find("pool: walking (1 answers)"), std::string::npos);
  EXPECT_NE(html.find("cases&lt;&amp;&gt;"), std::string::npos);
  EXPECT_EQ(html.find("<msg>"), std::string::npos);
  EXPECT_NE(html.find("&lt;msg&gt;"), std::string::npos);
  EXPECT_EQ(html.find("nan"), std::string::npos);
  EXPECT_NE(html.find("frames[0].position_m"), std::string::npos);
  EXPECT_EQ(html.find("Synthetic control"), std::string::npos);
}

TEST(case_eval_report, SaysWhenItIsTheSyntheticControl) {
  eval::CaseEvalResult r = hand_made();
  r.options.synthetic_control = eval::SyntheticControlOptions{.seed = 4};
  EXPECT_NE(case_eval_report_html(r).find("Synthetic control (seed 4)"), std::string::npos);
}

}  // namespace
}  // namespace flyloc::report
