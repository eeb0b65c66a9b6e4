#include "flyloc/eval/demo.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace flyloc::eval {
namespace {

TEST(Demo, DetectionsScoreOneToOneAtTheIouThreshold) {
  const std::vector<Detection> truth{{1, 1, {0, 0, 10, 20}, 1, 0}, {2, 1, {0, 0, 10, 20}, 1, 0}};
  // Frame 1: two detections on the same true box (one matches); frame 2: shifted by half a width
  // (IoU 1/3: no match); frame 3: nothing to match.
  const std::vector<Detection> dets{{1, -1, {0, 0, 10, 20}, 1, 0},
                                    {1, -1, {1, 0, 10, 20}, 1, 0},
                                    {2, -1, {5, 0, 10, 20}, 1, 0},
                                    {3, -1, {0, 0, 10, 20}, 1, 0}};
  const DetectionScore s = score_detections(dets, truth);
  EXPECT_DOUBLE_EQ(s.recall, 0.5);
  EXPECT_DOUBLE_EQ(s.precision, 0.25);
  EXPECT_DOUBLE_EQ(score_detections(dets, truth, 0.3).recall, 1.0);  // 1/3 >= 0.3
  EXPECT_EQ(score_detections({}, truth).precision, 0.0);
  EXPECT_EQ(score_detections(dets, {}).recall, 0.0);
}

TEST(Demo, RowsCompareWithTheTruthAtTheReferenceFrame) {
  const sim::SimulationOutput sim = sim::simulate(*sim::preset("paper"));
  const std::vector<Method> methods{Method::kPaper, Method::kMle};
  const MeasurementDemo d = measurement_demo(sim, methods, 3.0);
  ASSERT_EQ(d.rows.size(), 2u);
  ASSERT_EQ(d.results.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const DemoRow& r = d.rows[i];
    const Estimate& e = d.results[i].targets.at(0).estimate;
    EXPECT_EQ(r.method, e.method);
    ASSERT_TRUE(r.versus) << r.message;
    const TruthRow* t = nullptr;
    for (const TruthRow& row : sim.truth) {
      if (row.id == 1 && row.frame == e.state.frame) t = &row;
    }
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(r.versus->truth, t->p_world);
    EXPECT_EQ(r.versus->estimate, e.state.position);
    EXPECT_DOUBLE_EQ(r.versus->horizontal_error_m, (e.state.position - t->p_world).head<2>().norm());
    ASSERT_TRUE(r.versus->crlb_horizontal_m);
    EXPECT_GT(*r.versus->crlb_horizontal_m, 0);
  }
  // The paper's 4 frames bound the position less tightly than all 40 (more frames, more information).
  EXPECT_GT(*d.rows[0].versus->crlb_horizontal_m, *d.rows[1].versus->crlb_horizontal_m);
  // An estimate that is not ok, or a truth id without rows, compares with nothing.
  Estimate bad = d.results[1].targets[0].estimate;
  bad.status = Status::kUnobservable;
  EXPECT_FALSE(demo_row(bad, sim.truth, 1, Vec3::Zero(), {}).versus);
  EXPECT_FALSE(demo_row(d.results[1].targets[0].estimate, sim.truth, 9, Vec3::Zero(), {}).versus);
}

}  // namespace
}  // namespace flyloc::eval
