// Costs of the pieces around the estimators: telemetry streams interpolated to frame times, the
// simulator's wind, wall registration for baseline calibration, and the HTML report.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "flyloc/calibration/baseline.hpp"
#include "flyloc/pipeline/localize.hpp"
#include "flyloc/pipeline/telemetry_sync.hpp"
#include "flyloc/report/html.hpp"
#include "flyloc/sim/scenario.hpp"

namespace {

using namespace flyloc;

// The paper's flight as 10 Hz positions and 50 Hz attitude; 40 frames at 5 Hz, offset 0.05 s.
void BM_SyncTelemetry40Frames(benchmark::State& state) {
  const sim::FlightOptions f;
  TelemetryStreams s;
  for (int k = 0; k <= 80; ++k) s.positions.push_back({k / 10.0, sim::camera_pose_at(f, k / 10.0).T_world_cam.t});
  for (int k = 0; k <= 400; ++k) {
    s.attitudes.push_back({k / 50.0, Quat(sim::camera_pose_at(f, k / 50.0).T_world_cam.R)});
  }
  std::vector<FrameTime> frames;
  for (int n = 1; n <= 40; ++n) frames.push_back({n, 0.05 + (n - 1) * 0.2});
  for (auto _ : state) {
    const Telemetry t = sync_telemetry(s, frames, 0.05);
    benchmark::DoNotOptimize(t.samples.back().T_world_cam.t.data());
  }
}
BENCHMARK(BM_SyncTelemetry40Frames);

// The paper's 40-frame flight with steady wind and 32-mode gusts (gust modes drawn once).
void BM_FlightWithGusts40Frames(benchmark::State& state) {
  sim::FlightOptions f;
  f.wind = {.steady_mps = Vec3(1, 0, 0), .gust_sigma_mps = 0.2};
  for (auto _ : state) {
    const auto poses = sim::simulate_flight(f);
    benchmark::DoNotOptimize(poses.back().T_world_cam.t.data());
  }
}
BENCHMARK(BM_FlightWithGusts40Frames);

// Registration of a 640x360 textured image against a keyframe shifted by (7.3, -1.2) px: one
// image of baseline calibration (Lucas-Kanade + RANSAC similarity).
void BM_RegisterWallImage640(benchmark::State& state) {
  cv::Mat noise(360, 640, CV_8U);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::Mat key;
  cv::GaussianBlur(noise, key, cv::Size(0, 0), 2.0);
  cv::Mat image;
  const cv::Matx23d shift(1, 0, 7.3, 0, 1, -1.2);
  cv::warpAffine(key, image, shift, key.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  for (auto _ : state) {
    const auto r = calibration::register_images(key, image, cv::Matx23d(1, 0, 7, 0, 1, -1));
    benchmark::DoNotOptimize(r.warp(0, 2));
  }
}
BENCHMARK(BM_RegisterWallImage640)->Unit(benchmark::kMillisecond);

// The localization report of the paper's 40-frame flight with 40 thumbnails (as the demo's).
void BM_LocalizationReportHtml(benchmark::State& state) {
  const auto sc = sim::preset("paper");
  const auto out = sim::simulate(*sc);
  const LocalizeResult result = localize({out.camera, out.telemetry, out.detections, "sim"}, {});
  ImageBGR frame(1280, 720);
  std::mt19937 rng(3);
  for (auto& b : frame.data) b = static_cast<std::uint8_t>(rng() & 0xff);
  std::vector<report::Thumbnail> thumbs;
  for (const auto& c : out.telemetry.samples) thumbs.push_back(report::make_thumbnail(c.frame, c.time_s, frame));
  report::LocalizationReportInput in{.result = result, .telemetry = out.telemetry};
  in.camera = &out.camera;
  in.detections = out.detections;
  in.truth = out.truth;
  in.thumbnails = thumbs;
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string html = report::localization_report_html(in);
    bytes = html.size();
    benchmark::DoNotOptimize(html.data());
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_LocalizationReportHtml)->Unit(benchmark::kMillisecond);

// One 1280x720 frame to a 384 px JPEG thumbnail.
void BM_Thumbnail720p(benchmark::State& state) {
  ImageBGR frame(1280, 720);
  std::mt19937 rng(5);
  for (auto& b : frame.data) b = static_cast<std::uint8_t>(rng() & 0xff);
  for (auto _ : state) {
    const auto t = report::make_thumbnail(1, 0.0, frame);
    benchmark::DoNotOptimize(t.jpeg.data());
  }
}
BENCHMARK(BM_Thumbnail720p)->Unit(benchmark::kMillisecond);

}  // namespace
