// End-to-end tests of the flyloc CLI: the real binary, run through /bin/sh in a private
// temporary folder per test, on files written by `flyloc simulate` (seeded, so every run sees
// the same data). File formats: docs/formats.md.
#include <gtest/gtest.h>

#include <memory>

#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "e2e/e2e_util.hpp"
#include "support/require_installed.hpp"

namespace flyloc::e2e {
namespace {

const std::vector<std::string> kSimulatedFiles{"baselines.csv",  "camera.yaml", "detections.txt",
                                               "scenario.json", "telemetry.csv", "truth.csv"};

// ---------------------------------------------------------------------------------------------
// Helpers for `flyloc localize`

struct Localized {
  Outcome run;
  Json json;    ///< the whole result file (null unless the run exited 0)
  Json target;  ///< targets[0]
};

/// `flyloc localize` on the files of a simulate folder, writing `out_name` in the sandbox.
Localized localize(const Sandbox& sb, const std::string& sim, const std::string& method,
                   const std::vector<std::string>& extra = {},
                   const std::string& out_name = "result.json") {
  std::vector<std::string> args{"localize",     "--camera",     sim + "/camera.yaml",
                                "--telemetry",  sim + "/telemetry.csv",
                                "--detections", sim + "/detections.txt",
                                "--method",     method,
                                "--out",        sb.path(out_name),
                                "--quiet"};
  args.insert(args.end(), extra.begin(), extra.end());
  Localized l;
  l.run = sb.run(args);
  if (l.run.code == 0) {
    l.json = Json::parse(read_text(sb.path(out_name)));
    if (l.json.contains("targets") && !l.json["targets"].empty()) l.target = l.json["targets"][0];
  }
  return l;
}

/// The camera centre at `frame` from telemetry.csv.
Vec camera_at(const std::string& telemetry_csv, int frame) {
  const Table t = Table::read(telemetry_csv);
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (static_cast<int>(t.number(r, "frame")) == frame) {
      return {t.number(r, "x_m"), t.number(r, "y_m"), t.number(r, "z_m")};
    }
  }
  ADD_FAILURE() << "no telemetry at frame " << frame;
  return {NAN, NAN, NAN};
}

/// sqrt(trace) of position_cov_m2, after checking that it is a 3x3 symmetric positive-definite
/// matrix (Sylvester: positive leading minors); NaN if it is not.
double checked_sigma(const Json& target) {
  const Json& c = target.at("position_cov_m2");
  EXPECT_TRUE(c.is_array() && c.size() == 3) << c;
  if (!c.is_array() || c.size() != 3) return NAN;
  double a[3][3];
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(c[i].size(), 3u) << c;
    for (int j = 0; j < 3; ++j) a[i][j] = c.at(i).at(j).get<double>();
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(a[i][i], 0.0) << c;
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(a[i][j], a[j][i], 1e-12 * (std::abs(a[i][i]) + std::abs(a[j][j]))) << c;
    }
  }
  const double m2 = a[0][0] * a[1][1] - a[0][1] * a[1][0];
  const double m3 = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                    a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                    a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  EXPECT_GT(m2, 0.0) << c;
  EXPECT_GT(m3, 0.0) << c;
  return std::sqrt(a[0][0] + a[1][1] + a[2][2]);
}

/// Checks one "ok" target of a result against the simulated truth, and returns its position.
///
/// The error bound is 4 sqrt(trace(P)) for the method's own covariance P. Why that is safe for
/// a seeded test and still sharp: if the error e ~ N(0, P) with eigenvalues l_i of P, then
/// |e|^2 = sum l_i z_i^2 with z_i iid N(0,1), and sum l_i z_i^2 <= trace(P) max_i z_i^2, so
/// P(|e| > 4 sqrt(trace P)) <= P(max_i z_i^2 > 16) <= 3 P(chi2_1 > 16) = 3 * 6.3e-5 = 1.9e-4:
/// the bound holds with probability above 99.98 %, well beyond 99.9 %, for any shape of P.
/// (A broken estimate or an overconfident covariance is typically off by far more.)
/// Also, for a sanity check independent of P: error below 20 % of the range.
Vec expect_ok_near_truth(const Json& target, const std::string& method, int frame,
                         const std::string& sim) {
  EXPECT_EQ(target.at("id"), 1) << target;
  EXPECT_EQ(target.at("status"), "ok") << target;
  EXPECT_EQ(target.at("method"), method) << target;
  EXPECT_EQ(target.at("frame"), frame) << target;
  if (target.at("status") != "ok") return {NAN, NAN, NAN};
  const Vec p = vec(target.at("position_m"));
  const Vec truth = truth_position(sim + "/truth.csv", 1, frame);
  const double sigma = checked_sigma(target);
  const double err = distance(p, truth);
  EXPECT_LE(err, 4 * sigma) << method << ": error " << err << " m, sqrt(trace P) " << sigma << " m";

  const double range = target.at("range_m").get<double>();
  EXPECT_GT(range, 0.0);
  // range_m: from the camera centre at the reference frame.
  EXPECT_NEAR(range, distance(p, camera_at(sim + "/telemetry.csv", frame)), 1e-6 * range);
  EXPECT_LE(err, 0.2 * range) << method << ": error " << err << " m at range " << range << " m";
  EXPECT_EQ(target.at("velocity_mps").size(), 3u);
  return p;
}

std::vector<int> frames_used(const Json& target) { return target.at("frames_used").get<std::vector<int>>(); }

// ---------------------------------------------------------------------------------------------
// 1. Help

TEST(CliHelp, TopLevelListsEverySubcommand) {
  Sandbox sb;
  const Outcome r = sb.run({"--help"});
  ASSERT_EQ(r.code, 0) << r;
  for (const char* word : {"localize", "simulate", "eval", "demo", "--version"}) {
    EXPECT_TRUE(contains(r.out, word)) << word << "\n" << r;
  }
  const Outcome v = sb.run({"--version"});
  EXPECT_EQ(v.code, 0) << v;
  EXPECT_TRUE(contains(v.out, "flyloc 0.")) << v;
}

TEST(CliHelp, EverySubcommandDocumentsItsKeyFlags) {
  Sandbox sb;
  const std::vector<std::pair<std::vector<std::string>, std::vector<std::string>>> cases{
      {{"localize"},
       {"--camera", "--telemetry", "--baselines", "--direction", "--detections", "--out",
        "--method", "--frames", "--at-frame", "--target", "--pixel-sigma", "--origin", "--loss",
        "--video", "--images", "--detector", "--sync", "--detections-out", "--geojson", "--kml", "--csv"}},
      {{"render"}, {"--preset", "--scenario", "--out", "--video", "--format", "--no-clutter"}},
      {{"calibrate"}, {"camera", "ratio"}},
      {{"calibrate", "camera"}, {"--images", "--board", "--square-m", "--out"}},
      {{"calibrate", "ratio"}, {"--depth-m", "--offset-m", "--offset-px", "--out"}},
      {{"simulate"}, {"--preset", "--scenario", "--out", "--seed", "--pixel-sigma", "--dropout"}},
      {{"eval"}, {"paper", "families"}},
      {{"eval", "paper"}, {"--trials", "--seed", "--pixel-sigma", "--json", "--out"}},
      {{"demo"}, {"--out", "--seed", "--pixel-sigma", "--measurement-level"}},
  };
  for (const auto& [command, flags] : cases) {
    auto args = command;
    args.push_back("--help");
    const Outcome r = sb.run(args);
    EXPECT_EQ(r.code, 0) << join(args, ' ') << "\n" << r;
    for (const auto& flag : flags) {
      EXPECT_TRUE(contains(r.out, flag)) << join(args, ' ') << " does not mention " << flag << "\n" << r;
    }
  }
}

TEST(CliHelp, NoSubcommandOrUnknownOneIsAUsageError) {
  Sandbox sb;
  const Outcome none = sb.run({});
  EXPECT_EQ(none.code, 2) << none;
  const Outcome unknown = sb.run({"frobnicate"});
  EXPECT_EQ(unknown.code, 2) << unknown;
  EXPECT_FALSE(unknown.err.empty()) << unknown;
}

// ---------------------------------------------------------------------------------------------
// 2. simulate -> localize

TEST(Simulate, WritesTheSixFilesAndNothingElse) {
  Sandbox sb;
  const Outcome r = sb.run({"simulate", "--preset", "paper", "--out", sb.path("sim"), "--seed", "3"});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_EQ(entries(sb.path("sim")), kSimulatedFiles);  // no temporaries left behind
  EXPECT_TRUE(contains(r.out, "40 frames")) << r;
  EXPECT_TRUE(r.err.empty()) << r;

  EXPECT_EQ(read_lines(sb.path("sim/telemetry.csv")).size(), 41u);  // header + 40 frames
  EXPECT_EQ(read_lines(sb.path("sim/truth.csv")).size(), 41u);
  EXPECT_EQ(detected_frames(sb.path("sim/detections.txt"), 1).size(), 40u);
  const Json scenario = Json::parse(read_text(sb.path("sim/scenario.json")));
  EXPECT_EQ(scenario.at("seed"), 3);
  EXPECT_EQ(scenario.at("name"), "paper");
}

TEST(Simulate, FalseDetectionsAlsoListsTheFalseBoxes) {
  Sandbox sb;
  const Outcome r = sb.run({"simulate", "--preset", "false-detections", "--out", sb.path("fd"),
                            "--seed", "3"});
  ASSERT_EQ(r.code, 0) << r;
  std::vector<std::string> expected = kSimulatedFiles;
  expected.push_back("false_detections.csv");
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(entries(sb.path("fd")), expected);
  EXPECT_TRUE(contains(r.out, "false_detections.csv")) << r;
  // The same flight, target and seed as "paper": detections.txt differs exactly in the listed rows.
  const std::string paper = sb.simulate("paper", 3);
  ASSERT_FALSE(HasFailure());
  const auto listed = read_lines(sb.path("fd/false_detections.csv"));
  ASSERT_FALSE(listed.empty());
  EXPECT_EQ(listed[0], "frame,id");
  const auto fd = read_lines(sb.path("fd/detections.txt"));
  const auto plain = read_lines(paper + "/detections.txt");
  ASSERT_EQ(fd.size(), plain.size());
  std::vector<std::string> differ{"frame,id"};
  for (std::size_t i = 0; i < fd.size(); ++i) {
    if (fd[i] != plain[i]) differ.push_back(join({split(fd[i])[0], split(fd[i])[1]}));
  }
  EXPECT_EQ(differ, listed);
  EXPECT_EQ(read_text(sb.path("fd/truth.csv")), read_text(paper + "/truth.csv"));
}

class LocalizeEveryFrameMethod : public ::testing::TestWithParam<std::string> {};

TEST_P(LocalizeEveryFrameMethod, PaperPresetIsLocalizedNearTruth) {
  const std::string method = GetParam();
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 3);
  ASSERT_FALSE(HasFailure());
  const auto frames = detected_frames(sim + "/detections.txt", 1);
  ASSERT_GE(frames.size(), 4u);

  const Localized l = localize(sb, sim, method);
  ASSERT_EQ(l.run.code, 0) << l.run;
  EXPECT_TRUE(l.run.out.empty()) << l.run;  // --quiet
  EXPECT_TRUE(l.run.err.empty()) << l.run;
  EXPECT_EQ(l.json.at("schema"), "flyloc.localization/1");
  ASSERT_EQ(l.json.at("targets").size(), 1u) << l.json;
  EXPECT_FALSE(l.json.contains("origin"));  // simulate was given no --origin
  expect_ok_near_truth(l.target, method, frames.back(), sim);

  if (method == "paper") {  // the first two and the last two detected frames
    const std::vector<int> expected{frames[0], frames[1], frames[frames.size() - 2], frames.back()};
    EXPECT_EQ(frames_used(l.target), expected);
  } else {
    EXPECT_EQ(frames_used(l.target), frames);
  }
  EXPECT_EQ(l.target.at("detections"), static_cast<int>(frames.size()));
}

INSTANTIATE_TEST_SUITE_P(Methods, LocalizeEveryFrameMethod, ::testing::Values("paper", "linear", "mle"),
                         [](const auto& p) { return p.param; });

TEST(Localize, StereoOnAStationaryTarget) {
  Sandbox sb;
  const std::string sim = sb.simulate("stationary", 3);
  ASSERT_FALSE(HasFailure());
  const auto frames = detected_frames(sim + "/detections.txt", 1);
  ASSERT_GE(frames.size(), 2u);
  const Localized l = localize(sb, sim, "stereo");
  ASSERT_EQ(l.run.code, 0) << l.run;
  expect_ok_near_truth(l.target, "stereo", frames.back(), sim);
  EXPECT_EQ(frames_used(l.target), (std::vector<int>{frames.front(), frames.back()}));
}

TEST(Localize, ParallelOnATargetMovingAlongTheFlightLine) {
  Sandbox sb;
  const std::string sim = sb.simulate("paper-0", 3);
  ASSERT_FALSE(HasFailure());
  const auto frames = detected_frames(sim + "/detections.txt", 1);
  ASSERT_GE(frames.size(), 3u);
  const Localized l = localize(sb, sim, "parallel");
  ASSERT_EQ(l.run.code, 0) << l.run;
  expect_ok_near_truth(l.target, "parallel", frames.back(), sim);
  const auto used = frames_used(l.target);
  ASSERT_EQ(used.size(), 3u);
  EXPECT_EQ(used.front(), frames.front());
  EXPECT_EQ(used.back(), frames.back());
  const int middle = frames[(frames.size() - 1) / 2];  // "first, middle, last"
  EXPECT_LE(std::abs(used[1] - middle), 1);
}

TEST(Localize, PaperWithExplicitFrames) {
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 3);
  ASSERT_FALSE(HasFailure());
  const Localized l = localize(sb, sim, "paper", {"--frames", "1,2,18,19"});
  ASSERT_EQ(l.run.code, 0) << l.run;
  expect_ok_near_truth(l.target, "paper", 19, sim);  // reported at the last frame used
  EXPECT_EQ(frames_used(l.target), (std::vector<int>{1, 2, 18, 19}));
}

TEST(Localize, MleReportedAtARequestedFrame) {
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 3);
  ASSERT_FALSE(HasFailure());
  const Localized l = localize(sb, sim, "mle", {"--at-frame", "21"});
  ASSERT_EQ(l.run.code, 0) << l.run;
  expect_ok_near_truth(l.target, "mle", 21, sim);
  EXPECT_EQ(frames_used(l.target).size(), 40u);  // all frames still used
  const Table truth = Table::read(sim + "/truth.csv");
  EXPECT_NEAR(l.target.at("time_s").get<double>(), truth.number(20, "time_s"), 1e-12);  // frame 21
}

// The library names its fields (target, at_frame); the CLI names the flag that set them.
TEST(Localize, ErrorsAboutAnOptionNameItsFlag) {
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 3);
  ASSERT_FALSE(HasFailure());
  for (const auto& [extra, said] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--target", "7"}, "--target: no detections of target 7"},
           {{"--target", "7", "--stream"}, "--target: no detections of target 7"},
           {{"--at-frame", "99"}, "--at-frame: frame 99 has no telemetry row"}}) {
    const Localized l = localize(sb, sim, "mle", extra);
    EXPECT_EQ(l.run.code, 2) << l.run;
    EXPECT_TRUE(contains(l.run.err, said)) << l.run;
    EXPECT_FALSE(contains(l.run.err, "'target'") || contains(l.run.err, "'at_frame'")) << l.run;
  }
}

TEST(Localize, WithoutOutWritesTheSameJsonToStdout) {
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 3);
  ASSERT_FALSE(HasFailure());
  const Localized file = localize(sb, sim, "auto");
  ASSERT_EQ(file.run.code, 0) << file.run;
  const Outcome r = sb.run({"localize", "--camera", sim + "/camera.yaml", "--telemetry",
                        sim + "/telemetry.csv", "--detections", sim + "/detections.txt"});
  ASSERT_EQ(r.code, 0) << r;
  // Default method auto; no time stamps in the result, so the bytes are the same.
  EXPECT_EQ(r.out, read_text(sb.path("result.json")));
}

TEST(Localize, WithOutAndNoQuietPrintsATable) {
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 3);
  ASSERT_FALSE(HasFailure());
  const Outcome r = sb.run({"localize", "--camera", sim + "/camera.yaml", "--telemetry",
                        sim + "/telemetry.csv", "--detections", sim + "/detections.txt",
                        "--method", "linear", "--out", sb.path("r.json")});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "status")) << r;
  EXPECT_TRUE(contains(r.out, "linear")) << r;
  EXPECT_TRUE(contains(r.out, " ok ")) << r;
  EXPECT_TRUE(fs::exists(sb.path("r.json")));
}

// ---------------------------------------------------------------------------------------------
// 3. Baselines instead of telemetry

// A stabilised (level) flight, made by editing the preset's scenario.json: the paper's three
// columns, no roll_deg. Baselines also put the first camera at (0,0,0) while simulate starts it at
// (0,0,1.5): every camera centre is shifted by the same vector, and bearings are invariant to
// that, so the estimate shifts by exactly (0,0,-1.5); we compare x, y directly and z + 1.5.
TEST(Baselines, AgreeWithTelemetryOnAStabilisedLevelFlight) {
  Sandbox sb;
  const std::string paper = sb.simulate("paper", 3, "paper");
  ASSERT_FALSE(HasFailure());
  // The preset itself rolls (see the next test).
  const Table tel = Table::read(paper + "/telemetry.csv");
  EXPECT_GT(std::abs(tel.number(0, "roll_deg")), 1.0);
  EXPECT_EQ(tel.number(0, "z_m"), 1.5);

  Json scenario = Json::parse(read_text(paper + "/scenario.json"));
  scenario["flight"]["stabilised"] = true;
  write_text(sb.path("stabilised.json"), scenario.dump(2));
  const Outcome sim_run = sb.run({"simulate", "--scenario", sb.path("stabilised.json"), "--out",
                              sb.path("sim"), "--quiet"});
  ASSERT_EQ(sim_run.code, 0) << sim_run;
  const std::string sim = sb.path("sim");
  EXPECT_EQ(Table::read(sim + "/telemetry.csv").number(0, "roll_deg"), 0.0);
  EXPECT_EQ(read_lines(sim + "/baselines.csv").front(), "frame,time_s,baseline_m");

  for (const std::string method : {"mle", "paper", "linear"}) {
    SCOPED_TRACE(method);
    const Localized t = localize(sb, sim, method, {}, "telemetry.json");
    ASSERT_EQ(t.run.code, 0) << t.run;
    const Outcome r = sb.run({"localize", "--camera", sim + "/camera.yaml", "--baselines",
                          sim + "/baselines.csv", "--direction", "left", "--detections",
                          sim + "/detections.txt", "--method", method, "--out", sb.path("baselines.json"),
                          "--quiet"});
    ASSERT_EQ(r.code, 0) << r;
    const Json b = Json::parse(read_text(sb.path("baselines.json"))).at("targets").at(0);
    ASSERT_EQ(b.at("status"), "ok") << b;
    const Vec pt = expect_ok_near_truth(t.target, method, detected_frames(sim + "/detections.txt", 1).back(), sim);
    const Vec pb = vec(b.at("position_m"));
    EXPECT_NEAR(pb[0], pt[0], 1e-6);
    EXPECT_NEAR(pb[1], pt[1], 1e-6);
    EXPECT_NEAR(pb[2] + 1.5, pt[2], 1e-6);
    EXPECT_NEAR(b.at("range_m").get<double>(), t.target.at("range_m").get<double>(), 1e-6);
    EXPECT_EQ(b.at("frames_used"), t.target.at("frames_used"));
  }
}

// With the camera rolling, simulate's baselines.csv carries the roll (optional roll_deg, as the
// baseline calibration measures it), so baselines and telemetry give the same estimate there too.
TEST(Baselines, CarryTheRollOfTheRollingPaperPreset) {
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 3);
  ASSERT_FALSE(HasFailure());
  const Table b = Table::read(sim + "/baselines.csv");
  EXPECT_NEAR(b.number(0, "roll_deg"), Table::read(sim + "/telemetry.csv").number(0, "roll_deg"), 1e-9);
  const Localized t = localize(sb, sim, "mle", {}, "telemetry.json");
  ASSERT_EQ(t.run.code, 0) << t.run;
  const Outcome r = sb.run({"localize", "--camera", sim + "/camera.yaml", "--baselines",
                        sim + "/baselines.csv", "--direction", "left", "--detections",
                        sim + "/detections.txt", "--method", "mle", "--out", sb.path("r.json"), "--quiet"});
  ASSERT_EQ(r.code, 0) << r;
  const Json bt = Json::parse(read_text(sb.path("r.json"))).at("targets").at(0);
  ASSERT_EQ(bt.at("status"), "ok") << bt;
  const Vec pt = vec(t.target.at("position_m")), pb = vec(bt.at("position_m"));
  EXPECT_NEAR(pb[0], pt[0], 1e-6);
  EXPECT_NEAR(pb[1], pt[1], 1e-6);
  EXPECT_NEAR(pb[2] + 1.5, pt[2], 1e-6);  // baselines put the camera 1.5 m lower
}

// ---------------------------------------------------------------------------------------------
// 4. Degenerate input

TEST(Degenerate, ConstantSpeedFlightIsUnobservable) {
  Sandbox sb;
  const std::string sim = sb.simulate("constant-speed", 3);
  ASSERT_FALSE(HasFailure());
  const Localized l = localize(sb, sim, "mle");
  ASSERT_EQ(l.run.code, 0) << l.run;  // a valid answer, not an error
  const Json& t = l.target;
  EXPECT_EQ(t.at("status"), "unobservable") << t;
  EXPECT_TRUE(contains(t.at("message").get<std::string>(), "constant velocity")) << t;
  for (const char* key : {"position_m", "velocity_mps", "position_cov_m2", "range_m", "state_cov"}) {
    EXPECT_TRUE(t.at(key).is_null()) << key << ": " << t;
  }
  EXPECT_FALSE(t.contains("lat_deg"));
  EXPECT_EQ(t.at("frame"), 40);
  EXPECT_EQ(t.at("method"), "mle");
  EXPECT_FALSE(t.at("frames_used").empty());
}

TEST(Degenerate, ThreeDetectionsAreInsufficient) {
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 3);
  ASSERT_FALSE(HasFailure());
  auto rows = read_lines(sim + "/detections.txt");
  ASSERT_GE(rows.size(), 3u);
  rows.resize(3);
  write_lines(sim + "/detections.txt", rows);
  for (const std::string method : {"mle", "linear", "paper"}) {
    const Localized l = localize(sb, sim, method);
    ASSERT_EQ(l.run.code, 0) << l.run;
    EXPECT_EQ(l.target.at("status"), "insufficient") << l.target;
    EXPECT_TRUE(l.target.at("position_m").is_null()) << l.target;
    EXPECT_EQ(l.target.at("detections"), 3);
  }
}

// ---------------------------------------------------------------------------------------------
// 5. eval paper

TEST(EvalPaper, MarkdownHasEveryDirectionAndStationaryRow) {
  Sandbox sb;
  const Outcome r = sb.run({"eval", "paper", "--trials", "5", "--seed", "1"});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "5 trials")) << r;
  for (const char* dir : {"0", "30", "45", "60", "90"}) {
    for (const char* method : {"paper", "linear", "mle"}) {
      const std::string row = std::string("| ") + dir + "° | " + method + " |";
      EXPECT_TRUE(contains(r.out, row)) << row << "\n" << r;
    }
  }
  for (const char* depth : {"| 2.75 |", "| 5.50 |", "| 7.25 |", "| 9.00 |"}) {
    EXPECT_TRUE(contains(r.out, depth)) << depth << "\n" << r;
  }
  // Seeded: the same again.
  EXPECT_EQ(sb.run({"eval", "paper", "--trials", "5", "--seed", "1"}).out, r.out);
}

TEST(EvalPaper, JsonHasTheSchemaFiveDirectionsAndThreeMethodsEach) {
  Sandbox sb;
  const Outcome r = sb.run({"eval", "paper", "--trials", "5", "--seed", "1", "--json"});
  ASSERT_EQ(r.code, 0) << r;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j.at("schema"), "flyloc.eval.paper/1");
  EXPECT_EQ(j.at("options").at("trials"), 5);
  EXPECT_EQ(j.at("options").at("seed"), 1);
  const Json& dirs = j.at("directions");
  ASSERT_EQ(dirs.size(), 5u);
  const std::vector<double> expected_dirs{0, 30, 45, 60, 90};
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    EXPECT_EQ(dirs[i].at("direction_deg").get<double>(), expected_dirs[i]);
    std::vector<std::string> methods;
    for (const auto& m : dirs[i].at("methods")) {
      methods.push_back(m.at("method").get<std::string>());
      EXPECT_EQ(m.at("trials"), 5);
      EXPECT_LE(m.at("returned").get<int>(), 5);
    }
    EXPECT_EQ(methods, (std::vector<std::string>{"paper", "linear", "mle"}));
  }
  std::vector<double> depths;
  for (const auto& row : j.at("stationary")) depths.push_back(row.at("depth_m").get<double>());
  EXPECT_EQ(depths, (std::vector<double>{2.75, 5.5, 7.25, 9.0}));

  // --out writes the same text to a file, atomically (nothing else in the folder).
  const std::string dir = sb.folder("out");
  const Outcome f = sb.run({"eval", "paper", "--trials", "5", "--seed", "1", "--json", "--out", dir + "/e.json"});
  ASSERT_EQ(f.code, 0) << f;
  EXPECT_TRUE(f.out.empty()) << f;
  EXPECT_EQ(read_text(dir + "/e.json"), r.out);
  EXPECT_EQ(entries(dir), std::vector<std::string>{"e.json"});
}

TEST(EvalPaper, InvalidOptionsAreRejected) {
  Sandbox sb;
  const Outcome r = sb.run({"eval", "paper", "--trials", "0"});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "trials")) << r;
}

// ---------------------------------------------------------------------------------------------
// 6. demo

// Rows are "method status frame ..." in the order printed.
std::vector<std::pair<std::string, std::string>> demo_rows(const std::string& out) {
  std::vector<std::pair<std::string, std::string>> rows;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::string method, status;
    words >> method >> status;
    if (method == "paper" || method == "linear" || method == "mle") rows.emplace_back(method, status);
  }
  return rows;
}

TEST(Demo, RendersDetectsTracksAndLocalizesThenShowsTheConstantSpeedFlight) {
  Sandbox sb;
  const std::string out = sb.path("demo");
  const Outcome r = sb.run({"demo", "--out", out});
  ASSERT_EQ(r.code, 0) << r;
  const auto rows = demo_rows(r.out);
  ASSERT_EQ(rows.size(), 4u) << r;
  EXPECT_EQ(rows[0], (std::pair<std::string, std::string>{"paper", "ok"})) << r;
  EXPECT_EQ(rows[1], (std::pair<std::string, std::string>{"mle", "ok"})) << r;
  EXPECT_EQ(rows[2].second, "unobservable") << r;
  EXPECT_EQ(rows[3].second, "unobservable") << r;
  EXPECT_TRUE(contains(r.out, "constant speed")) << r;
  EXPECT_TRUE(contains(r.out, "recall")) << r;

  for (const char* name : {"camera.yaml", "telemetry.csv", "detections.txt", "true_boxes.txt", "truth.csv",
                           "result.json", "topdown.svg", "frames/frame_000001.jpg", "annotated/frame_000040.jpg"}) {
    EXPECT_TRUE(fs::exists(out + "/" + name)) << name;
  }
  const Json result = Json::parse(read_text(out + "/result.json"));
  EXPECT_EQ(result.at("schema"), "flyloc.localization/1");
  EXPECT_EQ(result.at("targets").at(0).at("method"), "mle");
  EXPECT_EQ(result.at("targets").at(0).at("status"), "ok");
  // The tracked detections it wrote are valid localize input, and the frames are valid --images.
  const Localized l = localize(sb, out, "mle");
  ASSERT_EQ(l.run.code, 0) << l.run;
  const Outcome img = sb.run({"localize", "--camera", out + "/camera.yaml", "--telemetry", out + "/telemetry.csv",
                              "--images", out + "/frames/*.jpg", "--target", "auto", "--out", sb.path("img.json"),
                              "--quiet"});
  ASSERT_EQ(img.code, 0) << img;
  const Json ji = Json::parse(read_text(sb.path("img.json")));
  ASSERT_EQ(ji.at("targets").size(), 1u);
  EXPECT_EQ(ji.at("targets").at(0).at("status"), "ok");
}

TEST(Demo, MeasurementLevelPrintsEveryAllFramesMethod) {
  Sandbox sb;
  const Outcome r = sb.run({"demo", "--measurement-level", "--out", ""});
  ASSERT_EQ(r.code, 0) << r;
  const auto rows = demo_rows(r.out);
  ASSERT_EQ(rows.size(), 5u) << r;
  EXPECT_EQ(rows[0], (std::pair<std::string, std::string>{"paper", "ok"})) << r;
  EXPECT_EQ(rows[1], (std::pair<std::string, std::string>{"linear", "ok"})) << r;
  EXPECT_EQ(rows[2], (std::pair<std::string, std::string>{"mle", "ok"})) << r;
}

TEST(Demo, AnOutFolderThatCannotBeCreatedIsABadInputError) {
  Sandbox sb;
  write_text(sb.path("file"), "not a folder\n");
  const Outcome r = sb.run({"demo", "--out", sb.path("file") + "/sub"});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, sb.path("file") + "/sub")) << r;
}

// ---------------------------------------------------------------------------------------------
// 7. Bad input: exit code 2, a message naming the culprit, and no output file

struct BadInputCase {
  std::string name;
  /// Edits the simulated files in `sim` (or adds arguments) to make the input bad.
  std::function<void(const std::string& sim, std::vector<std::string>& args)> spoil;
  /// Every one of these must appear in stderr ("{sim}" is replaced by the simulate folder).
  std::vector<std::string> expected;
};

std::string replace_sim(std::string s, const std::string& sim) {
  const std::string key = "{sim}";
  if (const auto at = s.find(key); at != std::string::npos) s.replace(at, key.size(), sim);
  return s;
}

/// Sets `args[flag]` (the value after it) to `value`.
void set_arg(std::vector<std::string>& args, const std::string& flag, const std::string& value) {
  const auto it = std::find(args.begin(), args.end(), flag);
  ASSERT_NE(it, args.end()) << flag;
  *(it + 1) = value;
}

/// Rewrites one column out of a CSV file (header and rows).
void drop_column(const std::string& csv, const std::string& column) {
  auto lines = read_lines(csv);
  const auto header = split(lines.at(0));
  const auto at = static_cast<std::size_t>(std::find(header.begin(), header.end(), column) - header.begin());
  ASSERT_LT(at, header.size()) << column;
  for (auto& line : lines) {
    auto fields = split(line);
    fields.erase(fields.begin() + static_cast<std::ptrdiff_t>(at));
    line = join(fields);
  }
  write_lines(csv, lines);
}

/// Sets a CSV cell (1-based file line, column by header name).
void set_cell(const std::string& csv, std::size_t line, const std::string& column, const std::string& value) {
  auto lines = read_lines(csv);
  const auto header = split(lines.at(0));
  const auto at = static_cast<std::size_t>(std::find(header.begin(), header.end(), column) - header.begin());
  ASSERT_LT(at, header.size()) << column;
  auto fields = split(lines.at(line - 1));
  fields.at(at) = value;
  lines[line - 1] = join(fields);
  write_lines(csv, lines);
}

void set_line(const std::string& file, std::size_t line, const std::string& text) {
  auto lines = read_lines(file);
  lines.at(line - 1) = text;
  write_lines(file, lines);
}

const std::vector<BadInputCase>& bad_input_cases() {
  static const std::vector<BadInputCase> cases{
      {"MalformedDetectionsRow",
       [](const std::string& sim, auto&) { set_line(sim + "/detections.txt", 5, "1,1,abc,10,20,30,1"); },
       {"{sim}/detections.txt:5:", "'bb_left'", "abc"}},
      {"TelemetryWithoutTimeColumn",
       [](const std::string& sim, auto&) { drop_column(sim + "/telemetry.csv", "time_s"); },
       {"{sim}/telemetry.csv:1:", "'time_s'", "missing column"}},
      {"NanInTelemetry",
       [](const std::string& sim, auto&) { set_cell(sim + "/telemetry.csv", 7, "x_m", "nan"); },
       {"{sim}/telemetry.csv:7:", "'x_m'", "finite"}},
      {"UnknownMethod", [](const std::string&, auto& args) { set_arg(args, "--method", "foo"); },
       {"--method", "'foo'"}},
      {"DetectionInAFrameWithoutTelemetry",
       [](const std::string& sim, auto&) {
         auto rows = read_lines(sim + "/detections.txt");
         auto fields = split(rows.at(6));
         fields[0] = "99";
         rows[6] = join(fields);
         write_lines(sim + "/detections.txt", rows);
       },
       {"{sim}/detections.txt:7:", "'frame'", "99"}},
      {"EmptyDetections", [](const std::string& sim, auto&) { write_text(sim + "/detections.txt", ""); },
       {"{sim}/detections.txt", "empty"}},
      {"EmptyTelemetry", [](const std::string& sim, auto&) { write_text(sim + "/telemetry.csv", ""); },
       {"{sim}/telemetry.csv", "empty"}},
      {"MissingCameraFile", [](const std::string& sim, auto&) { fs::remove(sim + "/camera.yaml"); },
       {"{sim}/camera.yaml"}},
      {"MalformedFrameList",
       [](const std::string&, auto& args) {
         args.push_back("--frames");
         args.push_back("1,x");
       },
       {"--frames", "1,x"}},
      {"BadDirectionWithBaselines",
       [](const std::string& sim, auto& args) {
         const auto it = std::find(args.begin(), args.end(), "--telemetry");
         *it = "--baselines";
         *(it + 1) = sim + "/baselines.csv";
         args.push_back("--direction");
         args.push_back("up");
       },
       {"--direction"}},
      {"BothTelemetryAndBaselines",
       [](const std::string& sim, auto& args) {
         args.push_back("--baselines");
         args.push_back(sim + "/baselines.csv");
       },
       {"--baselines", "--telemetry"}},
      {"NoPoseSource",
       [](const std::string&, auto& args) {
         const auto it = std::find(args.begin(), args.end(), "--telemetry");
         args.erase(it, it + 2);
       },
       {"--telemetry"}},
      {"MissingRequiredFlag",
       [](const std::string&, auto& args) {
         const auto it = std::find(args.begin(), args.end(), "--camera");
         args.erase(it, it + 2);
       },
       {"--camera"}},
  };
  return cases;
}

class BadInput : public ::testing::TestWithParam<BadInputCase> {};

TEST_P(BadInput, ExitsWithTwoNamesTheCulpritAndWritesNothing) {
  const BadInputCase& c = GetParam();
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 3);
  ASSERT_FALSE(HasFailure());
  const std::string out_dir = sb.folder("out");
  const std::string out = out_dir + "/result.json";
  std::vector<std::string> args{"localize",     "--camera",     sim + "/camera.yaml",
                                "--telemetry",  sim + "/telemetry.csv",
                                "--detections", sim + "/detections.txt",
                                "--method",     "mle",
                                "--out",        out};
  c.spoil(sim, args);
  ASSERT_FALSE(HasFailure());

  const Outcome r = sb.run(args);
  EXPECT_EQ(r.code, 2) << r;
  for (const auto& e : c.expected) {
    EXPECT_TRUE(contains(r.err, replace_sim(e, sim))) << "stderr lacks " << replace_sim(e, sim) << "\n" << r;
  }
  EXPECT_TRUE(r.out.empty()) << r;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(entries(out_dir).empty()) << join(entries(out_dir));  // no temporaries either
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInput, ::testing::ValuesIn(bad_input_cases()),
                         [](const auto& p) { return p.param.name; });

TEST(BadInputKeepsOldOutput, AFailedRunLeavesAnExistingResultUntouched) {
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 3);
  ASSERT_FALSE(HasFailure());
  const Localized good = localize(sb, sim, "mle");
  ASSERT_EQ(good.run.code, 0) << good.run;
  const std::string before = read_text(sb.path("result.json"));
  set_line(sim + "/detections.txt", 3, "3,1,1,2,3");  // too few fields
  const Localized bad = localize(sb, sim, "mle");
  EXPECT_EQ(bad.run.code, 2) << bad.run;
  EXPECT_TRUE(contains(bad.run.err, sim + "/detections.txt:3:")) << bad.run;
  EXPECT_EQ(read_text(sb.path("result.json")), before);
}

TEST(SimulateBadInput, UnknownPresetWritesNoFolder) {
  Sandbox sb;
  const Outcome r = sb.run({"simulate", "--preset", "no-such-preset", "--out", sb.path("sim")});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "--preset")) << r;
  EXPECT_TRUE(contains(r.err, "no-such-preset")) << r;
  EXPECT_FALSE(fs::exists(sb.path("sim")));
}

TEST(SimulateBadInput, NewScenarioKeysOutOfRangeNameTheFileAndKey) {
  Sandbox sb;
  const std::vector<std::pair<std::string, std::string>> cases{
      {R"({"measurement": {"false_detection_probability": 1.5}})",
       "'measurement.false_detection_probability'"},
      {R"({"preset": "descending", "flight": {"climb_rate_mps": -7}})", "'flight.climb_rate_mps'"},
      {R"({"flight": {"direction": "up"}})", "'flight.direction'"}};
  for (const auto& [text, key] : cases) {
    write_text(sb.path("bad.json"), text);
    const Outcome r =
        sb.run({"simulate", "--scenario", sb.path("bad.json"), "--out", sb.path("sim")});
    EXPECT_EQ(r.code, 2) << r;
    EXPECT_TRUE(contains(r.err, sb.path("bad.json"))) << r;
    EXPECT_TRUE(contains(r.err, key)) << key << "\n" << r;
    EXPECT_FALSE(fs::exists(sb.path("sim")));
  }
}

TEST(SimulateBadInput, AFileThatCannotBeWrittenLeavesNoPartialOutput) {
  Sandbox sb;
  const std::string dir = sb.folder("sim");
  fs::create_directories(dir + "/truth.csv");  // a folder where simulate wants to write a file
  const Outcome r = sb.run({"simulate", "--preset", "paper", "--seed", "3", "--out", dir, "--quiet"});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, dir + "/truth.csv")) << r;
  EXPECT_EQ(entries(dir), std::vector<std::string>{"truth.csv"});  // nothing else, no temporaries
}

// --target auto picks the longest of the tracks pixels give; detections have ids: exit 2, not "all".
TEST(LocalizeFlags, TargetAutoIsForPixels) {
  Sandbox sb;
  const std::string d = sb.simulate("paper", 1);
  const Outcome r = sb.run({"localize", "--camera", d + "/camera.yaml", "--telemetry", d + "/telemetry.csv",
                            "--detections", d + "/detections.txt", "--target", "auto", "--out", sb.path("r.json")});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "--target")) << r;
  EXPECT_TRUE(contains(r.err, "longest track")) << r;
  EXPECT_FALSE(fs::exists(sb.path("r.json")));
}

// ---------------------------------------------------------------------------------------------
// 8. Determinism

TEST(Determinism, SameSeedSameBytesOtherSeedOtherDetections) {
  Sandbox sb;
  const std::string a = sb.simulate("paper", 7, "a");
  const std::string b = sb.simulate("paper", 7, "b");
  const std::string c = sb.simulate("paper", 8, "c");
  ASSERT_FALSE(HasFailure());
  ASSERT_EQ(entries(a), kSimulatedFiles);
  for (const auto& name : kSimulatedFiles) {
    EXPECT_EQ(read_text(a + "/" + name), read_text(b + "/" + name)) << name;
  }
  EXPECT_NE(read_text(a + "/detections.txt"), read_text(c + "/detections.txt"));
  // Only the noise depends on the seed: the flight and the target's path do not.
  EXPECT_EQ(read_text(a + "/telemetry.csv"), read_text(c + "/telemetry.csv"));
  EXPECT_EQ(read_text(a + "/truth.csv"), read_text(c + "/truth.csv"));

  // And localize is deterministic too (no time stamps in the result): the same bytes but for the
  // folder of the inputs, which the result's assumptions list.
  const Localized r1 = localize(sb, a, "mle", {}, "r1.json");
  const Localized r2 = localize(sb, b, "mle", {}, "r2.json");
  ASSERT_EQ(r1.run.code, 0) << r1.run;
  ASSERT_EQ(r2.run.code, 0) << r2.run;
  std::string t1 = read_text(sb.path("r1.json")), t2 = read_text(sb.path("r2.json"));
  for (std::size_t at = 0; (at = t1.find(a + "/", at)) != std::string::npos;) t1.replace(at, a.size(), b);
  EXPECT_NE(t1, read_text(sb.path("r1.json")));  // the sources are listed
  EXPECT_EQ(t1, t2);
}

// Pixels in: bad input at the command line (a short rendered flight as the good input).
class PixelsBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    box_ = std::make_unique<Sandbox>();
    write_text(box_->path("short.json"),
               "{\"schema\": \"flyloc.scenario/1\", \"preset\": \"paper\", \"flight\": {\"num_frames\": 6}}\n");
    const Outcome r = box_->run({"render", "--scenario", box_->path("short.json"), "--out", box_->path("flight"),
                                 "--format", "jpg", "--quiet"});
    ASSERT_EQ(r.code, 0) << r;
  }
  Outcome localize_images(const std::vector<std::string>& extra) const {
    std::vector<std::string> args{"localize", "--images", box_->path("flight") + "/frames/*.jpg",
                                  "--out", box_->path("out.json"), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    return box_->run(args);
  }
  std::unique_ptr<Sandbox> box_;
};

TEST_F(PixelsBadInput, UnreadableVideo) {
  write_text(box_->path("broken.avi"), "not a video\n");
  const Outcome r = box_->run({"localize", "--video", box_->path("broken.avi"), "--camera",
                               box_->path("flight") + "/camera.yaml", "--telemetry",
                               box_->path("flight") + "/telemetry.csv", "--out", box_->path("out.json")});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "broken.avi")) << r;
  EXPECT_FALSE(fs::exists(box_->path("out.json")));
}

// A live source (a device or a stream URL) is read once: the report, which reads the video again
// for its frames, cannot take one; an unreachable device names itself.
TEST_F(PixelsBadInput, LiveVideoCannotBeReadTwiceAndAMissingDeviceNamesItself) {
  const std::vector<std::string> common{"--camera", box_->path("flight") + "/camera.yaml", "--telemetry",
                                        box_->path("flight") + "/telemetry.csv", "--out", box_->path("out.json")};
  std::vector<std::string> args{"localize", "--video", "file:///nonexistent/stream.avi", "--report",
                                box_->path("r.html")};
  args.insert(args.end(), common.begin(), common.end());
  Outcome r = box_->run(args);
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "--report")) << r;
  EXPECT_TRUE(contains(r.err, "read twice")) << r;
  args = {"localize", "--video", "/dev/video99"};
  args.insert(args.end(), common.begin(), common.end());
  r = box_->run(args);
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "/dev/video99")) << r;
  EXPECT_TRUE(contains(r.err, "cannot open the camera device")) << r;
  EXPECT_FALSE(fs::exists(box_->path("out.json")));
  EXPECT_FALSE(fs::exists(box_->path("r.html")));
}

TEST_F(PixelsBadInput, FramesWithoutTelemetryRows) {
  const std::string tele = read_text(box_->path("flight") + "/telemetry.csv");
  write_text(box_->path("tele3.csv"), tele.substr(0, tele.find('\n', tele.find("\n3,") + 1) + 1));  // frames 1-3
  const Outcome r = localize_images({"--camera", box_->path("flight") + "/camera.yaml", "--telemetry",
                                     box_->path("tele3.csv")});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "frame 4 has no telemetry row")) << r;
  EXPECT_FALSE(fs::exists(box_->path("out.json")));
}

TEST_F(PixelsBadInput, CameraFileOfAnotherSize) {
  write_text(box_->path("small.yaml"), "%YAML:1.0\n---\nimage_width: 640\nimage_height: 360\nR_px: 258.2\n");
  const Outcome r = localize_images({"--camera", box_->path("small.yaml"), "--telemetry",
                                     box_->path("flight") + "/telemetry.csv"});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "1280x720")) << r;
  EXPECT_TRUE(contains(r.err, "640x360")) << r;
  EXPECT_FALSE(fs::exists(box_->path("out.json")));
}

// Geodetic outputs through the binary: GeoJSON, KML and CSV beside the result JSON.
TEST(GeoOutputs, GeojsonKmlAndCsvWithAnOrigin) {
  Sandbox sb;
  const std::string sim = sb.path("sim");
  ASSERT_EQ(sb.run({"simulate", "--preset", "paper", "--out", sim, "--quiet"}).code, 0);
  const Outcome r = sb.run({"localize", "--camera", sim + "/camera.yaml", "--telemetry", sim + "/telemetry.csv",
                            "--detections", sim + "/detections.txt", "--origin", "47.3769,8.5417,500",
                            "--out", sb.path("r.json"), "--geojson", sb.path("r.geojson"), "--kml",
                            sb.path("r.kml"), "--csv", sb.path("r.csv"), "--quiet"});
  ASSERT_EQ(r.code, 0) << r;
  const Json g = Json::parse(read_text(sb.path("r.geojson")));
  EXPECT_EQ(g.at("type"), "FeatureCollection");
  EXPECT_GE(g.at("features").size(), 4u);  // point, ellipse, track, drone path
  EXPECT_TRUE(contains(read_text(sb.path("r.kml")), "<kml xmlns=\"http://www.opengis.net/kml/2.2\">"));
  EXPECT_TRUE(contains(read_text(sb.path("r.csv")), "id,status,method,frame"));
  // Without an origin GeoJSON is refused, before anything is written.
  const Outcome no = sb.run({"localize", "--camera", sim + "/camera.yaml", "--telemetry", sim + "/telemetry.csv",
                             "--detections", sim + "/detections.txt", "--out", sb.path("n.json"), "--geojson",
                             sb.path("n.geojson")});
  EXPECT_EQ(no.code, 2) << no;
  EXPECT_TRUE(contains(no.err, "--geojson")) << no;
  EXPECT_FALSE(fs::exists(sb.path("n.json")));
  EXPECT_FALSE(fs::exists(sb.path("n.geojson")));
}

// Calibration through the binary: OpenCV's sample chessboards and the paper's Table 1.
TEST(Calibrate, CameraOnOpenCvSamplesAndThePapersRatio) {
  Sandbox sb;
  const std::string data = "/usr/share/doc/opencv-doc/examples/data";
  FLYLOC_REQUIRE_INSTALLED(data + "/left01.jpg", "opencv-doc");
  const Outcome c = sb.run({"calibrate", "camera", "--images", data + "/left0*.jpg", data + "/left1*.jpg",
                            "--board", "9x6", "--square-m", "0.025", "--fix-aspect-ratio", "--out",
                            sb.path("cam.yaml")});
  ASSERT_EQ(c.code, 0) << c;
  // The file is a camera file localize reads.
  const std::string yaml = read_text(sb.path("cam.yaml"));
  EXPECT_TRUE(contains(yaml, "camera_matrix")) << yaml;
  EXPECT_TRUE(contains(yaml, "avg_reprojection_error")) << yaml;
  const Outcome bad = sb.run({"calibrate", "camera", "--images", data + "/left01.jpg", "--board", "9by6",
                              "--square-m", "0.025", "--out", sb.path("bad.yaml")});
  EXPECT_EQ(bad.code, 2) << bad;
  EXPECT_TRUE(contains(bad.err, "--board")) << bad;
  EXPECT_FALSE(fs::exists(sb.path("bad.yaml")));
  // Table 1: P = 57 cm, p = 320 px, Z = R P / p gives back R = 516.49.
  const Outcome r = sb.run({"calibrate", "ratio", "--depth-m", "0.9199978125", "--offset-m", "0.57",
                            "--offset-px", "320", "--image-width", "1280", "--image-height", "720", "--out",
                            sb.path("paper.yaml")});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "516.49")) << r;
  EXPECT_TRUE(contains(read_text(sb.path("paper.yaml")), "R_px")) << r;
}

}  // namespace
}  // namespace flyloc::e2e
