#include "flyloc/pipeline/run.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "flyloc/core/error.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc {
namespace {

struct Paper {
  sim::SimulationOutput out = sim::simulate(*sim::preset("paper"));
  RunConfig config() const {
    RunConfig c;
    c.camera = &out.camera;
    c.camera_source = "cam.yaml";
    c.poses.per_frame = out.telemetry;
    c.poses.source = "telemetry.csv";
    c.detections = out.detections;
    c.detections_source = "detections.txt";
    return c;
  }
};

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

TEST(Run, DetectionsWithAPosePerFrameAreLocalizeAndRecordWhatTheyAssumed) {
  const Paper p;
  RunConfig c = p.config();
  c.localize.pixel_sigma = 2.5;
  const RunRecord r = run(c);
  const LocalizeResult direct = localize({p.out.camera, p.out.telemetry, p.out.detections, "d"}, c.localize);
  ASSERT_EQ(r.result.targets.size(), 1u);
  EXPECT_EQ(r.result.targets[0].estimate.state.position, direct.targets[0].estimate.state.position);
  EXPECT_EQ(r.result.targets[0].estimate.state.covariance, direct.targets[0].estimate.state.covariance);
  EXPECT_EQ(r.tracks.size(), p.out.detections.size());
  EXPECT_EQ(r.telemetry.samples.size(), p.out.telemetry.samples.size());
  ASSERT_TRUE(r.result.assumptions);
  const RunAssumptions& a = *r.result.assumptions;
  EXPECT_EQ(a.method, "mle");
  EXPECT_EQ(a.pixel_sigma_px, 2.5);
  EXPECT_EQ(a.pose_sync, "frame");
  EXPECT_EQ(a.ground, "none");  // mle takes no cues
  EXPECT_FALSE(a.speed_sigma_mps);
  ASSERT_EQ(a.sources.size(), 3u);
  EXPECT_EQ(a.sources[0].role, "camera");
  EXPECT_EQ(a.sources[0].name, "cam.yaml");
  EXPECT_EQ(a.sources[1].role, "telemetry");
  EXPECT_EQ(a.sources[2].role, "detections");
  EXPECT_EQ(a.sources[2].name, "detections.txt");
}

TEST(Run, InterpolatedAtFrameTimesThatAreTheSampleTimesGivesTheSamePoses) {
  const Paper p;
  RunConfig c = p.config();
  c.poses.sync = FrameSync::kTime;
  c.poses.fps = 1.0 / p.out.telemetry.samples[1].time_s;  // frame 1 at t = 0, then every dt
  const RunRecord r = run(c);
  ASSERT_EQ(r.telemetry.samples.size(), p.out.telemetry.samples.size());
  for (std::size_t i = 0; i < r.telemetry.samples.size(); ++i) {
    const CameraSample& a = r.telemetry.samples[i];
    const CameraSample& b = p.out.telemetry.samples[i];
    EXPECT_EQ(a.frame, b.frame);
    EXPECT_NEAR((a.T_world_cam.t - b.T_world_cam.t).norm(), 0, 1e-9) << a.frame;
    EXPECT_NEAR((a.T_world_cam.R - b.T_world_cam.R).norm(), 0, 1e-9) << a.frame;
  }
  EXPECT_EQ(r.result.assumptions->pose_sync, "time");
  const Vec3 batch = run(p.config()).result.targets[0].estimate.state.position;
  EXPECT_NEAR((r.result.targets[0].estimate.state.position - batch).norm(), 0, 1e-6);
}

TEST(Run, AFrameWithoutATimeNamesTheDetectionsLine) {
  const Paper p;
  RunConfig c = p.config();
  c.poses.sync = FrameSync::kTime;
  for (int k = 0; k < 40; ++k) {
    if (k + 1 != 21) c.poses.frame_times.push_back({k + 1, 0.2 * k, k + 2});
  }
  c.poses.frame_times_source = "frames.csv";
  std::vector<Detection> dets = *c.detections;
  for (std::size_t i = 0; i < dets.size(); ++i) dets[i].source_line = static_cast<int>(i) + 1;
  c.detections = dets;
  int line = 0;
  for (const Detection& d : dets) {
    if (d.frame == 21 && line == 0) line = d.source_line;
  }
  try {
    (void)run(c);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "detections.txt");
    EXPECT_EQ(e.line(), line);
    EXPECT_EQ(e.field(), "frame");
    EXPECT_NE(std::string(e.what()).find("frame 21 has no time in frames.csv"), std::string::npos) << e.what();
  }
}

TEST(Run, BaselinesAreCorrectedForTheWind) {
  const Paper p;
  RunConfig c = p.config();
  c.poses.baselines = true;
  c.poses.wind_mps = 1.5;
  c.poses.flight_direction = Vec3(-2, 0, 0);  // any length: the direction is what counts
  const RunRecord r = run(c);
  const double t0 = p.out.telemetry.samples.front().time_s;
  for (std::size_t i = 0; i < r.telemetry.samples.size(); ++i) {
    const CameraSample& s = p.out.telemetry.samples[i];
    const Vec3 want = s.T_world_cam.t + 1.5 * (s.time_s - t0) * Vec3(-1, 0, 0);
    EXPECT_NEAR((r.telemetry.samples[i].T_world_cam.t - want).norm(), 0, 1e-12);
  }
  EXPECT_EQ(r.result.assumptions->wind_mps, 1.5);
  EXPECT_EQ(r.result.assumptions->sources[1].role, "baselines");
}

TEST(Run, TheGroundCueIsRecordedAsItCame) {
  const Paper p;
  RunConfig c = p.config();
  c.localize.method = Method::kAuto;
  c.localize.agl_m = 1.5;
  RunAssumptions a = assumptions_of(c);
  EXPECT_EQ(a.ground, "constant");
  EXPECT_EQ(a.agl_m, 1.5);
  EXPECT_TRUE(a.speed_sigma_mps && a.velocity_change_sigma_mps && a.manoeuvre_windows);
  for (CameraSample& s : c.poses.per_frame->samples) s.agl_m = 1.5;
  c.localize.agl_m.reset();
  a = assumptions_of(c);
  EXPECT_EQ(a.ground, "telemetry");
  EXPECT_FALSE(a.agl_m);
  c.localize.method = Method::kMle;
  EXPECT_EQ(assumptions_of(c).ground, "none");  // mle would not use it
}

TEST(Run, ValidateNamesTheField) {
  const Paper p;
  const auto problem = [&](auto change) {
    RunConfig c = p.config();
    change(c);
    return c.validate();
  };
  EXPECT_EQ(p.config().validate(), "");
  const std::vector<std::pair<std::string, std::string>> cases{
      {problem([](RunConfig& c) { c.camera = nullptr; }), "camera "},
      {problem([](RunConfig& c) { c.detections.reset(); }), "detections or pixels"},
      {problem([](RunConfig& c) { c.poses.per_frame.reset(); }), "poses: "},
      {problem([](RunConfig& c) { c.poses.time_offset_s = 1; }), "poses.time_offset_s "},
      {problem([](RunConfig& c) { c.poses.sync = FrameSync::kTime; }), "poses.frame_times:"},
      {problem([](RunConfig& c) { c.poses.fps = 5; }), "poses.frame_times:"},
      {problem([](RunConfig& c) { c.poses.sync = FrameSync::kTime, c.poses.fps = 0; }), "poses.fps "},
      {problem([](RunConfig& c) {
         c.poses.sync = FrameSync::kTime, c.poses.fps = 5, c.poses.frame_times = {{1, 0, 0}};
       }), "poses.fps:"},
      {problem([](RunConfig& c) { c.poses.sync = FrameSync::kTime, c.poses.frame_times = {{1, 0, 0}}, c.poses.first_frame_time_s = 1; }),
       "poses.first_frame_time_s "},
      {problem([](RunConfig& c) { c.poses.wind_mps = 1; }), "poses.wind_mps "},
      {problem([](RunConfig& c) { c.poses.baselines = true, c.poses.wind_mps = 1, c.poses.flight_direction = Vec3::Zero(); }),
       "poses.flight_direction "},
      {problem([](RunConfig& c) { c.poses.baselines = true, c.poses.sync = FrameSync::kTime, c.poses.fps = 5; }),
       "poses.sync:"},
      {problem([](RunConfig& c) { c.longest_track_only = true; }), "longest_track_only "},
      {problem([](RunConfig& c) { c.localize.pixel_sigma = -1; }), "localize.pixel_sigma "},
  };
  for (const auto& [bad, prefix] : cases) EXPECT_TRUE(starts_with(bad, prefix)) << prefix << " <- " << bad;
  RunConfig c = p.config();
  c.poses.time_offset_s = 1;
  try {
    (void)run(c);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "run configuration");
    EXPECT_NE(std::string(e.what()).find("poses.time_offset_s"), std::string::npos);
  }
}

}  // namespace
}  // namespace flyloc
