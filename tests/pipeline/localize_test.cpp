#include <gtest/gtest.h>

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
  EXPECT_THROW((void)localize({out.camera, out.telemetry, out.detections, "sim"}, only2), InputError);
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

}  // namespace
}  // namespace flyloc
