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

void run(const RenderArgs& a, const CLI::App& c) {
  // Every check before any work or any file.
  for (const char* flag : {"--pixel-sigma", "--dropout"}) {
    reject_if_given(c, flag, "is the noise of simulated detections (flyloc simulate); render draws the targets "
                             "themselves, and localize detects them in the frames");
  }
  if (!a.wall_distance_m) {
    for (const char* flag : {"--wall-tile-m", "--wall-seed"}) {
      reject_if_given(c, flag, "shapes the wall of --wall-distance-m");
    }
  }
  if (a.format != "png" && a.format != "jpg") throw InputError("--format", 0, "", "png or jpg");
  check_output_folder("--out", a.out);
  check_output_files({{"--video", a.video}}, {a.out, (std::filesystem::path(a.out) / "frames").string()});
  const sim::Scenario sc = render::ground_targets(scenario_from(a.scenario));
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
  }
  check_valid(ro.validate(), {{"noise_sigma", "--noise"}, {"wall.distance_m", "--wall-distance-m"},
                              {"wall.tile_width_m", "--wall-tile-m"}, {"wall.tile_height_m", "--wall-tile-m"}},
              "render");
  const render::Renderer renderer(ro);
  const sim::SimulationOutput sim = sim::simulate(sc);
  namespace fs = std::filesystem;
  // Frames, video and files appear together or not at all (docs/cli.md, "Outputs").
  io::OutputTransaction files;
  files.create_directories((fs::path(a.out) / "frames").string());

  Progress progress("render");
  // The video is written frame by frame into its staged temporary (a long flight's frames are
  // not kept); commit renames it with the rest.
  std::optional<render::VideoFileWriter> video;
  if (!a.video.empty()) video.emplace(files.stage(a.video), 1.0 / sc.flight.frame_interval_s);
  std::vector<Detection> boxes;
  for (std::size_t i = 0; i < sim.true_telemetry.samples.size(); ++i) {
    auto f = renderer.render(sc, sim, sim.true_telemetry.samples[i].frame);
    boxes.insert(boxes.end(), f.true_boxes.begin(), f.true_boxes.end());
    files.add_written((fs::path(a.out) / "frames" / fmt::format("frame_{:06d}.{}", f.frame, a.format)).string(),
                      [&](const std::string& temp) { io::write_image(temp, f.image); });
    if (video) video->write(f);
    progress.update(static_cast<int>(i + 1), static_cast<int>(sim.true_telemetry.samples.size()));
  }
  if (video) video->close();
  const auto path = [&](const char* name) { return (fs::path(a.out) / name).string(); };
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
  c->callback([a, c] { run(*a, *c); });
}

}  // namespace flyloc::cli
