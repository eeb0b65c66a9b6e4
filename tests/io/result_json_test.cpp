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

// The additions of issue 10: model, cues, size_m, turn_rate_deg_s, rejected_frames, fit,
// covariance_first_order.
TEST(ResultJson, ModelCuesFitRoundTrip) {
  const TempDir dir;
  TargetResult t = ok_target();
  Estimate& e = t.estimate;
  e.method = "auto";
  e.model = "ground_constant_turn";
  e.cues = {{"bearings", 0.625}, {"size", 0.125}, {"ground", 0.25}};
  e.size_m = SizeEstimate{1.7125, 0.0625};
  e.turn_rate = TurnRateEstimate{-20.5, 1.25};
  e.rejected_frames = {7, 12};
  e.fit = FitTest{81.5, 74, 0.25859, 1.0 / 3, "cauchy"};
  TargetResult plain = unobservable_target();  // the defaults: written, read back unchanged
  LocalizeResult r;
  r.targets = {t, plain};
  const std::string json = result_to_json(r);
  EXPECT_NE(json.find("\"cues\": {\n        \"bearings\": 0.625,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"cues\": {},"), std::string::npos) << json;
  EXPECT_NE(json.find("\"size_m\": null"), std::string::npos) << json;
  EXPECT_NE(json.find("\"turn_rate_deg_s\": {\n        \"value\": -20.5,\n        \"sigma\": 1.25"), std::string::npos)
      << json;
  EXPECT_EQ(json.find("\"turn_rate_deg_s\""), json.rfind("\"turn_rate_deg_s\""));  // only where there is one
  EXPECT_NE(json.find("\"fit\": null"), std::string::npos) << json;
  EXPECT_NE(json.find("\"rejected_frames\": []"), std::string::npos) << json;
  EXPECT_NE(json.find("\"covariance_first_order\": false"), std::string::npos) << json;
  const LocalizeResult back = read_result_file(dir.write("r.json", json));
  ASSERT_EQ(back.targets.size(), 2U);
  const Estimate& a = back.targets[0].estimate;
  EXPECT_EQ(a.model, "ground_constant_turn");
  ASSERT_TRUE(a.turn_rate);
  EXPECT_EQ(a.turn_rate->value_deg_s, -20.5);
  EXPECT_EQ(a.turn_rate->sigma_deg_s, 1.25);
  ASSERT_EQ(a.cues.size(), 3U);  // in the order written
  EXPECT_EQ(a.cues[0].cue, "bearings");
  EXPECT_EQ(a.cues[0].share, 0.625);
  EXPECT_EQ(a.cues[2].cue, "ground");
  EXPECT_EQ(a.cues[2].share, 0.25);
  ASSERT_TRUE(a.size_m);
  EXPECT_EQ(a.size_m->value_m, 1.7125);
  EXPECT_EQ(a.size_m->sigma_m, 0.0625);
  EXPECT_EQ(a.rejected_frames, (std::vector<int>{7, 12}));
  ASSERT_TRUE(a.fit);
  EXPECT_EQ(a.fit->chi2, 81.5);
  EXPECT_EQ(a.fit->dof, 74);
  EXPECT_EQ(a.fit->p_value, 0.25859);
  EXPECT_EQ(a.fit->noise_scale, 1.0 / 3);
  EXPECT_EQ(a.fit->loss, "cauchy");
  EXPECT_FALSE(a.covariance_first_order);
  const Estimate& b = back.targets[1].estimate;
  EXPECT_EQ(b.model, "constant_velocity");
  EXPECT_TRUE(b.cues.empty());
  EXPECT_FALSE(b.size_m);
  EXPECT_FALSE(b.turn_rate);
  EXPECT_TRUE(b.rejected_frames.empty());
  EXPECT_FALSE(b.fit);
  // A fit without a noise scale, and a first-order covariance.
  e.fit->noise_scale.reset();
  e.covariance_first_order = true;
  r.targets = {t};
  const std::string second = result_to_json(r);
  EXPECT_NE(second.find("\"noise_scale\": null"), std::string::npos) << second;
  const Estimate c = read_result_file(dir.write("r2.json", second)).targets.at(0).estimate;
  ASSERT_TRUE(c.fit);
  EXPECT_FALSE(c.fit->noise_scale);
  EXPECT_TRUE(c.covariance_first_order);
  EXPECT_EQ(result_to_json(read_result_file(dir.path("r2.json"))), second);  // a fixed point
}

// A file of an earlier flyloc (no model, cues, ...) reads with the defaults.
TEST(ResultJson, OlderFileHasTheDefaults) {
  const TempDir dir;
  const auto path = dir.write("r.json", R"({"schema": "flyloc.localization/1", "targets": [
    {"id": 3, "status": "unobservable", "message": "", "method": "mle", "frame": 5, "time_s": 1.0,
     "position_m": null, "velocity_mps": null, "position_cov_m2": null, "range_m": null,
     "frames_used": [1, 5], "iterations": 0, "cost": 0, "detections": 5}]})");
  const Estimate e = read_result_file(path).targets.at(0).estimate;
  EXPECT_EQ(e.model, "constant_velocity");
  EXPECT_TRUE(e.cues.empty());
  EXPECT_FALSE(e.size_m);
  EXPECT_TRUE(e.rejected_frames.empty());
  EXPECT_FALSE(e.fit);
  EXPECT_FALSE(e.covariance_first_order);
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
  // The additions of issue 10: each bad value names its key path.
  const auto extra = [&](const std::string& add) { return with("\"frames_used\": [1]", "\"frames_used\": [1], " + add); };
  fails("model.json", extra(R"("model": 3)"), 0, "targets[0].model");
  fails("cues.json", extra(R"("cues": [0.5])"), 0, "targets[0].cues");
  fails("cue_text.json", extra(R"("cues": {"size": "big"})"), 0, "targets[0].cues.size");
  EXPECT_NE(fails("cue_share.json", extra(R"("cues": {"bearings": 1.5})"), 0, "targets[0].cues.bearings")
                .find("[0, 1]"),
            std::string::npos);
  fails("size.json", extra(R"("size_m": 1.7)"), 0, "targets[0].size_m");
  fails("size_value.json", extra(R"("size_m": {"sigma": 0.1})"), 0, "targets[0].size_m.value");
  fails("size_neg.json", extra(R"("size_m": {"value": -1, "sigma": 0.1})"), 0, "targets[0].size_m.value");
  fails("size_sigma.json", extra(R"("size_m": {"value": 1.7, "sigma": -0.1})"), 0, "targets[0].size_m.sigma");
  fails("turn.json", extra(R"("turn_rate_deg_s": -20)"), 0, "targets[0].turn_rate_deg_s");
  fails("turn_value.json", extra(R"("turn_rate_deg_s": {"sigma": 1})"), 0, "targets[0].turn_rate_deg_s.value");
  fails("turn_sigma.json", extra(R"("turn_rate_deg_s": {"value": -20, "sigma": -1})"), 0,
        "targets[0].turn_rate_deg_s.sigma");
  fails("rejected.json", extra(R"("rejected_frames": 3)"), 0, "targets[0].rejected_frames");
  fails("rejected_int.json", extra(R"("rejected_frames": [3.5])"), 0, "targets[0].rejected_frames");
  fails("fit.json", extra(R"("fit": "good")"), 0, "targets[0].fit");
  fails("fit_chi2.json", extra(R"("fit": {"dof": 3, "p_value": 0.5})"), 0, "targets[0].fit.chi2");
  fails("fit_neg.json", extra(R"("fit": {"chi2": -1, "dof": 3, "p_value": 0.5})"), 0, "targets[0].fit.chi2");
  fails("fit_dof.json", extra(R"("fit": {"chi2": 1, "dof": 2.5, "p_value": 0.5})"), 0, "targets[0].fit.dof");
  fails("fit_p.json", extra(R"("fit": {"chi2": 1, "dof": 3, "p_value": 2})"), 0, "targets[0].fit.p_value");
  fails("fit_scale.json", extra(R"("fit": {"chi2": 1, "dof": 3, "p_value": 0.5, "noise_scale": 0})"), 0,
        "targets[0].fit.noise_scale");
  fails("fit_loss.json", extra(R"("fit": {"chi2": 1, "dof": 3, "p_value": 0.5, "loss": "l2"})"), 0,
        "targets[0].fit.loss");
  fails("first_order.json", extra(R"("covariance_first_order": 1)"), 0, "targets[0].covariance_first_order");
  // A fit of an earlier flyloc has no loss: it was a plain one.
  const LocalizeResult older = read_result_file(dir.write(
      "extra_ok.json", extra(R"("model": "static", "cues": {}, "size_m": null, "rejected_frames": [],
      "fit": {"chi2": 1, "dof": 3, "p_value": 0.5, "noise_scale": null}, "covariance_first_order": true)")));
  ASSERT_TRUE(older.targets.at(0).estimate.fit);
  EXPECT_EQ(older.targets.at(0).estimate.fit->loss, "none");
}

// What the run assumed travels with the result (issue 11: report needs no flags to draw it).
TEST(ResultJson, AssumptionsRoundTripAndNameTheirField) {
  LocalizeResult r;
  r.targets = {ok_target()};
  RunAssumptions a;
  a.method = "auto";
  a.pixel_sigma_px = 2.5;
  a.loss = "cauchy";
  a.loss_scale = 3;
  a.max_range_sigma_ratio = 0.5;
  a.frames = {1, 2, 40};
  a.at_frame = 21;
  a.ground = "constant";
  a.agl_m = 1.65;
  a.ground_slope_sigma_rad = 0.03;
  a.size_prior_m = Vec2(1.7, 0.1);
  a.speed_sigma_mps = 2.5;
  a.velocity_change_sigma_mps = 0.5;
  a.manoeuvre_windows = false;
  a.pose_sync = "time";
  a.time_offset_s = -0.125;
  a.wind_mps = 1.5;
  a.detector = "hog";
  a.sources = {{"camera", "cam.yaml"}, {"telemetry", "run/telemetry.csv"}};
  a.pose_notes = {"camera attitude: gimbal (earth)", "height is above take-off"};
  r.assumptions = a;
  const TempDir dir;
  const std::string path = dir.write("r.json", result_to_json(r));
  const LocalizeResult back = read_result_file(path);
  ASSERT_TRUE(back.assumptions);
  const RunAssumptions& b = *back.assumptions;
  EXPECT_EQ(b.method, "auto");
  EXPECT_EQ(b.pixel_sigma_px, 2.5);
  EXPECT_EQ(b.loss, "cauchy");
  EXPECT_EQ(b.loss_scale, 3);
  EXPECT_EQ(b.max_range_sigma_ratio, 0.5);
  EXPECT_EQ(b.frames, a.frames);
  EXPECT_EQ(b.at_frame, 21);
  EXPECT_EQ(b.ground, "constant");
  EXPECT_EQ(b.agl_m, 1.65);
  EXPECT_EQ(b.ground_slope_sigma_rad, 0.03);
  ASSERT_TRUE(b.size_prior_m);
  EXPECT_EQ(*b.size_prior_m, Vec2(1.7, 0.1));
  EXPECT_EQ(b.speed_sigma_mps, 2.5);
  EXPECT_EQ(b.velocity_change_sigma_mps, 0.5);
  EXPECT_EQ(b.manoeuvre_windows, false);
  EXPECT_EQ(b.pose_sync, "time");
  EXPECT_EQ(b.time_offset_s, -0.125);
  EXPECT_EQ(b.wind_mps, 1.5);
  EXPECT_EQ(b.detector, "hog");
  ASSERT_EQ(b.sources.size(), 2u);
  EXPECT_EQ(b.sources[1].role, "telemetry");
  EXPECT_EQ(b.sources[1].name, "run/telemetry.csv");
  EXPECT_EQ(b.pose_notes, a.pose_notes);
  EXPECT_EQ(result_to_json(back), result_to_json(r));
  // Unset optionals are null and read back unset; a result without assumptions has none.
  r.assumptions = RunAssumptions{.method = "mle"};
  const LocalizeResult plain = read_result_file(dir.write("plain.json", result_to_json(r)));
  ASSERT_TRUE(plain.assumptions);
  EXPECT_FALSE(plain.assumptions->agl_m);
  EXPECT_FALSE(plain.assumptions->manoeuvre_windows);
  EXPECT_TRUE(plain.assumptions->detector.empty());
  r.assumptions.reset();
  EXPECT_FALSE(read_result_file(dir.write("none.json", result_to_json(r))).assumptions);

  const auto fails = [&](const std::string& name, const std::string& assumptions, const std::string& field) {
    const std::string text = R"({"schema": "flyloc.localization/1", "targets": [], "assumptions": )" + assumptions + "}";
    const auto p = dir.write(name, text);
    return expect_input_error([&] { (void)read_result_file(p); }, p, 0, field);
  };
  fails("a1.json", "[]", "assumptions");
  fails("a2.json", R"({"pixel_sigma_px": 3})", "assumptions.method");
  fails("a3.json", R"({"method": "auto", "pixel_sigma_px": -1})", "assumptions.pixel_sigma_px");
  fails("a4.json", R"({"method": "auto", "pixel_sigma_px": 3, "loss": "l2"})", "assumptions.loss");
  fails("a5.json", R"({"method": "auto", "pixel_sigma_px": 3, "ground": "sea"})", "assumptions.ground");
  fails("a6.json", R"({"method": "auto", "pixel_sigma_px": 3, "size_prior_m": {"mean": 1.7}})",
        "assumptions.size_prior_m.sigma");
  fails("a7.json", R"({"method": "auto", "pixel_sigma_px": 3, "pose_sync": "gps"})", "assumptions.pose_sync");
  fails("a8.json", R"({"method": "auto", "pixel_sigma_px": 3, "sources": [{"role": "camera"}]})",
        "assumptions.sources[0].name");
  fails("a9.json", R"({"method": "auto", "pixel_sigma_px": 3, "manoeuvre_windows": 1})",
        "assumptions.manoeuvre_windows");
}

}  // namespace
}  // namespace flyloc::io
