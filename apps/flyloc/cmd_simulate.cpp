// flyloc simulate: a measurement-level flight -> the fixed input files plus truth.csv.
#include <CLI/CLI.hpp>
#include <cmath>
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
#include "flyloc/pipeline/telemetry_sync.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::cli {
namespace {

struct SimulateArgs {
  ScenarioArgs scenario;
  std::string out;
  bool quiet = false;
  // Telemetry at its own rates (docs/formats.md, "Telemetry streams").
  std::optional<double> gps_hz, attitude_hz;
  double clock_offset_s = 0;  // camera clock minus telemetry clock, in frames.csv
};

constexpr double kMaxStreamSamples = 1e7;

// Times k / hz, k = 0, 1, ..., up to the first one at or after t_end (so the stream spans every
// frame), on the telemetry clock (the simulator's).
std::vector<double> stream_times(double hz, double t_end, const char* flag) {
  if (!(hz > 0 && std::isfinite(hz))) throw InputError(flag, 0, "", "must be a positive rate, Hz");
  if (t_end * hz > kMaxStreamSamples) {
    throw InputError(flag, 0, "", fmt::format("{} Hz over {} s is more than {} samples", hz, t_end,
                                              kMaxStreamSamples));
  }
  auto k = static_cast<long>(std::ceil(t_end * hz));
  while (static_cast<double>(k) / hz < t_end) ++k;
  std::vector<double> times;
  for (long i = 0; i <= k; ++i) times.push_back(static_cast<double>(i) / hz);
  return times;
}

// The true flight sampled at each stream's own rate (sim::camera_pose_at, wind included).
TelemetryStreams sample_streams(const sim::Scenario& sc, const sim::SimulationOutput& out,
                                const SimulateArgs& a) {
  if (sc.measurement.position_noise_m > 0 || sc.measurement.attitude_noise_deg > 0) {
    throw InputError("--gps-hz", 0, "",
                     "the streams sample the true flight; the scenario's pose noise "
                     "(measurement.position_noise_m, attitude_noise_deg) is not simulated for them");
  }
  const double t_end = out.true_telemetry.samples.back().time_s;
  TelemetryStreams s;
  s.origin = sc.origin;
  for (const double t : stream_times(*a.gps_hz, t_end, "--gps-hz")) {
    s.positions.push_back({t, sim::camera_pose_at(sc.flight, t).T_world_cam.t, 0});
  }
  for (const double t : stream_times(*a.attitude_hz, t_end, "--attitude-hz")) {
    s.attitudes.push_back({t, Quat(sim::camera_pose_at(sc.flight, t).T_world_cam.R), 0});
  }
  return s;
}

void run(const SimulateArgs& a, const CLI::App& cmd) {
  // Every input check happens before anything is written.
  check_output_folder("--out", a.out);
  const sim::Scenario sc = scenario_from(a.scenario);
  const bool streams = a.gps_hz || a.attitude_hz;
  if (streams && !(a.gps_hz && a.attitude_hz)) {
    throw InputError(a.gps_hz ? "--attitude-hz" : "--gps-hz", 0, "", "--gps-hz and --attitude-hz go together");
  }
  if (!std::isfinite(a.clock_offset_s)) throw InputError("--clock-offset-s", 0, "", "must be finite");
  if (!streams) reject_if_given(cmd, "--clock-offset-s", "applies to frames.csv: give --gps-hz and --attitude-hz");
  const sim::SimulationOutput out = sim::simulate(sc);
  std::optional<TelemetryStreams> st;
  if (streams) st = sample_streams(sc, out, a);
  // All the files (and the folder, if it is new) appear together or not at all.
  const auto path = [&](const char* name) { return (std::filesystem::path(a.out) / name).string(); };
  io::OutputTransaction files;
  files.create_directories(a.out);
  files.add(path("camera.yaml"), io::camera_to_yaml(out.camera));
  files.add(path("telemetry.csv"), io::telemetry_to_csv(out.telemetry));
  files.add(path("baselines.csv"), io::baselines_to_csv(out.telemetry));
  files.add(path("detections.txt"), io::detections_to_csv(out.detections));
  files.add(path("truth.csv"), io::truth_to_csv(out.truth));
  // Only when the scenario makes false boxes: other runs write the same files as before.
  const bool false_boxes = sc.measurement.false_detection_probability > 0;
  if (false_boxes) {
    files.add(path("false_detections.csv"), io::false_detections_to_csv(out.false_detections));
  }
  files.add(path("scenario.json"), io::scenario_to_json(sc));
  if (st) {
    std::vector<FrameTime> frames;
    for (const CameraSample& c : out.true_telemetry.samples) {
      frames.push_back({c.frame, c.time_s + a.clock_offset_s, 0});
    }
    files.add(path("gps.csv"), io::position_stream_to_csv(*st));
    files.add(path("attitude.csv"), io::attitude_stream_to_csv(*st));
    files.add(path("frames.csv"), io::frame_times_to_csv(frames));
  }
  files.commit();
  if (!a.quiet) {
    std::printf("simulated '%s': %zu frames, %zu targets, %zu detections -> %s/\n", sc.name.c_str(),
                out.telemetry.samples.size(), sc.targets.size(), out.detections.size(), a.out.c_str());
    std::printf("files: camera.yaml telemetry.csv baselines.csv detections.txt truth.csv scenario.json"
                "%s%s\n",
                false_boxes ? " false_detections.csv" : "",
                streams ? " gps.csv attitude.csv frames.csv" : "");
  }
}

}  // namespace

void add_simulate(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  auto* c = app.add_subcommand("simulate", "Simulate a flight and write the input files and truth");
  add_scenario_flags(*c, a->scenario);
  c->add_option("--out", a->out, "output folder")->required();
  c->add_option("--gps-hz", a->gps_hz, "also write gps.csv: the camera positions at this rate, Hz");
  c->add_option("--attitude-hz", a->attitude_hz, "also write attitude.csv: the orientations at this rate, Hz");
  c->add_option("--clock-offset-s", a->clock_offset_s,
                "camera clock minus telemetry clock in frames.csv, s (localize --time-offset-s)");
  c->add_flag("--quiet", a->quiet, "print nothing");
  c->callback([a, c] { run(*a, *c); });
}

}  // namespace flyloc::cli
