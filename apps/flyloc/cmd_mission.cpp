// flyloc mission --sim: the paper's mission loop on the simulated quadrotor, the camera rendered at
// the poses the vehicle reports (docs/mission.md). Thin: parse, call mission::run_mission, print a
// per-cycle table, write the files together (io::OutputTransaction).
#include <CLI/CLI.hpp>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <memory>

#include "common.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/core/rotation.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/camera_file.hpp"
#include "flyloc/io/detections.hpp"
#include "flyloc/io/result_json.hpp"
#include "flyloc/io/telemetry.hpp"
#include "flyloc/io/truth.hpp"
#include "flyloc/mission/mission.hpp"
#include "flyloc/report/mission_report.hpp"
#include "flyloc/vehicle/sim_vehicle.hpp"

namespace flyloc::cli {
namespace {

struct MissionArgs {
  bool sim = false;
  std::string out = "flyloc-mission";
  std::uint64_t seed = 1;
  bool measurement_level = false;
  int cycles = 3;
  bool no_advisor = false;
  std::string pattern = "accelerate";
  std::string failsafe = "hold";
  double pixel_sigma = 3.0;
};

std::atomic<bool> g_operator_stop{false};
extern "C" void on_sigint(int) { g_operator_stop.store(true); }

std::string table(const mission::MissionRecord& r) {
  std::string s = fmt::format("{:>5} {:<16} {:>7} {:<10} {:>23} {:>23} {:>8} {:>8}\n", "cycle", "manoeuvre", "frames",
                              "status", "estimate x, y, z m", "truth x, y, z m", "sd m", "err m");
  for (const auto& c : r.cycles) {
    const bool any = !c.record.result.targets.empty();
    const Estimate* e = any ? &c.record.result.targets.front().estimate : nullptr;
    const bool ok = e && e->ok();
    const auto v3 = [](const Vec3& p) { return fmt::format("{:7.2f} {:7.2f} {:6.2f}", p.x(), p.y(), p.z()); };
    s += fmt::format("{:>5} {:<16} {:>7} {:<10} {:>23} {:>23} {:>8} {:>8}\n", c.index, c.manoeuvre.name(),
                     fmt::format("{}-{}", c.first_frame, c.last_frame),
                     any ? std::string(to_string(e->status)) : "no target", ok ? v3(e->state.position) : "-",
                     c.truth ? v3(c.truth->p_world) : "-",
                     ok ? fmt::format("{:.2f}", std::sqrt(e->state.covariance.topLeftCorner<3, 3>().trace())) : "-",
                     ok && c.truth ? fmt::format("{:.2f}", (e->state.position - c.truth->p_world).norm()) : "-");
  }
  return s;
}

void run(const MissionArgs& a, const CLI::App& c) {
  if (!a.sim) {
    throw InputError("--sim", 0, "", "is required: only the simulated vehicle is implemented (MAVLink: not yet)");
  }
  mission::MissionOptions o;
  o.seed = a.seed;
  o.cycles = a.cycles;
  o.advisor = !a.no_advisor;
  o.measurement_level = a.measurement_level;
  o.pixel_sigma = a.pixel_sigma;
  if (a.pattern == "accelerate") {
    o.pattern = mission::Pattern::kAccelerate;
  } else if (a.pattern == "sine") {
    o.pattern = mission::Pattern::kSine;
  } else if (a.pattern == "constant") {
    o.pattern = mission::Pattern::kConstant;
  } else {
    throw InputError("--pattern", 0, "", "must be accelerate, sine or constant");
  }
  if (given(c, "--pattern") && o.advisor) {
    throw InputError("--pattern", 0, "", "needs --no-advisor (the advisor chooses each cycle's manoeuvre)");
  }
  if (a.failsafe != "hold" && a.failsafe != "land") throw InputError("--failsafe", 0, "", "must be hold or land");
  o.failsafe = a.failsafe == "land" ? vehicle::Failsafe::kLand : vehicle::Failsafe::kHold;
  check_valid(o.validate(), {{"cycles", "--cycles"}, {"pixel_sigma", "--pixel-sigma"}, {"seed", "--seed"}});
  check_output_folder("--out", a.out);

  vehicle::SimVehicleOptions vo;
  vo.initial_yaw_rad = kPi / 2;  // facing the target, north
  vo.link_loss_failsafe = o.failsafe;
  vehicle::SimVehicle vehicle(vo);
  const sim::Scenario world = mission::paper_world(a.seed);

  std::printf("flyloc mission --sim: take-off, %d cycles of a %d-frame burst at %.0f ms, localize, reposition; land\n",
              o.cycles, o.burst_frames, 1000 * o.frame_interval_s);
  std::printf("  target: a pedestrian 12 m north of home walking 1.4 m/s at 45 deg, left and away; %s; %s\n",
              o.measurement_level ? "measurement level (simulated detections)" : "rendered frames, HOG + tracking",
              o.advisor ? "the advisor picks each manoeuvre" : ("fixed pattern " + a.pattern).c_str());
  g_operator_stop.store(false);
  const auto previous = std::signal(SIGINT, on_sigint);
  mission::MissionRecord r;
  {
    std::optional<Progress> progress;
    std::string stage;
    r = mission::run_mission(vehicle, o, world, [&](const std::string& now, int done, int total) {
      if (now != stage) progress.emplace(now), stage = now;
      progress->update(done, total);
    }, &g_operator_stop);
  }
  std::signal(SIGINT, previous);
  std::printf("\n");
  std::fputs(table(r).c_str(), stdout);
  std::printf("\noutcome: %s (%s); %.1f s of flight\n", mission::to_string(r.outcome).c_str(), r.message.c_str(),
              r.log.empty() ? 0.0 : r.log.back().time_s);

  namespace fs = std::filesystem;
  const auto p = [&](const std::string& n) { return (fs::path(a.out) / n).string(); };
  io::OutputTransaction files;
  files.create_directories(a.out);
  files.add(p("result.json"), io::result_to_json(r.result));
  files.add(p("truth.csv"), io::truth_to_csv(r.truth));
  files.add(p("flight_log.csv"), mission::flight_log_csv(r.log));
  files.add(p("telemetry.csv"), io::telemetry_to_csv(r.telemetry));
  files.add(p("detections.txt"), io::detections_to_csv(r.detections));
  files.add(p("camera.yaml"), io::camera_to_yaml(r.camera));
  files.add(p("report.html"),
            report::mission_report_html(r, "flyloc mission (simulation)",
                                        fmt::format("seed {}, {} cycles, {}, {}", a.seed, o.cycles,
                                                    o.measurement_level ? "measurement level" : "rendered frames",
                                                    o.advisor ? "advisor" : "fixed pattern " + a.pattern)));
  files.commit();
  std::printf("wrote %s/: result.json truth.csv flight_log.csv telemetry.csv detections.txt camera.yaml report.html\n",
              a.out.c_str());
}

}  // namespace

void add_mission(CLI::App& app) {
  auto a = std::make_shared<MissionArgs>();
  auto* c = app.add_subcommand("mission", "Fly the paper's mission loop (take-off, bursts, localize, reposition, land)");
  c->add_flag("--sim", a->sim, "fly the simulated quadrotor with a simulated camera (required for now)");
  c->add_option("--out", a->out, "output folder")->capture_default_str();
  c->add_option("--seed", a->seed, "random seed (target, pixel noise, rendering)")->capture_default_str();
  c->add_flag("--measurement-level", a->measurement_level,
              "skip the pixels: simulated detections with --pixel-sigma noise at the vehicle's poses");
  c->add_option("--cycles", a->cycles, "localize cycles")->capture_default_str();
  c->add_flag("--no-advisor", a->no_advisor, "fly --pattern every cycle instead of the advisor's choice");
  c->add_option("--pattern", a->pattern, "with --no-advisor: accelerate, sine or constant")->capture_default_str();
  c->add_option("--failsafe", a->failsafe, "on link loss or Ctrl-C: hold or land")->capture_default_str();
  c->add_option("--pixel-sigma", a->pixel_sigma, "pixel noise, px (simulated and assumed)")->capture_default_str();
  c->callback([a, c] { run(*a, *c); });
}

}  // namespace flyloc::cli
