#include <gtest/gtest.h>

#include <filesystem>

#include "flyloc/core/error.hpp"
#include "flyloc/eval/paper_eval.hpp"
#include "flyloc/report/html.hpp"
#include "flyloc/report/topdown.hpp"
#include "flyloc/sim/scenario.hpp"
#include "report_test_util.hpp"

namespace flyloc::report {
namespace {

using test::count;

// A small hand-built flight: 6 frames, the camera flying west and accelerating, looking north;
// one target walking north-west 10 m ahead; the estimate a little off the truth.
struct Fixture {
  CameraModel camera = CameraModel::paper(1280, 720, 516.49);
  Telemetry telemetry;
  std::vector<TruthRow> truth;
  std::vector<Detection> detections;
  LocalizeResult result;

  Fixture() {
    const Vec3 p0(-1, 10, 0), v(-0.7, 0.7, 0);
    for (int f = 1; f <= 6; ++f) {
      const double t = 0.2 * (f - 1);
      CameraSample c;
      c.frame = f;
      c.time_s = t;
      c.T_world_cam.R << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // x east, y down, optical axis north
      c.T_world_cam.t = Vec3(-2.0 * t * t, 0, 1.5);
      telemetry.samples.push_back(c);
      truth.push_back({f, 1, t, p0 + v * t, v});
      const auto px = camera.project(c.T_world_cam.inverse() * (p0 + v * t));
      detections.push_back({f, 1, {px->x() - 15, px->y() - 35, 30, 70}, 0.9, 0});
    }
    TargetResult tr;
    tr.id = 1;
    tr.detections = 6;
    auto& e = tr.estimate;
    e.status = Status::kOk;
    e.message = "converged";
    e.method = "mle";
    e.state.frame = 6;
    e.state.time_s = 1.0;
    e.state.position = Vec3(-1.8, 10.9, 0.1);
    e.state.velocity = Vec3(-0.6, 0.8, 0);
    e.state.covariance = Mat6::Identity() * 0.01;
    e.state.covariance.topLeftCorner<2, 2>() << 0.09, 0.05, 0.05, 0.16;
    e.range_m = 11.2;
    e.frames_used = {1, 2, 3, 5, 6};
    e.iterations = 4;
    e.cost = 2.5;
    result.targets.push_back(tr);
  }
  [[nodiscard]] std::vector<Observation> observations() const {
    return observations_for({camera, telemetry, detections, "test"}, 1, 3.0);
  }
};

// The map of a fixed result against the committed SVG (FLYLOC_UPDATE_GOLDEN=1 rewrites it).
TEST(TopDown, MatchesGolden) {
  const Fixture f;
  TopDownInput in{f.telemetry, f.result, {f.observations()}, f.truth, "golden: hand-built flight"};
  in.hidden_rays = true;
  test::expect_golden(topdown_svg(in), "report_topdown.svg");
}

TEST(TopDown, HiddenRaysOnlyForUnusedFrames) {
  const Fixture f;
  TopDownInput in{f.telemetry, f.result, {f.observations()}, f.truth};
  in.hidden_rays = true;
  const std::string svg = topdown_svg(in);
  EXPECT_EQ(count(svg, "class='ray'"), 5u);
  EXPECT_EQ(count(svg, "class='ray-other'"), 1u);
  EXPECT_EQ(count(svg, "class='camera' data-frame="), 6u);
  EXPECT_EQ(count(svg, "class='truth-at'"), 1u);
}

TEST(TruthId, SameIdElseTheOnlyOne) {
  const std::vector<TruthRow> one{{1, 1, 0, Vec3::Zero(), Vec3::Zero()}};
  const std::vector<TruthRow> two{{1, 1, 0, Vec3::Zero(), Vec3::Zero()}, {1, 2, 0, Vec3::Zero(), Vec3::Zero()}};
  EXPECT_EQ(truth_id_for(1, one), 1);
  EXPECT_EQ(truth_id_for(7, one), 1);  // a tracker's id for the simulator's only target
  EXPECT_EQ(truth_id_for(2, two), 2);
  EXPECT_EQ(truth_id_for(7, two), -1);
  EXPECT_EQ(truth_id_for(1, {}), -1);
}

TEST(Html, LocalizationReportHasEverySectionAndIsDeterministic) {
  const Fixture f;
  ImageBGR img(1280, 720);
  std::vector<Thumbnail> thumbs;
  for (int k = 1; k <= 6; ++k) thumbs.push_back(make_thumbnail(k, 0.2 * (k - 1), img));
  const std::vector<Detection> raw{{3, -1, {10, 10, 20, 40}, 0.3, 0}};  // in no track: rejected
  LocalizationReportInput in{.result = f.result, .telemetry = f.telemetry};
  in.camera = &f.camera;
  in.detections = f.detections;
  in.raw_detections = raw;
  in.truth = f.truth;
  in.thumbnails = thumbs;
  in.title = "test <report>";
  const std::string html = localization_report_html(in);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("<title>test &lt;report&gt;</title>"), std::string::npos);
  for (const char* k : {"id='map'", "id='targets'", "id='frames'", "class='topdown'", "class='legend'",
                        "class='kv target-table'", "class='plot residuals'", "class='timeline'",
                        "depth error (the paper&#39;s metric)"}) {
    EXPECT_NE(html.find(k), std::string::npos) << k;
  }
  EXPECT_EQ(count(html, "<figure class='frame"), 6u);
  EXPECT_EQ(count(html, "<figure class='frame used'"), 5u);
  EXPECT_EQ(count(html, "data:image/jpeg;base64,/9j/"), 6u);  // JPEG's magic, base64
  EXPECT_EQ(count(html, "class='rejected'"), 1u);
  EXPECT_EQ(count(html, "http://") , count(html, "http://www.w3.org/2000/svg")) << "no network references";
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html, localization_report_html(in));
}

// The residual band is the result's own pixel noise unless the caller overrides it (issue 11:
// report renders a result without being told flags again).
TEST(Html, ResidualBandComesFromTheResultsAssumptions) {
  const Fixture f;
  LocalizeResult result = f.result;
  LocalizationReportInput in{.result = result, .telemetry = f.telemetry};
  in.camera = &f.camera;
  in.detections = f.detections;
  EXPECT_NE(localization_report_html(in).find("±2σ = ±6.0 px"), std::string::npos);  // none recorded: 3 px
  result.assumptions = RunAssumptions{.method = "auto", .pixel_sigma_px = 2.0};
  const std::string html = localization_report_html(in);
  EXPECT_NE(html.find("±2σ = ±4.0 px"), std::string::npos);
  EXPECT_NE(html.find("assumed: method auto, pixel noise 2.00 px"), std::string::npos);
  in.pixel_sigma = 1.0;
  const std::string over = localization_report_html(in);
  EXPECT_NE(over.find("±2σ = ±2.0 px"), std::string::npos);
  EXPECT_NE(over.find("(residuals drawn at 1.00 px)"), std::string::npos);
  in.pixel_sigma = -1.0;
  EXPECT_EQ(in.validate(), "pixel_sigma must be a positive number");
}

TEST(Html, ReportWithoutCameraOrFramesStillRenders) {
  const Fixture f;
  const LocalizationReportInput in{.result = f.result, .telemetry = f.telemetry};
  const std::string html = localization_report_html(in);
  EXPECT_NE(html.find("class='topdown'"), std::string::npos);
  EXPECT_EQ(html.find("class='plot residuals'"), std::string::npos);  // residuals need the camera
  EXPECT_NE(html.find("No frames were given"), std::string::npos);
}

TEST(Html, UnobservableTargetShowsStatusAndMessage) {
  Fixture f;
  auto& e = f.result.targets[0].estimate;
  e.status = Status::kUnobservable;
  e.message = "the camera moved at constant velocity";
  LocalizationReportInput in{.result = f.result, .telemetry = f.telemetry};
  in.camera = &f.camera;
  in.detections = f.detections;
  const std::string html = localization_report_html(in);
  EXPECT_NE(html.find("<span class='status-bad'>unobservable</span>"), std::string::npos);
  EXPECT_NE(html.find("the camera moved at constant velocity"), std::string::npos);
  EXPECT_EQ(html.find("class='ellipse95'"), std::string::npos);
}

TEST(Html, WriteReportWithMissingTruthThrowsAndWritesNothing) {
  const Fixture f;
  const auto out = std::filesystem::temp_directory_path() / "flyloc-report-test-missing-truth.html";
  std::filesystem::remove(out);
  const LocalizationReportInput in{.result = f.result, .telemetry = f.telemetry};
  ReportSources src;
  src.truth = "/nonexistent/truth.csv";
  EXPECT_THROW(write_localization_report(out.string(), in, src), InputError);
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(Html, ThumbnailKeepsAspectAndIsSmall) {
  ImageBGR img(1280, 720);
  for (std::size_t i = 0; i < img.data.size(); ++i) img.data[i] = static_cast<std::uint8_t>((i * 7) % 251);
  const Thumbnail t = make_thumbnail(3, 0.4, img, {.width_px = 320, .quality = 70, .max_frames = 10});
  EXPECT_EQ(t.width, 320);
  EXPECT_EQ(t.height, 180);
  EXPECT_DOUBLE_EQ(t.scale, 0.25);
  ASSERT_GT(t.jpeg.size(), 3u);
  EXPECT_EQ(static_cast<unsigned char>(t.jpeg[0]), 0xFF);
  EXPECT_EQ(static_cast<unsigned char>(t.jpeg[1]), 0xD8);
  EXPECT_LT(t.jpeg.size(), 60000u);
}

TEST(Html, ThumbnailsThinLongSourcesButKeepUsedFrames) {
  std::vector<Frame> frames;
  for (int k = 0; k < 30; ++k) frames.push_back({k, k + 1, 0.2 * k, ImageBGR(64, 36)});
  MemoryFrameSource src(frames);
  const std::vector<int> keep{2};
  const auto t = thumbnails_from(src, {.width_px = 32, .quality = 50, .max_frames = 10}, keep);
  ASSERT_EQ(t.size(), 11u);  // every 3rd of 30, and frame 2
  EXPECT_EQ(t[0].frame, 1);
  EXPECT_EQ(t[1].frame, 2);
  EXPECT_EQ(t[2].frame, 4);
}

eval::PaperEvalResult small_eval() {
  eval::PaperEvalResult r;
  r.options.trials = 3;
  for (double dir : {0.0, 45.0}) {
    eval::DirectionRow d;
    d.direction_deg = dir;
    for (const char* m : {"paper", "mle"}) {
      eval::ErrorStats s;
      s.method = m;
      s.trials = 3;
      s.returned = 3;
      s.depth_err_median = 0.02;
      s.depth_err_p90 = 0.05;
      s.pos_err_median = 0.3;
      s.pos_err_p90 = 0.7;
      d.methods.push_back(s);
    }
    d.mle_roll_ignored = d.methods.back();
    d.wind = {d.methods.back(), d.methods.back(), d.methods.back()};
    d.crlb_all_m = 0.25;
    d.crlb_paper_m = 3.0;
    if (dir == 0.0) d.published = eval::Published{0.016, 0.75};
    r.directions.push_back(d);
  }
  eval::StationaryRow row;
  row.depth_m = 2.75;
  eval::StationaryCell c;
  c.method = "classical stereo, 1 m";
  c.returned = 3;
  c.depth_median_m = 2.7;
  c.error_median = 0.02;
  c.published_depth_m = 2.45;
  c.published_error = 0.11;
  row.cells.push_back(c);
  r.stationary.push_back(row);
  return r;
}

TEST(Html, EvalReportHasPlotsTablesAndPublishedFigures) {
  const std::string html = eval_report_html(small_eval());
  for (const char* k : {"class='plot eval-position'", "class='plot eval-depth'", "class='plot eval-stationary'",
                        "class='eval-moving'", "class='eval-roll'", "class='eval-wind'", "class='eval-stationary'",
                        "paper&#39;s published (median of 3)", "CRLB, all frames", "1.6 % / 0.75 m"}) {
    EXPECT_NE(html.find(k), std::string::npos) << k;
  }
  EXPECT_EQ(html, eval_report_html(small_eval()));
}

}  // namespace
}  // namespace flyloc::report
