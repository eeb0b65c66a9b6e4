// Detection throughput at 1280x720: full-frame HOG with the upscaling 60-px people need, versus
// HOG restricted to a tracker's predicted region (~3x the person box) at the expected height.
// frames/s in the "fps" counter (wall clock: OpenCV's HOG runs its pyramid levels in parallel).
// And the whole tracked chain (HOG, tracker, localization) on a rendered flight with five people.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <tuple>
#include <opencv2/imgproc.hpp>

#include "flyloc/detection/hog_detector.hpp"
#include "flyloc/detection/make_detector.hpp"
#include "flyloc/pipeline/track_localize.hpp"
#include "flyloc/render/annotate.hpp"
#include "flyloc/render/renderer.hpp"
#include "flyloc/sim/scenario.hpp"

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

/// A detector that times the one it wraps: the chain's time spent detecting, whole frames and regions.
class TimedDetector final : public Detector {
 public:
  explicit TimedDetector(Detector& inner) : inner_(inner) {}
  std::vector<ScoredBox> detect(const cv::Mat& bgr, int frame) override {
    const auto t0 = std::chrono::steady_clock::now();
    auto out = inner_.detect(bgr, frame);
    whole_s += seconds_since(t0);
    return out;
  }
  std::vector<ScoredBox> detect(const cv::Mat& bgr, int frame, std::span<const SearchRegion> regions) override {
    const auto t0 = std::chrono::steady_clock::now();
    auto out = inner_.detect(bgr, frame, regions);
    regions_s += seconds_since(t0);
    region_count += regions.size();
    return out;
  }
  [[nodiscard]] std::string name() const override { return inner_.name(); }
  double whole_s = 0, regions_s = 0;
  std::size_t region_count = 0;

 private:
  static double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  Detector& inner_;
};

/// The paper's flight filmed at 10 Hz (80 frames, 1280x720, clutter on) with five pedestrians
/// 10-14 m from the camera (60-90 px tall) walking in the paper's directions, through
/// track_and_localize as `localize --video` runs it: the whole frame once a second, the tracks'
/// predicted regions in between. Frames are rendered once; "fps" counts the chain's frames per
/// second of wall time (real time for this camera at >= 10); whole_ms and regions_ms the detector's
/// time per frame of each kind.
void BM_TrackedPipelineFivePeople(benchmark::State& state) {
  static const auto flight = [] {
    sim::Scenario sc = sim::paper_scenario({});
    sc.flight.frame_interval_s = 0.1;  // the paper's 8 s flight at 10 Hz
    sc.flight.num_frames = 80;
    const sim::TargetOptions first = sc.targets.front();
    const double dx[5] = {0, -3.5, 3.5, -7, 7}, dy[5] = {0, 2.5, 1.5, 4, 3}, dir[5] = {45, 0, 90, 30, 60};
    sc.targets.clear();
    for (int k = 0; k < 5; ++k) {
      sim::TargetOptions t = first;
      t.id = k + 1;
      t.position += Vec3(dx[k], dy[k], 0);
      const double phi = dir[k] * 3.14159265358979323846 / 180;
      t.velocity = 1.4 * Vec3(-std::cos(phi), std::sin(phi), 0);
      sc.targets.push_back(t);
    }
    sc = render::ground_targets(sc);
    sim::SimulationOutput out = sim::simulate(sc);
    render::RenderOptions ro;
    ro.sprite_cache_dir = (std::filesystem::temp_directory_path() / "flyloc-render-test-cache").string();
    const render::Renderer r(ro);
    std::vector<Frame> frames;
    std::vector<Detection> truth;  // the pedestrians' true boxes, where wholly in the image
    for (const auto& s : out.true_telemetry.samples) {
      auto rf = r.render(sc, out, s.frame);
      for (std::size_t k = 0; k < rf.targets.size(); ++k) {
        if (rf.targets[k].fully_inside) truth.push_back({rf.frame, rf.targets[k].id, rf.targets[k].box, 1, 0});
      }
      frames.push_back({static_cast<int>(frames.size()), rf.frame, rf.time_s, std::move(rf.image)});
    }
    return std::tuple{std::move(out), std::move(frames), std::move(truth)};
  }();
  const auto& [sim_out, frames, truth] = flight;
  detection::DetectorOptions d;
  d.kind = "hog";
  d.hog.min_height_px = kPersonHeightPx;
  auto hog = detection::make_detector(d);
  TimedDetector detector(*hog);
  TrackLocalizeResult last;
  for (auto _ : state) {
    MemoryFrameSource source(frames);
    last = track_and_localize(source, detector, sim_out.camera, sim_out.telemetry, {});
    benchmark::DoNotOptimize(last.result.targets.data());
  }
  state.counters["fps"] = benchmark::Counter(double(state.iterations() * frames.size()), benchmark::Counter::kIsRate);
  state.counters["frames"] = double(frames.size());
  state.counters["tracks"] = double(last.result.targets.size());
  // People tracked: those one confirmed track follows (IoU >= 0.5) in half the frames they are seen whole.
  std::map<int, int> seen;
  std::map<std::pair<int, int>, int> followed;  // (person, track) -> frames
  for (const Detection& t : truth) {
    ++seen[t.id];
    for (const Detection& d : last.tracks) {
      if (d.frame == t.frame && iou(d.box, t.box) >= 0.5) ++followed[{t.id, d.id}];
    }
  }
  std::set<int> people;
  for (const auto& [key, n] : followed) {
    if (2 * n >= seen[key.first]) people.insert(key.first);
  }
  state.counters["people_tracked"] = double(people.size());
  state.counters["whole_frames"] = double(last.full_frame_searches);
  const double runs = double(state.iterations());
  state.counters["whole_ms"] = 1e3 * detector.whole_s / runs / std::max(1, last.full_frame_searches);
  state.counters["regions_ms"] = 1e3 * detector.regions_s / runs / std::max(1, last.frames - last.full_frame_searches);
  state.counters["regions_per_frame"] = double(detector.region_count) / runs / std::max(1, last.frames - last.full_frame_searches);
}

BENCHMARK_CAPTURE(BM_HogFullFrame, native_96px, HogOptions{.upscale = 1.0})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_HogFullFrame, upscaled_60px, HogOptions{.min_height_px = kPersonHeightPx})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_HogRegions)->Arg(1)->Arg(5)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TrackedPipelineFivePeople)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

}  // namespace
