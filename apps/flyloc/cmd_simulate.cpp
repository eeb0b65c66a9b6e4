// flyloc simulate: a measurement-level flight -> the fixed input files plus truth.csv.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <memory>

#include "common.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/camera_file.hpp"
#include "flyloc/io/detections.hpp"
#include "flyloc/io/scenario_json.hpp"
#include "flyloc/io/telemetry.hpp"
#include "flyloc/io/truth.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::cli {
namespace {

struct SimulateArgs {
  std::string preset = "paper", scenario, out, origin;
  std::optional<std::uint64_t> seed;
  std::optional<double> pixel_sigma, dropout, direction_deg, depth_m, speed_mps;
  bool toward = false, brief = false, quiet = false;
};

sim::Scenario build(const SimulateArgs& a) {
  sim::Scenario sc;
  const bool paper_params = a.direction_deg || a.depth_m || a.speed_mps || a.toward || a.brief;
  if (!a.scenario.empty()) {
    if (paper_params) {
      throw InputError("--scenario", 0, "", "the paper-geometry flags apply to --preset paper only");
    }
    sc = io::read_scenario_file(a.scenario);
  } else if (paper_params) {
    if (a.preset.rfind("paper", 0) != 0) {
      throw InputError("--preset", 0, "", "--direction-deg, --depth-m, --speed-mps, --toward and "
                                          "--brief apply to the paper presets only");
    }
    sim::PaperPreset p;
    if (const auto base = sim::preset(a.preset); !base) {
      throw InputError("--preset", 0, "", fmt::format("unknown preset '{}'", a.preset));
    }
    if (a.preset.size() > 6) p.direction_deg = std::stod(a.preset.substr(6));
    if (a.direction_deg) p.direction_deg = *a.direction_deg;
    if (a.depth_m) p.depth_m = *a.depth_m;
    if (a.speed_mps) p.speed_mps = *a.speed_mps;
    p.toward = a.toward;
    p.brief_profile = a.brief;
    sc = sim::paper_scenario(p);
  } else {
    const auto base = sim::preset(a.preset);
    if (!base) {
      throw InputError("--preset", 0, "",
                       fmt::format("unknown preset '{}' (one of: {})", a.preset,
                                   fmt::join(sim::preset_names(), ", ")));
    }
    sc = *base;
  }
  if (a.seed) sc.seed = *a.seed;
  if (a.pixel_sigma) sc.measurement.pixel_sigma = *a.pixel_sigma;
  if (a.dropout) sc.measurement.dropout_probability = *a.dropout;
  if (!a.origin.empty()) sc.origin = parse_origin(a.origin, "--origin");
  if (const auto bad = sc.validate(); !bad.empty()) throw InputError("scenario", 0, "", bad);
  return sc;
}

void run(const SimulateArgs& a) {
  const sim::Scenario sc = build(a);  // every input check happens before anything is written
  const sim::SimulationOutput out = sim::simulate(sc);
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) throw InputError("--out", 0, "", fmt::format("cannot create '{}': {}", a.out, ec.message()));
  // All six files appear together or not at all.
  const auto path = [&](const char* name) { return (std::filesystem::path(a.out) / name).string(); };
  io::OutputTransaction files;
  files.add(path("camera.yaml"), io::camera_to_yaml(out.camera));
  files.add(path("telemetry.csv"), io::telemetry_to_csv(out.telemetry));
  files.add(path("baselines.csv"), io::baselines_to_csv(out.telemetry));
  files.add(path("detections.txt"), io::detections_to_csv(out.detections));
  files.add(path("truth.csv"), io::truth_to_csv(out.truth));
  files.add(path("scenario.json"), io::scenario_to_json(sc));
  files.commit();
  if (!a.quiet) {
    std::printf("simulated '%s': %zu frames, %zu targets, %zu detections -> %s/\n", sc.name.c_str(),
                out.telemetry.samples.size(), sc.targets.size(), out.detections.size(), a.out.c_str());
    std::printf("files: camera.yaml telemetry.csv baselines.csv detections.txt truth.csv scenario.json\n");
  }
}

}  // namespace

void add_simulate(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  auto* c = app.add_subcommand("simulate", "Simulate a flight and write the input files and truth");
  c->add_option("--preset", a->preset, "named scenario (see docs/simulator.md)")->capture_default_str();
  c->add_option("--scenario", a->scenario, "scenario JSON file instead of a preset");
  c->add_option("--out", a->out, "output folder")->required();
  c->add_option("--seed", a->seed, "random seed");
  c->add_option("--pixel-sigma", a->pixel_sigma, "detection noise, px");
  c->add_option("--dropout", a->dropout, "probability of a missed detection");
  c->add_option("--direction-deg", a->direction_deg, "paper presets: direction from the flight line");
  c->add_option("--depth-m", a->depth_m, "paper presets: depth when straight ahead (frame 21)");
  c->add_option("--speed-mps", a->speed_mps, "paper presets: target speed");
  c->add_flag("--toward", a->toward, "paper presets: target walks toward the flight line");
  c->add_flag("--brief", a->brief, "paper presets: the AR.Drone's 11.11 m/s profile");
  c->add_option("--origin", a->origin, "geodetic origin lat,lon,alt: telemetry gets lat/lon too");
  c->add_flag("--quiet", a->quiet, "print nothing");
  c->callback([a] { run(*a); });
}

}  // namespace flyloc::cli
