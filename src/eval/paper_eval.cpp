#include "flyloc/eval/paper_eval.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <nlohmann/json.hpp>

#include "flyloc/core/hash.hpp"
#include "flyloc/core/random.hpp"
#include "flyloc/core/rotation.hpp"
#include "flyloc/estimation/crlb.hpp"
#include "flyloc/estimation/estimators.hpp"
#include "flyloc/estimation/metrics.hpp"
#include "flyloc/pipeline/localize.hpp"
#include "flyloc/pipeline/wind.hpp"
#include "flyloc/sim/scenario.hpp"
#include "parallel.hpp"
#include "quantile.hpp"

namespace flyloc::eval {

std::string PaperEvalOptions::validate() const {
  const auto finite_at_least = [](double x, double low) { return std::isfinite(x) && x >= low; };
  if (trials < 1) return "trials must be at least 1";
  if (threads < 0) return "threads must be >= 0 (0: every core)";
  if (!(pixel_sigma > 0) || !std::isfinite(pixel_sigma)) return "pixel_sigma must be a positive number";
  if (!(depth_m > 0) || !std::isfinite(depth_m)) return "depth_m must be a positive number";
  if (!finite_at_least(speed_mps, 0)) return "speed_mps must be a number >= 0";
  if (!std::isfinite(wind_mps)) return "wind_mps must be finite";
  if (!finite_at_least(gust_sigma_mps, 0)) return "gust_sigma_mps must be a number >= 0";
  return {};
}

namespace {

// NaN metrics (undefined for this truth) stay out of the medians.
void push_finite(std::vector<double>& v, double x) {
  if (std::isfinite(x)) v.push_back(x);
}

using detail::quantile;

// Published medians of Tables 2, 4 and 5 (Yow & Kim 2020; docs/math.md §9); 30 and 90 deg are lost.
std::optional<Published> published_for(double direction_deg) {
  const std::map<int, Published> table{{0, {0.016, 0.750}}, {45, {0.213, 3.708}},
                                       {60, {0.019, 0.405}}};
  const auto it = table.find(static_cast<int>(std::lround(direction_deg)));
  if (it == table.end() || std::abs(direction_deg - it->first) > 1e-9) return std::nullopt;
  return it->second;
}

// Well-spread per-trial seeds from (seed, case and trial).
std::uint64_t mix(std::uint64_t a, std::uint64_t b) { return mix64(a ^ mix64(b)); }

struct Sample {
  std::vector<Observation> obs;
  std::vector<Observation> obs_roll_ignored;  // the same detections, telemetry without the roll
  TruthRow truth_at_last;  // truth at the last frame the target was seen
  Vec3 c1;                 // camera at the first image
};

// Observations of the scenario's first target; their covariance assumes `sigma_px`.
Sample sample(const sim::Scenario& sc, double sigma_px) {
  const sim::SimulationOutput out = sim::simulate(sc);
  Sample s;
  const LocalizeInput in{out.camera, out.telemetry, out.detections, "simulated"};
  s.obs = observations_for(in, sc.targets.front().id, sigma_px);
  // What a user who ignores the airframe's bank would feed in (paper: level camera assumed).
  Telemetry level = out.telemetry;
  for (auto& c : level.samples) {
    const auto ypr = ypr_from_R_world_cam(c.T_world_cam.R);
    c.T_world_cam.R = R_world_cam_from_ypr(ypr.yaw_rad, ypr.pitch_rad, 0.0);
  }
  s.obs_roll_ignored =
      observations_for({out.camera, level, out.detections, "simulated"}, sc.targets.front().id, sigma_px);
  s.c1 = out.telemetry.samples.front().T_world_cam.t;
  if (!s.obs.empty()) {
    for (const auto& t : out.truth) {
      if (t.frame == s.obs.back().frame && t.id == sc.targets.front().id) s.truth_at_last = t;
    }
  }
  return s;
}

// One method's answer in one trial (the metrics NaN where it gave none).
struct Outcome {
  bool returned = false;
  bool flagged = false;  // 1-sigma range uncertainty above the range
  double depth = NAN;    // paper_depth_error
  double pos = NAN;      // horizontal_error
};

// One moving-target trial: paper, linear, mle; mle with the roll ignored; the three wind rows.
struct MovingTrial {
  std::array<Outcome, 3> methods;
  Outcome roll_ignored;
  std::array<Outcome, 3> wind;
};

struct Tally {
  std::vector<double> depth, pos;
  int trials = 0, returned = 0, flagged = 0;
  void add(const Outcome& o) {
    ++trials;
    if (!o.returned) return;
    ++returned;
    if (o.flagged) ++flagged;
    push_finite(depth, o.depth);
    pos.push_back(o.pos);
  }
  ErrorStats stats(const std::string& name) const {
    ErrorStats e;
    e.method = name;
    e.trials = trials;
    e.returned = returned;
    e.flagged = flagged;
    e.depth_err_median = quantile(depth, 0.5);
    e.depth_err_p90 = quantile(depth, 0.9);
    e.pos_err_median = quantile(pos, 0.5);
    e.pos_err_p90 = quantile(pos, 0.9);
    return e;
  }
};

// sqrt(trace) of the horizontal position CRLB at the noise-free geometry of `sc`: all frames
// in view, or (paper4) the paper's first two and last two of them.
double horizontal_crlb(sim::Scenario sc, double sigma_px, bool paper4) {
  sc.measurement.pixel_sigma = 0.0;
  const Sample s = sample(sc, sigma_px);
  if (s.obs.size() < 4) return std::nan("");
  std::vector<Observation> sub = s.obs;
  if (paper4) sub = {s.obs[0], s.obs[1], s.obs[s.obs.size() - 2], s.obs.back()};
  TargetState truth;
  truth.time_s = s.truth_at_last.time_s;
  truth.position = s.truth_at_last.p_world;
  truth.velocity = s.truth_at_last.v_world;
  const auto c = crlb(truth, sub);
  return c ? std::sqrt((*c)(0, 0) + (*c)(1, 1)) : std::nan("");
}

// The same target under wind: detections from the windy flight; camera positions as a user
// would have them: still-air calibrated baselines (the calm flight's positions), those corrected
// by the known steady component (the paper's multiplier), or GPS (the true positions). Attitude
// comes from the IMU in all three, so the rows differ by the positions alone.
struct WindSample {
  std::vector<Observation> uncorrected, corrected, gps;
  TruthRow truth_at_last;
};

WindSample wind_sample(const sim::Scenario& calm, double wind_mps, double gust_sigma_mps,
                       double sigma_px) {
  sim::Scenario sc = calm;
  const Vec3 along = sim::flight_direction(calm.flight);
  sc.flight.wind.steady_mps = wind_mps * along;
  sc.flight.wind.gust_sigma_mps = gust_sigma_mps;
  sc.flight.wind.seed = sc.seed;
  const sim::SimulationOutput out = sim::simulate(sc);
  const int id = sc.targets.front().id;
  Telemetry baselines = out.telemetry;
  const auto still = sim::simulate_flight(calm.flight);
  for (std::size_t i = 0; i < baselines.samples.size(); ++i) {
    baselines.samples[i].T_world_cam.t = still[i].T_world_cam.t;
  }
  WindSample w;
  w.uncorrected = observations_for({out.camera, baselines, out.detections, "simulated"}, id, sigma_px);
  w.corrected = observations_for(
      {out.camera, correct_baselines_for_wind(baselines, wind_mps, along), out.detections, "simulated"},
      id, sigma_px);
  w.gps = observations_for({out.camera, out.telemetry, out.detections, "simulated"}, id, sigma_px);
  if (!w.gps.empty()) {
    for (const auto& t : out.truth) {
      if (t.frame == w.gps.back().frame && t.id == id) w.truth_at_last = t;
    }
  }
  return w;
}

}  // namespace

PaperEvalResult run_paper_eval(const PaperEvalOptions& opt) {
  PaperEvalResult result;
  result.options = opt;
  result.options.progress = nullptr;
  const int total = opt.trials * static_cast<int>(opt.directions_deg.size() + opt.stationary_depths_m.size());
  int done = 0;  // under parallel_for's mutex
  const auto trial_done = [&] {
    if (opt.progress) opt.progress(++done, total);
  };
  const std::vector<Method> methods{Method::kPaper, Method::kLinear, Method::kMle};
  EstimateOptions raw;
  raw.max_range_sigma_ratio = 1e12;  // evaluate the estimators themselves; the gate is counted

  for (std::size_t di = 0; di < opt.directions_deg.size(); ++di) {
    sim::PaperPreset preset;
    preset.direction_deg = opt.directions_deg[di];
    preset.depth_m = opt.depth_m;
    preset.speed_mps = opt.speed_mps;
    preset.brief_profile = opt.brief_profile;
    sim::Scenario sc = sim::paper_scenario(preset);
    sc.measurement.pixel_sigma = opt.pixel_sigma;

    DirectionRow row;
    row.direction_deg = preset.direction_deg;
    row.published = published_for(preset.direction_deg);
    std::vector<MovingTrial> trials(static_cast<std::size_t>(opt.trials));
    detail::parallel_for(
        opt.trials, opt.threads,
        [&](int t) {
          sim::Scenario trial = sc;
          trial.seed = mix(opt.seed, di * 100000 + static_cast<std::uint64_t>(t));
          MovingTrial& out = trials[static_cast<std::size_t>(t)];
          const Sample s = sample(trial, opt.pixel_sigma);
          {
            const Estimate e = estimate(Method::kMle, s.obs_roll_ignored, raw);
            if (e.ok()) {
              out.roll_ignored = {.returned = true, .flagged = false,
                                  .depth = paper_depth_error(e.state.position, s.truth_at_last.p_world, s.c1),
                                  .pos = horizontal_error(e.state.position, s.truth_at_last.p_world)};
            }
          }
          {
            const WindSample w = wind_sample(trial, opt.wind_mps, opt.gust_sigma_mps, opt.pixel_sigma);
            const std::vector<Observation>* cases[3] = {&w.uncorrected, &w.corrected, &w.gps};
            for (std::size_t k = 0; k < 3; ++k) {
              const Estimate e = estimate(Method::kMle, *cases[k], raw);
              if (!e.ok()) continue;
              const Vec3 c1 = cases[k]->front().camera_position();
              out.wind[k] = {.returned = true, .flagged = false,
                             .depth = paper_depth_error(e.state.position, w.truth_at_last.p_world, c1),
                             .pos = horizontal_error(e.state.position, w.truth_at_last.p_world)};
            }
          }
          for (std::size_t m = 0; m < methods.size(); ++m) {
            const Estimate e = estimate(methods[m], s.obs, raw);
            if (!e.ok()) continue;
            out.methods[m] = {.returned = true,
                              .flagged = range_sigma(e.state, s.obs.back().camera_position()) > e.range_m,
                              .depth = paper_depth_error(e.state.position, s.truth_at_last.p_world, s.c1),
                              .pos = horizontal_error(e.state.position, s.truth_at_last.p_world)};
          }
        },
        trial_done);
    std::vector<Tally> tally(methods.size());
    Tally roll_ignored;
    std::vector<Tally> wind(3);
    for (const MovingTrial& t : trials) {  // in trial order
      for (std::size_t m = 0; m < methods.size(); ++m) tally[m].add(t.methods[m]);
      roll_ignored.add(t.roll_ignored);
      for (std::size_t k = 0; k < 3; ++k) wind[k].add(t.wind[k]);
    }
    for (std::size_t m = 0; m < methods.size(); ++m) {
      row.methods.push_back(tally[m].stats(std::string(to_string(methods[m]))));
    }
    row.mle_roll_ignored = roll_ignored.stats("mle, roll ignored");
    row.wind = {wind[0].stats("mle, wind, baselines uncorrected"),
                wind[1].stats("mle, wind, baselines corrected (wind_mps)"),
                wind[2].stats("mle, wind, GPS telemetry")};
    row.crlb_all_m = horizontal_crlb(sc, opt.pixel_sigma, false);
    row.crlb_paper_m = horizontal_crlb(sc, opt.pixel_sigma, true);
    result.directions.push_back(row);
  }

  // Stationary (Tables 7-8): classical stereo 1 m, the marker method's 15 m two-image baseline,
  // and ours over the 40-image flight.
  const std::map<double, std::array<double, 6>> published{
      {2.75, {2.45, 0.110, 2.41, 0.124, 2.35, 0.145}},
      {5.50, {7.18, 0.314, 4.93, 0.104, 6.01, 0.093}},
      {7.25, {8.79, 0.212, 7.84, 0.081, 7.51, 0.036}},
      {9.00, {10.01, 0.112, 9.35, 0.039, 8.96, 0.004}}};
  for (std::size_t zi = 0; zi < opt.stationary_depths_m.size(); ++zi) {
    const double Z = opt.stationary_depths_m[zi];
    StationaryRow row;
    row.depth_m = Z;
    const CameraModel cam = CameraModel::paper(1280, 720, 516.49);
    sim::Scenario flight = sim::stationary_scenario(Z);
    flight.measurement.pixel_sigma = opt.pixel_sigma;
    const Vec3 target = flight.targets.front().position;
    // Per trial the measured depth Z' of each cell, or none where the method gave no answer.
    std::vector<std::array<std::optional<double>, 4>> trials(static_cast<std::size_t>(opt.trials));
    detail::parallel_for(
        opt.trials, opt.threads,
        [&](int t) {
          auto& out = trials[static_cast<std::size_t>(t)];
          // The two-image pixel noise: the trial's own stream (seed, depth, trial).
          SeededRandom rng(mix(mix(opt.seed, 900000 + zi), static_cast<std::uint64_t>(t)));
          // Two-image baselines, centred on the target (the marker's cameras must see it: the
          // field of view is not enforced for these two).
          for (std::size_t k = 0; k < 2; ++k) {
            const double B = k == 0 ? 1.0 : 15.0;
            std::vector<Observation> two;
            for (int j = 0; j < 2; ++j) {
              Pose3 T;
              T.R = R_world_cam_from_ypr(0, 0, 0);  // looking north, level
              T.t = target + Vec3(B / 2 - j * B, -Z, 0);
              const auto px = cam.project(T.inverse() * target);
              const double nx = rng.normal();
              const double ny = rng.normal();
              const Vec2 m = *px + opt.pixel_sigma * Vec2(nx, ny);
              two.push_back(*make_observation(cam, T, j + 1, j * 1.0, m, opt.pixel_sigma));
            }
            const Estimate e = estimate(Method::kStereo, two, raw);
            if (e.ok()) out[k] = e.state.position.y() - two.front().camera_position().y();
          }
          sim::Scenario trial = flight;
          trial.seed = mix(opt.seed, 800000 + zi * 10000 + static_cast<std::uint64_t>(t));
          const Sample s = sample(trial, opt.pixel_sigma);
          for (std::size_t k = 0; k < 2; ++k) {
            const Estimate e = estimate(k == 0 ? Method::kStereo : Method::kMle, s.obs, raw);
            if (e.ok()) out[2 + k] = e.state.position.y() - s.c1.y();
          }
        },
        trial_done);
    std::vector<std::vector<double>> depth(4), err(4);
    for (const auto& t : trials) {  // in trial order
      for (std::size_t k = 0; k < 4; ++k) {
        if (!t[k]) continue;
        depth[k].push_back(*t[k]);
        err[k].push_back(std::abs(*t[k] - Z) / Z);
      }
    }
    const char* names[4] = {"classical stereo, 1 m", "marker method, 15 m", "ours: stereo over the flight",
                            "ours: mle over the flight"};
    const auto pub = published.find(Z);
    for (int k = 0; k < 4; ++k) {
      StationaryCell c;
      c.method = names[k];
      c.depth_median_m = quantile(depth[k], 0.5);
      c.error_median = quantile(err[k], 0.5);
      c.returned = static_cast<int>(depth[k].size());
      if (pub != published.end() && k < 3) {
        c.published_depth_m = pub->second[2 * k];
        c.published_error = pub->second[2 * k + 1];
      }
      row.cells.push_back(c);
    }
    result.stationary.push_back(row);
  }
  return result;
}

}  // namespace flyloc::eval

namespace flyloc::eval {
namespace {

std::string pct(double f) { return std::isfinite(f) ? fmt::format("{:.1f}", 100 * f) : "-"; }
std::string num(double v, int digits = 2) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "-";
}

}  // namespace

std::string to_markdown(const PaperEvalResult& r) {
  const auto& o = r.options;
  std::string s;
  s += fmt::format(
      "## Moving target ({} trials, {} px noise, {:.1f} m ahead at frame 21, {:.1f} m/s, {} "
      "profile, seed {})\n\n",
      o.trials, o.pixel_sigma, o.depth_m, o.speed_mps, o.brief_profile ? "brief" : "paper", o.seed);
  s += "Depth error: the paper's metric (relative error of the distance from the first camera "
       "position, %). Position error: horizontal, m. CRLB: sqrt(trace) of the horizontal "
       "position bound for the frames the method uses. ok: trials with a number; wide: of "
       "those, 1-sigma range uncertainty above the range (flyloc reports these as unobservable "
       "by default).\n\n";
  s += "| direction | method | ok % | wide % | depth err median % | depth err p90 % | pos err "
       "median m | pos err p90 m | CRLB m | paper's published (median of 3): depth % / pos m |\n";
  s += "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& d : r.directions) {
    for (const auto& m : d.methods) {
      const double bound = m.method == "paper" ? d.crlb_paper_m : d.crlb_all_m;
      std::string pub = "-";
      if (d.published && m.method == "paper") {
        pub = fmt::format("{} / {}", pct(d.published->depth_err_median),
                          num(d.published->pos_err_median));
      }
      s += fmt::format("| {:.0f}° | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", d.direction_deg,
                       m.method, pct(double(m.returned) / m.trials),
                       pct(m.returned ? double(m.flagged) / m.returned : 0.0),
                       pct(m.depth_err_median), pct(m.depth_err_p90), num(m.pos_err_median),
                       num(m.pos_err_p90), num(bound), pub);
    }
  }
  s += "\n## Camera roll: used vs ignored\n\nThe airframe banks while it accelerates (7.7 deg for "
       "the paper profile) and the camera with it. mle with the telemetry's roll, and with the roll "
       "set to zero (a level camera assumed):\n\n";
  s += "| direction | pos err median m, roll used | p90 | pos err median m, roll ignored | p90 |\n"
       "|---|---|---|---|---|\n";
  for (const auto& d : r.directions) {
    const auto& used = d.methods.back();
    const auto& ign = d.mle_roll_ignored;
    s += fmt::format("| {:.0f}° | {} | {} | {} | {} |\n", d.direction_deg, num(used.pos_err_median),
                     num(used.pos_err_p90), num(ign.pos_err_median), num(ign.pos_err_p90));
  }
  s += fmt::format(
      "\n## Wind: {:.1f} m/s tail wind along the flight line, gusts {:.2f} m/s (1 sigma, 2 s)\n\n"
      "Paper sec. 7.2: the wind carries the drone, so still-air calibrated baselines are wrong by "
      "the drift. mle with the baselines as calibrated, corrected by the known steady wind "
      "(`wind_mps`, the paper's multiplier; gusts stay uncorrected), and with GPS positions:\n\n",
      o.wind_mps, o.gust_sigma_mps);
  s += "| direction | uncorrected: pos err median m | p90 | corrected: pos err median m | p90 | "
       "GPS: pos err median m | p90 |\n|---|---|---|---|---|---|---|\n";
  for (const auto& d : r.directions) {
    if (d.wind.size() != 3) continue;
    s += fmt::format("| {:.0f}° | {} | {} | {} | {} | {} | {} |\n", d.direction_deg,
                     num(d.wind[0].pos_err_median), num(d.wind[0].pos_err_p90),
                     num(d.wind[1].pos_err_median), num(d.wind[1].pos_err_p90),
                     num(d.wind[2].pos_err_median), num(d.wind[2].pos_err_p90));
  }
  s += fmt::format("\n## Stationary target (Tables 7-8; {} trials, {} px noise)\n\n", o.trials,
                   o.pixel_sigma);
  s += "| depth Z m | method | measured Z' m (median) | error % (median) | paper's Z' m | paper's "
       "error % |\n|---|---|---|---|---|---|\n";
  for (const auto& row : r.stationary) {
    for (const auto& c : row.cells) {
      s += fmt::format("| {:.2f} | {} | {} | {} | {} | {} |\n", row.depth_m, c.method,
                       c.returned ? num(c.depth_median_m) : "-",
                       c.returned ? pct(c.error_median) : "-",
                       c.published_depth_m ? num(*c.published_depth_m) : "-",
                       c.published_error ? pct(*c.published_error) : "-");
    }
  }
  return s;
}

std::string to_json(const PaperEvalResult& r) {
  using nlohmann::json;
  auto fin = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json j;
  j["schema"] = "flyloc.eval.paper/1";
  const auto& o = r.options;
  j["options"] = {{"trials", o.trials},         {"seed", o.seed},
                  {"pixel_sigma", o.pixel_sigma}, {"depth_m", o.depth_m},
                  {"speed_mps", o.speed_mps},   {"profile", o.brief_profile ? "brief" : "paper"},
                  {"wind_mps", o.wind_mps},     {"gust_sigma_mps", o.gust_sigma_mps}};
  j["directions"] = json::array();
  for (const auto& d : r.directions) {
    json jd{{"direction_deg", d.direction_deg},
            {"crlb_all_m", fin(d.crlb_all_m)},
            {"crlb_paper_m", fin(d.crlb_paper_m)},
            {"methods", json::array()}};
    for (const auto& m : d.methods) {
      jd["methods"].push_back({{"method", m.method},
                               {"trials", m.trials},
                               {"returned", m.returned},
                               {"wide", m.flagged},
                               {"depth_err_median", fin(m.depth_err_median)},
                               {"depth_err_p90", fin(m.depth_err_p90)},
                               {"pos_err_median_m", fin(m.pos_err_median)},
                               {"pos_err_p90_m", fin(m.pos_err_p90)}});
    }
    jd["mle_roll_ignored"] = {{"returned", d.mle_roll_ignored.returned},
                              {"pos_err_median_m", fin(d.mle_roll_ignored.pos_err_median)},
                              {"pos_err_p90_m", fin(d.mle_roll_ignored.pos_err_p90)}};
    jd["wind"] = json::array();
    for (const auto& w : d.wind) {
      jd["wind"].push_back({{"method", w.method},
                            {"returned", w.returned},
                            {"pos_err_median_m", fin(w.pos_err_median)},
                            {"pos_err_p90_m", fin(w.pos_err_p90)}});
    }
    if (d.published) {
      jd["published"] = {{"depth_err_median", d.published->depth_err_median},
                         {"pos_err_median_m", d.published->pos_err_median}};
    }
    j["directions"].push_back(jd);
  }
  j["stationary"] = json::array();
  for (const auto& row : r.stationary) {
    json jr{{"depth_m", row.depth_m}, {"methods", json::array()}};
    for (const auto& c : row.cells) {
      json jc{{"method", c.method},
              {"returned", c.returned},
              {"depth_median_m", fin(c.depth_median_m)},
              {"error_median", fin(c.error_median)}};
      if (c.published_depth_m) jc["published_depth_m"] = *c.published_depth_m;
      if (c.published_error) jc["published_error"] = *c.published_error;
      jr["methods"].push_back(jc);
    }
    j["stationary"].push_back(jr);
  }
  return j.dump(2) + "\n";
}

}  // namespace flyloc::eval
