// End-to-end: `flyloc localize --stream` (issue 11; docs/cli.md, "localize"; docs/formats.md,
// "Estimate lines"): one JSON line per frame per target, read back here as JSON, from detections
// and from pixels (a rendered flight's video, its images, the video as a live stream URL), and
// the flags --stream cannot take refused with exit 2 before anything is written.
#include "e2e_util.hpp"
#include "flyloc/io/estimate_lines.hpp"

namespace flyloc::e2e {
namespace {

using Args = std::vector<std::string>;

Args concat(Args a, const Args& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

class StreamCli : public ::testing::Test {
 protected:
  void SetUp() override {
    sim_ = sb_.simulate("two-targets", 3);
    out_ = sb_.folder("out");
  }
  [[nodiscard]] Args localize(const Args& extra) const {
    return concat({"localize", "--camera", sim_ + "/camera.yaml", "--telemetry", sim_ + "/telemetry.csv",
                   "--detections", sim_ + "/detections.txt"},
                  extra);
  }

  Sandbox sb_;
  std::string sim_, out_;
};

// The 3x3 position covariance's inverse applied to d, by Cramer's rule (the test stays free of
// the library's linear algebra).
double nees3(const Vec& d, const Json& cov) {
  double c[3][3];
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) c[r][k] = cov.at(r).at(k).get<double>();
  }
  const double det = c[0][0] * (c[1][1] * c[2][2] - c[1][2] * c[2][1]) -
                     c[0][1] * (c[1][0] * c[2][2] - c[1][2] * c[2][0]) +
                     c[0][2] * (c[1][0] * c[2][1] - c[1][1] * c[2][0]);
  double inv[3][3];
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) {
      const int r1 = (k + 1) % 3, r2 = (k + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      inv[r][k] = (c[r1][c1] * c[r2][c2] - c[r1][c2] * c[r2][c1]) / det;
    }
  }
  double q = 0;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) q += d[r] * inv[r][k] * d[k];
  }
  return q;
}

TEST_F(StreamCli, OneLinePerFramePerTargetAndTheLastAnswersNearTheTruth) {
  ASSERT_FALSE(HasFailure());
  const std::string file = out_ + "/estimates.jsonl";
  const Outcome r = sb_.run(localize({"--stream", "--out", file}));
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "status")) << "the last answers as a table\n" << r;

  // Every detection (frame, id) once, by frame then id.
  std::vector<std::pair<int, int>> detected;
  for (const auto& line : read_lines(sim_ + "/detections.txt")) {
    const auto f = split(line);
    detected.emplace_back(std::stoi(f[0]), std::stoi(f[1]));
  }
  std::sort(detected.begin(), detected.end());
  const auto lines = read_lines(file);
  ASSERT_EQ(lines.size(), detected.size());
  std::map<int, Json> last;
  std::map<int, int> seen;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const Json j = Json::parse(lines[i]);
    ASSERT_EQ(j.at("schema"), "flyloc.estimate/1") << lines[i];
    EXPECT_EQ(j.at("frame").get<int>(), detected[i].first) << lines[i];
    EXPECT_EQ(j.at("id").get<int>(), detected[i].second) << lines[i];
    EXPECT_TRUE(j.at("time_s").is_number());
    const int id = j.at("id").get<int>();
    EXPECT_EQ(j.at("observations").get<int>(), ++seen[id]);
    const std::string status = j.at("status");
    if (seen[id] < 3) {
      EXPECT_EQ(status, "insufficient") << "auto needs 3 frames: " << lines[i];
    }
    const bool ok = status == "ok";
    for (const char* key : {"position", "velocity", "covariance", "range_m"}) {
      EXPECT_EQ(j.contains(key), ok) << key << ": " << lines[i];
    }
    if (ok) {
      EXPECT_EQ(j.at("covariance").size(), 6u);
      for (const Json& row : j.at("covariance")) EXPECT_EQ(row.size(), 6u);
    }
    last[id] = j;
  }
  ASSERT_EQ(last.size(), 2u);

  // The last line of each target: its truth within the covariance's 99.9 % ellipsoid
  // (chi-square, 3 dof: 16.27), and the batch answer, to the last digit.
  const std::string batch = out_ + "/r.json";
  const Outcome b = sb_.run(localize({"--out", batch, "--quiet"}));
  ASSERT_EQ(b.code, 0) << b;
  const Json result = Json::parse(read_text(batch));
  for (const auto& [id, j] : last) {
    ASSERT_EQ(j.at("status"), "ok") << j.dump();
    const int frame = j.at("frame").get<int>();
    const Vec p = vec(j.at("position"));
    const Vec t = truth_position(sim_ + "/truth.csv", id, frame);
    const Vec d{p[0] - t[0], p[1] - t[1], p[2] - t[2]};
    EXPECT_LT(nees3(d, j.at("covariance")), 16.27) << "target " << id << " off by " << distance(p, t) << " m";
    bool found = false;
    for (const Json& target : result.at("targets")) {
      if (target.at("id").get<int>() != id) continue;
      found = true;
      EXPECT_EQ(target.at("frame").get<int>(), frame);
      EXPECT_EQ(target.at("position_m"), j.at("position")) << "the batch answer at the last frame";
      EXPECT_EQ(target.at("state_cov"), j.at("covariance"));
    }
    EXPECT_TRUE(found) << id;
  }

  // The library reads the lines back.
  const auto read = io::read_estimate_lines(file);
  ASSERT_EQ(read.size(), lines.size());
  EXPECT_EQ(read.back().frame, last.rbegin()->second.at("frame").get<int>());
}

TEST_F(StreamCli, WithoutOutTheLinesGoToStdoutAndQuietKeepsStdoutEmpty) {
  ASSERT_FALSE(HasFailure());
  const std::string file = out_ + "/e.jsonl";
  const Outcome to_file = sb_.run(localize({"--stream", "--out", file, "--quiet"}));
  ASSERT_EQ(to_file.code, 0) << to_file;
  EXPECT_EQ(to_file.out, "");
  const Outcome to_stdout = sb_.run(localize({"--stream"}));
  ASSERT_EQ(to_stdout.code, 0) << to_stdout;
  EXPECT_EQ(to_stdout.out, read_text(file));
  // --target: that id's lines only.
  const Outcome one = sb_.run(localize({"--stream", "--target", "2"}));
  ASSERT_EQ(one.code, 0) << one;
  std::istringstream in(one.out);
  int n = 0;
  for (std::string line; std::getline(in, line); ++n) EXPECT_EQ(Json::parse(line).at("id"), 2) << line;
  EXPECT_EQ(n, static_cast<int>(detected_frames(sim_ + "/detections.txt", 2).size()));
}

TEST_F(StreamCli, FlagsItCannotTakeAreRefusedBeforeAnythingIsWritten) {
  ASSERT_FALSE(HasFailure());
  const std::string file = out_ + "/e.jsonl";
  const auto refused = [&](const Args& args, const std::vector<std::string>& names) {
    const Outcome r = sb_.run(args);
    EXPECT_EQ(r.code, 2) << join(args, ' ') << "\n" << r;
    EXPECT_TRUE(r.out.empty()) << r;
    for (const auto& n : names) EXPECT_TRUE(contains(r.err, n)) << "stderr lacks " << n << "\n" << r;
    EXPECT_EQ(entries(out_), std::vector<std::string>{}) << join(args, ' ');
  };
  const Args pixels{"localize", "--camera", sim_ + "/camera.yaml", "--telemetry", sim_ + "/telemetry.csv",
                    "--stream", "--out", file};
  // The longest track is known only when every frame is tracked.
  refused(concat(pixels, {"--video", sim_ + "/none.avi", "--target", "auto"}), {"--target", "--stream"});
  for (const std::string flag : {"--report", "--geojson", "--kml", "--csv"}) {
    refused(localize({"--stream", "--out", file, flag, out_ + "/x"}), {flag, "--stream"});
  }
  refused(localize({"--stream", "--out", file, "--at-frame", "20"}), {"--at-frame", "--stream"});
  refused(localize({"--stream", "--out", file, "--frames", "1,2,39,40"}), {"--frames", "--stream"});
}

// From pixels: a rendered flight (the paper's, 40 frames), its video and its images.
class StreamPixelsCli : public ::testing::Test {
 protected:
  // The flight, rendered once for the suite (in the first test's SetUp: a Sandbox is named after
  // the running test).
  static void prepare() {
    sb_ = new Sandbox();
    const Outcome sim =
        sb_->run({"simulate", "--preset", "paper", "--seed", "4", "--out", sb_->path("sim"), "--quiet"});
    ASSERT_EQ(sim.code, 0) << sim;
    const Outcome r = sb_->run({"render", "--scenario", sb_->path("sim") + "/scenario.json", "--out",
                                sb_->path("flight"), "--video", sb_->path("flight") + "/flight.avi", "--quiet"});
    ASSERT_EQ(r.code, 0) << r;
    // The video streamed to a file, once for the tests below.
    streamed_ = sb_->run(localize({"--video", flight() + "/flight.avi", "--stream", "--out", lines_file(),
                                   "--detections-out", sb_->path("tracks.txt")}));
  }
  static void TearDownTestSuite() {
    delete sb_;
    sb_ = nullptr;
  }
  void SetUp() override {
    if (!sb_) prepare();
    ASSERT_EQ(streamed_.code, 0) << streamed_;
  }
  [[nodiscard]] static Args localize(const Args& extra) {
    return concat({"localize", "--camera", flight() + "/camera.yaml", "--telemetry", flight() + "/telemetry.csv"},
                  extra);
  }
  static std::string flight() { return sb_->path("flight"); }
  static std::string lines_file() { return sb_->path("video.jsonl"); }
  static Sandbox* sb_;
  static Outcome streamed_;  // the video streamed to lines_file()
};
Sandbox* StreamPixelsCli::sb_ = nullptr;
Outcome StreamPixelsCli::streamed_;

// The video's lines: by frame then id, honest statuses, each track's window growing by its
// frames; each track's last line is the batch answer of `localize --video` for it (the window
// holds every frame), and the pedestrian's is within its covariance's 99.7 % ellipsoid of the
// truth (chi-square, 3 dof: 14.16).
TEST_F(StreamPixelsCli, VideoLinesPerFrameEndAtTheBatchAnswer) {
  ASSERT_FALSE(HasFailure());
  EXPECT_TRUE(contains(streamed_.out, "status")) << "the last answers as a table\n" << streamed_;
  const auto lines = read_lines(lines_file());
  ASSERT_GT(lines.size(), 20u);
  std::map<int, Json> last;
  std::map<int, int> count;
  std::pair<int, int> previous{0, 0};
  for (const std::string& line : lines) {
    const Json j = Json::parse(line);
    ASSERT_EQ(j.at("schema"), "flyloc.estimate/1") << line;
    const std::pair<int, int> at{j.at("frame").get<int>(), j.at("id").get<int>()};
    EXPECT_GT(at, previous) << "by frame, then id: " << line;
    previous = at;
    const int id = at.second, n = j.at("observations").get<int>();
    if (last.contains(id)) {
      EXPECT_EQ(n, last.at(id).at("observations").get<int>() + 1) << line;
    } else {
      EXPECT_GE(n, 3) << "a track answers from its confirmation (3 hits), with its tentative frames: " << line;
    }
    const bool ok = j.at("status") == "ok";
    if (n < 3) {
      EXPECT_EQ(j.at("status"), "insufficient") << "auto needs 3 frames: " << line;
    }
    for (const char* key : {"position", "velocity", "covariance", "range_m"}) {
      EXPECT_EQ(j.contains(key), ok) << key << ": " << line;
    }
    ++count[id];
    last[id] = j;
  }
  EXPECT_FALSE(read_text(sb_->path("tracks.txt")).empty()) << "--detections-out: the tracks at the end";

  const std::string batch = sb_->path("video.json");
  const Outcome b = sb_->run(localize({"--video", flight() + "/flight.avi", "--out", batch, "--quiet"}));
  ASSERT_EQ(b.code, 0) << b;
  const Json result = Json::parse(read_text(batch));
  ASSERT_EQ(result.at("targets").size(), last.size());
  int longest = 0;
  for (const Json& target : result.at("targets")) {
    const int id = target.at("id").get<int>();
    ASSERT_TRUE(last.contains(id)) << id;
    const Json& j = last.at(id);
    EXPECT_EQ(target.at("frame"), j.at("frame"));
    EXPECT_EQ(target.at("detections"), j.at("observations"));
    EXPECT_EQ(target.at("status"), j.at("status")) << j.dump();
    if (j.at("status") == "ok") {
      EXPECT_EQ(target.at("position_m"), j.at("position")) << "the batch answer at the last frame";
      EXPECT_EQ(target.at("state_cov"), j.at("covariance"));
    }
    if (longest == 0 || count[id] > count[longest]) longest = id;
  }
  const Json& j = last.at(longest);
  ASSERT_EQ(j.at("status"), "ok") << j.dump();
  const Vec p = vec(j.at("position"));
  const Vec t = truth_position(flight() + "/truth.csv", 1, j.at("frame").get<int>());
  const Vec d{p[0] - t[0], p[1] - t[1], p[2] - t[2]};
  EXPECT_LT(nees3(d, j.at("covariance")), 14.16) << "off by " << distance(p, t) << " m";
}

// Without --out the lines go to stdout as they are made: the video read as a live stream URL
// (file://, timed by the capture clock, its frames matched to the telemetry by number) gives
// the lines --out wrote from the file; and the images stream too.
TEST_F(StreamPixelsCli, StdoutImagesAndALiveStreamURL) {
  ASSERT_FALSE(HasFailure());
  const Outcome live = sb_->run(localize({"--video", "file://" + flight() + "/flight.avi", "--stream"}));
  ASSERT_EQ(live.code, 0) << live;
  EXPECT_FALSE(read_text(lines_file()).empty());
  EXPECT_EQ(live.out, read_text(lines_file()));

  // Frames 1-19 of the images: their lines are the video's up to frame 19 but for the pixels
  // (PNG, not the video's JPEG), so only their order and range are checked.
  const Outcome images =
      sb_->run(localize({"--images", flight() + "/frames/frame_0000[01]*.png", "--stream", "--quiet"}));
  ASSERT_EQ(images.code, 0) << images;
  std::istringstream in(images.out);
  int n = 0, frame = 0;
  for (std::string line; std::getline(in, line); ++n) {
    const Json j = Json::parse(line);
    EXPECT_GE(j.at("frame").get<int>(), frame) << line;
    frame = j.at("frame").get<int>();
    EXPECT_LE(frame, 19) << line;
  }
  EXPECT_GT(n, 5);
}

}  // namespace
}  // namespace flyloc::e2e
