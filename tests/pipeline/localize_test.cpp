#include <gtest/gtest.h>

#include <limits>
#include <utility>
#include <vector>

#include "flyloc/core/error.hpp"
#include "flyloc/pipeline/localize.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc {
namespace {

TEST(Localize, EveryTargetOfTwo) {
  const auto sc = sim::preset("two-targets");
  ASSERT_TRUE(sc);
  const auto out = sim::simulate(*sc);
  const LocalizeResult r = localize({out.camera, out.telemetry, out.detections, "sim"}, {});
  ASSERT_EQ(r.targets.size(), 2u);
  for (const auto& t : r.targets) {
    ASSERT_TRUE(t.estimate.ok()) << t.estimate.message;
    const TruthRow* truth = nullptr;
    for (const auto& row : out.truth) {
      if (row.id == t.id && row.frame == t.estimate.state.frame) truth = &row;
    }
    ASSERT_NE(truth, nullptr);
    const Mat3 P = t.estimate.state.covariance.topLeftCorner<3, 3>();
    const Vec3 e = t.estimate.state.position - truth->p_world;
    // 3-D Gaussian: e^T P^-1 e > 21.1 has probability 1e-4.
    EXPECT_LT(e.dot(P.ldlt().solve(e)), 21.1) << t.id;
  }
  LocalizeOptions only2;
  only2.target = 2;
  EXPECT_EQ(localize({out.camera, out.telemetry, out.detections, "sim"}, only2).targets.size(), 1u);
  only2.target = 7;
  try {
    (void)localize({out.camera, out.telemetry, out.detections, "sim"}, only2);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {  // the option's field, not a flag (apps/ maps it)
    EXPECT_EQ(e.source(), "");
    EXPECT_EQ(e.field(), "target");
    EXPECT_STREQ(e.what(), "'target': no detections of target 7");
  }
  LocalizeOptions at;
  at.at_frame = 99;
  try {
    (void)localize({out.camera, out.telemetry, out.detections, "sim"}, at);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "");
    EXPECT_EQ(e.field(), "at_frame");
  }
}

TEST(Localize, UnassociatedKeepsTheMostConfidentAndMissingTelemetryNamesTheLine) {
  const auto sc = sim::preset("paper");
  const auto out = sim::simulate(*sc);
  std::vector<Detection> dets = out.detections;
  for (auto& d : dets) d.id = -1;
  Detection decoy = dets[5];
  decoy.box.left += 300;
  decoy.confidence = 0.2;
  dets[5].confidence = 0.9;
  dets.push_back(decoy);
  const LocalizeInput in{out.camera, out.telemetry, dets, "dets.txt"};
  const auto obs = observations_for(in, -1, 3.0);
  ASSERT_EQ(obs.size(), out.detections.size());
  EXPECT_NEAR(obs[5].pixel.x(), dets[5].box.center().x(), 1e-12);

  dets.back().frame = 99;
  dets.back().source_line = 41;
  try {
    (void)observations_for({out.camera, out.telemetry, dets, "dets.txt"}, -1, 3.0);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "dets.txt");
    EXPECT_EQ(e.line(), 41);
    EXPECT_EQ(e.field(), "frame");
  }
}

// The ground cue's height: a telemetry sample's agl_m, else the constant of the options.
TEST(Localize, ObservationsCarryTheHeightAboveGround) {
  const auto sc = sim::preset("paper");
  const auto out = sim::simulate(*sc);
  const LocalizeInput in{out.camera, out.telemetry, out.detections, "sim"};
  const int id = out.detections.front().id;
  for (const Observation& o : observations_for(in, id, 3.0)) EXPECT_FALSE(o.agl_m);
  const auto constant = observations_for(in, id, 3.0, 1.65);
  ASSERT_FALSE(constant.empty());
  for (const Observation& o : constant) EXPECT_EQ(o.agl_m, 1.65);
  // Telemetry with its own heights (one frame without): the sample's wins, the constant fills in.
  Telemetry measured = out.telemetry;
  for (CameraSample& s : measured.samples) s.agl_m = 10.0 + s.frame;
  const int gap = constant[1].frame;
  for (CameraSample& s : measured.samples) {
    if (s.frame == gap) s.agl_m.reset();
  }
  const auto obs = observations_for({out.camera, measured, out.detections, "sim"}, id, 3.0, 1.65);
  ASSERT_EQ(obs.size(), constant.size());
  for (const Observation& o : obs) EXPECT_EQ(o.agl_m, o.frame == gap ? 1.65 : 10.0 + o.frame) << o.frame;
}

TEST(Localize, ValidateNamesAglM) {
  LocalizeOptions o;
  EXPECT_EQ(o.validate(), "");
  o.agl_m = 0.0;
  EXPECT_EQ(o.validate(), "");
  for (const double bad : {-0.1, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    o.agl_m = bad;
    EXPECT_EQ(o.validate().rfind("agl_m ", 0), 0U) << o.validate();
  }
  // localize refuses it before any work.
  const auto sc = sim::preset("paper");
  const auto out = sim::simulate(*sc);
  o.agl_m = -1;
  EXPECT_THROW((void)localize({out.camera, out.telemetry, out.detections, "sim"}, o), InputError);
}

// A 100 x 50 image: the margin is 0.5 + 2 px across and 0.5 + 1 px down; observations_for
// rejects exactly the boxes box_fits_image refuses.
TEST(Localize, BoxFitsImageIsTheRuleLocalizeApplies) {
  const CameraModel camera(100, 50, 100, 100, 49.5, 24.5);
  Telemetry telemetry;
  telemetry.samples.push_back({.frame = 1, .time_s = 0, .T_world_cam = {}});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::pair<Box, bool>> boxes{
      {{0, 0, 10, 10}, true},          {{-2.5, -1.5, 10, 10}, true},   {{-2.6, 0, 10, 10}, false},
      {{0, -1.6, 10, 10}, false},      {{91.5, 0, 10, 10}, true},      {{91.6, 0, 10, 10}, false},
      {{0, 40.5, 10, 10}, true},       {{0, 40.6, 10, 10}, false},     {{0, 0, 0, 10}, false},
      {{0, 0, 10, nan}, false},        {{99.5, 49.5, 1, 0.5}, true},   {{99.6, 0, 0.1, 10}, false}};
  for (const auto& [box, fits] : boxes) {
    SCOPED_TRACE(::testing::Message() << box.left << " " << box.top << " " << box.width << " " << box.height);
    EXPECT_EQ(box_fits_image(camera, box), fits);
    const std::vector<Detection> d{{.frame = 1, .id = 1, .box = box}};
    bool threw = false;
    try {
      (void)observations_for({camera, telemetry, d}, 1, 1.0);
    } catch (const InputError&) {
      threw = true;
    }
    EXPECT_EQ(threw, !fits);
  }
}

}  // namespace
}  // namespace flyloc
