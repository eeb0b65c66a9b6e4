#include "flyloc/io/result_json.hpp"

#include <gtest/gtest.h>

#include "io_test_util.hpp"

namespace flyloc::io {
namespace {

using flyloc::testing::expect_input_error;
using flyloc::testing::TempDir;

TargetResult ok_target() {
  TargetResult t;
  t.id = 1;
  t.detections = 40;
  t.geodetic = Geodetic{45.000123456789012, 7.1, 301.25};
  Estimate& e = t.estimate;
  e.status = Status::kOk;
  e.message = "converged";
  e.method = "mle";
  e.state.frame = 40;
  e.state.time_s = 7.8;
  e.state.position = Vec3(-12.5, 10.0 / 3, 1.5);
  e.state.velocity = Vec3(-0.99, 0.99, 1e-300);
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) e.state.covariance(r, c) = 0.01 * (r + 1) * (c + 1) + (r == c);
  }
  e.range_m = 10.123456789;
  e.frames_used = {1, 2, 39, 40};
  e.iterations = 6;
  e.cost = 17.25;
  return t;
}

TargetResult unobservable_target() {
  TargetResult t;
  t.id = 2;
  t.detections = 12;
  t.geodetic = Geodetic{1, 2, 3};  // must not be written for a state that is not ok
  Estimate& e = t.estimate;
  e.status = Status::kUnobservable;
  e.message = "drone velocity constant: depth not observable";
  e.method = "mle";
  e.state.frame = 40;
  e.state.time_s = 7.8;
  e.state.position = Vec3(1, 2, 3);  // garbage the estimator left behind
  e.range_m = 99;
  e.frames_used = {1, 40};
  return t;
}

TEST(ResultJson, OkAndUnobservable) {
  LocalizeResult r;
  r.targets = {ok_target(), unobservable_target()};
  r.origin = Geodetic{45, 7, 300};
  const std::string json = result_to_json(r);
  // Documented order and spelling (docs/formats.md).
  EXPECT_EQ(json.find("\"schema\": \"flyloc.localization/1\""), 4U) << json;
  EXPECT_NE(json.find("\"status\": \"unobservable\""), std::string::npos);
  EXPECT_NE(json.find("\"position_m\": null"), std::string::npos);
  EXPECT_NE(json.find("\"velocity_mps\": null"), std::string::npos);
  EXPECT_NE(json.find("\"position_cov_m2\": null"), std::string::npos);
  EXPECT_NE(json.find("\"range_m\": null"), std::string::npos);
  EXPECT_NE(json.find("\"origin\""), std::string::npos);
  EXPECT_EQ(json.find("flyloc_version"), std::string::npos);
  // lat/lon in the origin and for the ok target only.
  const auto count = [&](const std::string& s) {
    int n = 0;
    for (auto at = json.find(s); at != std::string::npos; at = json.find(s, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("\"lat_deg\""), 2);
  EXPECT_EQ(count("\"alt_m\""), 2);
  EXPECT_EQ(count("\"alt_m\": 301.25"), 1);
  EXPECT_EQ(count("\"alt_m\": 3.0"), 0);  // the unobservable target's
  EXPECT_EQ(result_to_json(r), json);     // deterministic
}

TEST(ResultJson, RoundTrip) {
  const TempDir dir;
  LocalizeResult r;
  r.targets = {ok_target(), unobservable_target()};
  r.origin = Geodetic{45, 7, 300};
  write_result_file(dir.path("result.json"), r);
  const LocalizeResult back = read_result_file(dir.path("result.json"));
  ASSERT_TRUE(back.origin);
  EXPECT_EQ(back.origin->alt_m, 300.0);
  ASSERT_EQ(back.targets.size(), 2U);

  const TargetResult& a = back.targets[0];
  const TargetResult& want = r.targets[0];
  EXPECT_EQ(a.id, 1);
  EXPECT_EQ(a.detections, 40);
  EXPECT_EQ(a.estimate.status, Status::kOk);
  EXPECT_EQ(a.estimate.message, want.estimate.message);
  EXPECT_EQ(a.estimate.method, "mle");
  EXPECT_EQ(a.estimate.state.frame, 40);
  EXPECT_EQ(a.estimate.state.time_s, 7.8);
  EXPECT_EQ(a.estimate.state.position, want.estimate.state.position);  // exact doubles
  EXPECT_EQ(a.estimate.state.velocity, want.estimate.state.velocity);
  EXPECT_EQ(a.estimate.state.covariance, want.estimate.state.covariance);
  EXPECT_EQ(a.estimate.range_m, want.estimate.range_m);
  EXPECT_EQ(a.estimate.frames_used, want.estimate.frames_used);
  EXPECT_EQ(a.estimate.iterations, 6);
  EXPECT_EQ(a.estimate.cost, 17.25);
  ASSERT_TRUE(a.geodetic);
  EXPECT_EQ(a.geodetic->lat_deg, want.geodetic->lat_deg);

  const TargetResult& b = back.targets[1];
  EXPECT_EQ(b.estimate.status, Status::kUnobservable);
  EXPECT_EQ(b.estimate.message, r.targets[1].estimate.message);
  EXPECT_EQ(b.estimate.state.frame, 40);
  EXPECT_EQ(b.estimate.frames_used, (std::vector<int>{1, 40}));
  EXPECT_EQ(b.estimate.state.position, Vec3::Zero());  // not carried: it was null
  EXPECT_EQ(b.estimate.range_m, 0.0);
  EXPECT_FALSE(b.geodetic);
}

TEST(ResultJson, NoOriginNoGeodetic) {
  LocalizeResult r;
  TargetResult t = ok_target();
  t.geodetic.reset();
  r.targets = {t};
  const std::string json = result_to_json(r);
  EXPECT_EQ(json.find("lat_deg"), std::string::npos);
  EXPECT_EQ(json.find("origin"), std::string::npos);
  const TempDir dir;
  const LocalizeResult back = read_result_file(dir.write("r.json", json));
  EXPECT_FALSE(back.origin);
  EXPECT_FALSE(back.targets.at(0).geodetic);
}

TEST(ResultJson, MinimalFileWithoutExtensions) {
  const TempDir dir;
  const auto path = dir.write("r.json", R"({"schema": "flyloc.localization/1", "targets": [
    {"id": 3, "status": "ok", "message": "", "method": "linear", "frame": 5, "time_s": 1.0,
     "position_m": [1, 2, 3], "velocity_mps": [0, 0, 0],
     "position_cov_m2": [[1, 0, 0], [0, 2, 0], [0, 0, 3]], "range_m": 3.7, "frames_used": [1, 5]}]})");
  const LocalizeResult r = read_result_file(path);
  ASSERT_EQ(r.targets.size(), 1U);
  EXPECT_EQ(r.targets[0].estimate.state.covariance(1, 1), 2.0);
  EXPECT_EQ(r.targets[0].estimate.state.covariance(4, 4), 0.0);  // velocity block unknown
  EXPECT_EQ(r.targets[0].estimate.state.position, Vec3(1, 2, 3));
}

TEST(ResultJson, Errors) {
  const TempDir dir;
  const auto fails = [&](const std::string& name, const std::string& content, int line,
                         const std::string& field) {
    const auto path = dir.write(name, content);
    return expect_input_error([&] { (void)read_result_file(path); }, path, line, field);
  };
  const std::string target =
      R"({"id": 1, "status": "ok", "message": "", "method": "mle", "frame": 1,
    "time_s": 0, "position_m": [1, 2, 3], "velocity_mps": [0, 0, 0],
    "position_cov_m2": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "range_m": 1, "frames_used": [1]})";
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string t = target;
    t.replace(t.find(from), from.size(), to);
    return R"({"schema": "flyloc.localization/1", "targets": [)" + t + "]}";
  };
  expect_input_error([&] { (void)read_result_file(dir.path("none.json")); }, dir.path("none.json"),
                     0, "");
  EXPECT_NE(fails("syntax.json", "{\n\"schema\": \n]", 3, "").find("not valid JSON"),
            std::string::npos);
  fails("schema.json", R"({"schema": "other/2", "targets": []})", 0, "schema");
  fails("noschema.json", R"({"targets": []})", 0, "schema");
  fails("notargets.json", R"({"schema": "flyloc.localization/1"})", 0, "targets");
  fails("status.json", with("\"ok\"", "\"great\""), 0, "targets[0].status");
  fails("position.json", with("[1, 2, 3]", "null"), 0, "targets[0].position_m");
  fails("cov.json", with("[0, 0, 1]]", "[0, 0]]"), 0, "targets[0].position_cov_m2");
  fails("frame.json", with("\"frame\": 1", "\"frame\": 1.5"), 0, "targets[0].frame");
  fails("id.json", with("\"id\": 1,", ""), 0, "targets[0].id");
  EXPECT_NO_THROW((void)read_result_file(dir.write("ok.json", with("\"ok\"", "\"ok\""))));
}

}  // namespace
}  // namespace flyloc::io
