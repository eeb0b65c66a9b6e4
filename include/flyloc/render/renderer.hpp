#pragma once
/// The renderer: pixels for a simulated flight. Sky and a procedural ground plane (z = 0), optional
/// seeded clutter (poles, trees), an optional tiled wall (baseline calibration), pedestrian sprites cut from real footage placed at the targets'
/// true positions, motion blur and sensor noise; plus the true box of every pasted sprite.
/// Model, conventions, cache and options: docs/renderer.md. No OpenCV types in this header.
///
/// Convention: a rendered pedestrian stands with its feet on the ground under the target's true
/// horizontal position (x, y, 0) and is height_m tall, so the target's "position" (the point its
/// box centre images) is the box centre point (x, y, height_m / 2); the target's own z is ignored.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "flyloc/core/image.hpp"
#include "flyloc/core/records.hpp"
#include "flyloc/render/sprites.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::render {

/// A vertical wall with a brick pattern, parallel to the flight line, for baseline calibration
/// (the paper's Procedure 1; docs/renderer.md sec. 2.1, docs/calibration.md). The wall plane is
/// at `distance_m` from the camera centre at the first image, measured along the horizontal
/// projection of that image's optical axis, and faces the camera. Rows of tiles (running bond:
/// odd rows offset by half a tile) start at the ground; every tile has its own shade and every
/// row a small horizontal joint offset, so the pattern is not exactly periodic.
struct WallOptions {
  bool enabled = false;
  double distance_m = 5.0;      ///< camera centre (first image) to the wall plane, m
  double tile_width_m = 0.40;   ///< tile period along the wall (tile + one joint), m
  double tile_height_m = 0.20;  ///< row period (tile + one joint), m
  double joint_m = 0.015;       ///< mortar joint width, m
  double height_m = 12.0;       ///< top of the wall above the ground (z = 0), m
  double joint_jitter = 0.08;   ///< per-row joint offset, fraction of tile_width_m (+-)
  double shade_variation = 0.25;  ///< per-tile brightness factor in [1 - v, 1 + v]
  /// The wall's own pattern (shades, jitter, surface noise); independent of RenderOptions::seed
  /// so that runs with different sensor noise see the same wall.
  std::uint64_t pattern_seed = 1;

  [[nodiscard]] std::string validate() const;  ///< empty when valid; else names the field
};

struct RenderOptions {
  std::uint64_t seed = 1;
  bool clutter = true;
  int clutter_count = 12;           ///< poles and trees placed around the flight
  double noise_sigma = 3.0;         ///< Gaussian sensor noise, grey levels (0: none)
  double exposure_fraction = 0.3;   ///< shutter open time / frame interval (0: no motion blur)
  std::string sprite_cache_dir;     ///< empty: default_cache_dir()
  std::string vtest_path = kDefaultVtestPath;
  /// Off by default. With a wall, clutter and pedestrians behind the wall plane are not drawn
  /// (and not reported).
  WallOptions wall;

  [[nodiscard]] std::string validate() const;  ///< empty when valid; else names the field
};

/// One target as rendered in a frame (only targets whose sprite is at least partly in the image).
struct TargetRender {
  int id = 0;
  Box box;                   ///< tight box of the pasted sprite's mask (alpha >= 0.5), unclipped
  bool fully_inside = false; ///< the box lies entirely inside the image
  double depth_m = 0;        ///< camera-frame z of the centre point (x, y, height/2)
  /// Fraction of the sprite's in-image mask pixels hidden by nearer sprites or clutter.
  double occlusion = 0;
};

struct RenderedFrame {
  int frame = 0;
  double time_s = 0;
  ImageBGR image;
  std::vector<Detection> true_boxes;  ///< one per TargetRender, id = target id, confidence 1
  std::vector<TargetRender> targets;  ///< sorted by id
};

class Renderer {
 public:
  /// Loads the sprites (from the cache, else from vtest.avi, writing the cache) and builds the
  /// ground texture. Throws flyloc::InputError when the video is needed and missing (naming the
  /// path and scripts/install-deps.sh), or std::invalid_argument on invalid options.
  explicit Renderer(const RenderOptions& options);
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  /// Renders frame `frame` of `sim` (its true poses and truth). Deterministic for
  /// (options.seed, scenario, frame). Requires the frame to exist in sim.true_telemetry.
  [[nodiscard]] RenderedFrame render(const sim::Scenario& scenario,
                                     const sim::SimulationOutput& sim, int frame) const;

  [[nodiscard]] const SpriteSet& sprites() const;
  [[nodiscard]] const RenderOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes images as `folder/frame_000001.png`, ... (the frame number, 6 digits), creating the
/// folder. Throws flyloc::InputError naming the file when one cannot be written.
void write_frames_png(const std::string& folder, const std::vector<RenderedFrame>& frames);

/// Writes the images as a Motion-JPEG .avi at fps frames per second. All images must have the
/// same size. Throws flyloc::InputError naming the file when it cannot be written.
void write_video(const std::string& path, const std::vector<RenderedFrame>& frames, double fps);

/// A Motion-JPEG .avi written one frame at a time, so that a long flight's frames need not be
/// kept (the size is the first frame's). Throws flyloc::InputError naming the file.
class VideoFileWriter {
 public:
  VideoFileWriter(std::string path, double fps);
  ~VideoFileWriter();
  VideoFileWriter(const VideoFileWriter&) = delete;
  VideoFileWriter& operator=(const VideoFileWriter&) = delete;

  void write(const RenderedFrame& frame);
  /// Finishes the file; throws when no frame was written.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads a PNG (or any image OpenCV reads) as BGR. Throws flyloc::InputError naming the file.
[[nodiscard]] ImageBGR read_image(const std::string& path);

struct VideoInfo {
  int frames = 0;  ///< frames actually decoded (not the container's claim)
  int width = 0;
  int height = 0;
  double fps = 0;
};
/// Decodes a video with cv::VideoCapture and counts its frames. Throws flyloc::InputError naming
/// the file when it cannot be opened.
[[nodiscard]] VideoInfo read_video_info(const std::string& path);

}  // namespace flyloc::render
