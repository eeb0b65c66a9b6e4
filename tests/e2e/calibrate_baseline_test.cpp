// End to end: `flyloc render --wall-distance-m` makes wall flights, `flyloc calibrate baseline`
// measures them (docs/cli.md, docs/calibration.md "Baseline calibration"); bad input exits 2.
#include "e2e/e2e_util.hpp"

namespace flyloc::e2e {
namespace {

// Renders the paper's flight (40 images at 200 ms, the camera banked with the airframe) at
// 640x360 with the paper's field of view (R = 516.49 / 2 px), facing a wall 5 m ahead: the
// scenario written by `simulate --preset paper`, edited (smaller camera, optional gusts, fewer
// images), then `render --scenario`. Sensor noise from `seed`. Returns the folder.
std::string render_wall_run(const Sandbox& box, int seed, const std::string& name, double gust_mps = 0,
                            int frames = 40) {
  const std::string sim = box.simulate("paper", seed, name + "-sim");
  Json sc = Json::parse(read_text(sim + "/scenario.json"));
  sc["camera"] = {{"image_width", 640}, {"image_height", 360}, {"R_px", 516.49 / 2}};
  sc["flight"]["num_frames"] = frames;
  sc["flight"]["wind"]["gust_sigma_mps"] = gust_mps;
  sc["flight"]["wind"]["seed"] = 100 + seed;
  write_text(box.path(name + ".json"), sc.dump(2));
  const Outcome r = box.run({"render", "--scenario", box.path(name + ".json"), "--seed", std::to_string(seed),
                             "--wall-distance-m", "5", "--no-clutter", "--out", box.path(name), "--quiet"});
  EXPECT_EQ(r.code, 0) << r;
  return box.path(name);
}

TEST(CalibrateBaseline, RenderedWallFlightsGiveTheTelemetrysDistances) {
  Sandbox box;
  // Gusts of 0.1 m/s: the two runs fly different distances, like real flights.
  const std::string a = render_wall_run(box, 1, "run1", 0.1), b = render_wall_run(box, 2, "run2", 0.1);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const std::string out = box.path("baselines.csv");
  const Outcome r = box.run({"calibrate", "baseline", "--images", a + "/frames/*.png", "--images",
                             b + "/frames/*.png", "--camera", a + "/camera.yaml", "--wall-distance-m", "5",
                             "--tile-m", "0.4", "--fps", "5", "--out", out});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "run 1")) << r.out;
  EXPECT_TRUE(contains(r.out, "all images registered")) << r.out;
  EXPECT_TRUE(contains(r.out, "wrote")) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;  // no progress bar: stderr is not a terminal

  // Truth: each camera flies west (-x) from its telemetry's first position. The file holds
  // the mean of the two runs; the bound: within 2 % of the distance flown at every image
  // (the library test measures 0.03 %).
  const Table ta = Table::read(a + "/telemetry.csv"), tb = Table::read(b + "/telemetry.csv");
  const Table cal = Table::read(out);
  // The camera banks with the airframe: the calibration measures the roll too.
  ASSERT_EQ(cal.header, (std::vector<std::string>{"frame", "time_s", "baseline_m", "roll_deg"}));
  ASSERT_EQ(cal.rows.size(), ta.rows.size());
  ASSERT_EQ(cal.rows.size(), tb.rows.size());
  auto flown_to = [](const Table& t, std::size_t i) { return t.number(0, "x_m") - t.number(i, "x_m"); };
  const std::size_t last = cal.rows.size() - 1;
  const double flown = 0.5 * (flown_to(ta, last) + flown_to(tb, last));
  EXPECT_NEAR(flown, 15.5, 1.0);
  EXPECT_GT(std::abs(flown_to(ta, last) - flown_to(tb, last)), 0.01);  // the gusts differ
  for (std::size_t i = 0; i < cal.rows.size(); ++i) {
    EXPECT_EQ(cal.number(i, "frame"), ta.number(i, "frame"));
    EXPECT_NEAR(cal.number(i, "time_s"), 0.2 * static_cast<double>(i), 1e-9);
    EXPECT_NEAR(cal.number(i, "baseline_m"), 0.5 * (flown_to(ta, i) + flown_to(tb, i)), 0.02 * flown)
        << "row " << i;
    // Within the library test's bound for a few keyframe links (< 0.5 deg; the bank is 7.7).
    EXPECT_NEAR(cal.number(i, "roll_deg"), ta.number(i, "roll_deg"), 0.5) << "row " << i;
  }

  // The file is what localize --baselines reads: it localizes the paper's target from the
  // simulated detections of the same flight.
  const std::string sim = box.simulate("paper", 1);
  const Outcome loc = box.run({"localize", "--camera", sim + "/camera.yaml", "--baselines", out, "--direction",
                               "left", "--detections", sim + "/detections.txt", "--out", box.path("result.json"),
                               "--quiet"});
  ASSERT_EQ(loc.code, 0) << loc;
  const Json res = Json::parse(read_text(box.path("result.json")));
  EXPECT_EQ(res.at("targets").at(0).at("status"), "ok") << res.dump(2);
}

TEST(CalibrateBaseline, BadInputExitsTwoAndWritesNothing) {
  Sandbox box;
  const std::string run = render_wall_run(box, 3, "run", 0, 3);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const std::string out = box.path("baselines.csv");
  const std::string glob = run + "/frames/*.png";
  auto calibrate = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"calibrate", "baseline", "--out", out};
    args.insert(args.end(), extra.begin(), extra.end());
    return box.run(args);
  };
  // No image matches.
  Outcome r = calibrate({"--images", box.path("nothing/*.png"), "--camera", run + "/camera.yaml",
                         "--wall-distance-m", "5"});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "--images")) << r.err;
  // An unquoted glob: the shell hands over single files.
  r = calibrate({"--images", run + "/frames/frame_000001.png", "--camera", run + "/camera.yaml",
                 "--wall-distance-m", "5"});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "quote the glob")) << r.err;
  // Images of another size than the camera file's: names the image.
  write_lines(box.path("small.yaml"), {"%YAML:1.0", "---", "image_width: 320", "image_height: 180",
                                       "R_px: 129.1225"});
  r = calibrate({"--images", glob, "--camera", box.path("small.yaml"), "--wall-distance-m", "5"});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "frame_000001.png")) << r.err;
  EXPECT_TRUE(contains(r.err, "320x180")) << r.err;
  // No scale.
  r = calibrate({"--images", glob, "--camera", run + "/camera.yaml"});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "--wall-distance-m")) << r.err;
  // Both --fps and --frame-interval-s; a negative distance.
  r = calibrate({"--images", glob, "--camera", run + "/camera.yaml", "--wall-distance-m", "5", "--fps", "5",
                 "--frame-interval-s", "0.2"});
  EXPECT_EQ(r.code, 2) << r;
  r = calibrate({"--images", glob, "--camera", run + "/camera.yaml", "--wall-distance-m", "-5"});
  EXPECT_EQ(r.code, 2) << r;
  // Missing camera file.
  r = calibrate({"--images", glob, "--camera", box.path("none.yaml"), "--wall-distance-m", "5"});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "none.yaml")) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // render: a bad wall.
  r = box.run({"render", "--preset", "paper", "--wall-distance-m", "0", "--out", box.path("bad"), "--quiet"});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "--wall-distance-m")) << r.err;
}

TEST(CalibrateBaseline, HelpNamesTheFlags) {
  Sandbox box;
  const Outcome r = box.run({"calibrate", "baseline", "--help"});
  EXPECT_EQ(r.code, 0) << r;
  for (const char* flag : {"--images", "--camera", "--wall-distance-m", "--tile-m", "--fps", "--out"})
    EXPECT_TRUE(contains(r.out, flag)) << flag << "\n" << r.out;
  const Outcome h = box.run({"render", "--help"});
  EXPECT_TRUE(contains(h.out, "--wall-distance-m")) << h.out;
}

}  // namespace
}  // namespace flyloc::e2e
