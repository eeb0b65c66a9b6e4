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
  ScenarioArgs scenario;
  std::string out;
  bool quiet = false;
};

void run(const SimulateArgs& a) {
  // Every input check happens before anything is written.
  const sim::Scenario sc = scenario_from(a.scenario);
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
  add_scenario_flags(*c, a->scenario);
  c->add_option("--out", a->out, "output folder")->required();
  c->add_flag("--quiet", a->quiet, "print nothing");
  c->callback([a] { run(*a); });
}

}  // namespace flyloc::cli
