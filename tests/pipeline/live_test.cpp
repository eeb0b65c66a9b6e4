// The run on live poses (pipeline/live.hpp) against a scripted source on a virtual clock: the
// samples arriving as time passes give run()'s record on the same samples, bit for bit; a source
// that falls silent ends the run with the frames reached; one that never sends is an InputError
// naming it; a frame far ahead of the clock is refused. MAVLink over a socket:
// tests/e2e/mavlink_live_test.cpp.
#include "flyloc/pipeline/live.hpp"

#include <gtest/gtest.h>

#include "flyloc/core/error.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc {
namespace {

// Gives each sample once the virtual clock passed its time plus `delay_s`; poll() advances the
// clock by its timeout. Silent after `stop_after_s` (sample time).
class ScriptedSource final : public LivePoseSource {
 public:
  ScriptedSource(TelemetryStreams s, double start_s, double delay_s, double stop_after_s = INFINITY)
      : s_(std::move(s)), now_(start_s), delay_(delay_s), stop_(stop_after_s) {}
  PoseUpdate poll(double timeout_s) override {
    now_ += timeout_s;
    ++polls_;
    PoseUpdate u;
    for (; p_ < s_.positions.size() && s_.positions[p_].time_s + delay_ <= now_ && s_.positions[p_].time_s <= stop_; ++p_) {
      u.positions.push_back(s_.positions[p_]);
    }
    for (; a_ < s_.attitudes.size() && s_.attitudes[a_].time_s + delay_ <= now_ && s_.attitudes[a_].time_s <= stop_; ++a_) {
      u.attitudes.push_back(s_.attitudes[a_]);
    }
    return u;
  }
  [[nodiscard]] double now() const override { return now_; }
  [[nodiscard]] std::optional<Geodetic> origin() const override { return p_ > 0 ? s_.origin : std::nullopt; }
  [[nodiscard]] std::string name() const override { return "scripted"; }
  int polls_ = 0;

 private:
  TelemetryStreams s_;
  std::size_t p_ = 0, a_ = 0;
  double now_, delay_, stop_;
};

struct Flight {
  sim::SimulationOutput out = sim::simulate(*sim::preset("paper"));
  TelemetryStreams streams;
  std::vector<FrameTime> times;
  Flight() {
    streams.origin = Geodetic{47.0, 8.0, 400.0};
    streams.position_source = streams.attitude_source = "scripted";
    for (const CameraSample& c : out.telemetry.samples) {
      streams.positions.push_back({c.time_s, c.T_world_cam.t, 0, c.agl_m});
      streams.attitudes.push_back({c.time_s, Quat(c.T_world_cam.R).normalized(), 0});
      times.push_back({c.frame, c.time_s, 0});
    }
  }
  [[nodiscard]] RunConfig config() const {
    RunConfig c;
    c.camera = &out.camera;
    c.poses.streams = streams;
    c.poses.sync = FrameSync::kTime;
    c.poses.frame_times = times;
    c.poses.source = "scripted";
    c.detections = out.detections;
    c.localize.method = Method::kMle;
    return c;
  }
};

TEST(RunLive, SamplesAsTheyArriveGiveTheBatchRecord) {
  const Flight f;
  const RunRecord batch = run(f.config());
  RunConfig live = f.config();
  live.poses.streams.reset();  // they come from the source
  ScriptedSource source(f.streams, -1.0, 0.01);
  LiveSummary summary;
  int emitted = 0;
  LiveRunOptions options;
  options.session.stream = true;
  const RunRecord r = run_live(live, source, options, [&](const std::vector<StreamEstimate>& e) {
    emitted += static_cast<int>(e.size());
  }, &summary);
  EXPECT_EQ(summary.frames_pushed, 40);
  EXPECT_FALSE(summary.telemetry_stopped);
  EXPECT_EQ(summary.positions, 40);
  EXPECT_EQ(emitted, 40);  // one target, a line per frame
  ASSERT_EQ(r.result.targets.size(), batch.result.targets.size());
  const Estimate& a = r.result.targets[0].estimate;
  const Estimate& b = batch.result.targets[0].estimate;
  EXPECT_EQ(a.status, b.status);
  EXPECT_TRUE(a.state.position == b.state.position) << a.state.position.transpose() << " / " << b.state.position.transpose();
  EXPECT_TRUE(a.state.covariance == b.state.covariance);
  EXPECT_EQ(r.result.origin->lat_deg, 47.0);  // the source's origin, known at its first position
  // Bounded: the clock ran to the last frame and a delay, in polls of poll_s.
  EXPECT_LT(source.polls_, static_cast<int>((f.times.back().time_s + 1.0 + 0.01) / options.poll_s) + 10);
}

TEST(RunLive, SilenceEndsTheRunWithTheFramesReached) {
  const Flight f;
  RunConfig live = f.config();
  live.poses.streams.reset();
  ScriptedSource source(f.streams, -0.1, 0.0, /*stop_after_s=*/f.times[19].time_s);  // frames 1..20 covered
  LiveSummary summary;
  LiveRunOptions options;
  options.telemetry_timeout_s = 0.5;
  const RunRecord r = run_live(live, source, options, {}, &summary);
  EXPECT_TRUE(summary.telemetry_stopped);
  EXPECT_EQ(summary.frames_pushed, 20);
  EXPECT_EQ(summary.frames_left, 20);
  ASSERT_EQ(r.result.targets.size(), 1u);
  EXPECT_EQ(r.result.targets[0].detections, 20);
}

TEST(RunLive, NoPositionOrAFrameOffTheClockIsAnInputError) {
  const Flight f;
  RunConfig live = f.config();
  live.poses.streams.reset();
  ScriptedSource silent(f.streams, -1.0, 0.0, /*stop_after_s=*/-INFINITY);
  LiveRunOptions options;
  options.telemetry_timeout_s = 0.3;
  try {
    (void)run_live(live, silent, options);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "scripted");
    EXPECT_NE(std::string(e.what()).find("no position arrived within 0.3 s"), std::string::npos) << e.what();
  }
  for (FrameTime& t : live.poses.frame_times) t.time_s += 1000;  // not on the source's clock
  ScriptedSource source(f.streams, -0.1, 0.0);
  try {
    (void)run_live(live, source, options);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ahead of scripted's clock"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace flyloc
