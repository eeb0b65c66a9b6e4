// flyloc render: a rendered flight -> frames + camera + telemetry + truth + true boxes.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <optional>

#include "common.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/camera_file.hpp"
#include "flyloc/io/detections.hpp"
#include "flyloc/io/frames.hpp"
#include "flyloc/io/scenario_json.hpp"
#include "flyloc/io/telemetry.hpp"
#include "flyloc/io/truth.hpp"
#include "flyloc/render/annotate.hpp"
#include "flyloc/render/renderer.hpp"

namespace flyloc::cli {
namespace {

struct RenderArgs {
  ScenarioArgs scenario;
  std::string out, video, format = "png";
  bool no_clutter = false, quiet = false;
  double noise = 3.0;
  std::optional<double> wall_distance_m;  // a tiled wall for baseline calibration
  double wall_tile_m = 0.4;
  std::uint64_t wall_seed = 1;
};

void run(const RenderArgs& a) {
  const sim::Scenario sc = render::ground_targets(scenario_from(a.scenario));
  if (a.format != "png" && a.format != "jpg") throw InputError("--format", 0, "", "png or jpg");
  render::RenderOptions ro;
  ro.seed = sc.seed;
  ro.clutter = !a.no_clutter;
  ro.noise_sigma = a.noise;
  if (a.wall_distance_m) {
    ro.wall.enabled = true;
    ro.wall.distance_m = *a.wall_distance_m;
    ro.wall.tile_width_m = a.wall_tile_m;
    ro.wall.tile_height_m = a.wall_tile_m / 2;
    ro.wall.pattern_seed = a.wall_seed;
    if (const auto bad = ro.wall.validate(); !bad.empty()) {
      const bool tile = bad.rfind("distance_m", 0) != 0;
      throw InputError(tile ? "--wall-tile-m" : "--wall-distance-m", 0, "", bad);
    }
  }
  if (const auto bad = ro.validate(); !bad.empty()) throw InputError("--noise", 0, "", bad);
  const render::Renderer renderer(ro);
  const sim::SimulationOutput sim = sim::simulate(sc);
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(a.out) / "frames", ec);
  if (ec) throw InputError("--out", 0, "", fmt::format("cannot create '{}': {}", a.out, ec.message()));

  Progress progress("render");
  std::vector<render::RenderedFrame> frames;
  std::vector<Detection> boxes;
  for (std::size_t i = 0; i < sim.true_telemetry.samples.size(); ++i) {
    auto f = renderer.render(sc, sim, sim.true_telemetry.samples[i].frame);
    boxes.insert(boxes.end(), f.true_boxes.begin(), f.true_boxes.end());
    io::write_image((fs::path(a.out) / "frames" / fmt::format("frame_{:06d}.{}", f.frame, a.format)).string(),
                    f.image);
    if (!a.video.empty()) frames.push_back(std::move(f));
    progress.update(static_cast<int>(i + 1), static_cast<int>(sim.true_telemetry.samples.size()));
  }
  if (!a.video.empty()) render::write_video(a.video, frames, 1.0 / sc.flight.frame_interval_s);
  const auto path = [&](const char* name) { return (fs::path(a.out) / name).string(); };
  io::OutputTransaction files;
  files.add(path("camera.yaml"), io::camera_to_yaml(sim.camera));
  files.add(path("telemetry.csv"), io::telemetry_to_csv(sim.telemetry));
  files.add(path("truth.csv"), io::truth_to_csv(sim.truth));
  files.add(path("true_boxes.txt"), io::detections_to_csv(boxes));
  files.add(path("scenario.json"), io::scenario_to_json(sc));
  files.commit();
  if (!a.quiet) {
    std::printf("rendered '%s': %zu frames %dx%d -> %s/frames/, camera.yaml telemetry.csv truth.csv "
                "true_boxes.txt scenario.json%s\n",
                sc.name.c_str(), sim.true_telemetry.samples.size(), sim.camera.width(), sim.camera.height(),
                a.out.c_str(), a.video.empty() ? "" : (" and " + a.video).c_str());
  }
}

}  // namespace

void add_render(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  auto* c = app.add_subcommand("render", "Render a simulated flight: frames, camera, telemetry, truth, true boxes");
  add_scenario_flags(*c, a->scenario);
  c->add_option("--out", a->out, "output folder (frames in OUT/frames/)")->required();
  c->add_option("--video", a->video, "also write the frames as a Motion-JPEG .avi");
  c->add_option("--format", a->format, "frame files: png (lossless) or jpg")->capture_default_str();
  c->add_option("--noise", a->noise, "sensor noise, grey levels")->capture_default_str();
  c->add_flag("--no-clutter", a->no_clutter, "no poles and trees");
  c->add_option("--wall-distance-m", a->wall_distance_m,
                "draw a tiled wall this far ahead of the first camera position, parallel to the flight "
                "(baseline calibration); it hides what is behind it");
  c->add_option("--wall-tile-m", a->wall_tile_m, "the wall's tile period along it, m (rows half as high)")
      ->capture_default_str();
  c->add_option("--wall-seed", a->wall_seed, "the wall pattern's seed (the same wall for every run)")
      ->capture_default_str();
  c->add_flag("--quiet", a->quiet, "print nothing");
  c->callback([a] { run(*a); });
}

}  // namespace flyloc::cli
