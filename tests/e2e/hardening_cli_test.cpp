// End-to-end hardening of the command line (issue 9, faults 4 and 5; docs/cli.md, "Rules every
// command follows"): a run that exits 2 leaves no output behind, not even a folder it created;
// every output path is checked before any work; a flag that cannot take effect in the combination
// given, or a value out of its range, is exit 2 with a message that names the flag.
#include <initializer_list>

#include "e2e_util.hpp"

namespace flyloc::e2e {
namespace {

using Args = std::vector<std::string>;
using Names = std::vector<std::string>;

/// Everything under `dir`, recursively (hidden temporaries included), as sorted relative paths.
Names tree(const fs::path& dir) {
  Names names;
  for (const auto& e : fs::recursive_directory_iterator(dir)) names.push_back(fs::relative(e.path(), dir).string());
  std::sort(names.begin(), names.end());
  return names;
}

/// Exit 2, nothing on stdout, and stderr names every one of `names` (a flag, a file).
void expect_refused(const Outcome& r, std::initializer_list<std::string> names, const std::string& what) {
  EXPECT_EQ(r.code, 2) << what << "\n" << r;
  EXPECT_TRUE(r.out.empty()) << what << "\n" << r;
  for (const auto& n : names) EXPECT_TRUE(contains(r.err, n)) << what << ": stderr lacks " << n << "\n" << r;
}

Args concat(Args a, const Args& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

/// A 6-frame scenario (the paper's flight, shortened): quick to render.
std::string short_scenario(const Sandbox& sb) {
  const std::string path = sb.path("short.json");
  write_text(path, "{\"schema\": \"flyloc.scenario/1\", \"preset\": \"paper\", \"flight\": {\"num_frames\": 6}}\n");
  return path;
}

/// `render` of the short scenario into `folder` (jpg frames, and a video); the good pixel input.
std::string render_short(const Sandbox& sb, const std::string& folder = "flight") {
  const Outcome r = sb.run({"render", "--scenario", short_scenario(sb), "--out", sb.path(folder), "--format", "jpg",
                            "--video", sb.path(folder) + "/flight.avi", "--quiet"});
  EXPECT_EQ(r.code, 0) << r;
  return sb.path(folder);
}

/// `localize` of a simulated folder by its per-frame telemetry, plus `extra`.
Args localize_args(const std::string& sim, const Args& extra) {
  return concat({"localize", "--camera", sim + "/camera.yaml", "--telemetry", sim + "/telemetry.csv",
                 "--detections", sim + "/detections.txt"},
                extra);
}

// ---------------------------------------------------------------------------------------------
// Fault 4: outputs are all or nothing.

// The first case: the detections were written before the result failed.
TEST(HalfWrittenOutputs, LocalizeImagesWithAnUnwritableOutLeavesNoDetectionsOut) {
  Sandbox sb;
  const std::string flight = render_short(sb);
  ASSERT_FALSE(HasFailure());
  const std::string out = sb.folder("out");
  const Outcome r = sb.run({"localize", "--camera", flight + "/camera.yaml", "--telemetry", flight + "/telemetry.csv",
                            "--images", flight + "/frames/*.jpg", "--detections-out", out + "/tracks.txt", "--out",
                            sb.path("nodir") + "/r.json"});
  expect_refused(r, {"--out", sb.path("nodir")}, "unwritable --out");
  EXPECT_EQ(tree(out), Names{});
  EXPECT_FALSE(fs::exists(sb.path("nodir")));
}

// The second case: the frames were written before the video failed.
TEST(HalfWrittenOutputs, RenderWithAVideoInAMissingFolderLeavesNoFrames) {
  Sandbox sb;
  const Outcome r = sb.run({"render", "--scenario", short_scenario(sb), "--video", sb.path("nodir") + "/v.avi",
                            "--out", sb.path("flight"), "--quiet"});
  expect_refused(r, {"--video", sb.path("nodir")}, "video in a missing folder");
  EXPECT_FALSE(fs::exists(sb.path("flight")));
  EXPECT_FALSE(fs::exists(sb.path("nodir")));
}

// A failure that no check can foresee (the last rename): the frames, the video and the folders
// the run created go again; what was there before stays.
TEST(HalfWrittenOutputs, RenderFailingAtTheLastFileRemovesItsFramesVideoAndFolders) {
  Sandbox sb;
  const std::string out = sb.folder("flight");
  fs::create_directories(out + "/truth.csv/inner");  // a folder where render wants to write a file
  const Outcome r = sb.run({"render", "--scenario", short_scenario(sb), "--out", out, "--video", out + "/v.avi",
                            "--quiet"});
  expect_refused(r, {out + "/truth.csv"}, "late failure");
  EXPECT_EQ(tree(out), (Names{"truth.csv", "truth.csv/inner"}));
}

TEST(HalfWrittenOutputs, DemoWithABadReportOrPixelSigmaLeavesNoOutFolder) {
  Sandbox sb;
  const std::string demo = sb.path("demo");
  expect_refused(sb.run({"demo", "--out", demo, "--report", sb.path("nodir") + "/r.html"}),
                 {"--report", sb.path("nodir")}, "report in a missing folder");
  EXPECT_FALSE(fs::exists(demo));
  // A negative noise reached the simulator's internal check (abort) after the folders existed.
  expect_refused(sb.run({"demo", "--out", demo, "--pixel-sigma", "-1"}), {"--pixel-sigma"}, "negative sigma");
  EXPECT_FALSE(fs::exists(demo));
  EXPECT_EQ(entries(sb.root()), (Names{".capture"}));
}

TEST(HalfWrittenOutputs, OneFileForTwoOutputsIsRefused) {
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 3);
  ASSERT_FALSE(HasFailure());
  const std::string out = sb.folder("out");
  // Without the check the CSV silently replaced the result JSON.
  expect_refused(sb.run(localize_args(sim, {"--out", out + "/r.json", "--csv", out + "/r.json"})),
                 {"--csv", "--out"}, "--csv = --out");
  EXPECT_EQ(tree(out), Names{});
}

// Each command names a bad output before it reads (or computes) anything: the inputs here do not
// even exist, so a command that looked at them first would name them instead.
TEST(HalfWrittenOutputs, EveryCommandChecksItsOutputsBeforeItsInputs) {
  Sandbox sb;
  const std::string scenario = short_scenario(sb);
  const std::string missing = sb.path("missing");
  const std::string nodir = sb.path("nodir");
  const std::vector<std::pair<Args, std::string>> cases{
      {{"localize", "--camera", missing + ".yaml", "--telemetry", missing + ".csv", "--detections", missing + ".txt",
        "--out", nodir + "/r.json"},
       "--out"},
      {{"localize", "--camera", missing + ".yaml", "--telemetry", missing + ".csv", "--detections", missing + ".txt",
        "--out", sb.path("r.json"), "--report", nodir + "/r.html"},
       "--report"},
      {{"report", "--result", missing + ".json", "--out", nodir + "/r.html"}, "--out"},
      {{"calibrate", "camera", "--images", missing + "/*.png", "--board", "9x6", "--square-m", "0.025", "--out",
        nodir + "/c.yaml"},
       "--out"},
      {{"calibrate", "baseline", "--images", missing + "/*.png", "--camera", missing + ".yaml", "--wall-distance-m",
        "5", "--out", nodir + "/b.csv"},
       "--out"},
      {{"calibrate", "ratio", "--depth-m", "1", "--offset-m", "0.5", "--offset-px", "100", "--image-width", "640",
        "--image-height", "480", "--out", nodir + "/c.yaml"},
       "--out"},
      {{"eval", "paper", "--trials", "1", "--out", nodir + "/e.md"}, "--out"},
      // Output folders are created, but not their parents.
      {{"simulate", "--scenario", scenario, "--out", nodir + "/sim"}, "--out"},
      {{"render", "--scenario", scenario, "--out", nodir + "/flight", "--quiet"}, "--out"},
      {{"demo", "--out", nodir + "/demo"}, "--out"},
  };
  for (const auto& [args, flag] : cases) {
    expect_refused(sb.run(args), {flag, nodir}, join(args, ' '));
    EXPECT_FALSE(fs::exists(nodir)) << join(args, ' ');
    EXPECT_EQ(entries(sb.root()), (Names{".capture", "short.json"})) << join(args, ' ');
  }
}

// ---------------------------------------------------------------------------------------------
// Fault 5: options that cannot take effect, and values out of range.

TEST(OptionsThatDoNothing, LocalizeWithDetectionsRefusesTheDetectorFlags) {
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 3);
  ASSERT_FALSE(HasFailure());
  const std::string out = sb.folder("out");
  for (const Args& flag : std::vector<Args>{{"--detector", "hog"},
                                            {"--model", sb.path("yolo.onnx")},
                                            {"--min-height-px", "80"},
                                            {"--full-frame"},
                                            {"--detections-out", out + "/tracks.txt"}}) {
    const Outcome r = sb.run(localize_args(sim, concat(flag, {"--out", out + "/r.json"})));
    expect_refused(r, {flag[0], "--video or --images"}, flag[0]);
    EXPECT_EQ(tree(out), Names{}) << flag[0];
  }
}

TEST(OptionsThatDoNothing, LocalizeRefusesFlagsOfAnotherPoseSourceOrMethod) {
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 3);
  ASSERT_FALSE(HasFailure());
  const std::string out = sb.folder("out");
  const Args baselines{"localize", "--camera", sim + "/camera.yaml", "--baselines", sim + "/baselines.csv",
                       "--detections", sim + "/detections.txt"};
  const std::vector<std::pair<Args, std::string>> cases{
      {localize_args(sim, {"--direction", "right"}), "--direction"},
      {localize_args(sim, {"--wind-mps", "0"}), "--wind-mps"},  // given, even as the default
      {localize_args(sim, {"--time-offset-s", "0"}), "--time-offset-s"},
      {localize_args(sim, {"--method", "paper", "--loss", "huber"}), "--loss"},
      {localize_args(sim, {"--loss-scale", "3"}), "--loss-scale"},
      {concat(baselines, {"--sync", "frame"}), "--sync"},
  };
  for (const auto& [args, flag] : cases) {
    expect_refused(sb.run(concat(args, {"--out", out + "/r.json"})), {flag}, join(args, ' '));
    EXPECT_EQ(tree(out), Names{}) << join(args, ' ');
  }
}

TEST(OptionsThatDoNothing, LocalizeRejectsValuesOutOfRange) {
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 3);
  ASSERT_FALSE(HasFailure());
  const std::string out = sb.folder("out");
  const Args images{"localize", "--camera", sim + "/camera.yaml", "--telemetry", sim + "/telemetry.csv",
                    "--images", sb.path("frames") + "/*.png"};
  const std::vector<std::pair<Args, std::string>> cases{
      {localize_args(sim, {"--loss", "huber", "--loss-scale", "inf"}), "--loss-scale"},
      {localize_args(sim, {"--max-range-sigma", "inf"}), "--max-range-sigma"},
      {localize_args(sim, {"--pixel-sigma", "nan"}), "--pixel-sigma"},
      {concat(images, {"--min-height-px", "inf"}), "--min-height-px"},  // before any image is opened
  };
  for (const auto& [args, flag] : cases) {
    expect_refused(sb.run(concat(args, {"--out", out + "/r.json"})), {flag}, join(args, ' '));
    EXPECT_EQ(tree(out), Names{}) << join(args, ' ');
  }
}

TEST(OptionsThatDoNothing, LocalizePixelFlagsThatDoNotApplyToTheSourceOrDetector) {
  Sandbox sb;
  const std::string flight = render_short(sb);
  ASSERT_FALSE(HasFailure());
  const std::string out = sb.folder("out");
  const Args poses{"localize", "--camera", flight + "/camera.yaml", "--telemetry", flight + "/telemetry.csv"};
  const Args images = concat(poses, {"--images", flight + "/frames/*.jpg"});
  const std::vector<std::pair<Args, std::string>> cases{
      {concat(images, {"--model", sb.path("yolo.onnx")}), "--model"},  // hog has no model
      {concat(images, {"--detector", "mot", "--detections", flight + "/true_boxes.txt", "--min-height-px", "80"}),
       "--min-height-px"},
      {concat(poses, {"--video", flight + "/flight.avi", "--fps", "5"}), "--fps"},  // a video has its own times
  };
  for (const auto& [args, flag] : cases) {
    expect_refused(sb.run(concat(args, {"--out", out + "/r.json"})), {flag}, join(args, ' '));
    EXPECT_EQ(tree(out), Names{}) << join(args, ' ');
  }
}

class ReportOptions : public ::testing::Test {
 protected:
  void SetUp() override {
    sim_ = sb_.simulate("paper", 1);
    ASSERT_FALSE(HasFailure());
    const Outcome r = sb_.run(localize_args(sim_, {"--out", sb_.path("result.json"), "--quiet"}));
    ASSERT_EQ(r.code, 0) << r;
    out_ = sb_.folder("out");
  }
  Outcome report(const Args& extra) const {
    return sb_.run(concat({"report", "--result", sb_.path("result.json"), "--out", out_ + "/r.html"}, extra));
  }
  Sandbox sb_;
  std::string sim_, out_;
};

// The case: the residual band and the covariance were drawn from any number.
TEST_F(ReportOptions, PixelSigmaMustBePositive) {
  for (const char* sigma : {"0", "-3", "nan", "inf"}) {
    expect_refused(report({"--telemetry", sim_ + "/telemetry.csv", "--camera", sim_ + "/camera.yaml", "--detections",
                           sim_ + "/detections.txt", "--pixel-sigma", sigma}),
                   {"--pixel-sigma"}, sigma);
    EXPECT_EQ(tree(out_), Names{}) << sigma;
  }
}

TEST_F(ReportOptions, LayerFlagsWithoutTheirLayerAreRefused) {
  const Args telemetry{"--telemetry", sim_ + "/telemetry.csv"};
  const std::vector<std::pair<Args, std::string>> cases{
      {concat(telemetry, {"--direction", "right"}), "--direction"},
      {{"--baselines", sim_ + "/baselines.csv", "--origin", "47,8,400"}, "--origin"},
      {concat(telemetry, {"--camera", sim_ + "/camera.yaml"}), "--camera"},
      {concat(telemetry, {"--pixel-sigma", "2"}), "--pixel-sigma"},
      {concat(telemetry, {"--fps", "10"}), "--fps"},
      {concat(telemetry, {"--thumb-width", "200"}), "--thumb-width"},
      {concat(telemetry, {"--true-boxes", sim_ + "/detections.txt"}), "--true-boxes"},
      {concat(telemetry, {"--raw-detections", sim_ + "/detections.txt"}), "--raw-detections"},
  };
  for (const auto& [args, flag] : cases) {
    expect_refused(report(args), {flag}, join(args, ' '));
    EXPECT_EQ(tree(out_), Names{}) << join(args, ' ');
  }
}

TEST_F(ReportOptions, ThumbnailWidthAndFrameRateMustBeInRange) {
  const std::string flight = render_short(sb_);
  ASSERT_FALSE(HasFailure());
  const Args frames{"--telemetry", sim_ + "/telemetry.csv", "--frames", flight + "/frames/*.jpg"};
  for (const auto& [extra, flag] : std::vector<std::pair<Args, std::string>>{
           {{"--thumb-width", "0"}, "--thumb-width"}, {{"--fps", "inf"}, "--fps"}}) {
    expect_refused(report(concat(frames, extra)), {flag}, join(extra, ' '));
    EXPECT_EQ(tree(out_), Names{}) << join(extra, ' ');
  }
}

TEST(OptionsThatDoNothing, CalibrateRatioImageSizeWithoutOut) {
  Sandbox sb;
  const Args ratio{"calibrate", "ratio", "--depth-m", "0.92", "--offset-m", "0.57", "--offset-px", "320"};
  for (const char* flag : {"--image-width", "--image-height"}) {
    expect_refused(sb.run(concat(ratio, {flag, "640"})), {flag, "--out"}, flag);
  }
  EXPECT_EQ(entries(sb.root()), (Names{".capture"}));
}

TEST(OptionsThatDoNothing, CalibrateRejectsNonFiniteValuesNamingTheFlag) {
  Sandbox sb;
  const std::string missing = sb.path("missing");
  const Args baseline{"calibrate", "baseline", "--images", missing + "/*.png", "--camera", missing + ".yaml",
                      "--out", sb.path("b.csv")};
  const std::vector<std::pair<Args, std::string>> cases{
      {{"calibrate", "camera", "--images", missing + "/*.png", "--board", "9x6", "--square-m", "inf", "--out",
        sb.path("c.yaml")},
       "--square-m"},
      {concat(baseline, {"--wall-distance-m", "inf"}), "--wall-distance-m"},
      {concat(baseline, {"--tile-m", "inf"}), "--tile-m"},
      {concat(baseline, {"--wall-distance-m", "5", "--fps", "inf"}), "--fps"},
      {concat(baseline, {"--wall-distance-m", "5", "--frame-interval-s", "inf"}), "--frame-interval-s"},
  };
  for (const auto& [args, flag] : cases) {
    expect_refused(sb.run(args), {flag}, join(args, ' '));
    EXPECT_EQ(entries(sb.root()), (Names{".capture"})) << join(args, ' ');
  }
}

// The case: the frames are the same whatever detection noise is asked for.
TEST(OptionsThatDoNothing, RenderRefusesDetectionNoiseAndWallFlagsWithoutAWall) {
  Sandbox sb;
  const std::string scenario = short_scenario(sb);
  for (const Args& flag : std::vector<Args>{{"--pixel-sigma", "2"}, {"--dropout", "0.2"}, {"--wall-tile-m", "0.5"},
                                            {"--wall-seed", "3"}}) {
    const Outcome r = sb.run(concat({"render", "--scenario", scenario, "--out", sb.path("flight"), "--quiet"}, flag));
    expect_refused(r, {flag[0]}, flag[0]);
    EXPECT_FALSE(fs::exists(sb.path("flight"))) << flag[0];
  }
}

TEST(OptionsThatDoNothing, SimulateNamesTheFlagOfABadValue) {
  Sandbox sb;
  const std::vector<std::pair<Args, std::string>> cases{
      {{"--pixel-sigma", "nan"}, "--pixel-sigma"},     {{"--dropout", "1.5"}, "--dropout"},
      {{"--depth-m", "-5"}, "--depth-m"},              {{"--speed-mps", "nan"}, "--speed-mps"},
      {{"--direction-deg", "inf"}, "--direction-deg"}, {{"--clock-offset-s", "0"}, "--clock-offset-s"},
  };
  for (const auto& [extra, flag] : cases) {
    const Outcome r = sb.run(concat({"simulate", "--preset", "paper", "--out", sb.path("sim"), "--quiet"}, extra));
    expect_refused(r, {flag}, join(extra, ' '));
    EXPECT_FALSE(fs::exists(sb.path("sim"))) << join(extra, ' ');
  }
}

TEST(OptionsThatDoNothing, EvalNamesTheFlagOfABadValue) {
  Sandbox sb;
  const std::vector<std::pair<Args, std::string>> cases{
      {{"--pixel-sigma", "inf"}, "--pixel-sigma"}, {{"--depth-m", "-1"}, "--depth-m"},
      {{"--speed-mps", "-1"}, "--speed-mps"},      {{"--gust-mps", "nan"}, "--gust-mps"},
      {{"--wind-mps", "inf"}, "--wind-mps"},
  };
  for (const auto& [extra, flag] : cases) {
    const Outcome r = sb.run(concat({"eval", "paper", "--trials", "1", "--out", sb.path("e.md")}, extra));
    expect_refused(r, {flag}, join(extra, ' '));
    EXPECT_FALSE(fs::exists(sb.path("e.md"))) << join(extra, ' ');
  }
}

TEST(OptionsThatDoNothing, DemoMeasurementLevelRefusesAnOutFolder) {
  Sandbox sb;
  expect_refused(sb.run({"demo", "--measurement-level", "--out", sb.path("demo")}), {"--out", "--measurement-level"},
                 "--measurement-level --out");
  EXPECT_EQ(entries(sb.root()), (Names{".capture"}));
}

}  // namespace
}  // namespace flyloc::e2e
