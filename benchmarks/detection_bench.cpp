// Detection throughput at 1280x720: full-frame HOG with the upscaling 60-px people need, versus
// HOG restricted to a tracker's predicted region (~3x the person box) at the expected height.
// frames/s in the "fps" counter (wall clock: OpenCV's HOG runs its pyramid levels in parallel).
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "flyloc/detection/hog_detector.hpp"

namespace {

using namespace flyloc;
using namespace flyloc::detection;

constexpr double kPersonHeightPx = 60;  // 10-20 m away at the paper's focal length

/// 1280x720 seeded grass texture with a few person-sized dark figures (the scan cost hardly
/// depends on the content; the benchmark links no video reader).
const cv::Mat& frame() {
  static const cv::Mat img = [] {
    cv::Mat out(720, 1280, CV_8UC3);
    cv::theRNG().state = 42;
    cv::randn(out, cv::Scalar(60, 120, 70), cv::Scalar(18, 28, 18));
    for (int i = 0; i < 6; ++i) {
      const cv::Point c(300 + 130 * i, 330 + 15 * i);
      cv::ellipse(out, c, cv::Size(11, 22), 0, 0, 360, cv::Scalar(40, 40, 60), cv::FILLED);
      cv::circle(out, c - cv::Point(0, 30), 7, cv::Scalar(90, 110, 170), cv::FILLED);
      cv::line(out, c + cv::Point(-5, 18), c + cv::Point(-7, 40), cv::Scalar(30, 30, 30), 5);
      cv::line(out, c + cv::Point(5, 18), c + cv::Point(8, 40), cv::Scalar(30, 30, 30), 5);
    }
    return out;
  }();
  return img;
}

void report(benchmark::State& state, double pixels, std::size_t boxes) {
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["Mpx_scanned"] = pixels / 1e6;
  state.counters["boxes"] = double(boxes);
}

void BM_HogFullFrame(benchmark::State& state, HogOptions options) {
  HogDetector hog(options);
  std::size_t n = 0;
  for (auto _ : state) {
    const auto boxes = hog.detect(frame(), 0);
    n = boxes.size();
    benchmark::DoNotOptimize(boxes.data());
  }
  report(state, hog.last_pixels_searched(), n);
}

/// targets predicted regions of 3x a 25x60 person box, expected height 60 px +-20 %.
void BM_HogRegions(benchmark::State& state) {
  const int targets = static_cast<int>(state.range(0));
  HogDetector hog({.min_height_px = kPersonHeightPx});
  std::vector<SearchRegion> regions;
  const double w = kPersonHeightPx * 0.42, h = kPersonHeightPx;
  for (int i = 0; i < targets; ++i) {
    const Vec2 c(300.0 + 130 * i, 330.0 + 15 * i);  // on the figures of frame()
    regions.push_back({{c.x() - 1.5 * w, c.y() - 1.5 * h, 3 * w, 3 * h}, 0.8 * h, 1.2 * h});
  }
  std::size_t n = 0;
  for (auto _ : state) {
    const auto boxes = hog.detect(frame(), 0, regions);
    n = boxes.size();
    benchmark::DoNotOptimize(boxes.data());
  }
  report(state, hog.last_pixels_searched(), n);
}

BENCHMARK_CAPTURE(BM_HogFullFrame, native_96px, HogOptions{.upscale = 1.0})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_HogFullFrame, upscaled_60px, HogOptions{.min_height_px = kPersonHeightPx})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_HogRegions)->Arg(1)->Arg(5)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
