// `flyloc eval cases` end to end on three real cases of the KITTI dev set, read in place through
// symlinks (the data's licence keeps it out of the repository), and on bad input. Asserts the
// table's rows and the JSON's structure, not accuracy: the estimators are still changing.
#include <gtest/gtest.h>

#include "e2e_util.hpp"
#include "support/require_installed.hpp"

#ifndef FLYLOC_KITTI_DEV_DIR
#error "FLYLOC_KITTI_DEV_DIR must name the KITTI dev cases (set by tests/CMakeLists.txt)"
#endif

namespace flyloc::e2e {
namespace {

// A moving car (10 frames, no ego manoeuvre), a parked car (20 frames, the camera turned and
// moved 7.4 m) and a walking pedestrian (40 frames).
const std::vector<std::string> kCases{"0011_Car000_f0001_n10", "0011_Car027_f0181_n20",
                                      "0011_Pedestrian045_f0001_n40"};

// Ends the test when the dev set is missing: a failure in CI (CI=true), a skip elsewhere.
#define REQUIRE_KITTI_DEV()                                                                           \
  do {                                                                                                \
    if (!fs::is_directory(FLYLOC_KITTI_DEV_DIR "/" + kCases[0])) {                                    \
      const std::string why = std::string("the KITTI dev cases are missing: ") + FLYLOC_KITTI_DEV_DIR; \
      if (::flyloc::testing::in_ci()) GTEST_FAIL() << why << "; CI=true, where no test may skip";     \
      GTEST_SKIP() << why;                                                                            \
    }                                                                                                 \
  } while (false)

// <sandbox>/cases/<name> -> the dev set's folder, for each case.
std::string link_cases(const Sandbox& box) {
  const std::string dir = box.folder("cases");
  for (const auto& c : kCases) fs::create_directory_symlink(fs::path(FLYLOC_KITTI_DEV_DIR) / c, fs::path(dir) / c);
  return dir;
}

const std::vector<std::string> kGroups{
    "all", "static", "moving", "static, camera moved >= 5 m", "pool: moving_pedestrian", "pool: moving_vehicle",
    "pool: static_vehicle", "window: 10 frames", "window: 20 frames", "window: 40 frames", "manoeuvre: yes",
    "manoeuvre: no"};
// The model-choice groups after them, present where they have cases: auto answers the parked car
// (0011_Car027) with a moving model and the moving car (0011_Car000) with the static one; mle
// answers everything with its constant-velocity model.
std::vector<std::string> with(std::vector<std::string> groups, std::initializer_list<const char*> more) {
  groups.insert(groups.end(), more.begin(), more.end());
  return groups;
}

TEST(EvalCases, ThreeRealCasesGiveTheGroupTable) {
  REQUIRE_KITTI_DEV();
  Sandbox box;
  const std::string dir = link_cases(box);
  const Outcome r = box.run({"eval", "cases", dir});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "3 cases, 3 targets; method auto")) << r;
  EXPECT_TRUE(contains(r.out, "0 input errors")) << r;
  EXPECT_TRUE(contains(r.out, "| group | cases | ok | unobservable | insufficient | failed |")) << r;
  // Rows in this order, each with its number of cases.
  std::size_t at = 0;
  const auto groups =
      with(kGroups, {"static, answered with a moving model", "moving, answered with the static model"});
  for (const auto& g : groups) {
    const int n = g == "all" ? 3 : g == "moving" || g == "manoeuvre: yes" ? 2 : 1;
    const std::string row = "| " + g + " | " + std::to_string(n) + " | ";
    const auto found = r.out.find(row, at);
    ASSERT_NE(found, std::string::npos) << row << "\n" << r;
    at = found;
  }
  EXPECT_TRUE(r.err.empty()) << r;  // no progress bar without a terminal
}

TEST(EvalCases, JsonAndReportWithPassedThroughOptions) {
  REQUIRE_KITTI_DEV();
  Sandbox box;
  const std::string dir = link_cases(box);
  const Outcome r = box.run({"eval", "cases", dir, "--json", "--method", "mle", "--pixel-sigma", "2", "--loss",
                             "huber", "--out", box.path("cases.json"), "--report", box.path("cases.html")});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(r.out.empty()) << r;
  const Json j = Json::parse(read_text(box.path("cases.json")));
  EXPECT_EQ(j.at("schema"), "flyloc.eval.cases/1");
  EXPECT_EQ(j.at("options").at("method"), "mle");
  EXPECT_EQ(j.at("options").at("pixel_sigma_px"), 2.0);
  EXPECT_EQ(j.at("options").at("loss"), "huber");
  const auto groups = with(kGroups, {"static, answered with a moving model"});
  ASSERT_EQ(j.at("groups").size(), groups.size());
  for (std::size_t i = 0; i < groups.size(); ++i) {
    const Json& g = j.at("groups")[i];
    EXPECT_EQ(g.at("name"), groups[i]);
    EXPECT_EQ(g.at("ok").get<int>() + g.at("unobservable").get<int>() + g.at("insufficient").get<int>() +
                  g.at("failed").get<int>(),
              g.at("cases").get<int>())
        << g;
    for (const char* key : {"answered", "range_error_rel_median", "range_error_rel_p90", "position_error_median_m",
                            "coverage95_3d", "coverage95_h", "nees_3d", "nees_h"}) {
      EXPECT_TRUE(g.contains(key)) << key;
    }
  }
  ASSERT_EQ(j.at("cases").size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const Json& c = j.at("cases")[i];
    EXPECT_EQ(c.at("case"), kCases[i]);
    EXPECT_EQ(c.at("id"), 1);
    EXPECT_EQ(c.at("method"), "mle");
    EXPECT_GT(c.at("true_range_m").get<double>(), 1.0) << c;
    const bool ok = c.at("status") == "ok";
    EXPECT_EQ(c.at("range_error_rel").is_number(), ok) << c;
    EXPECT_EQ(c.at("covered95_3d").is_boolean(), ok) << c;
  }
  EXPECT_EQ(j.at("cases")[1].at("static"), true);
  EXPECT_EQ(j.at("cases")[1].at("pool"), "static_vehicle");
  EXPECT_TRUE(j.at("input_errors").empty());
  const std::string html = read_text(box.path("cases.html"));
  EXPECT_TRUE(contains(html, "class='plot cases-range-error'"));
  EXPECT_TRUE(contains(html, "class='bars cases-coverage'"));
  EXPECT_TRUE(contains(html, "<table class='cases-rows'>"));
}

TEST(EvalCases, GlobAndLimitSelectCases) {
  REQUIRE_KITTI_DEV();
  Sandbox box;
  const std::string dir = link_cases(box);
  Outcome r = box.run({"eval", "cases", dir, "--cases", "*_Car*", "--method", "linear"});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "2 cases, 2 targets")) << r;
  r = box.run({"eval", "cases", dir, "--limit", "1", "--method", "linear", "--json"});
  ASSERT_EQ(r.code, 0) << r;
  const Json j = Json::parse(r.out);
  ASSERT_EQ(j.at("cases").size(), 1u);
  EXPECT_EQ(j.at("cases")[0].at("case"), kCases[0]);
}

TEST(EvalCases, MalformedTruthIsListedAsAnInputErrorOfItsCase) {
  REQUIRE_KITTI_DEV();
  Sandbox box;
  const std::string dir = link_cases(box);
  // A fourth case: the real files, but a truth.json without frames[2].position_m.
  const fs::path bad = fs::path(dir) / "0011_Car000_broken";
  fs::create_directory(bad);
  const fs::path src = fs::path(FLYLOC_KITTI_DEV_DIR) / kCases[0];
  for (const char* f : {"camera.yaml", "telemetry.csv", "detections.csv"}) fs::create_symlink(src / f, bad / f);
  Json truth = Json::parse(read_text(src / "truth.json"));
  truth.at("frames")[2].erase("position_m");
  write_text(bad / "truth.json", truth.dump(1));

  Outcome r = box.run({"eval", "cases", dir, "--method", "linear"});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "4 cases, 3 targets")) << r;
  EXPECT_TRUE(contains(r.out, "1 input error\n")) << r;
  EXPECT_TRUE(contains(r.out, "- 0011_Car000_broken: " + (bad / "truth.json").string() +
                                  ": 'frames[2].position_m': is missing"))
      << r;
  r = box.run({"eval", "cases", dir, "--method", "linear", "--json"});
  ASSERT_EQ(r.code, 0) << r;
  const Json j = Json::parse(r.out);
  ASSERT_EQ(j.at("input_errors").size(), 1u);
  EXPECT_EQ(j.at("input_errors")[0].at("case"), "0011_Car000_broken");
  EXPECT_EQ(j.at("input_errors")[0].at("file"), (bad / "truth.json").string());
  EXPECT_EQ(j.at("input_errors")[0].at("key"), "frames[2].position_m");
  EXPECT_EQ(j.at("cases").size(), 3u);
}

TEST(EvalCases, SyntheticControlSaysSoAndKeepsItsSeed) {
  REQUIRE_KITTI_DEV();
  Sandbox box;
  const std::string dir = link_cases(box);
  Outcome r = box.run({"eval", "cases", dir, "--synthetic-control"});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "3 cases, 3 targets")) << r;
  EXPECT_TRUE(contains(r.out, "\nSynthetic control (seed 1): ")) << r;
  r = box.run({"eval", "cases", dir, "--synthetic-control", "--seed", "7", "--json"});
  ASSERT_EQ(r.code, 0) << r;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j.at("options").at("synthetic_control").at("seed"), 7);
  ASSERT_EQ(j.at("cases").size(), 3u);
  for (const Json& c : j.at("cases")) EXPECT_TRUE(c.at("skipped_frames").is_number_integer()) << c;
  // The seed means nothing without the control.
  r = box.run({"eval", "cases", dir, "--seed", "7"});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "--synthetic-control")) << r;
}

TEST(EvalCases, HelpListsTheSelectionOutputAndEveryEstimationFlag) {
  Sandbox box;
  const Outcome r = box.run({"eval", "cases", "--help"});
  ASSERT_EQ(r.code, 0) << r;
  for (const char* flag : {"DIR", "--cases", "--limit", "--json", "--out", "--report", "--method", "--frames",
                           "--at-frame", "--pixel-sigma", "--loss", "--loss-scale", "--max-range-sigma", "--agl-m",
                           "--size-prior-m", "--ground-slope-deg", "--synthetic-control", "--seed"}) {
    EXPECT_TRUE(contains(r.out, flag)) << flag << "\n" << r;
  }
  const Outcome e = box.run({"eval", "--help"});
  EXPECT_TRUE(contains(e.out, "cases")) << e;
}

TEST(EvalCases, BadInputIsExit2AndWritesNothing) {
  Sandbox box;
  const std::string missing = box.path("no-cases-here");
  Outcome r = box.run({"eval", "cases", missing, "--out", box.path("out.md"), "--report", box.path("r.html")});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, missing)) << r;
  EXPECT_TRUE(contains(r.err, "does not exist")) << r;
  EXPECT_FALSE(fs::exists(box.path("out.md")));
  EXPECT_FALSE(fs::exists(box.path("r.html")));

  const std::string empty = box.folder("empty");
  r = box.run({"eval", "cases", empty});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "holds no case folders")) << r;

  r = box.run({"eval", "cases", empty, "--limit", "0"});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "--limit")) << r;

  r = box.run({"eval", "cases", empty, "--out", box.path("nodir/out.md")});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "--out")) << r;

  r = box.run({"eval", "cases", empty, "--method", "nope"});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "--method")) << r;
}

}  // namespace
}  // namespace flyloc::e2e
