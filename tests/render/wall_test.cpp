// The tiled wall of baseline calibration (docs/renderer.md sec. 2.1): placement and perspective
// with the true (rolled) pose, determinism, the pattern's own seed, what it hides, options.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "flyloc/core/rotation.hpp"
#include "flyloc/render/renderer.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::render {
namespace {

std::string cache_dir() { return (std::filesystem::temp_directory_path() / "flyloc-render-test-cache").string(); }

RenderOptions wall_options(double distance_m) {
  RenderOptions o;
  o.clutter = false;
  o.noise_sigma = 0;
  o.exposure_fraction = 0;
  o.sprite_cache_dir = cache_dir();
  o.wall.enabled = true;
  o.wall.distance_m = distance_m;
  return o;
}

sim::Scenario flight(bool stabilised) {
  sim::Scenario s = sim::paper_scenario({});
  s.camera = CameraModel::paper(640, 360, 516.49 / 2);
  s.targets.clear();
  s.flight.stabilised = stabilised;
  return s;
}

double grey_at(const ImageBGR& im, double u, double v) {
  const int x = static_cast<int>(std::lround(u)), y = static_cast<int>(std::lround(v));
  const std::uint8_t* p = &im.data[(static_cast<std::size_t>(y) * im.width + x) * 3];
  return 0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2];
}

// The horizontal joints (mortar, light grey ~178) and the middle of the rows (brick, grey
// 97 +- 25 % shade +- surface noise) seen where the true pose projects them.
void expect_rows_where_projected(bool stabilised, int frame) {
  RenderOptions o = wall_options(5.0);
  o.wall.joint_m = 0.04;  // 2 px wide at 5 m with f = 258 px: the joint centre is pure mortar
  const Renderer renderer(o);
  const sim::Scenario s = flight(stabilised);
  const sim::SimulationOutput out = sim::simulate(s);
  const RenderedFrame f = renderer.render(s, out, frame);
  const Pose3 T_cam_world = out.true_telemetry.find(frame)->T_world_cam.inverse();
  const double D = 5.0, H = o.wall.tile_height_m;
  const Vec3 c0 = out.true_telemetry.samples.front().T_world_cam.t;  // the wall is at y = c0.y + D
  int joints = 0, joint_bright = 0, middles = 0, middle_dark = 0;
  for (int k = 2; k <= 20; ++k) {
    for (double x = -8; x <= 8; x += 0.137) {
      for (const bool joint : {true, false}) {
        const Vec3 p(c0.x() + x, c0.y() + D, (k + (joint ? 0.0 : 0.5)) * H);
        const auto px = s.camera.project(T_cam_world * p);
        if (!px || px->x() < 2 || px->y() < 2 || px->x() > 637 || px->y() > 357) continue;
        const double g = grey_at(f.image, px->x(), px->y());
        if (joint) {
          ++joints;
          joint_bright += g > 150;
        } else {
          ++middles;
          middle_dark += g < 150;
        }
      }
    }
  }
  ASSERT_GT(joints, 500);
  ASSERT_GT(middles, 500);
  // Rounding to the nearest pixel puts a sample at most 0.7 px off the 2-px joint's centre, so
  // (nearly) every joint sample is mortar. A mid-row sample is brick (at most 1.25 * 97 grey
  // plus < 30 % surface noise: below 150 but for the brightest few %) unless it falls on a
  // vertical joint: (4 cm joint + 2 cm footprint) / 40 cm tile = 15 % of them. A renderer that
  // misplaced the rows by half a row would swap the two fractions.
  EXPECT_GE(joint_bright, 0.98 * joints) << "stabilised " << stabilised << " frame " << frame;
  EXPECT_GE(middle_dark, 0.80 * middles) << "stabilised " << stabilised << " frame " << frame;
}

TEST(Wall, RowsAppearWhereTheLevelCameraProjectsThem) { expect_rows_where_projected(true, 20); }

TEST(Wall, RowsAppearWhereTheBankedCameraProjectsThem) {
  // The camera rolls 7.7 deg with the airframe: the rows tilt across the image by
  // 640 px * tan(7.7 deg) = 87 px, far more than a row (10 px), so a renderer that ignored the
  // roll would fail this.
  const sim::SimulationOutput out = sim::simulate(flight(false));
  ASSERT_GT(std::abs(ypr_from_R_world_cam(out.true_telemetry.find(30)->T_world_cam.R).roll_rad), 7.0 * kPi / 180);
  expect_rows_where_projected(false, 30);
}

TEST(Wall, DeterministicAndItsPatternHasItsOwnSeed) {
  const sim::Scenario s = flight(false);
  const sim::SimulationOutput out = sim::simulate(s);
  RenderOptions o = wall_options(5.0);
  const ImageBGR a = Renderer(o).render(s, out, 7).image;
  EXPECT_EQ(a.data, Renderer(o).render(s, out, 7).image.data);
  // Rows 20..150 see only the wall: its foot is 1.5 m below the camera, at v = 179.5 + 258 *
  // 1.5 / 5 = 257, tilted by at most 320 px * tan(7.7 deg) = 43 px by the roll.
  auto wall_rows = [](const ImageBGR& im) {
    return std::vector<std::uint8_t>(im.data.begin() + 20 * im.width * 3, im.data.begin() + 150 * im.width * 3);
  };
  o.seed = 99;  // the ground's texture, sensor noise and clutter draws: the wall stays the same
  const ImageBGR b = Renderer(o).render(s, out, 7).image;
  EXPECT_NE(a.data, b.data);  // the ground below the wall changed
  EXPECT_EQ(wall_rows(a), wall_rows(b));
  o.wall.pattern_seed = 2;
  EXPECT_NE(wall_rows(a), wall_rows(Renderer(o).render(s, out, 7).image));
  o.wall.enabled = false;
  EXPECT_NE(wall_rows(a), wall_rows(Renderer(o).render(s, out, 7).image));
}

TEST(Wall, TilesVaryFromTileToTile) {
  // Per-tile shade: the centres of neighbouring tiles in one row differ, so the pattern is not
  // periodic (registration cannot alias by a tile).
  RenderOptions o = wall_options(5.0);
  o.wall.shade_variation = 0.25;
  const sim::Scenario s = flight(true);
  const sim::SimulationOutput out = sim::simulate(s);
  const RenderedFrame f = Renderer(o).render(s, out, 1);
  const Pose3 T_cam_world = out.true_telemetry.find(1)->T_world_cam.inverse();
  const Vec3 c0 = out.true_telemetry.samples.front().T_world_cam.t;
  // Row 7 (z 1.4..1.6 m, even: no half-tile offset, jitter <= 8 % of a tile): centres at
  // (i + 0.5) W up to the jitter; sample at (i + 0.5) W, well inside the tile.
  std::vector<double> g;
  for (int i = -8; i < 8; ++i) {
    const Vec3 p(c0.x() + (i + 0.5) * o.wall.tile_width_m, c0.y() + 5.0, 7.5 * o.wall.tile_height_m);
    const auto px = s.camera.project(T_cam_world * p);
    ASSERT_TRUE(px);
    g.push_back(grey_at(f.image, px->x(), px->y()));
  }
  double mean = 0, var = 0;
  const auto m = static_cast<double>(g.size());
  for (double x : g) mean += x / m;
  for (double x : g) var += (x - mean) * (x - mean) / (m - 1);
  // Shade uniform in [0.75, 1.25] of grey ~97: sd 0.25 / sqrt(3) * 97 = 14; require > 5.
  EXPECT_GT(std::sqrt(var), 5.0);
}

TEST(Wall, HidesWhatIsBehindIt) {
  // The paper's pedestrian is 10 m ahead: behind a wall at 5 m, in front of one at 30 m.
  sim::Scenario s = *sim::preset("paper");
  for (auto& t : s.targets) t.position.z() = t.height_m / 2;
  const sim::SimulationOutput out = sim::simulate(s);
  RenderOptions o = wall_options(5.0);
  o.clutter = true;
  EXPECT_TRUE(Renderer(o).render(s, out, 21).targets.empty());
  o.wall.distance_m = 30.0;
  const RenderedFrame far = Renderer(o).render(s, out, 21);
  ASSERT_EQ(far.targets.size(), 1u);
  o.wall.enabled = false;
  const RenderedFrame none = Renderer(o).render(s, out, 21);
  ASSERT_EQ(none.targets.size(), 1u);
  EXPECT_EQ(far.targets[0].box.left, none.targets[0].box.left);
  EXPECT_EQ(far.targets[0].box.height, none.targets[0].box.height);
}

TEST(Wall, OptionsAreValidatedByName) {
  RenderOptions o = wall_options(5.0);
  EXPECT_EQ(o.validate(), "");
  o.wall.distance_m = 0;
  EXPECT_NE(o.validate().find("wall.distance_m"), std::string::npos) << o.validate();
  EXPECT_THROW(Renderer{o}, std::invalid_argument);
  o = wall_options(5.0);
  o.wall.joint_m = 0.15;  // more than half of the 0.2 m row
  EXPECT_NE(o.validate().find("wall.joint_m"), std::string::npos) << o.validate();
  o = wall_options(5.0);
  o.wall.tile_width_m = -1;
  EXPECT_NE(o.validate().find("wall.tile_width_m"), std::string::npos) << o.validate();
  o.wall.enabled = false;  // a disabled wall's fields are not used
  EXPECT_EQ(o.validate(), "");
}

}  // namespace
}  // namespace flyloc::render
