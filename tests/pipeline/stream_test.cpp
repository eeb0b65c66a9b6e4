// The streaming localizer (pipeline/stream.hpp): a sliding-window re-solve with the batch
// estimator, so its answers are the batch's on the same frames.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <span>
#include <vector>

#include "flyloc/core/error.hpp"
#include "flyloc/pipeline/localize.hpp"
#include "flyloc/pipeline/stream.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc {
namespace {

sim::SimulationOutput simulated(const std::string& preset) {
  const auto sc = sim::preset(preset);
  EXPECT_TRUE(sc) << preset;
  return sim::simulate(*sc);
}

// Every answer of a stream, in the order emitted.
std::vector<StreamEstimate> stream_all(const sim::SimulationOutput& out, const StreamLocalizeOptions& options) {
  std::vector<StreamEstimate> all;
  stream_localize({out.camera, out.telemetry, out.detections, "sim"}, options,
                  [&](const StreamEstimate& e) { all.push_back(e); });
  return all;
}

StreamOptions options(int window = kStreamWindowFrames, int every = 1, Method m = Method::kAuto) {
  StreamOptions o;
  o.method = m;
  o.max_window_frames = window;
  o.solve_every = every;
  return o;
}

LocalizeOptions auto_batch() {
  LocalizeOptions o;
  o.method = Method::kAuto;
  return o;
}

StreamLocalizeOptions auto_stream() {
  StreamLocalizeOptions o;
  o.localize.method = Method::kAuto;
  return o;
}

void expect_same_estimate(const Estimate& a, const Estimate& b, const std::string& what) {
  EXPECT_EQ(a.status, b.status) << what;
  EXPECT_EQ(a.message, b.message) << what;
  EXPECT_EQ(a.method, b.method) << what;
  EXPECT_EQ(a.model, b.model) << what;
  EXPECT_EQ(a.frames_used, b.frames_used) << what;
  EXPECT_EQ(a.state.frame, b.state.frame) << what;
  EXPECT_EQ(a.state.time_s, b.state.time_s) << what;
  // Bit for bit: the same observations through the same estimator.
  EXPECT_TRUE(a.state.position == b.state.position) << what;
  EXPECT_TRUE(a.state.velocity == b.state.velocity) << what;
  EXPECT_TRUE(a.state.covariance == b.state.covariance) << what;
  EXPECT_EQ(a.range_m, b.range_m) << what;
  EXPECT_EQ(a.cost, b.cost) << what;
}

TEST(StreamLocalizer, NoNumberBeforeTheMethodsMinimumFrames) {
  const auto out = simulated("paper");
  for (const Method m : {Method::kAuto, Method::kMle, Method::kStatic}) {
    StreamLocalizeOptions o;
    o.localize.method = m;
    const auto all = stream_all(out, o);
    ASSERT_FALSE(all.empty());
    for (const StreamEstimate& e : all) {
      if (e.observations < min_frames(m)) {
        EXPECT_EQ(e.estimate.status, Status::kInsufficient) << to_string(m) << " frame " << e.frame;
        EXPECT_FALSE(e.estimate.ok());
        EXPECT_NE(e.estimate.message.find("needs at least"), std::string::npos) << e.estimate.message;
      } else {
        EXPECT_NE(e.estimate.status, Status::kInsufficient) << to_string(m) << " frame " << e.frame;
      }
    }
    // The paper's flight answers by its last frame.
    EXPECT_TRUE(all.back().estimate.ok()) << to_string(m) << ": " << all.back().estimate.message;
  }
}

TEST(StreamLocalizer, OneAnswerPerObservedTargetPerFrameAtThatFrame) {
  const auto out = simulated("two-targets");
  std::map<int, std::set<int>> detected;  // frame -> ids
  for (const Detection& d : out.detections) detected[d.frame].insert(d.id);
  const auto all = stream_all(out, auto_stream());

  std::map<int, std::vector<int>> answered;  // frame -> ids, in the order emitted
  int previous_frame = std::numeric_limits<int>::min();
  std::map<int, int> seen;  // id -> its frames so far
  for (const StreamEstimate& e : all) {
    EXPECT_GE(e.frame, previous_frame) << "answers come by frame";
    previous_frame = e.frame;
    answered[e.frame].push_back(e.id);
    const CameraSample* s = out.telemetry.find(e.frame);
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(e.time_s, s->time_s);
    EXPECT_EQ(e.observations, ++seen[e.id]) << "the default window holds every frame";
    if (e.estimate.ok()) {
      // At the frame pushed, its range from that frame's camera.
      EXPECT_EQ(e.estimate.state.frame, e.frame);
      EXPECT_EQ(e.estimate.state.time_s, e.time_s);
      EXPECT_DOUBLE_EQ(e.estimate.range_m, (e.estimate.state.position - s->T_world_cam.t).norm());
      EXPECT_EQ(e.estimate.frames_used.back(), e.frame);
    }
  }
  ASSERT_EQ(answered.size(), detected.size());
  for (const auto& [frame, ids] : detected) {
    EXPECT_EQ(answered[frame], std::vector<int>(ids.begin(), ids.end())) << "frame " << frame;
  }
  EXPECT_EQ(seen.size(), 2u);
}

TEST(StreamLocalizer, LastFrameIsTheBatchAnswerBitForBit) {
  for (const char* preset : {"two-targets", "paper"}) {
    const auto out = simulated(preset);
    const auto all = stream_all(out, auto_stream());
    std::map<int, StreamEstimate> last;
    for (const StreamEstimate& e : all) last.insert_or_assign(e.id, e);
    const LocalizeResult batch = localize({out.camera, out.telemetry, out.detections, "sim"}, auto_batch());
    ASSERT_EQ(batch.targets.size(), last.size());
    for (const TargetResult& t : batch.targets) {
      ASSERT_TRUE(t.estimate.ok()) << t.estimate.message;
      const StreamEstimate& s = last.at(t.id);
      EXPECT_EQ(s.observations, t.detections);
      expect_same_estimate(s.estimate, t.estimate, std::string(preset) + " target " + std::to_string(t.id));
    }
  }
}

TEST(StreamLocalizer, TheWindowKeepsTheMostRecentFrames) {
  const auto out = simulated("paper");
  const LocalizeInput in{out.camera, out.telemetry, out.detections, "sim"};
  const int id = out.detections.front().id;
  const auto obs = observations_for(in, id, 3.0);
  ASSERT_EQ(obs.size(), 40u);
  constexpr int kWindow = 12;
  StreamLocalizer stream(options(kWindow));
  for (std::size_t k = 0; k < obs.size(); ++k) {
    const TargetObservation to{id, obs[k]};
    const auto answers = stream.push(obs[k].frame, obs[k].time_s, {&to, 1});
    ASSERT_EQ(answers.size(), 1u);
    const auto window = stream.window(id);
    const std::size_t n = std::min<std::size_t>(k + 1, kWindow);
    ASSERT_EQ(window.size(), n);
    EXPECT_EQ(answers[0].observations, static_cast<int>(n));
    EXPECT_EQ(window.front().frame, obs[k + 1 - n].frame);
    EXPECT_EQ(window.back().frame, obs[k].frame);
    // The answer is the batch estimator's on the window, at the frame pushed.
    const std::vector<Observation> recent(obs.begin() + static_cast<std::ptrdiff_t>(k + 1 - n),
                                          obs.begin() + static_cast<std::ptrdiff_t>(k + 1));
    expect_same_estimate(answers[0].estimate, estimate(Method::kAuto, recent), "frame " + std::to_string(obs[k].frame));
    for (int f : answers[0].estimate.frames_used) EXPECT_GE(f, window.front().frame);
  }
  EXPECT_EQ(stream.targets(), std::vector<int>{id});
  EXPECT_TRUE(stream.window(id + 1).empty());
}

TEST(StreamLocalizer, SolvesEveryNthFrameOfATarget) {
  const auto out = simulated("paper");
  StreamLocalizeOptions o = auto_stream();
  o.solve_every = 5;
  const auto all = stream_all(out, o);
  ASSERT_EQ(all.size(), 8u);  // 40 frames
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i].observations, 5 * static_cast<int>(i + 1));
}

TEST(StreamLocalizer, AnInvalidObservationFailsItsFrameOnly) {
  const auto out = simulated("paper");
  const LocalizeInput in{out.camera, out.telemetry, out.detections, "sim"};
  auto obs = observations_for(in, 1, 3.0);
  obs[5].T_world_cam.t.x() = std::numeric_limits<double>::quiet_NaN();
  StreamLocalizer stream({});
  for (std::size_t k = 0; k < obs.size(); ++k) {
    const TargetObservation to{1, obs[k]};
    const auto a = stream.push(obs[k].frame, obs[k].time_s, {&to, 1});
    ASSERT_EQ(a.size(), 1u);
    if (k == 5) {
      EXPECT_EQ(a[0].estimate.status, Status::kFailed);
      EXPECT_NE(a[0].estimate.message.find("invalid input at frame " + std::to_string(obs[k].frame)), std::string::npos)
          << a[0].estimate.message;
    }
    EXPECT_EQ(a[0].observations, static_cast<int>(k < 5 ? k + 1 : k)) << "not kept in the window";
  }
  EXPECT_EQ(stream.window(1).size(), 39u);
}

// A target known only later (a track confirmed after its tentative frames): its earlier frames
// added, the next push answers as if they had been pushed, bit for bit.
TEST(StreamLocalizer, EarlierObservationsJoinTheWindowOfANewTarget) {
  const auto out = simulated("paper");
  const auto obs = observations_for({out.camera, out.telemetry, out.detections, "sim"}, 1, 3.0);
  ASSERT_GT(obs.size(), 10u);
  StreamLocalizer pushed(options());
  std::vector<StreamEstimate> want;
  for (const Observation& o : obs) want = pushed.push(o.frame, o.time_s, std::vector<TargetObservation>{{1, o}});

  StreamLocalizer late(options());
  const std::size_t k = 6;
  for (std::size_t i = 0; i < k; ++i) {
    EXPECT_TRUE(late.push(obs[i].frame, obs[i].time_s, {}).empty());  // frames without the target yet
  }
  late.add_earlier(1, std::span(obs).first(k));
  EXPECT_EQ(late.window(1).size(), k);
  std::vector<StreamEstimate> got;
  for (std::size_t i = k; i < obs.size(); ++i) {
    got = late.push(obs[i].frame, obs[i].time_s, std::vector<TargetObservation>{{1, obs[i]}});
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(got[0].observations, static_cast<int>(i) + 1);
  }
  ASSERT_EQ(want.size(), 1u);
  expect_same_estimate(got[0].estimate, want[0].estimate, "the last frame");
}

TEST(StreamLocalizer, AFrameWithoutTargetsAnswersNothing) {
  StreamLocalizer stream({});
  EXPECT_TRUE(stream.push(1, 0.0, {}).empty());
  EXPECT_TRUE(stream.targets().empty());
}

TEST(StreamLocalizerDeathTest, FramesMustIncrease) {
  StreamLocalizer stream({});
  (void)stream.push(3, 0.4, {});
  EXPECT_DEATH((void)stream.push(3, 0.6, {}), "increase");
  EXPECT_DEATH((void)stream.push(4, 0.4, {}), "increase");
  EXPECT_DEATH(StreamLocalizer(options(kStreamWindowFrames, 0)), "valid options");
  // Earlier observations: of a target not observed yet, and not after the last frame pushed.
  const auto out = simulated("paper");
  const auto obs = observations_for({out.camera, out.telemetry, out.detections, "sim"}, 1, 3.0);
  ASSERT_GT(obs.size(), 5u);
  StreamLocalizer late({});
  (void)late.push(obs[2].frame, obs[2].time_s, std::vector<TargetObservation>{{1, obs[2]}});
  EXPECT_DEATH(late.add_earlier(1, std::span(obs).first(2)), "not observed yet");
  EXPECT_DEATH(late.add_earlier(2, std::span(obs).subspan(3, 2)), "last frame pushed");
}

TEST(StreamOptions, ValidateNamesTheField) {
  EXPECT_EQ(StreamOptions{}.validate(), "");
  const auto starts = [](const StreamOptions& o, const std::string& field) {
    const std::string bad = o.validate();
    EXPECT_EQ(bad.rfind(field + " ", 0), 0u) << bad;
  };
  StreamOptions o;
  o.estimate.frames = {1, 2, 3};
  starts(o, "estimate.frames");
  o = {};
  o.estimate.reference = ReferenceFrame{};
  starts(o, "estimate.reference");
  starts(options(2), "max_window_frames");  // auto needs 3
  EXPECT_EQ(options(2, 1, Method::kStereo).validate(), "");
  starts(options(kStreamWindowFrames, 0), "solve_every");
  o = {};
  o.estimate.max_iterations = 0;
  starts(o, "estimate.max_iterations");

  EXPECT_EQ(StreamLocalizeOptions{}.validate(), "");
  StreamLocalizeOptions so;
  so.localize.at_frame = 40;
  EXPECT_EQ(so.validate().rfind("at_frame ", 0), 0u) << so.validate();
  so = {};
  so.localize.estimate.frames = {1, 40};
  EXPECT_EQ(so.validate().rfind("frames ", 0), 0u) << so.validate();
  so = {};
  so.localize.pixel_sigma = 0;
  EXPECT_EQ(so.validate().rfind("pixel_sigma ", 0), 0u) << so.validate();
  so = {};
  so.max_window_frames = 1;
  EXPECT_EQ(so.validate().rfind("max_window_frames ", 0), 0u) << so.validate();
}

TEST(StreamLocalize, BadInputThrowsBeforeTheFirstAnswer) {
  const auto out = simulated("paper");
  int emitted = 0;
  const auto count = [&](const StreamEstimate&) { ++emitted; };
  std::vector<Detection> dets = out.detections;
  dets.back().frame = 99;  // no telemetry
  dets.back().source_line = 40;
  try {
    stream_localize({out.camera, out.telemetry, dets, "dets.txt"}, {}, count);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "dets.txt");
    EXPECT_EQ(e.line(), 40);
    EXPECT_EQ(e.field(), "frame");
  }
  EXPECT_EQ(emitted, 0);

  StreamLocalizeOptions only;
  only.localize.target = 7;
  try {
    stream_localize({out.camera, out.telemetry, out.detections, "sim"}, only, count);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {  // the option's field, not a flag
    EXPECT_EQ(e.source(), "");
    EXPECT_EQ(e.field(), "target");
  }
  only.localize.target = 1;
  stream_localize({out.camera, out.telemetry, out.detections, "sim"}, only, count);
  EXPECT_EQ(emitted, 40);

  StreamLocalizeOptions at;
  at.localize.at_frame = 40;
  EXPECT_THROW(stream_localize({out.camera, out.telemetry, out.detections, "sim"}, at, count), InputError);

  Telemetry backwards = out.telemetry;
  backwards.samples.back().time_s = 0;
  emitted = 0;
  EXPECT_THROW(stream_localize({out.camera, backwards, out.detections, "sim"}, {}, count), InputError);
  EXPECT_EQ(emitted, 0);
}

}  // namespace
}  // namespace flyloc
