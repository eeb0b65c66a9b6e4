// Non-finite input never becomes a diagnosis, and metrics never divide by zero (issue #9).
#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <utility>

#include "flyloc/estimation/estimators.hpp"
#include "flyloc/estimation/metrics.hpp"
#include "support/paper_geometry.hpp"

namespace flyloc {
namespace {

TEST(EstimateInput, NonFiniteOrBrokenPosesAreFailedInputNotUnobservableGeometry) {
  const testing::Geometry g;
  const auto cam = CameraModel::paper(1280, 720, 516.49);
  const auto clean = testing::observe(g, testing::paper_target(g, 45, 10, 1.4, false, 21, 40), cam, 0, nullptr);
  ASSERT_EQ(clean.size(), 40u);
  ASSERT_TRUE(estimate(Method::kMle, clean).ok());
  struct Case {
    const char* says;
    void (*spoil)(Observation&);
  };
  const Case cases[] = {
      {"camera position is not finite", [](Observation& o) { o.T_world_cam.t.x() = std::numeric_limits<double>::quiet_NaN(); }},
      {"camera rotation is not finite", [](Observation& o) { o.T_world_cam.R(1, 2) = std::numeric_limits<double>::infinity(); }},
      {"not a rotation matrix", [](Observation& o) { o.T_world_cam.R *= 2.0; }},
      {"time is not finite", [](Observation& o) { o.time_s = std::numeric_limits<double>::quiet_NaN(); }},
      {"bearing is not a unit vector", [](Observation& o) { o.b_cam = Vec3(0, 0, 2); }},
      {"bearing covariance is not finite", [](Observation& o) { o.cov_b_cam(0, 0) = std::numeric_limits<double>::quiet_NaN(); }},
  };
  // Frames are checked two at a time: the spoiled one first or second of its pair, or the last
  // of an odd count, alone; the message names it.
  for (const Method m : {Method::kPaper, Method::kStereo, Method::kParallel, Method::kLinear, Method::kMle}) {
    for (const Case& c : cases) {
      for (const auto& [count, spoiled] : {std::pair<std::size_t, std::size_t>{40, 20}, {40, 21}, {39, 38}}) {
        auto obs = clean;
        obs.resize(count);
        c.spoil(obs[spoiled]);
        const Estimate e = estimate(m, obs);
        EXPECT_EQ(e.status, Status::kFailed) << to_string(m) << ": " << c.says << ": " << e.message;
        EXPECT_NE(e.message.find(c.says), std::string::npos) << e.message;
        EXPECT_NE(e.message.find(fmt::format("invalid input at frame {}:", obs[spoiled].frame)), std::string::npos)
            << e.message;
        EXPECT_EQ(e.message.find("constant velocity"), std::string::npos) << e.message;
      }
    }
  }
}

TEST(PaperDepthError, IsUndefinedWhenTheTruthIsAtTheFirstCamera) {
  const Vec3 c1(1, 2, 3);
  EXPECT_DOUBLE_EQ(paper_depth_error(Vec3(1, 12, 3), Vec3(1, 10, 3), c1), 0.25);  // 10 m vs 8 m
  EXPECT_TRUE(std::isnan(paper_depth_error(Vec3(1, 12, 3), Vec3(1, 2, 7), c1)));  // same horizontal point
}

}  // namespace
}  // namespace flyloc
