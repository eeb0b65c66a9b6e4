// flyloc demo: the paper's scenario at the measurement level, localized by every applicable
// method, truth beside the estimates; then the same target seen from a constant-speed flight.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <memory>

#include "common.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/estimation/crlb.hpp"
#include "flyloc/estimation/metrics.hpp"
#include "flyloc/io/camera_file.hpp"
#include "flyloc/io/detections.hpp"
#include "flyloc/io/result_json.hpp"
#include "flyloc/io/telemetry.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/truth.hpp"
#include "flyloc/report/topdown.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::cli {
namespace {

struct DemoArgs {
  std::string out = "flyloc-demo";
  std::uint64_t seed = 1;
  double pixel_sigma = 3.0;
};

const TruthRow* truth_at(const sim::SimulationOutput& s, int id, int frame) {
  for (const auto& t : s.truth) {
    if (t.id == id && t.frame == frame) return &t;
  }
  return nullptr;
}

std::string table(const sim::SimulationOutput& sim, const std::vector<Method>& methods,
                  double sigma_px, LocalizeResult* mle_result) {
  std::string s = fmt::format("{:<8} {:<12} {:>5} {:>17} {:>17} {:>9} {:>9} {:>8}  {}\n", "method", "status",
                              "frame", "estimate x, y m", "truth x, y m", "depth err", "pos err", "CRLB",
                              "message");
  for (Method m : methods) {
    LocalizeOptions opt;
    opt.method = m;
    opt.pixel_sigma = sigma_px;
    const LocalizeResult r = localize({sim.camera, sim.telemetry, sim.detections, "simulated"}, opt);
    if (m == Method::kMle && mle_result) *mle_result = r;
    for (const auto& t : r.targets) {
      const auto& e = t.estimate;
      const TruthRow* truth = truth_at(sim, t.id, e.state.frame);
      if (!e.ok() || !truth) {
        s += fmt::format("{:<8} {:<12} {:>5} {:>17} {:>17} {:>9} {:>9} {:>8}  {}\n", e.method,
                         to_string(e.status), e.state.frame, "-", "-", "-", "-", "-", e.message);
        continue;
      }
      const Vec3 c1 = sim.telemetry.samples.front().T_world_cam.t;
      const auto obs = observations_for({sim.camera, sim.telemetry, sim.detections, "simulated"}, t.id, sigma_px);
      std::vector<Observation> used;
      for (const auto& o : obs) {
        if (std::find(e.frames_used.begin(), e.frames_used.end(), o.frame) != e.frames_used.end()) used.push_back(o);
      }
      TargetState ts;
      ts.time_s = truth->time_s;
      ts.position = truth->p_world;
      ts.velocity = truth->v_world;
      const auto bound = crlb(ts, used);
      s += fmt::format("{:<8} {:<12} {:>5} {:>8.2f} {:>8.2f} {:>8.2f} {:>8.2f} {:>8.1f}% {:>7.2f} m {:>6.2f} m  {}\n",
                       e.method, to_string(e.status), e.state.frame, e.state.position.x(),
                       e.state.position.y(), truth->p_world.x(), truth->p_world.y(),
                       100 * paper_depth_error(e.state.position, truth->p_world, c1),
                       horizontal_error(e.state.position, truth->p_world),
                       bound ? std::sqrt((*bound)(0, 0) + (*bound)(1, 1)) : NAN, e.message);
    }
  }
  return s;
}

void run(const DemoArgs& a) {
  sim::Scenario sc = sim::paper_scenario({});
  sc.seed = a.seed;
  sc.measurement.pixel_sigma = a.pixel_sigma;
  const auto sim = sim::simulate(sc);
  std::printf("flyloc demo: the paper's scenario (Yow & Kim 2020) at the measurement level\n");
  std::printf("  drone: 40 images at 200 ms, accelerating sideways from hover (tau 2 s), %.1f m flown\n",
              (sim.telemetry.samples.back().T_world_cam.t - sim.telemetry.samples.front().T_world_cam.t).norm());
  std::printf("  target: pedestrian 10 m ahead at frame 21, walking 1.4 m/s at 45 deg, left and away\n");
  std::printf("  detections: %zu, box-centre noise %.1f px; depth err = the paper's metric; CRLB = "
              "sqrt(trace) of the horizontal position bound for the frames used\n\n",
              sim.detections.size(), a.pixel_sigma);
  LocalizeResult mle;
  std::fputs(table(sim, {Method::kPaper, Method::kLinear, Method::kMle}, a.pixel_sigma, &mle).c_str(), stdout);

  sim::Scenario flat = sc;
  flat.flight.pattern = sim::FlightPattern::kConstant;
  const auto sim_flat = sim::simulate(flat);
  std::printf("\nThe same target seen from a flight at constant speed (%.2f m/s): the depth "
              "ambiguity of the paper's Sec. 3.4\n\n", flat.flight.max_speed_mps);
  std::fputs(table(sim_flat, {Method::kPaper, Method::kMle}, a.pixel_sigma, nullptr).c_str(), stdout);

  if (!a.out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.out, ec);
    if (ec) throw InputError("--out", 0, "", fmt::format("cannot create '{}': {}", a.out, ec.message()));
    const auto p = [&](const char* n) { return (std::filesystem::path(a.out) / n).string(); };
    io::write_camera_file(p("camera.yaml"), sim.camera);
    io::write_telemetry(p("telemetry.csv"), sim.telemetry);
    io::write_detections(p("detections.txt"), sim.detections);
    io::write_truth(p("truth.csv"), sim.truth);
    io::write_result_file(p("result.json"), mle);
    const LocalizeInput in{sim.camera, sim.telemetry, sim.detections, "simulated"};
    std::vector<std::vector<Observation>> obs;
    for (const auto& t : mle.targets) obs.push_back(observations_for(in, t.id, a.pixel_sigma));
    io::write_file_atomic(p("topdown.svg"),
                          report::topdown_svg({sim.telemetry, mle, obs, sim.truth,
                                               "flyloc demo: the paper's scenario, mle"}));
    std::printf("\nwrote %s/: camera.yaml telemetry.csv detections.txt truth.csv result.json (mle) "
                "topdown.svg\n", a.out.c_str());
  }
}

}  // namespace

void add_demo(CLI::App& app) {
  auto a = std::make_shared<DemoArgs>();
  auto* c = app.add_subcommand("demo", "Simulate the paper's scenario, localize it, print truth vs estimates");
  c->add_option("--out", a->out, "folder for the simulated files and the result ('' for none)")
      ->capture_default_str();
  c->add_option("--seed", a->seed, "random seed")->capture_default_str();
  c->add_option("--pixel-sigma", a->pixel_sigma, "detection noise, px")->capture_default_str();
  c->callback([a] { run(*a); });
}

}  // namespace flyloc::cli
