// The renderer: geometry of the pasted sprites, horizon, sky/ground, determinism, occlusion,
// writers (docs/renderer.md).
#include "flyloc/render/renderer.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "flyloc/core/error.hpp"
#include "flyloc/sim/scenario.hpp"
#include "support/require_installed.hpp"

namespace flyloc::render {
namespace {

// A cache of deterministic content shared by all test processes (atomic writes, validated reads).
std::string shared_cache_dir() {
  return (std::filesystem::temp_directory_path() / "flyloc-render-test-cache").string();
}

// A fresh, empty folder for one test; removed by the caller's ScopedDir.
struct ScopedDir {
  std::filesystem::path path;
  explicit ScopedDir(const std::string& tag) {
    static int counter = 0;
    path = std::filesystem::temp_directory_path() /
           ("flyloc-render-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~ScopedDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  [[nodiscard]] std::string str() const { return path.string(); }
};

RenderOptions quiet_options() {  // no clutter, noise or blur: exact pixels for geometry
  RenderOptions o;
  o.clutter = false;
  o.noise_sigma = 0;
  o.exposure_fraction = 0;
  o.sprite_cache_dir = shared_cache_dir();
  return o;
}

// The paper's camera and flight; targets given by the caller with their centres at height/2.
sim::Scenario scenario_with(std::vector<sim::TargetOptions> targets, bool stabilised) {
  sim::Scenario s = *sim::preset("paper");
  s.flight.stabilised = stabilised;
  for (auto& t : targets) t.position.z() = t.height_m / 2;
  s.targets = std::move(targets);
  return s;
}

sim::TargetOptions linear_target(int id, Vec3 p, Vec3 v, double t_ref = 0) {
  sim::TargetOptions t;
  t.id = id;
  t.motion = sim::TargetMotion::kLinear;
  t.position = p;
  t.velocity = v;
  t.reference_time_s = t_ref;
  return t;
}


std::uint8_t at(const ImageBGR& im, int v, int u, int k) {
  return im.data[(static_cast<std::size_t>(v) * im.width + u) * 3 + k];
}

struct Stats {
  double mean[3] = {0, 0, 0};
  double sd[3] = {0, 0, 0};
};
// Mean and standard deviation per channel over rows [v0, v1).
Stats row_stats(const ImageBGR& im, int v0, int v1) {
  Stats s;
  double sq[3] = {0, 0, 0};
  const double n = static_cast<double>(v1 - v0) * im.width;
  for (int v = v0; v < v1; ++v) {
    for (int u = 0; u < im.width; ++u) {
      for (int k = 0; k < 3; ++k) {
        const double x = at(im, v, u, k);
        s.mean[k] += x;
        sq[k] += x * x;
      }
    }
  }
  for (int k = 0; k < 3; ++k) {
    s.mean[k] /= n;
    s.sd[k] = std::sqrt(std::max(0.0, sq[k] / n - s.mean[k] * s.mean[k]));
  }
  return s;
}

#define REQUIRE_VTEST() FLYLOC_REQUIRE_INSTALLED(kDefaultVtestPath, "opencv-doc")

// The paper's target path (45 deg, away), feet on the ground.
sim::Scenario paper_rendered(bool stabilised) {
  sim::Scenario s = *sim::preset("paper");
  s.flight.stabilised = stabilised;
  for (auto& t : s.targets) t.position.z() = t.height_m / 2;
  return s;
}

TEST(Renderer, TrueBoxCentreAndHeightMatchTheTargetCentreProjection) {
  REQUIRE_VTEST();
  const Renderer r(quiet_options());
  for (bool stabilised : {true, false}) {
    const sim::Scenario s = paper_rendered(stabilised);
    const sim::SimulationOutput out = sim::simulate(s);
    int checked = 0;
    for (int f = 1; f <= 40; f += 3) {
      const RenderedFrame fr = r.render(s, out, f);
      ASSERT_EQ(fr.true_boxes.size(), 1u) << "frame " << f;
      ASSERT_EQ(fr.targets.size(), 1u);
      const Detection& d = fr.true_boxes[0];
      EXPECT_EQ(d.frame, f);
      EXPECT_EQ(d.id, 1);
      EXPECT_EQ(d.confidence, 1.0);
      const TruthRow* truth = nullptr;
      for (const auto& row : out.truth) {
        if (row.frame == f) truth = &row;
      }
      ASSERT_NE(truth, nullptr);
      const Pose3 T_cam_world = out.true_telemetry.find(f)->T_world_cam.inverse();
      const Vec3 centre(truth->p_world.x(), truth->p_world.y(), 1.7 / 2);
      const Vec3 pc = T_cam_world * centre;
      const Vec2 px = *s.camera.project(pc);
      EXPECT_LT((d.box.center() - px).norm(), 1.5) << "frame " << f << " stabilised " << stabilised;
      EXPECT_NEAR(fr.targets[0].depth_m, pc.z(), 1e-9);
      if (stabilised) {  // upright sprite: box height = f h / depth
        const double expected = s.camera.fy() * 1.7 / pc.z();
        EXPECT_NEAR(d.box.height / expected, 1.0, 0.05) << "frame " << f;
      }
      EXPECT_TRUE(fr.targets[0].fully_inside);
      EXPECT_EQ(fr.targets[0].occlusion, 0.0);
      ++checked;
    }
    EXPECT_GE(checked, 13);
  }
}

// Row (v + 0.5) of the strongest vertical colour step in the middle columns.
double strongest_edge_row(const ImageBGR& img) {
  double best = -1;
  int row = -1;
  for (int v = 0; v + 1 < img.height; ++v) {
    double sum = 0;
    for (int u = img.width / 2 - 50; u < img.width / 2 + 50; ++u) {
      for (int k = 0; k < 3; ++k) sum += std::abs(at(img, v, u, k) - at(img, v + 1, u, k));
    }
    if (sum > best) {
      best = sum;
      row = v;
    }
  }
  return row + 0.5;
}

TEST(Renderer, HorizonIsWhereFarPointsProjectAndSkyDiffersFromGround) {
  REQUIRE_VTEST();
  const Renderer r(quiet_options());
  for (double pitch_deg : {0.0, -6.0, 4.0}) {
    sim::Scenario s = *sim::preset("paper");
    s.targets.clear();
    s.flight.stabilised = true;
    s.flight.camera_pitch_deg = pitch_deg;
    const sim::SimulationOutput out = sim::simulate(s);
    const RenderedFrame fr = r.render(s, out, 1);
    EXPECT_TRUE(fr.true_boxes.empty());
    const ImageBGR& img = fr.image;
    const Pose3 T_world_cam = out.true_telemetry.find(1)->T_world_cam;
    const Vec3 far = T_world_cam.t + Vec3(0, 1e7, 0);  // far north, at camera height
    const double v_far = s.camera.project(T_world_cam.inverse() * far)->y();
    if (pitch_deg == 0.0) {
      EXPECT_NEAR(v_far, s.camera.cy(), 1e-3);
    }
    EXPECT_NEAR(strongest_edge_row(img), v_far, 1.0) << "pitch " << pitch_deg;

    const int h = static_cast<int>(v_far);
    const Stats sky = row_stats(img, 0, h - 10), ground = row_stats(img, h + 30, img.height);
    EXPECT_GT(sky.mean[0], sky.mean[2] + 20) << "sky is blue";
    const double diff = std::hypot(sky.mean[0] - ground.mean[0], sky.mean[1] - ground.mean[1],
                                   sky.mean[2] - ground.mean[2]);
    EXPECT_GT(diff, 60.0);
    EXPECT_GT(ground.sd[1], 8.0) << "ground is textured";
    EXPECT_LT(sky.sd[1], 20.0) << "sky is a smooth gradient";
  }
}

TEST(Renderer, SameSeedSameBytesOtherSeedDiffers) {
  REQUIRE_VTEST();
  const sim::Scenario s = *sim::preset("two-targets");
  const sim::SimulationOutput out = sim::simulate(s);
  RenderOptions o;  // everything on
  o.sprite_cache_dir = shared_cache_dir();
  const Renderer a(o), b(o);
  const RenderedFrame fa = a.render(s, out, 7), fb = b.render(s, out, 7), fa2 = a.render(s, out, 7);
  EXPECT_EQ(fa.image.data, fb.image.data);
  EXPECT_EQ(fa.image.data, fa2.image.data);
  ASSERT_EQ(fa.true_boxes.size(), fb.true_boxes.size());
  o.seed = 2;
  const Renderer c(o);
  const RenderedFrame fc = c.render(s, out, 7);
  EXPECT_NE(fa.image.data, fc.image.data);
  // Frames differ from each other (noise and motion), too.
  EXPECT_NE(a.render(s, out, 8).image.data, fa.image.data);
}

TEST(Renderer, NearerTargetOccludesTheFartherOne) {
  REQUIRE_VTEST();
  // Both straight ahead at the first frame: id 2 behind id 1.
  sim::TargetOptions near = linear_target(1, Vec3(0, 6, 0), Vec3(0, 0, 0));
  sim::TargetOptions far = linear_target(2, Vec3(0, 9, 0), Vec3(0, 0, 0));
  near.motion = far.motion = sim::TargetMotion::kStationary;
  const sim::Scenario s = scenario_with({near, far}, true);
  const sim::SimulationOutput out = sim::simulate(s);
  const RenderedFrame fr = Renderer(quiet_options()).render(s, out, 1);
  ASSERT_EQ(fr.targets.size(), 2u);
  EXPECT_EQ(fr.targets[0].id, 1);
  EXPECT_EQ(fr.targets[0].occlusion, 0.0);
  EXPECT_GT(fr.targets[1].occlusion, 0.3);
  EXPECT_LT(fr.targets[1].occlusion, 1.0);  // its head shows above the nearer one
}

TEST(Renderer, PartlyVisibleTargetsAreReportedNotFullyInside) {
  REQUIRE_VTEST();
  // Straddles the left image border at the first frame (u = cx - f x / z with x / z = 1.24).
  sim::TargetOptions t = linear_target(1, Vec3(-6.2, 5, 0), Vec3(0, 0, 0));
  t.motion = sim::TargetMotion::kStationary;
  sim::TargetOptions gone = linear_target(2, Vec3(0, -5, 0), Vec3(0, 0, 0));  // behind the camera
  gone.motion = sim::TargetMotion::kStationary;
  const sim::Scenario s = scenario_with({t, gone}, true);
  const sim::SimulationOutput out = sim::simulate(s);
  const RenderedFrame fr = Renderer(quiet_options()).render(s, out, 1);
  ASSERT_EQ(fr.targets.size(), 1u);
  EXPECT_EQ(fr.targets[0].id, 1);
  EXPECT_FALSE(fr.targets[0].fully_inside);
  EXPECT_LT(fr.true_boxes[0].box.left, -0.5);
  EXPECT_GT(fr.true_boxes[0].box.left + fr.true_boxes[0].box.width, -0.5);
}

TEST(Renderer, SpriteIsMirroredWithTheWalkingDirection) {
  REQUIRE_VTEST();
  // Same place at frame 1 (t = 0, the reference time), walking right or left.
  auto render_walking = [](double vx) {
    sim::TargetOptions t = linear_target(1, Vec3(0, 5, 0), Vec3(vx, 0, 0));
    const sim::Scenario s = scenario_with({t}, true);
    const sim::SimulationOutput out = sim::simulate(s);
    return Renderer(quiet_options()).render(s, out, 1);
  };
  const RenderedFrame fr_right = render_walking(1.0), fr_left = render_walking(-1.0);
  ASSERT_EQ(fr_right.true_boxes.size(), 1u);
  ASSERT_EQ(fr_left.true_boxes.size(), 1u);
  const Box b = fr_right.true_boxes[0].box;
  EXPECT_LT((fr_left.true_boxes[0].box.center() - b.center()).norm(), 1.5);
  // Sum of |right - left| over the box, and of |right - mirrored left| (mirrored about the box).
  double direct = 0, mirrored = 0;
  const int u0 = static_cast<int>(b.left + 0.5), v0 = static_cast<int>(b.top + 0.5);
  const int w = static_cast<int>(b.width), hgt = static_cast<int>(b.height);
  for (int v = v0; v < v0 + hgt; ++v) {
    for (int u = u0; u < u0 + w; ++u) {
      const int um = u0 + (w - 1) - (u - u0);
      for (int k = 0; k < 3; ++k) {
        direct += std::abs(at(fr_right.image, v, u, k) - at(fr_left.image, v, u, k));
        mirrored += std::abs(at(fr_right.image, v, u, k) - at(fr_left.image, v, um, k));
      }
    }
  }
  EXPECT_LT(mirrored, 0.5 * direct);
}

TEST(Renderer, WritesPngFramesAndMjpgVideoThatReadBack) {
  REQUIRE_VTEST();
  const sim::Scenario s = *sim::preset("paper");
  const sim::SimulationOutput out = sim::simulate(s);
  const Renderer r(quiet_options());
  std::vector<RenderedFrame> frames;
  for (int f = 1; f <= 3; ++f) frames.push_back(r.render(s, out, f));
  ScopedDir dir("writers");
  const std::string folder = (dir.path / "png").string();
  write_frames_png(folder, frames);
  for (const RenderedFrame& f : frames) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", f.frame);
    const ImageBGR back = read_image((dir.path / "png" / name).string());
    EXPECT_EQ(back.width, 1280);
    EXPECT_EQ(back.height, 720);
    EXPECT_EQ(back.data, f.image.data) << "PNG is lossless: " << name;
  }
  const std::string video = (dir.path / "frames.avi").string();
  write_video(video, frames, 5.0);
  const VideoInfo info = read_video_info(video);
  EXPECT_EQ(info.frames, 3);
  EXPECT_EQ(info.width, 1280);
  EXPECT_EQ(info.height, 720);
  EXPECT_NEAR(info.fps, 5.0, 1e-6);
  EXPECT_THROW((void)read_video_info((dir.path / "none.avi").string()), InputError);
  EXPECT_THROW(write_frames_png((dir.path / "frames.avi" / "sub").string(), frames), InputError);
  EXPECT_THROW(write_video(video, {}, 5.0), InputError);

  // Frame by frame (render --video of a long flight keeps no frames): the same video.
  const std::string streamed = (dir.path / "streamed.avi").string();
  {
    VideoFileWriter w(streamed, 5.0);
    for (const RenderedFrame& f : frames) w.write(f);
    RenderedFrame small = frames.front();
    small.image = ImageBGR(640, 360);
    EXPECT_THROW(w.write(small), InputError);
    w.close();
  }
  const VideoInfo s_info = read_video_info(streamed);
  EXPECT_EQ(s_info.frames, 3);
  EXPECT_EQ(s_info.width, 1280);
  EXPECT_NEAR(s_info.fps, 5.0, 1e-6);
  VideoFileWriter none((dir.path / "none2.avi").string(), 5.0);
  EXPECT_THROW(none.close(), InputError);
  EXPECT_THROW(VideoFileWriter((dir.path / "x.avi").string(), 0.0), InputError);
}

TEST(Renderer, Renders720pWithEverythingOn) {
  REQUIRE_VTEST();
  const sim::Scenario s = paper_rendered(false);
  const sim::SimulationOutput out = sim::simulate(s);
  RenderOptions o;
  o.sprite_cache_dir = shared_cache_dir();
  const Renderer r(o);
  const RenderedFrame fr = r.render(s, out, 21);
  EXPECT_EQ(fr.frame, 21);
  EXPECT_DOUBLE_EQ(fr.time_s, 4.0);
  EXPECT_EQ(fr.image.width, 1280);
  EXPECT_EQ(fr.image.height, 720);
  EXPECT_EQ(fr.image.data.size(), 1280u * 720u * 3u);
  EXPECT_EQ(fr.true_boxes.size(), 1u);
}

TEST(Renderer, InvalidOptionsAreRejectedNamingTheField) {
  RenderOptions o;
  EXPECT_EQ(o.validate(), "");
  o.clutter_count = -1;
  EXPECT_NE(o.validate().find("clutter_count"), std::string::npos);
  EXPECT_THROW(Renderer{o}, std::invalid_argument);
  o = RenderOptions{};
  o.exposure_fraction = 1.5;
  EXPECT_NE(o.validate().find("exposure_fraction"), std::string::npos);
  o = RenderOptions{};
  o.noise_sigma = -1;
  EXPECT_NE(o.validate().find("noise_sigma"), std::string::npos);
}

}  // namespace
}  // namespace flyloc::render
