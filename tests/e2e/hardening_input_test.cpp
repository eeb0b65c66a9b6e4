// Bad input as a user sends it (issue #9, faults 1, 2, 3, 6, 7): the binary exits 2 with a message
// that names the file, line and field (or the option), and writes nothing. Each of these aborted,
// answered nonsense or exited 1 before.
#include <gtest/gtest.h>

#include "e2e_util.hpp"
#include "support/onnx_model.hpp"
#include "support/require_installed.hpp"

namespace flyloc::e2e {
namespace {

// A short rendered flight at 320x180 (paper preset, no clutter): frames/, camera.yaml,
// telemetry.csv. Cached per test binary run: rendering costs a second or two.
struct SmallFlight {
  std::string dir;
  int frames = 0;
};

SmallFlight render_small_flight(const Sandbox& box, int frames = 12) {
  const std::string sim = box.simulate("paper", 3, "small-sim");
  Json sc = Json::parse(read_text(sim + "/scenario.json"));
  sc["camera"] = {{"image_width", 320}, {"image_height", 180}, {"R_px", 516.49 / 4}};
  sc["flight"]["num_frames"] = frames;
  write_text(box.path("small.json"), sc.dump(2));
  const Outcome r = box.run({"render", "--scenario", box.path("small.json"), "--no-clutter", "--out",
                             box.path("small"), "--quiet"});
  EXPECT_EQ(r.code, 0) << r;
  return {box.path("small"), frames};
}

// The rendered frames renamed f_1.png ... f_N.png: text order is f_1, f_10, f_11, f_12, f_2, ...
std::string numbered_without_padding(const Sandbox& box, const SmallFlight& f) {
  const std::string dir = box.folder("run");
  int n = 0;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(f.dir + "/frames")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& p : files) fs::copy_file(p, fs::path(dir) / ("f_" + std::to_string(++n) + ".png"));
  EXPECT_EQ(n, f.frames);
  return dir;
}

TEST(ImageOrder, FramesAreOrderedByTheLastNumberInTheirNames) {
  Sandbox box;
  const SmallFlight f = render_small_flight(box);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const std::string run = numbered_without_padding(box, f);
  const std::string out = box.path("r.json");
  const Outcome r = box.run({"localize", "--images", run + "/f_*.png", "--camera", f.dir + "/camera.yaml",
                             "--telemetry", f.dir + "/telemetry.csv", "--out", out, "--quiet"});
  ASSERT_EQ(r.code, 0) << r;  // was 134: the tracker's "predict() for a frame before the last update"
  EXPECT_TRUE(fs::exists(out));
}

TEST(ImageOrder, TwoFilesWithOneFrameNumberAreNamed) {
  Sandbox box;
  const SmallFlight f = render_small_flight(box, 6);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const std::string run = numbered_without_padding(box, f);
  fs::copy_file(run + "/f_3.png", run + "/f_003.png");
  const std::string out = box.path("r.json");
  const Outcome r = box.run({"localize", "--images", run + "/f_*.png", "--camera", f.dir + "/camera.yaml",
                             "--telemetry", f.dir + "/telemetry.csv", "--out", out});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "f_003.png") && contains(r.err, "f_3.png")) << r;
  EXPECT_TRUE(contains(r.err, "frame number 3")) << r;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Globs, CalibrateTakesTheShellsBracketPatterns) {
  Sandbox box;
  const std::string data = "/usr/share/doc/opencv-doc/examples/data";
  FLYLOC_REQUIRE_INSTALLED(data + "/left01.jpg", "opencv-doc");
  const std::string out = box.path("cam.yaml");
  const Outcome r = box.run({"calibrate", "camera", "--images", data + "/left[0-9][0-9].jpg", "--board", "9x6",
                             "--square-m", "0.025", "--out", out});
  ASSERT_EQ(r.code, 0) << r;  // was "no file matches": cv::glob knows only '*' and '?'
  EXPECT_TRUE(contains(r.out, "left01.jpg")) << r.out;
  EXPECT_TRUE(contains(r.out, "left14.jpg")) << r.out;
  EXPECT_FALSE(contains(r.out, "left.jpg")) << r.out;
  EXPECT_TRUE(fs::exists(out));
}

TEST(Globs, LocalizeTakesQuestionMarksAndBrackets) {
  Sandbox box;
  const SmallFlight f = render_small_flight(box, 6);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const std::string run = numbered_without_padding(box, f);
  const std::string out = box.path("r.json");
  const Outcome r = box.run({"localize", "--images", run + "/f_[1-6].pn?", "--camera", f.dir + "/camera.yaml",
                             "--telemetry", f.dir + "/telemetry.csv", "--out", out, "--quiet"});
  ASSERT_EQ(r.code, 0) << r;
  const Outcome none = box.run({"localize", "--images", run + "/f_[7-9].png", "--camera",
                                f.dir + "/camera.yaml", "--telemetry", f.dir + "/telemetry.csv", "--out",
                                box.path("none.json")});
  EXPECT_EQ(none.code, 2) << none;
  EXPECT_TRUE(contains(none.err, "--images") && contains(none.err, "no file matches")) << none;
  EXPECT_FALSE(fs::exists(box.path("none.json")));
}

// simulate --origin writes lat/lon/alt next to x/y/z; keep only the geodetic columns.
std::string geodetic_telemetry(const Sandbox& box, const std::string& sim) {
  const Table t = Table::read(sim + "/telemetry.csv");
  std::vector<std::string> keep = {"frame", "time_s", "lat_deg", "lon_deg", "alt_m", "qw", "qx", "qy", "qz"};
  std::vector<std::string> lines{join(keep)};
  for (const auto& row : t.rows) {
    std::vector<std::string> f;
    for (const auto& k : keep) f.push_back(row.at(t.column(k)));
    lines.push_back(join(f));
  }
  write_lines(box.path("geo.csv"), lines);
  return box.path("geo.csv");
}

void set_field(const std::string& file, int line, const std::string& column, const std::string& value) {
  auto lines = read_lines(file);
  const auto header = split(lines.at(0));
  const auto col = static_cast<std::size_t>(std::find(header.begin(), header.end(), column) - header.begin());
  auto f = split(lines.at(static_cast<std::size_t>(line - 1)));
  f.at(col) = value;
  lines[static_cast<std::size_t>(line - 1)] = join(f);
  write_lines(file, lines);
}

TEST(GeodeticRange, ImpossibleLatitudeLongitudeOrAltitudeIsNamedByLineAndColumn) {
  Sandbox box;
  const Outcome s = box.run({"simulate", "--preset", "paper", "--seed", "1", "--origin", "47.0,8.0,500",
                             "--out", box.path("sim"), "--quiet"});
  ASSERT_EQ(s.code, 0) << s;
  const std::string geo = geodetic_telemetry(box, box.path("sim"));
  const auto localize = [&](const std::string& telemetry) {
    return box.run({"localize", "--camera", box.path("sim/camera.yaml"), "--telemetry", telemetry,
                    "--detections", box.path("sim/detections.txt"), "--out", box.path("r.json")});
  };
  const Outcome good = localize(geo);
  ASSERT_EQ(good.code, 0) << good;
  fs::remove(box.path("r.json"));
  for (const auto& [column, value, says] :
       std::vector<std::tuple<std::string, std::string, std::string>>{
           {"lat_deg", "95", "outside [-90, 90]"},
           {"lon_deg", "-200.5", "outside [-180, 180]"},
           {"alt_m", "1e9", "altitude"},
           {"alt_m", "inf", "finite"}}) {
    fs::copy_file(geo, box.path("bad.csv"), fs::copy_options::overwrite_existing);
    set_field(box.path("bad.csv"), 6, column, value);
    const Outcome r = localize(box.path("bad.csv"));
    EXPECT_EQ(r.code, 2) << column << " " << value << ": " << r;  // was a NaN track, "constant velocity"
    EXPECT_TRUE(contains(r.err, "bad.csv:6: '" + column + "'")) << r;
    EXPECT_TRUE(contains(r.err, says)) << r;
    EXPECT_FALSE(contains(r.err, "constant velocity")) << r;
    EXPECT_FALSE(fs::exists(box.path("r.json")));
  }
}

TEST(GeodeticRange, GpsStreamsAreCheckedToo) {
  Sandbox box;
  const Outcome s = box.run({"simulate", "--preset", "paper", "--seed", "1", "--origin", "47.0,8.0,500",
                             "--gps-hz", "10", "--attitude-hz", "50", "--out", box.path("sim"), "--quiet"});
  ASSERT_EQ(s.code, 0) << s;
  // Only the geodetic position columns, so that the reader must use them.
  const Table t = Table::read(box.path("sim/gps.csv"));
  std::vector<std::string> lines{"time_s,lat_deg,lon_deg,alt_m"};
  for (const auto& row : t.rows) {
    lines.push_back(join({row.at(t.column("time_s")), row.at(t.column("lat_deg")), row.at(t.column("lon_deg")),
                          row.at(t.column("alt_m"))}));
  }
  lines[3] = "0.2,47.0,181,500";
  write_lines(box.path("gps.csv"), lines);
  const Outcome r = box.run({"localize", "--camera", box.path("sim/camera.yaml"), "--gps", box.path("gps.csv"),
                             "--attitude", box.path("sim/attitude.csv"), "--frame-times",
                             box.path("sim/frames.csv"), "--detections", box.path("sim/detections.txt"),
                             "--out", box.path("r.json")});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "gps.csv:4: 'lon_deg'")) << r;
  EXPECT_FALSE(fs::exists(box.path("r.json")));
}

// Detections that cannot come from this camera: the file, line and field are named.
TEST(DetectionsOutsideTheCamera, FarOutBoxAndAnotherCamerasBoxesAreRejected) {
  Sandbox box;
  const std::string sim = box.simulate("paper", 1);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const auto localize = [&](const std::string& camera, const std::string& detections) {
    return box.run({"localize", "--camera", camera, "--telemetry", sim + "/telemetry.csv", "--detections",
                    detections, "--out", box.path("r.json")});
  };
  auto lines = read_lines(sim + "/detections.txt");
  auto f = split(lines.at(4));
  f.at(2) = "1e7";  // bb_left
  lines[4] = join(f);
  write_lines(box.path("far.csv"), lines);
  Outcome r = localize(sim + "/camera.yaml", box.path("far.csv"));
  EXPECT_EQ(r.code, 2) << r;  // was "linear system is singular"
  EXPECT_TRUE(contains(r.err, "far.csv:5: 'bb_left'")) << r;
  EXPECT_FALSE(fs::exists(box.path("r.json")));

  // The paper's 1280x720 detections against a 640x480 camera file.
  write_text(box.path("small.yaml"), "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                                     "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                                     "   data: [ 516.49, 0., 319.5, 0., 516.49, 239.5, 0., 0., 1. ]\n");
  r = localize(box.path("small.yaml"), sim + "/detections.txt");
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "detections.txt:")) << r;
  EXPECT_TRUE(contains(r.err, "640x480")) << r;
  EXPECT_FALSE(fs::exists(box.path("r.json")));
}

TEST(DetectionsOutsideTheCamera, APixelOutsideTheDistortionModelsValidRegionIsNamed) {
  Sandbox box;
  const std::string sim = box.simulate("paper", 1);
  ASSERT_FALSE(::testing::Test::HasFailure());
  // Strong barrel distortion: r_d = r (1 + k1 r^2) peaks at r_d = 0.544 for k1 = -0.5, so the
  // image corners (normalized radius 0.85 at f = 860 px) have no undistorted ray.
  write_text(box.path("fisheye.yaml"), "%YAML:1.0\n---\nimage_width: 1280\nimage_height: 720\n"
                                       "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                                       "   data: [ 860., 0., 639.5, 0., 860., 359.5, 0., 0., 1. ]\n"
                                       "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n"
                                       "   dt: d\n   data: [ -0.5, 0., 0., 0., 0. ]\n");
  auto lines = read_lines(sim + "/detections.txt");
  auto f = split(lines.at(2));
  f.at(2) = "1230";  // bb_left, bb_top, bb_width, bb_height: a box in the bottom-right corner
  f.at(3) = "640";
  f.at(4) = "40";
  f.at(5) = "70";
  lines[2] = join(f);
  write_lines(box.path("corner.csv"), lines);
  const Outcome r = box.run({"localize", "--camera", box.path("fisheye.yaml"), "--telemetry",
                             sim + "/telemetry.csv", "--detections", box.path("corner.csv"), "--out",
                             box.path("r.json")});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "corner.csv:3:")) << r;
  EXPECT_TRUE(contains(r.err, "valid region")) << r;
  EXPECT_FALSE(fs::exists(box.path("r.json")));
}

// The DNN detector on models that are not YOLO detectors: exit 2 naming the model and the shape.
TEST(DnnErrors, AnUnexpectedOutputShapeOrAFailingForwardIsABadModel) {
  Sandbox box;
  const SmallFlight f = render_small_flight(box, 3);
  ASSERT_FALSE(::testing::Test::HasFailure());
  // Identity: the output is the 1x3x640x640 input, a 4-D tensor no YOLO head gives.
  write_text(box.path("identity.onnx"),
             test::onnx_model({1, 3, 640, 640}, {{"Identity", {"images"}, {"out"}}}, "out", {1, 3, 640, 640}));
  // Reshape to 7 columns: fine for the declared 1x3x7x7 input, so the model loads, but the
  // detector feeds 1x3x640x640, which is not a multiple of 7: forward() throws.
  write_text(box.path("reshape.onnx"),
             test::onnx_model({1, 3, 7, 7}, {{"Reshape", {"images", "shape"}, {"out"}}}, "out", {1, 3, 7},
                              {{"shape", {1, -1, 7}}}));
  for (const auto& [model, says] : std::vector<std::pair<std::string, std::string>>{
           {"identity.onnx", "shape [1x3x640x640]"}, {"reshape.onnx", "the model failed on a 640x640 input"}}) {
    const Outcome r = box.run({"localize", "--images", f.dir + "/frames/*.png", "--camera", f.dir + "/camera.yaml",
                               "--telemetry", f.dir + "/telemetry.csv", "--detector", "dnn", "--model",
                               box.path(model), "--out", box.path("r.json")});
    EXPECT_EQ(r.code, 2) << model << ": " << r;  // was 1 (uncaught cv::Exception) or an abort
    EXPECT_TRUE(contains(r.err, box.path(model))) << r;
    EXPECT_TRUE(contains(r.err, says)) << r;
    EXPECT_FALSE(fs::exists(box.path("r.json")));
  }
}

}  // namespace
}  // namespace flyloc::e2e
