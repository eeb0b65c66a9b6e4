#include <gtest/gtest.h>

#include "flyloc/report/topdown.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc {
namespace {

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(TopDown, HasEveryLayerAndIsDeterministic) {
  const auto sc = sim::preset("paper");
  const auto out = sim::simulate(*sc);
  const LocalizeInput in{out.camera, out.telemetry, out.detections, "sim"};
  const LocalizeResult r = localize(in, {});
  ASSERT_TRUE(r.targets.at(0).estimate.ok());
  report::TopDownInput td{out.telemetry, r, {observations_for(in, 1, 3.0)}, out.truth};
  const std::string svg = report::topdown_svg(td);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_EQ(count(svg, "class='camera'"), out.telemetry.samples.size());
  EXPECT_EQ(count(svg, "class='ray'"), r.targets[0].estimate.frames_used.size());
  for (const char* k : {"class='ellipse95'", "class='estimate'", "class='truth'", "class='scale-bar'",
                        "class='north'", "class='legend'", "class='camera-path'"}) {
    EXPECT_EQ(count(svg, k), 1u) << k;
  }
  EXPECT_EQ(svg, report::topdown_svg(td));
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
}

}  // namespace
}  // namespace flyloc
