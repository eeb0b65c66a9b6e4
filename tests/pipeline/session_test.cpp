// The run frame by frame (pipeline/session.hpp): detections and poses pushed as they arrive, in
// any interleaving, give the batch run()'s record and, frame by frame, stream_localize()'s
// answers; frames wait for their poses (bounded), and a frame the poses cannot cover is the
// batch's InputError. Pixels: tests/pixels/pixels_test.cpp.
#include "flyloc/pipeline/session.hpp"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "flyloc/core/error.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc {
namespace {

struct Sim {
  sim::Scenario scenario;
  sim::SimulationOutput out;
  explicit Sim(const std::string& preset) : scenario(*sim::preset(preset)), out(sim::simulate(scenario)) {}

  // The batch configuration of the detections file, poses per frame.
  [[nodiscard]] RunConfig config(Method m = Method::kAuto) const {
    RunConfig c;
    c.camera = &out.camera;
    c.poses.per_frame = out.telemetry;
    c.poses.source = "telemetry.csv";
    c.detections = out.detections;
    c.detections_source = "detections.txt";
    c.localize.method = m;
    return c;
  }
  // The same with no poses or detections yet: they come by push.
  [[nodiscard]] RunConfig live(Method m = Method::kAuto) const {
    RunConfig c = config(m);
    c.poses.per_frame->samples.clear();
    c.detections->clear();
    return c;
  }
  [[nodiscard]] std::map<int, std::vector<Detection>> by_frame() const {
    std::map<int, std::vector<Detection>> f;
    for (const Detection& d : out.detections) f[d.frame].push_back(d);
    return f;
  }
};

void expect_same_estimate(const Estimate& a, const Estimate& b, const std::string& what) {
  EXPECT_EQ(a.status, b.status) << what;
  EXPECT_EQ(a.message, b.message) << what;
  EXPECT_EQ(a.model, b.model) << what;
  EXPECT_EQ(a.state.frame, b.state.frame) << what;
  EXPECT_EQ(a.state.time_s, b.state.time_s) << what;
  EXPECT_TRUE(a.state.position == b.state.position) << what;
  EXPECT_TRUE(a.state.velocity == b.state.velocity) << what;
  EXPECT_TRUE(a.state.covariance == b.state.covariance) << what;
}

void expect_same_record(const RunRecord& a, const RunRecord& b) {
  ASSERT_EQ(a.result.targets.size(), b.result.targets.size());
  for (std::size_t i = 0; i < a.result.targets.size(); ++i) {
    EXPECT_EQ(a.result.targets[i].id, b.result.targets[i].id);
    EXPECT_EQ(a.result.targets[i].detections, b.result.targets[i].detections);
    expect_same_estimate(a.result.targets[i].estimate, b.result.targets[i].estimate,
                         "target " + std::to_string(a.result.targets[i].id));
  }
  ASSERT_EQ(a.telemetry.samples.size(), b.telemetry.samples.size());
  for (std::size_t i = 0; i < a.telemetry.samples.size(); ++i) {
    EXPECT_EQ(a.telemetry.samples[i].frame, b.telemetry.samples[i].frame);
    EXPECT_TRUE(a.telemetry.samples[i].T_world_cam.t == b.telemetry.samples[i].T_world_cam.t);
  }
  EXPECT_EQ(a.tracks.size(), b.tracks.size());
  ASSERT_TRUE(a.result.assumptions && b.result.assumptions);
  EXPECT_EQ(a.result.assumptions->method, b.result.assumptions->method);
  EXPECT_EQ(a.result.assumptions->pose_sync, b.result.assumptions->pose_sync);
  EXPECT_EQ(a.result.assumptions->ground, b.result.assumptions->ground);
  EXPECT_EQ(a.result.assumptions->agl_m, b.result.assumptions->agl_m);
}

// Pushed frame by frame with each frame's pose just before it, the session answers as
// stream_localize() does at every frame, and finishes with run()'s record.
TEST(RunSession, DetectionsPushedLiveAnswerAsTheStreamAndFinishAsTheBatch) {
  const Sim s("two-targets");
  std::vector<StreamEstimate> want;
  StreamLocalizeOptions so;
  so.localize.method = Method::kAuto;
  stream_localize({s.out.camera, s.out.telemetry, s.out.detections, "sim"}, so,
                  [&](const StreamEstimate& e) { want.push_back(e); });

  RunSession session(s.live());
  std::vector<StreamEstimate> got;
  const auto frames = s.by_frame();
  for (const CameraSample& pose : s.out.telemetry.samples) {
    EXPECT_TRUE(session.push_pose(pose).empty());  // no frame waits for it
    const auto it = frames.find(pose.frame);
    if (it == frames.end()) continue;
    for (const StreamEstimate& e : session.push_detections({pose.frame, 0, 0}, it->second)) got.push_back(e);
  }
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].frame, want[i].frame);
    EXPECT_EQ(got[i].id, want[i].id);
    EXPECT_EQ(got[i].observations, want[i].observations);
    expect_same_estimate(got[i].estimate, want[i].estimate, "line " + std::to_string(i));
  }
  expect_same_record(session.finish(), run(s.config()));
}

// Poses pushed with the camera's height above the ground make the ground cue the telemetry's, as
// the same poses in the configuration do (the record's assumptions say which).
TEST(RunSession, PushedPosesWithAglGiveTheTelemetrysGroundCue) {
  Sim s("paper");
  for (CameraSample& c : s.out.telemetry.samples) c.agl_m = c.T_world_cam.t.z();  // flat ground at z = 0
  RunSession session(s.live());
  const auto frames = s.by_frame();
  for (const CameraSample& pose : s.out.telemetry.samples) {
    (void)session.push_pose(pose);
    const auto it = frames.find(pose.frame);
    if (it != frames.end()) (void)session.push_detections({pose.frame, 0, 0}, it->second);
  }
  const RunRecord live = session.finish(), batch = run(s.config());
  ASSERT_TRUE(live.result.assumptions);
  EXPECT_EQ(live.result.assumptions->ground, "telemetry");
  expect_same_record(live, batch);
}

// Poses that come late (three frames behind) or early: the frames wait and are answered when
// their pose comes, in frame order; the record is the batch's.
TEST(RunSession, FramesWaitForTheirPoses) {
  const Sim s("paper");
  const auto frames = s.by_frame();
  RunSession session(s.live(Method::kMle));
  const auto& poses = s.out.telemetry.samples;
  std::vector<int> answered;
  std::size_t next_pose = 0;
  for (const auto& [frame, dets] : frames) {
    for (const StreamEstimate& e : session.push_detections({frame, 0, 0}, dets)) answered.push_back(e.frame);
    // The pose of the frame 3 back.
    while (next_pose < poses.size() && poses[next_pose].frame <= frame - 3) {
      for (const StreamEstimate& e : session.push_pose(poses[next_pose++])) answered.push_back(e.frame);
    }
  }
  EXPECT_EQ(session.frames_waiting(), 3);
  while (next_pose < poses.size()) {
    for (const StreamEstimate& e : session.push_pose(poses[next_pose++])) answered.push_back(e.frame);
  }
  EXPECT_EQ(session.frames_waiting(), 0);
  std::vector<int> want;
  for (const auto& [frame, dets] : frames) want.push_back(frame);
  EXPECT_EQ(answered, want);  // every frame once, in order
  expect_same_record(session.finish(), run(s.config(Method::kMle)));
}

// Position and attitude streams at their own rates, pushed interleaved with the frames (each
// frame pushed as soon as it is taken, its poses a little later): the batch's interpolation.
TEST(RunSession, StreamsPushedLiveInterpolateAsTheBatch) {
  const Sim s("paper");
  const sim::FlightOptions& flight = s.scenario.flight;
  const double t_end = s.out.telemetry.samples.back().time_s;
  TelemetryStreams streams;
  for (int k = 0; k / 10.0 <= t_end + 0.1; ++k) {
    streams.positions.push_back({k / 10.0, sim::camera_pose_at(flight, k / 10.0).T_world_cam.t, k + 2});
  }
  for (int k = 0; k / 47.0 <= t_end + 0.1; ++k) {
    streams.attitudes.push_back({k / 47.0, Quat(sim::camera_pose_at(flight, k / 47.0).T_world_cam.R), k + 2});
  }
  const double offset = 0.25;  // camera clock minus telemetry clock
  const double fps = 1.0 / s.out.telemetry.samples[1].time_s;
  RunConfig batch = s.config(Method::kMle);
  batch.poses.per_frame.reset();
  batch.poses.streams = streams;
  batch.poses.sync = FrameSync::kTime;
  batch.poses.time_offset_s = offset;
  batch.poses.fps = fps;
  batch.poses.first_frame_time_s = offset;
  const RunRecord want = run(batch);

  RunConfig live = batch;
  live.poses.streams->positions.clear();
  live.poses.streams->attitudes.clear();
  live.poses.fps.reset();  // each push brings its frame's time
  live.poses.first_frame_time_s.reset();
  live.detections->clear();
  RunSession session(live, {.stream = false});
  std::size_t p = 0, a = 0;
  for (const auto& [frame, dets] : s.by_frame()) {
    const double t_cam = offset + (frame - 1) / fps;
    EXPECT_TRUE(session.push_detections({frame, t_cam, 0}, dets).empty());  // no answers: not streaming
    const double t = t_cam - offset - 0.3;  // the telemetry lags the frames by 0.3 s
    while (p < streams.positions.size() && streams.positions[p].time_s <= t) {
      (void)session.push_position(streams.positions[p++]);
    }
    while (a < streams.attitudes.size() && streams.attitudes[a].time_s <= t) {
      (void)session.push_attitude(streams.attitudes[a++]);
    }
    EXPECT_GT(session.frames_waiting(), 0);
  }
  while (p < streams.positions.size()) (void)session.push_position(streams.positions[p++]);
  while (a < streams.attitudes.size()) (void)session.push_attitude(streams.attitudes[a++]);
  EXPECT_EQ(session.frames_waiting(), 0);
  expect_same_record(session.finish(), want);
}

// Streaming answers are honest: no number before the method's fewest frames.
TEST(RunSession, NoNumberBeforeTheMethodsFewestFrames) {
  const Sim s("paper");
  for (const Method m : {Method::kAuto, Method::kMle, Method::kStatic}) {
    RunConfig c = s.config(m);
    RunSession session(c);
    (void)session.close_poses();
    int answers = 0;
    for (const auto& [frame, dets] : s.by_frame()) {
      for (const StreamEstimate& e : session.push_detections({frame, 0, 0}, dets)) {
        ++answers;
        if (e.observations < min_frames(m)) {
          EXPECT_EQ(e.estimate.status, Status::kInsufficient) << e.frame;
        }
        if (e.estimate.ok()) {
          EXPECT_GE(e.observations, min_frames(m));
        }
      }
    }
    EXPECT_EQ(answers, static_cast<int>(s.out.detections.size()));
  }
}

// A frame the poses passed without covering, or that falls before them, is the batch's
// InputError; so are more waiting frames than the bound, and poses out of order.
TEST(RunSession, FramesThePosesCannotCoverAreInputErrors) {
  const Sim s("paper");
  const auto frames = s.by_frame();
  const auto& poses = s.out.telemetry.samples;
  // By frame number: the poses skip frame 3.
  {
    RunConfig c = s.live();
    std::vector<Detection> dets = frames.at(3);
    dets.front().source_line = 7;
    RunSession session(c);
    (void)session.push_pose(poses[0]);
    (void)session.push_pose(poses[1]);
    (void)session.push_detections({3, 0, 0}, dets);  // waits
    EXPECT_EQ(session.frames_waiting(), 1);
    try {
      (void)session.push_pose(poses[3]);
      FAIL() << "no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), "detections.txt");
      EXPECT_EQ(e.line(), 7);
      EXPECT_NE(std::string(e.what()).find("frame 3 has no telemetry row"), std::string::npos) << e.what();
    }
  }
  // By time: a frame before the first position.
  {
    RunConfig c = s.live();
    c.poses.per_frame.reset();
    c.poses.streams = TelemetryStreams{};
    c.poses.streams->position_source = "gps.csv";
    c.poses.sync = FrameSync::kTime;
    RunSession session(c);
    for (const CameraSample& pose : poses) {
      if (pose.time_s >= 1.0) (void)session.push_pose(pose);
    }
    try {
      (void)session.push_detections({2, 0.2, 0}, frames.at(2));
      FAIL() << "no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), "gps.csv");
      EXPECT_EQ(e.field(), "time_s");
      EXPECT_NE(std::string(e.what()).find("lies outside the position stream's span"), std::string::npos) << e.what();
    }
  }
  // The bound on waiting frames.
  {
    RunSession session(s.live(), {.max_waiting_frames = 3});
    for (int f = 1; f <= 3; ++f) (void)session.push_detections({f, 0, 0}, frames.at(f));
    EXPECT_THROW((void)session.push_detections({4, 0, 0}, frames.at(4)), InputError);
  }
  // Poses out of order, and frames out of order.
  {
    RunSession session(s.live());
    (void)session.push_pose(poses[1]);
    EXPECT_THROW((void)session.push_pose(poses[0]), InputError);
    (void)session.push_detections({2, 0, 0}, frames.at(2));
    EXPECT_THROW((void)session.push_detections({1, 0, 0}, frames.at(1)), InputError);
  }
  // Closed poses: a frame without one is an error at once.
  {
    RunConfig c = s.config();
    c.poses.per_frame->samples.resize(5);
    RunSession session(c);
    (void)session.close_poses();
    EXPECT_NO_THROW((void)session.push_detections({5, 0, 0}, frames.at(5)));
    EXPECT_THROW((void)session.push_detections({6, 0, 0}, frames.at(6)), InputError);
  }
}

TEST(RunSession, TheConfigurationIsValidatedAsRunsIs) {
  const Sim s("paper");
  RunConfig c = s.config();
  c.localize.pixel_sigma = -1;
  try {
    RunSession session(c);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "run configuration");
    EXPECT_NE(std::string(e.what()).find("localize.pixel_sigma"), std::string::npos) << e.what();
  }
  // Streaming answers at each frame: no batch reference frame, no frame list.
  c = s.config();
  c.localize.at_frame = 20;
  EXPECT_THROW(RunSession session(c), InputError);
  EXPECT_NO_THROW(RunSession session(c, {.stream = false}));
  c = s.config();
  c.localize.estimate.frames = {1, 2, 39, 40};
  EXPECT_THROW(RunSession session(c), InputError);
  // Interpolated detections: the batch needs the frame times, the session's pushes bring them.
  c = s.live();
  c.poses.sync = FrameSync::kTime;
  EXPECT_EQ(c.validate().rfind("poses.frame_times:", 0), 0u) << c.validate();
  EXPECT_EQ(c.validate_session(), "");
}

}  // namespace
}  // namespace flyloc
