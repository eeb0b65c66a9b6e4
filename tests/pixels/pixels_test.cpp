// From pixels to positions, on rendered flights: the HOG detector against the renderer's true
// boxes, the tracker's identity, and the whole chain against the measurement-level simulator.
// Seeded; the renderer's sprites are cached in the shared test cache (tests/render).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <random>

#include "flyloc/core/error.hpp"
#include "flyloc/detection/detector.hpp"
#include "flyloc/detection/make_detector.hpp"
#include "flyloc/pipeline/session.hpp"
#include "flyloc/pipeline/track_localize.hpp"
#include "flyloc/render/annotate.hpp"
#include "flyloc/render/renderer.hpp"
#include "support/stats.hpp"

namespace flyloc {
namespace {

render::RenderOptions render_options(std::uint64_t seed, bool clutter) {
  render::RenderOptions o;
  o.seed = seed;
  o.clutter = clutter;
  o.sprite_cache_dir = (std::filesystem::temp_directory_path() / "flyloc-render-test-cache").string();
  return o;
}

struct RenderedFlight {
  sim::Scenario scenario;
  sim::SimulationOutput sim;
  std::vector<Frame> frames;
  std::vector<render::RenderedFrame> rendered;
};

RenderedFlight render_flight(sim::Scenario sc, std::uint64_t seed, bool clutter, int every = 1) {
  RenderedFlight f;
  sc.seed = seed;
  f.scenario = render::ground_targets(sc);
  f.sim = sim::simulate(f.scenario);
  const render::Renderer r(render_options(seed, clutter));
  for (std::size_t i = 0; i < f.sim.true_telemetry.samples.size(); i += every) {
    auto rf = r.render(f.scenario, f.sim, f.sim.true_telemetry.samples[i].frame);
    f.frames.push_back({static_cast<int>(f.frames.size()), rf.frame, rf.time_s, rf.image});
    f.rendered.push_back(std::move(rf));
  }
  return f;
}

detection::DetectorOptions hog60() {
  detection::DetectorOptions d;
  d.kind = "hog";
  d.hog.min_height_px = 60;
  return d;
}

// Recall and precision of full-frame HOG at IoU >= 0.5 against the renderer's true boxes, for
// pedestrians 60-400 px tall entirely in the image, on flights without clutter (with clutter,
// trees and poles are the paper's sec. 7.4 false positives; the tracker's test below covers them).
TEST(RenderedHog, RecallAndPrecisionAtLeast90Percent) {
  auto det = detection::make_detector(hog60());
  int truths = 0, found = 0, detections = 0, correct = 0;
  std::vector<double> heights;
  const std::vector<sim::Scenario> flights{sim::stationary_scenario(2.6), sim::stationary_scenario(5.0),
                                           sim::paper_scenario({}), sim::stationary_scenario(13.5)};
  for (std::size_t k = 0; k < flights.size(); ++k) {
    const auto f = render_flight(flights[k], 100 + k, false, 2);
    for (const auto& rf : f.rendered) {
      const cv::Mat img(rf.image.height, rf.image.width, CV_8UC3, const_cast<std::uint8_t*>(rf.image.data.data()));
      const auto boxes = det->detect(img, rf.frame);
      std::vector<Box> eligible;
      for (const auto& t : rf.targets) {
        if (t.fully_inside && t.box.height >= 60 && t.box.height <= 400 && t.occlusion < 0.2) {
          eligible.push_back(t.box);
        }
      }
      if (eligible.empty()) continue;  // precision only over frames that show a pedestrian
      for (const auto& t : eligible) {
        ++truths;
        heights.push_back(t.height);
        const bool hit = std::any_of(boxes.begin(), boxes.end(),
                                     [&](const auto& b) { return detection::iou(b.box, t) >= 0.5; });
        found += hit;
        if (!hit && std::getenv("FLYLOC_DEBUG")) {
          double best = 0;
          Box bb;
          for (const auto& b : boxes) if (detection::iou(b.box, t) > best) best = detection::iou(b.box, t), bb = b.box;
          std::printf("miss flight %zu frame %d truth %.0f,%.0f %.0fx%.0f best iou %.2f box %.0f,%.0f %.0fx%.0f n=%zu\n", k, rf.frame,
                      t.left, t.top, t.width, t.height, best, bb.left, bb.top, bb.width, bb.height, boxes.size());
        }
      }
      for (const auto& b : boxes) {
        ++detections;
        correct += std::any_of(eligible.begin(), eligible.end(),
                               [&](const Box& t) { return detection::iou(b.box, t) >= 0.5; });
      }
    }
  }
  ASSERT_GT(truths, 20);
  EXPECT_LT(*std::min_element(heights.begin(), heights.end()), 80.0);   // the small end is covered
  EXPECT_GT(*std::max_element(heights.begin(), heights.end()), 250.0);  // and the large one
  EXPECT_GE(double(found) / truths, 0.9) << found << " of " << truths;
  EXPECT_GE(double(correct) / detections, 0.9) << correct << " of " << detections;
}

// The whole chain on the demo's flight (clutter on): the longest track is the pedestrian, and
// mle's error stays within 2x the measurement-level simulator's 90th percentile at the same
// geometry and the pixel noise measured on the tracked boxes. If the pixels added only noise of
// that size, the rendered error would be one draw from that distribution (below its p90 with
// 90 % probability); twice the p90 leaves room for detector noise that is not Gaussian and fails
// on a real bias.
TEST(RenderedChain, MleWithinTwiceTheMeasurementLevelError) {
  const auto f = render_flight(sim::paper_scenario({}), 1, true);
  auto det = detection::make_detector(hog60());
  TrackLocalizeOptions to;
  to.longest_track_only = true;
  MemoryFrameSource src(f.frames);
  const auto r = track_and_localize(src, *det, f.sim.camera, f.sim.telemetry, to);
  ASSERT_EQ(r.result.targets.size(), 1u);
  const auto& e = r.result.targets[0].estimate;
  ASSERT_TRUE(e.ok()) << e.message;
  const int id = r.result.targets[0].id;

  // The track is the pedestrian: its boxes overlap the true ones in >= 90 % of the frames where
  // the pedestrian is fully visible, and the centre error gives the pixel noise.
  int visible = 0, on_track = 0;
  std::vector<double> du, dv;
  for (const auto& rf : f.rendered) {
    for (const auto& t : rf.targets) {
      if (!t.fully_inside) continue;
      ++visible;
      for (const auto& d : r.tracks) {
        if (d.id == id && d.frame == rf.frame && detection::iou(d.box, t.box) >= 0.5) {
          ++on_track;
          du.push_back(d.box.center().x() - t.box.center().x());
          dv.push_back(d.box.center().y() - t.box.center().y());
        }
      }
    }
  }
  ASSERT_GT(visible, 30);
  EXPECT_GE(double(on_track) / visible, 0.9);
  double s2 = 0;
  for (std::size_t i = 0; i < du.size(); ++i) s2 += du[i] * du[i] + dv[i] * dv[i];
  s2 /= 2.0 * static_cast<double>(du.size());
  const double sigma_px = std::max(1.0, std::sqrt(s2));

  const TruthRow* truth = nullptr;
  for (const auto& t : f.sim.truth) {
    if (t.frame == e.state.frame) truth = &t;
  }
  ASSERT_NE(truth, nullptr);
  const double err = (e.state.position - truth->p_world).norm();

  std::vector<double> errs;
  for (int trial = 0; trial < 200; ++trial) {
    sim::Scenario sc = f.scenario;
    sc.seed = 5000 + static_cast<std::uint64_t>(trial);
    sc.measurement.pixel_sigma = sigma_px;
    const auto s = sim::simulate(sc);
    LocalizeOptions lo;
    lo.pixel_sigma = sigma_px;
    const auto m = localize({s.camera, s.telemetry, s.detections, "sim"}, lo);
    const auto& me = m.targets.at(0).estimate;
    if (!me.ok()) continue;
    for (const auto& t : s.truth) {
      if (t.frame == me.state.frame) errs.push_back((me.state.position - t.p_world).norm());
    }
  }
  std::sort(errs.begin(), errs.end());
  ASSERT_GT(errs.size(), 150u);
  const double p90 = errs[errs.size() * 9 / 10];
  EXPECT_LE(err, 2 * p90) << "rendered error " << err << " m, measurement-level p90 " << p90
                          << " m at " << sigma_px << " px";
}

TEST(RenderedChain, BadInputNamesTheProblem) {
  const auto f = render_flight(sim::paper_scenario({}), 2, false, 10);
  auto det = detection::make_detector(hog60());
  // A camera file whose size differs from the frames.
  {
    MemoryFrameSource src(f.frames);
    const CameraModel small = CameraModel::paper(640, 360, 258.2);
    EXPECT_THROW((void)track_and_localize(src, *det, small, f.sim.telemetry, {}), InputError);
  }
  // Frames without a telemetry row.
  {
    Telemetry t = f.sim.telemetry;
    t.samples.erase(t.samples.begin() + 5, t.samples.end());
    MemoryFrameSource src(f.frames);
    try {
      (void)track_and_localize(src, *det, f.sim.camera, t, {});
      FAIL() << "expected InputError";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("has no telemetry row"), std::string::npos) << e.what();
    }
  }
}

// --sync time on blank frames with replayed detections: the tracked chain gives the same estimate
// as localizing the detections directly, with frame times offset from the telemetry's clock.
TEST(TrackAndLocalize, SyncByTimeMatchesDirectLocalization) {
  const auto sc = sim::preset("paper");
  const auto s = sim::simulate(*sc);
  std::vector<Frame> frames;
  const double offset = 0.5;  // camera clock minus telemetry clock
  for (const auto& c : s.telemetry.samples) {
    frames.push_back({static_cast<int>(frames.size()), c.frame, c.time_s + offset, ImageBGR(1280, 720)});
  }
  detection::DetectorOptions d;
  d.kind = "mot";
  d.mot = s.detections;
  auto det = detection::make_detector(d);
  TrackLocalizeOptions to;
  to.sync = FrameSync::kTime;
  to.time_offset_s = offset;
  MemoryFrameSource src(frames);
  const auto r = track_and_localize(src, *det, s.camera, s.telemetry, to);
  ASSERT_EQ(r.result.targets.size(), 1u);
  const auto direct = localize({s.camera, s.telemetry, s.detections, "sim"}, {});
  const auto& a = r.result.targets[0].estimate;
  const auto& b = direct.targets[0].estimate;
  ASSERT_TRUE(a.ok() && b.ok()) << a.message;
  EXPECT_LT((a.state.position - b.state.position).norm(), 1e-9);
  // Outside the telemetry's time span: an input error.
  to.time_offset_s = -5.0;
  MemoryFrameSource again(frames);
  EXPECT_THROW((void)track_and_localize(again, *det, s.camera, s.telemetry, to), InputError);
}

// Records which frames a detector was asked to search whole.
class WholeFrameLog final : public detection::Detector {
 public:
  explicit WholeFrameLog(detection::Detector& inner) : inner_(inner) {}
  std::vector<detection::ScoredBox> detect(const cv::Mat& bgr, int frame) override {
    whole.push_back(frame);
    return inner_.detect(bgr, frame);
  }
  std::vector<detection::ScoredBox> detect(const cv::Mat& bgr, int frame,
                                           std::span<const detection::SearchRegion> regions) override {
    return inner_.detect(bgr, frame, regions);
  }
  [[nodiscard]] std::string name() const override { return inner_.name(); }
  std::vector<int> whole;

 private:
  detection::Detector& inner_;
};

// New targets are looked for once a second of frame time (and at least every full_frame_every
// frames apart): every 5 frames at the paper's 5 Hz, every 10 at 10 Hz; by frames alone with a
// zero period. Before a track is confirmed every frame is searched whole.
TEST(TrackAndLocalize, WholeFrameSearchesOnceASecondOfFrameTime) {
  for (const double dt : {0.2, 0.1}) {
    auto sc = *sim::preset("paper");
    sc.flight.frame_interval_s = dt;
    sc.flight.num_frames = static_cast<int>(std::lround(8.0 / dt));
    const auto s = sim::simulate(sc);
    std::vector<Frame> frames;
    for (const auto& c : s.telemetry.samples) {
      frames.push_back({static_cast<int>(frames.size()), c.frame, c.time_s, ImageBGR(1280, 720)});
    }
    detection::DetectorOptions d;
    d.kind = "mot";
    d.mot = s.detections;
    auto mot = detection::make_detector(d);
    for (const double period : {1.0, 0.0}) {
      WholeFrameLog det(*mot);
      TrackLocalizeOptions to;
      to.full_frame_period_s = period;
      MemoryFrameSource src(frames);
      const auto r = track_and_localize(src, det, s.camera, s.telemetry, to);
      ASSERT_EQ(r.result.targets.size(), 1u);
      ASSERT_TRUE(r.result.targets[0].estimate.ok()) << r.result.targets[0].estimate.message;
      ASSERT_EQ(r.full_frame_searches, static_cast<int>(det.whole.size()));
      // The searches before the track's confirmation are consecutive; the rest are spaced.
      std::size_t k = 1;
      while (k < det.whole.size() && det.whole[k] == det.whole[k - 1] + 1) ++k;
      ASSERT_LT(k + 2, det.whole.size()) << "dt " << dt << " period " << period;
      const int expected = period > 0 ? static_cast<int>(std::lround(std::max(5.0, period / dt))) : 5;
      for (; k < det.whole.size(); ++k) {
        EXPECT_EQ(det.whole[k] - det.whole[k - 1], expected) << "dt " << dt << " period " << period << " at frame " << det.whole[k];
      }
    }
  }
  TrackLocalizeOptions bad;
  bad.full_frame_period_s = -1;
  EXPECT_NE(bad.validate().find("full_frame_period_s"), std::string::npos);
}

// The run frame by frame from pixels (pipeline/session.hpp), on blank frames with replayed
// detections (the tracker's work without the detector's cost).
struct Replayed {
  sim::SimulationOutput sim = sim::simulate(*sim::preset("two-targets"));
  std::vector<Frame> frames;
  std::unique_ptr<detection::Detector> detector;
  Replayed() {
    for (const auto& c : sim.telemetry.samples) {
      frames.push_back({static_cast<int>(frames.size()), c.frame, c.time_s,
                        ImageBGR(sim.camera.width(), sim.camera.height())});
    }
    detection::DetectorOptions d;
    d.kind = "mot";
    d.mot = sim.detections;
    detector = detection::make_detector(d);
  }
  RunConfig config(MemoryFrameSource* source) const {
    RunConfig c;
    c.camera = &sim.camera;
    c.poses.per_frame = sim.telemetry;
    PixelConfig px;
    px.frames = source;
    px.detector = detector.get();
    c.pixels = px;
    c.localize.method = Method::kAuto;
    return c;
  }
};

// Each confirmed track answers at each frame it is seen in, from its confirmation on, with its
// tentative frames in its window; no number before the method's fewest frames; the last answer
// of a track is the batch's for it, bit for bit (the window holds all its frames).
TEST(RunSessionPixels, StreamingEndsAtTheBatchAnswerOfEachTrack) {
  Replayed f;
  MemoryFrameSource batch_frames(f.frames);
  const RunRecord batch = run(f.config(&batch_frames));
  ASSERT_EQ(batch.result.targets.size(), 2u);

  Replayed g;  // a fresh replaying detector
  RunSession session(g.config(nullptr));
  (void)session.close_poses();
  std::vector<StreamEstimate> all;
  for (const Frame& frame : g.frames) {
    for (const StreamEstimate& e : session.push_frame(frame)) {
      if (!all.empty()) {
        EXPECT_TRUE(e.frame > all.back().frame || (e.frame == all.back().frame && e.id > all.back().id))
            << "by frame, then id";
      }
      all.push_back(e);
    }
  }
  const RunRecord finished = session.finish();
  ASSERT_EQ(finished.tracks.size(), batch.tracks.size());
  for (std::size_t i = 0; i < batch.tracks.size(); ++i) {
    EXPECT_EQ(finished.tracks[i].frame, batch.tracks[i].frame);
    EXPECT_EQ(finished.tracks[i].id, batch.tracks[i].id);
    EXPECT_TRUE(finished.tracks[i].box.center() == batch.tracks[i].box.center());
  }
  std::map<int, StreamEstimate> last;
  std::map<int, int> first_observations;
  for (const StreamEstimate& e : all) {
    if (e.observations < min_frames(Method::kAuto)) {
      EXPECT_EQ(e.estimate.status, Status::kInsufficient);
    }
    if (e.estimate.ok()) {
      EXPECT_GE(e.observations, min_frames(Method::kAuto));
    }
    first_observations.try_emplace(e.id, e.observations);
    last.insert_or_assign(e.id, e);
  }
  ASSERT_EQ(last.size(), 2u);
  for (const auto& [id, n] : first_observations) {
    EXPECT_GE(n, tracking::TrackerOptions{}.min_hits) << "track " << id << " starts with its tentative frames";
  }
  for (const TargetResult& t : batch.result.targets) {
    ASSERT_TRUE(last.contains(t.id)) << t.id;
    const StreamEstimate& e = last.at(t.id);
    ASSERT_TRUE(t.estimate.ok()) << t.estimate.message;
    EXPECT_EQ(e.observations, t.detections);
    EXPECT_EQ(e.frame, t.estimate.state.frame);
    EXPECT_TRUE(e.estimate.state.position == t.estimate.state.position) << t.id;
    EXPECT_TRUE(e.estimate.state.covariance == t.estimate.state.covariance) << t.id;
  }
  ASSERT_EQ(finished.result.targets.size(), batch.result.targets.size());
  for (std::size_t i = 0; i < batch.result.targets.size(); ++i) {
    EXPECT_TRUE(finished.result.targets[i].estimate.state.position == batch.result.targets[i].estimate.state.position);
  }
}

// Poses that come two frames after their frames: the frames wait, and are tracked in order when
// their pose comes; the record is the batch's.
TEST(RunSessionPixels, FramesWaitForLatePoses) {
  Replayed f;
  MemoryFrameSource batch_frames(f.frames);
  const RunRecord batch = run(f.config(&batch_frames));

  Replayed g;
  RunConfig c = g.config(nullptr);
  c.poses.per_frame->samples.clear();
  RunSession session(c, {.stream = false});
  const auto& poses = g.sim.telemetry.samples;
  for (std::size_t i = 0; i < g.frames.size(); ++i) {
    (void)session.push_frame(g.frames[i]);
    if (i >= 2) (void)session.push_pose(poses[i - 2]);
    EXPECT_EQ(session.frames_waiting(), i >= 2 ? 2 : static_cast<int>(i) + 1);
  }
  (void)session.push_pose(poses[poses.size() - 2]);
  (void)session.push_pose(poses.back());
  EXPECT_EQ(session.frames_waiting(), 0);
  const RunRecord r = session.finish();
  EXPECT_EQ(r.frames, batch.frames);
  ASSERT_EQ(r.tracks.size(), batch.tracks.size());
  for (std::size_t i = 0; i < r.tracks.size(); ++i) EXPECT_EQ(r.tracks[i].id, batch.tracks[i].id);
  ASSERT_EQ(r.result.targets.size(), batch.result.targets.size());
  for (std::size_t i = 0; i < r.result.targets.size(); ++i) {
    EXPECT_TRUE(r.result.targets[i].estimate.state.position == batch.result.targets[i].estimate.state.position);
  }
}

// Pixels posed from position and attitude streams (by time): at rates that sample every frame's
// instant (10 and 50 Hz for 5 Hz frames), the poses of the true per-frame telemetry.
TEST(RunSessionPixels, StreamsPoseFramesByTime) {
  Replayed f;
  const sim::Scenario sc = *sim::preset("two-targets");
  const double t_end = f.sim.true_telemetry.samples.back().time_s;
  TelemetryStreams streams;
  for (int k = 0; k <= static_cast<int>(std::lround(t_end * 10)) + 1; ++k) {
    streams.positions.push_back({k / 10.0, sim::camera_pose_at(sc.flight, k / 10.0).T_world_cam.t, 0});
  }
  for (int k = 0; k <= static_cast<int>(std::lround(t_end * 50)) + 1; ++k) {
    streams.attitudes.push_back({k / 50.0, Quat(sim::camera_pose_at(sc.flight, k / 50.0).T_world_cam.R), 0});
  }
  MemoryFrameSource a(f.frames);
  RunConfig by_frame = f.config(&a);
  by_frame.poses.per_frame = f.sim.true_telemetry;
  const RunRecord want = run(by_frame);
  Replayed g;
  MemoryFrameSource b(g.frames);
  RunConfig by_time = g.config(&b);
  by_time.poses.per_frame.reset();
  by_time.poses.streams = streams;
  ASSERT_EQ(by_time.validate(), "");
  const RunRecord got = run(by_time);
  ASSERT_EQ(got.telemetry.samples.size(), want.telemetry.samples.size());
  for (std::size_t i = 0; i < got.telemetry.samples.size(); ++i) {
    EXPECT_LT((got.telemetry.samples[i].T_world_cam.t - want.telemetry.samples[i].T_world_cam.t).norm(), 1e-9);
  }
  ASSERT_EQ(got.result.targets.size(), want.result.targets.size());
  for (std::size_t i = 0; i < got.result.targets.size(); ++i) {
    EXPECT_LT((got.result.targets[i].estimate.state.position - want.result.targets[i].estimate.state.position).norm(),
              1e-6);
  }
  EXPECT_EQ(got.result.assumptions->pose_sync, "time");
}

}  // namespace
}  // namespace flyloc
