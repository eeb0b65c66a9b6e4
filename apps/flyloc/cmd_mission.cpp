// flyloc mission --sim | --mavlink URL: the paper's mission loop on the simulated quadrotor or on a
// PX4/ArduPilot autopilot over MAVLink, the camera simulated at the poses the vehicle reports
// (docs/mission.md). Thin: parse, call mission::run_mission, send each cycle's estimate as
// CAMERA_TRACKING_GEO_STATUS (--mavlink), print a per-cycle table, write the files together.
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
#include "flyloc/geodesy/local_frame.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/camera_file.hpp"
#include "flyloc/io/detections.hpp"
#include "flyloc/io/geofence.hpp"
#include "flyloc/io/result_json.hpp"
#include "flyloc/io/telemetry.hpp"
#include "flyloc/io/truth.hpp"
#include "flyloc/mission/mission.hpp"
#include "flyloc/report/mission_report.hpp"
#include "flyloc/mavlink/udp.hpp"
#include "flyloc/vehicle/mavlink_vehicle.hpp"
#include "flyloc/vehicle/sim_vehicle.hpp"

namespace flyloc::cli {
namespace {

struct MissionArgs {
  bool sim = false;
  std::string mavlink;  // endpoint; empty = not given
  std::string autopilot = "px4";
  std::string out = "flyloc-mission";
  std::uint64_t seed = 1;
  bool measurement_level = false;
  int cycles = 3;
  int burst_frames = 40;
  bool no_advisor = false;
  std::string pattern = "accelerate";
  std::string failsafe = "hold";
  double pixel_sigma = 3.0;
  std::string geofence;  // GeoJSON polygon; empty = the circle only
  std::string home;      // --sim: lat,lon,alt of the take-off point (places --geofence)
  std::string wind;      // --sim: steady wind E,N m/s; empty = calm
  double gust_sigma_mps = 0;
};

// The --geofence polygons in the mission's ENU about home, each checked (its rings named as in the
// file), and the take-off point in the allowed region.
std::vector<mission::FencePolygon> fence_about(const std::vector<io::GeofencePolygon>& fence, const Geodetic& home,
                                               const std::string& file) {
  const LocalFrame frame(home);
  const auto ring = [&](const std::vector<Geodetic>& r) {
    std::vector<Vec2> out;
    for (const Geodetic& g : r) out.push_back(frame.to_enu({g.lat_deg, g.lon_deg, home.alt_m}).head<2>());
    return out;
  };
  const std::string at_home = fmt::format(" (home {:.7f}, {:.7f})", home.lat_deg, home.lon_deg);
  std::vector<mission::FencePolygon> out;
  for (const io::GeofencePolygon& g : fence) {
    mission::FencePolygon p{ring(g.outer), {}};
    for (const auto& h : g.holes) p.holes.push_back(ring(h));
    int r = -1;
    if (const std::string bad = mission::fence_polygon_problem(p, &r); !bad.empty()) {
      throw InputError(file, 0, fmt::format("{}[{}]", g.field, r), bad + at_home);
    }
    out.push_back(std::move(p));
  }
  if (!mission::inside_fence(out, Vec2::Zero())) {
    throw InputError(file, 0, fence.size() == 1 ? fence.front().field : "",
                     "must put the take-off point inside the geofence (outside every hole)" + at_home);
  }
  return out;
}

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

// The cycle's estimate for CAMERA_TRACKING_GEO_STATUS, at its reference time: geodetic through the
// tangent frame at home, the covariance blocks as they are (ENU).
vehicle::TrackedTarget tracked_target(const Estimate& e, const LocalFrame& frame, const vehicle::VehicleState& now,
                                      const vehicle::CameraMount& mount) {
  vehicle::TrackedTarget t;
  t.position = frame.to_geodetic(e.state.position);
  t.P_world = e.state.covariance.topLeftCorner<3, 3>();
  t.v_world = e.state.velocity;
  t.P_v_world = e.state.covariance.bottomRightCorner<3, 3>();
  t.distance_m = (e.state.position_at(now.time_s) - vehicle::camera_pose(now, mount).t).norm();
  return t;
}

void run(const MissionArgs& a, const CLI::App& c) {
  const bool mav = given(c, "--mavlink");
  if (a.sim == mav) throw InputError(mav ? "--mavlink" : "--sim", 0, "", "exactly one of --sim and --mavlink URL");
  if (given(c, "--autopilot") && !mav) throw InputError("--autopilot", 0, "", "needs --mavlink");
  vehicle::MavlinkVehicleOptions mo;
  if (mav) {
    const auto parsed = mavlink::parse_endpoint(a.mavlink);
    if (!parsed.ok()) throw InputError("--mavlink", 0, "", parsed.error);
    if (a.autopilot != "px4" && a.autopilot != "ardupilot") throw InputError("--autopilot", 0, "", "must be px4 or ardupilot");
    mo.endpoint = a.mavlink;
    mo.autopilot = a.autopilot == "px4" ? vehicle::AutopilotFlavour::kPx4 : vehicle::AutopilotFlavour::kArduPilot;
  }
  mission::MissionOptions o;
  o.seed = a.seed;
  o.cycles = a.cycles;
  o.burst_frames = a.burst_frames;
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
  check_valid(o.validate(), {{"cycles", "--cycles"}, {"burst_frames", "--burst-frames"}, {"pixel_sigma", "--pixel-sigma"}, {"seed", "--seed"}});
  check_output_folder("--out", a.out);
  std::vector<io::GeofencePolygon> fence;  // read before any connection: a bad file is exit 2 at once
  if (!a.geofence.empty()) fence = io::read_geofence(a.geofence);
  if (mav) reject_if_given(c, "--home", "places the --sim take-off; with --mavlink home is the autopilot's HOME_POSITION");
  if (mav) reject_if_given(c, "--wind", "blows in the --sim world; with --mavlink the wind is the autopilot's");
  if (mav) reject_if_given(c, "--gust-sigma-mps", "blows in the --sim world; with --mavlink the wind is the autopilot's");
  if (a.geofence.empty()) reject_if_given(c, "--home", "places --geofence (the simulated world is metres about take-off)");

  sim::Scenario world = mission::paper_world(a.seed);
  if (a.sim && !fence.empty()) {
    if (a.home.empty()) {
      throw InputError("--geofence", 0, "", "with --sim needs --home LAT,LON,ALT: where the simulated take-off is");
    }
    world.origin = parse_origin(a.home, "--home");
    o.limits.geofence_polygons = fence_about(fence, *world.origin, a.geofence);
  }
  std::unique_ptr<vehicle::Vehicle> owned;
  vehicle::MavlinkVehicle* mavlink_vehicle = nullptr;
  std::optional<LocalFrame> frame;  // --mavlink: the tangent frame at home
  if (mav) {
    mo.failsafe = o.failsafe;
    auto opened = vehicle::MavlinkVehicle::open(mo);
    if (!opened.vehicle) throw std::runtime_error("--mavlink " + a.mavlink + ": " + opened.error);
    std::printf("flyloc mission --mavlink %s: waiting for the autopilot (%s)\n", a.mavlink.c_str(),
                a.autopilot.c_str());
    std::fflush(stdout);
    const auto r = opened.vehicle->connect();
    if (!r.ok()) throw std::runtime_error("--mavlink " + a.mavlink + ": " + r.message);
    const auto home = opened.vehicle->state().home;
    if (home) {
      world.origin = *home;
      frame.emplace(*home);
      std::printf("  connected; home %.7f, %.7f, %.1f m\n", home->lat_deg, home->lon_deg, home->alt_m);
    } else {
      std::printf("  connected; home unknown: no CAMERA_TRACKING_GEO_STATUS will be sent\n");
    }
    if (!fence.empty()) {
      if (!home) {
        throw InputError("--geofence", 0, "", "the autopilot sent no HOME_POSITION: the fence cannot be placed");
      }
      o.limits.geofence_polygons = fence_about(fence, *home, a.geofence);
    }
    mavlink_vehicle = opened.vehicle.get();
    owned = std::move(opened.vehicle);
  } else {
    vehicle::SimVehicleOptions vo;
    vo.initial_yaw_rad = kPi / 2;  // facing the target, north
    vo.link_loss_failsafe = o.failsafe;
    if (!a.wind.empty()) {
      const auto w = parse_numbers(a.wind, 2, "--wind", "E,N in m/s");
      vo.wind.steady_mps = Vec3(w[0], w[1], 0);
    }
    vo.wind.gust_sigma_mps = a.gust_sigma_mps;
    vo.wind.seed = a.seed;
    vo.wind_compensation = true;  // as an autopilot flies: setpoints over the ground, a loiter that holds
    check_valid(vo.validate(), {{"wind.gust_sigma_mps", "--gust-sigma-mps"}, {"wind.steady_mps", "--wind"}});
    owned = std::make_unique<vehicle::SimVehicle>(vo);
  }
  vehicle::Vehicle& vehicle = *owned;

  std::printf("flyloc mission %s: take-off, %d cycles of a %d-frame burst at %.0f ms, localize, reposition; land\n",
              mav ? "--mavlink" : "--sim", o.cycles, o.burst_frames, 1000 * o.frame_interval_s);
  std::printf("  target: a pedestrian 12 m north of home walking 1.4 m/s at 45 deg, left and away; %s; %s\n",
              o.measurement_level ? "measurement level (simulated detections)" : "rendered frames, HOG + tracking",
              o.advisor ? "the advisor picks each manoeuvre" : ("fixed pattern " + a.pattern).c_str());
  g_operator_stop.store(false);
  const auto previous = std::signal(SIGINT, on_sigint);
  mission::MissionRecord r;
  int sent = 0;
  const mission::CycleCallback on_cycle = [&](const mission::CycleRecord& cycle) {
    if (!mavlink_vehicle || !frame || cycle.record.result.targets.empty()) return;
    const Estimate& e = cycle.record.result.targets.front().estimate;
    if (!e.ok()) return;
    if (mavlink_vehicle->send_tracking_status(tracked_target(e, *frame, vehicle.state(), o.mount))) ++sent;
  };
  {
    std::optional<Progress> progress;
    std::string stage;
    r = mission::run_mission(vehicle, o, world, [&](const std::string& now, int done, int total) {
      if (now != stage) progress.emplace(now), stage = now;
      progress->update(done, total);
    }, &g_operator_stop, on_cycle);
  }
  std::signal(SIGINT, previous);
  std::printf("\n");
  std::fputs(table(r).c_str(), stdout);
  std::printf("\noutcome: %s (%s); %.1f s of flight\n", mission::to_string(r.outcome).c_str(), r.message.c_str(),
              r.log.empty() ? 0.0 : r.log.back().time_s);
  if (mav) std::printf("sent %d CAMERA_TRACKING_GEO_STATUS\n", sent);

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
            report::mission_report_html(r, mav ? "flyloc mission (MAVLink)" : "flyloc mission (simulation)",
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
  c->add_flag("--sim", a->sim, "fly the simulated quadrotor with a simulated camera (or --mavlink)");
  c->add_option("--mavlink", a->mavlink,
                "fly a PX4/ArduPilot autopilot at this endpoint (udp://:14540 listen, udpout://host:port), "
                "the camera simulated at its reported poses");
  c->add_option("--autopilot", a->autopilot, "with --mavlink: px4 or ardupilot")->capture_default_str();
  c->add_option("--out", a->out, "output folder")->capture_default_str();
  c->add_option("--seed", a->seed, "random seed (target, pixel noise, rendering)")->capture_default_str();
  c->add_flag("--measurement-level", a->measurement_level,
              "skip the pixels: simulated detections with --pixel-sigma noise at the vehicle's poses");
  c->add_option("--cycles", a->cycles, "localize cycles")->capture_default_str();
  c->add_option("--burst-frames", a->burst_frames, "frames per burst, 200 ms apart (the paper's 40)")
      ->capture_default_str();
  c->add_flag("--no-advisor", a->no_advisor, "fly --pattern every cycle instead of the advisor's choice");
  c->add_option("--pattern", a->pattern, "with --no-advisor: accelerate, sine or constant")->capture_default_str();
  c->add_option("--failsafe", a->failsafe, "on link loss (--mavlink: heartbeat loss) or Ctrl-C: hold or land")->capture_default_str();
  c->add_option("--geofence", a->geofence,
                "a polygon geofence: GeoJSON Polygon or MultiPolygon (holes allowed; or in a Feature or "
                "FeatureCollection: the union), lon/lat WGS84");
  c->add_option("--home", a->home, "with --sim --geofence: the take-off point lat,lon,alt");
  c->add_option("--wind", a->wind, "with --sim: a steady wind E,N, m/s (the simulated autopilot leans into it and holds its position)");
  c->add_option("--gust-sigma-mps", a->gust_sigma_mps, "with --sim: gusts on the wind, 1-sigma per axis, m/s (seeded by --seed)")
      ->capture_default_str();
  c->add_option("--pixel-sigma", a->pixel_sigma, "pixel noise, px (simulated and assumed)")->capture_default_str();
  c->callback([a, c] { run(*a, *c); });
}

}  // namespace flyloc::cli
