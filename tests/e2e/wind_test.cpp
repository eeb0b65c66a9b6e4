// End-to-end: the wind correction of calibrated baselines (`localize --baselines --wind-mps`,
// paper sec. 7.2) and `localize --report`.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "e2e/e2e_util.hpp"

namespace flyloc::e2e {
namespace {

// A stabilised camera (level, as baselines assume) in a steady 1 m/s tail wind; the calm flight's
// baselines stand for the still-air calibration.
void simulate_windy(const Sandbox& sb) {
  write_text(sb.path("windy.json"),
             R"({"preset": "paper", "seed": 4, "flight": {"stabilised": true,
                 "wind": {"steady_mps": [-1.0, 0, 0]}}})");
  write_text(sb.path("calm.json"), R"({"preset": "paper", "seed": 4, "flight": {"stabilised": true}})");
  for (const char* name : {"windy", "calm"}) {
    const Outcome r = sb.run({"simulate", "--scenario", sb.path(std::string(name) + ".json"), "--out",
                              sb.path(name), "--quiet"});
    ASSERT_EQ(r.code, 0) << r;
  }
}

Json localize(const Sandbox& sb, std::vector<std::string> poses, const std::string& out) {
  std::vector<std::string> args{"localize", "--camera", sb.path("windy/camera.yaml"), "--detections",
                                sb.path("windy/detections.txt"), "--out", sb.path(out), "--quiet"};
  args.insert(args.end(), poses.begin(), poses.end());
  const Outcome r = sb.run(args);
  EXPECT_EQ(r.code, 0) << r;
  return r.code == 0 ? Json::parse(read_text(sb.path(out)))["targets"][0] : Json();
}

// For a steady wind the corrected baselines are the true positions: the estimate equals the one
// from the (exact) telemetry. Uncorrected, the camera path is short by w t, which a constant-
// velocity target absorbs as a velocity offset w: the estimate at the last frame is w t_last
// (7.8 m) off along the flight line, the velocity w off.
TEST(WindE2E, CorrectedBaselinesMatchTelemetry) {
  Sandbox sb;
  simulate_windy(sb);
  ASSERT_FALSE(::testing::Test::HasFailure());
  // mle: its bearing-only constant-velocity model is what the wind reparametrises exactly (auto's
  // telemetry-scale nuisance scales the camera path about the last camera, which the drift changes).
  const Json gps = localize(sb, {"--telemetry", sb.path("windy/telemetry.csv"), "--method", "mle"}, "gps.json");
  const Json fixed = localize(sb, {"--baselines", sb.path("calm/baselines.csv"), "--wind-mps", "1", "--method", "mle"},
                              "fixed.json");
  const Json raw = localize(sb, {"--baselines", sb.path("calm/baselines.csv"), "--method", "mle"}, "raw.json");
  ASSERT_EQ(gps["status"], "ok");
  ASSERT_EQ(fixed["status"], "ok");
  ASSERT_EQ(raw["status"], "ok");
  // Baselines put the first camera at the origin, the simulated telemetry at 1.5 m height.
  EXPECT_LT(horizontal_distance(vec(fixed["position_m"]), vec(gps["position_m"])), 1e-6);
  const Vec truth = truth_position(sb.path("windy/truth.csv"), 1, gps["frame"].get<int>());
  const Json& cov = gps["position_cov_m2"];
  const double sigma = std::sqrt(cov[0][0].get<double>() + cov[1][1].get<double>());
  EXPECT_LT(horizontal_distance(vec(gps["position_m"]), truth), 3 * sigma);
  // The mapping is exact (a reparametrisation of the constant-velocity target), so only the
  // solver's convergence separates the two: 1e-6 m.
  const double t0 = 0, t_last = gps["time_s"].get<double>();
  const Vec pr = vec(raw["position_m"]), pf = vec(fixed["position_m"]);
  const Vec vr = vec(raw["velocity_mps"]), vf = vec(fixed["velocity_mps"]);
  EXPECT_NEAR(pr[0] - pf[0], 1.0 * (t_last - t0), 1e-6) << "uncorrected: the drift w t (tail wind to the west)";
  EXPECT_NEAR(pr[1] - pf[1], 0.0, 1e-6);
  EXPECT_NEAR(vr[0] - vf[0], 1.0, 1e-6) << "the velocity absorbs w";
  EXPECT_NEAR(vr[1] - vf[1], 0.0, 1e-6);
}

TEST(WindE2E, WindWithMeasuredPositionsIsRefused) {
  Sandbox sb;
  simulate_windy(sb);
  const Outcome r = sb.run({"localize", "--camera", sb.path("windy/camera.yaml"), "--telemetry",
                            sb.path("windy/telemetry.csv"), "--detections", sb.path("windy/detections.txt"),
                            "--wind-mps", "1", "--out", sb.path("r.json")});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "--wind-mps")) << r;
  EXPECT_FALSE(fs::exists(sb.path("r.json")));
}

// localize --report writes the HTML next to the JSON, with the map and the target's table, and
// the truth's errors when --truth is given; a bad truth file writes neither.
TEST(LocalizeReportE2E, WritesTheReportWithTheResult) {
  Sandbox sb;
  const std::string sim = sb.simulate("paper", 2);
  const std::vector<std::string> base{"localize", "--camera", sim + "/camera.yaml", "--telemetry",
                                      sim + "/telemetry.csv", "--detections", sim + "/detections.txt",
                                      "--out", sb.path("r.json"), "--quiet", "--report", sb.path("r.html")};
  auto args = base;
  args.insert(args.end(), {"--truth", sim + "/truth.csv"});
  const Outcome r = sb.run(args);
  ASSERT_EQ(r.code, 0) << r;
  const std::string html = read_text(sb.path("r.html"));
  EXPECT_TRUE(contains(html, "<svg")) << "map";
  EXPECT_TRUE(contains(html, "position error")) << "truth errors";
  EXPECT_TRUE(contains(html, sim + "/telemetry.csv")) << "inputs listed";
  fs::remove(sb.path("r.json"));
  fs::remove(sb.path("r.html"));
  args = base;
  args.insert(args.end(), {"--truth", sb.path("missing.csv")});
  const Outcome bad = sb.run(args);
  EXPECT_EQ(bad.code, 2) << bad;
  EXPECT_FALSE(fs::exists(sb.path("r.json")));
  EXPECT_FALSE(fs::exists(sb.path("r.html")));
}

}  // namespace
}  // namespace flyloc::e2e
