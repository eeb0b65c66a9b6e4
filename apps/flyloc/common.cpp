#include "common.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fmt/ranges.h>

#include "flyloc/core/error.hpp"
#include "flyloc/core/rotation.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/scenario_json.hpp"

namespace flyloc::cli {

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = s.find(',', start);
    out.push_back(s.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

namespace {

}  // namespace

std::vector<int> parse_int_list(const std::string& text, const std::string& flag) {
  std::vector<int> out;
  for (const auto& item : split_commas(text)) {
    int v = 0;
    const auto [p, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (ec != std::errc() || p != item.data() + item.size() || item.empty()) {
      throw InputError(flag, 0, "", fmt::format("'{}' is not a comma-separated list of frame numbers", text));
    }
    out.push_back(v);
  }
  return out;
}

std::vector<double> parse_numbers(const std::string& text, std::size_t n, const std::string& flag,
                                  const std::string& what) {
  const auto items = split_commas(text);
  std::vector<double> v(n);
  bool ok = items.size() == n;
  for (std::size_t i = 0; ok && i < n; ++i) {
    const auto [p, ec] = std::from_chars(items[i].data(), items[i].data() + items[i].size(), v[i]);
    ok = ec == std::errc() && p == items[i].data() + items[i].size() && std::isfinite(v[i]);
  }
  if (!ok) throw InputError(flag, 0, "", fmt::format("'{}' is not {}", text, what));
  return v;
}

Geodetic parse_origin(const std::string& text, const std::string& flag) {
  const std::vector<double> v = parse_numbers(text, 3, flag, "lat,lon,alt in degrees and metres");
  if (const auto bad = geodetic_problem({v[0], v[1], v[2]}); !bad.field.empty()) {
    throw InputError(flag, 0, "", fmt::format("'{}': {}", text, bad.message));
  }
  return {v[0], v[1], v[2]};
}

bool given(const CLI::App& command, const std::string& flag) { return command.count(flag) > 0; }

void reject_if_given(const CLI::App& command, const std::string& flag, const std::string& why) {
  if (given(command, flag)) throw InputError(flag, 0, "", why);
}

void check_valid(const std::string& problem, std::initializer_list<FieldFlag> fields, const std::string& source) {
  if (problem.empty()) return;
  const FieldFlag* best = nullptr;
  for (const FieldFlag& f : fields) {
    if (f.flag.empty()) continue;  // a field no flag set this time
    const bool starts = problem.size() > f.field.size() && problem.compare(0, f.field.size(), f.field) == 0 &&
                        problem[f.field.size()] == ' ';
    if (starts && (!best || f.field.size() > best->field.size())) best = &f;
  }
  if (!best) throw InputError(source, 0, "", problem);
  throw InputError(best->flag, 0, "", problem.substr(best->field.size() + 1));
}

void with_field_flags(std::initializer_list<FieldFlag> fields, const std::function<void()>& body) {
  try {
    body();
  } catch (const InputError& e) {
    if (!e.source().empty() || e.line() != 0 || e.field().empty()) throw;
    for (const FieldFlag& f : fields) {
      if (f.field != e.field()) continue;
      const std::string prefix = "'" + f.field + "': ";  // core/error.cpp's layout of such an error
      const std::string what = e.what();
      throw InputError(f.flag, 0, "", what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what);
    }
    throw;
  }
}

void check_output_file(const std::string& flag, const std::string& path) {
  if (const std::string bad = io::output_file_problem(path); !bad.empty()) {
    throw InputError(flag, 0, "", fmt::format("cannot write '{}': {}", path, bad));
  }
}

void check_output_folder(const std::string& flag, const std::string& path) {
  if (const std::string bad = io::output_folder_problem(path); !bad.empty()) {
    throw InputError(flag, 0, "", fmt::format("cannot write the folder '{}': {}", path, bad));
  }
}

void check_output_files(std::initializer_list<std::pair<std::string, std::string>> outputs,
                        std::initializer_list<std::string> new_folders) {
  namespace fs = std::filesystem;
  const auto normal = [](const std::string& p) {
    fs::path n = fs::absolute(p).lexically_normal();
    return n.has_filename() ? n : n.parent_path();  // "run/" -> "run"
  };
  std::vector<std::pair<fs::path, std::string>> seen;  // (normalized path, flag)
  for (const auto& [flag, path] : outputs) {
    if (path.empty()) continue;
    const fs::path key = normal(path);
    const bool in_new_folder = std::any_of(new_folders.begin(), new_folders.end(), [&](const std::string& f) {
      return !f.empty() && !fs::exists(f) && normal(f) == key.parent_path();
    });
    if (!in_new_folder) check_output_file(flag, path);
    for (const auto& [other, other_flag] : seen) {
      if (other == key) throw InputError(flag, 0, "", fmt::format("'{}' is also the file of {}", path, other_flag));
    }
    seen.emplace_back(key, flag);
  }
}

void add_estimate_flags(CLI::App& c, EstimateFlags& f) {
  c.add_option("--method", f.method, fmt::format("{}", fmt::join(method_names(), "|")))->capture_default_str();
  c.add_option("--frames", f.frames, "frames to use, e.g. 1,2,39,40 (default: the method's choice)");
  c.add_option("--at-frame", f.at_frame, "report the state at this frame (default: last frame used)");
  c.add_option("--pixel-sigma", f.pixel_sigma, "pixel noise the covariance assumes, px")->capture_default_str();
  c.add_option("--loss", f.loss, "robust loss of the likelihood methods (mle, static, bearing-angle, ground, "
                                 "auto): none|huber|cauchy; with none, auto refits a fit its residuals reject "
                                 "with cauchy")
      ->capture_default_str();
  c.add_option("--loss-scale", f.loss_scale, "robust loss scale, sigmas")->capture_default_str();
  c.add_option("--max-range-sigma", f.max_range_sigma_ratio,
               "report unobservable when the 1-sigma range error exceeds this fraction of the range")
      ->capture_default_str();
  c.add_option("--agl-m", f.agl_m,
               "the camera's height above the ground below it, m, for every frame (the ground cue; "
               "or an agl_m column in the telemetry)");
  c.add_option("--size-prior-m", f.size_prior_m,
               "MEAN,SIGMA: a prior on the object's height, m, e.g. 1.7,0.1 (default: height unknown)");
  c.add_option("--ground-slope-deg", f.ground_slope_deg,
               "1-sigma slope of the ground between camera and target, deg (default 1.15 = 0.02 rad)");
  c.add_option("--speed-sigma-mps", f.speed_sigma_mps,
               "auto: 1-sigma speed of a motion its model test cannot see, m/s, kept in a static answer's "
               "covariance (default 2.5; 0: none)");
  c.add_option("--velocity-change-sigma-mps", f.velocity_change_sigma_mps,
               "auto: 1-sigma change of the target's velocity over the frames that its constant-velocity model "
               "does not have, m/s, kept in a moving answer's covariance (default 0.5; 0: none)");
  c.add_flag("--no-manoeuvre-windows", f.no_manoeuvre_windows,
             "auto: answer from all the frames even where their residuals reject one motion over them (by "
             "default auto then answers from the longest recent half, quarter, ... that passes, at least 8 "
             "frames)");
}

namespace {

// "1.7,0.1" -> (mean, sigma), both positive and finite.
Vec2 parse_size_prior(const std::string& text) {
  constexpr const char* kWhat = "MEAN,SIGMA: two positive numbers of metres, e.g. 1.7,0.1";
  const std::vector<double> v = parse_numbers(text, 2, "--size-prior-m", kWhat);
  if (!(v[0] > 0 && v[1] > 0)) throw InputError("--size-prior-m", 0, "", fmt::format("'{}' is not {}", text, kWhat));
  return {v[0], v[1]};
}

}  // namespace

LocalizeOptions localize_options(const EstimateFlags& f, const CLI::App& c) {
  LocalizeOptions opt;
  const auto method = parse_method(f.method);
  if (!method) {
    throw InputError("--method", 0, "",
                     fmt::format("unknown method '{}' (one of: {})", f.method, fmt::join(method_names(), ", ")));
  }
  opt.method = *method;
  if (!takes_loss(opt.method)) {
    reject_if_given(c, "--loss", "is the robust loss of the likelihood methods (mle, static, bearing-angle, "
                                 "ground, auto)");
  }
  if (f.loss == "none") reject_if_given(c, "--loss-scale", "scales --loss huber or cauchy");
  if (!takes_cues(opt.method)) {
    const std::string why = fmt::format("is a cue of --method static, bearing-angle, ground and auto; --method {} "
                                        "uses the bearings alone",
                                        f.method);
    for (const char* flag : {"--agl-m", "--size-prior-m", "--ground-slope-deg"}) reject_if_given(c, flag, why);
  }
  if (!f.frames.empty()) opt.estimate.frames = parse_int_list(f.frames, "--frames");
  opt.at_frame = f.at_frame;
  opt.pixel_sigma = f.pixel_sigma;
  opt.estimate.loss_scale = f.loss_scale;
  opt.estimate.max_range_sigma_ratio = f.max_range_sigma_ratio;
  const auto loss = parse_loss(f.loss);
  if (!loss) throw InputError("--loss", 0, "", fmt::format("unknown loss '{}' (none, huber, cauchy)", f.loss));
  opt.estimate.loss = *loss;
  opt.agl_m = f.agl_m;
  if (opt.method != Method::kAuto) {
    reject_if_given(c, "--speed-sigma-mps", "is the undetected motion of auto's static answers; give --method auto");
    reject_if_given(c, "--velocity-change-sigma-mps",
                    "is the undetected velocity change of auto's moving answers; give --method auto");
    reject_if_given(c, "--no-manoeuvre-windows", "is auto's manoeuvre test; give --method auto");
  }
  opt.estimate.manoeuvre_windows = !f.no_manoeuvre_windows;
  if (f.speed_sigma_mps) opt.estimate.speed_sigma_mps = *f.speed_sigma_mps;
  if (f.velocity_change_sigma_mps) opt.estimate.velocity_change_sigma_mps = *f.velocity_change_sigma_mps;
  if (given(c, "--size-prior-m")) opt.estimate.size_prior_m = parse_size_prior(f.size_prior_m);
  if (f.ground_slope_deg) {
    if (!(*f.ground_slope_deg >= 0 && *f.ground_slope_deg < 45)) {
      throw InputError("--ground-slope-deg", 0, "",
                       fmt::format("{} deg: the slope's 1-sigma must be at least 0 and below 45 deg",
                                   *f.ground_slope_deg));
    }
    opt.estimate.ground_slope_sigma_rad = deg2rad(*f.ground_slope_deg);
  }
  check_valid(opt.validate(), {{"pixel_sigma", "--pixel-sigma"}, {"loss_scale", "--loss-scale"},
                               {"max_range_sigma_ratio", "--max-range-sigma"}, {"frames", "--frames"},
                               {"agl_m", "--agl-m"}, {"size_prior_m", "--size-prior-m"},
                               {"ground_slope_sigma_rad", "--ground-slope-deg"},
                               {"speed_sigma_mps", "--speed-sigma-mps"},
                               {"velocity_change_sigma_mps", "--velocity-change-sigma-mps"}});
  return opt;
}

void check_ground_flags(const EstimateFlags& f, const CLI::App& c, const Telemetry& telemetry,
                        const std::string& source) {
  check_ground_flags(f, c, std::any_of(telemetry.samples.begin(), telemetry.samples.end(),
                                       [](const CameraSample& s) { return s.agl_m.has_value(); }),
                     source);
}

void check_ground_flags(const EstimateFlags& f, const CLI::App& c, bool column, const std::string& source) {
  if (column) {
    reject_if_given(c, "--agl-m", fmt::format("the telemetry {} has an agl_m column; give the camera's height "
                                              "above the ground one way, not both",
                                              source));
  }
  if (!column && !f.agl_m) {
    reject_if_given(c, "--ground-slope-deg", "is the ground's slope uncertainty of the ground cue, which needs "
                                             "--agl-m H or an agl_m column in the telemetry");
  }
}

Progress::Progress(std::string label) : label_(std::move(label)), tty_(isatty(STDERR_FILENO) != 0) {}

Progress::~Progress() {
  if (tty_ && last_percent_ >= 0) std::fputs("\n", stderr);
}

void Progress::update(int done, int total) {
  if (!tty_ || total <= 0) return;
  const int percent = 100 * done / total;
  if (percent == last_percent_) return;
  last_percent_ = percent;
  const int width = 30, filled = width * done / total;
  std::fprintf(stderr, "\r%s [%s%s] %3d%% (%d/%d)", label_.c_str(), std::string(filled, '#').c_str(),
               std::string(width - filled, '.').c_str(), percent, done, total);
  std::fflush(stderr);
}

std::string result_table(const LocalizeResult& result) {
  std::string s = fmt::format("{:>4}  {:<12} {:<13} {:>6}  {:>28}  {:>18}  {}\n", "id", "status", "method",
                              "frame", "position m (x, y, z)", "range m, sigma m", "message");
  for (const auto& t : result.targets) {
    const auto& e = t.estimate;
    if (e.ok()) {
      const auto& p = e.state.position;
      // sqrt(trace) of the position covariance: one number for the size of the error ellipsoid.
      const double sr = std::sqrt(e.state.covariance.topLeftCorner<3, 3>().trace());
      s += fmt::format("{:>4}  {:<12} {:<13} {:>6}  {:>8.2f} {:>8.2f} {:>8.2f}  {:>8.2f} +- {:<6.2f}  {}\n", t.id,
                       to_string(e.status), e.method, e.state.frame, p.x(), p.y(), p.z(), e.range_m,
                       sr, e.message);
    } else {
      s += fmt::format("{:>4}  {:<12} {:<13} {:>6}  {:>28}  {:>18}  {}\n", t.id, to_string(e.status),
                       e.method, e.state.frame, "-", "-", e.message);
    }
  }
  return s;
}

sim::Scenario scenario_from(const ScenarioArgs& a) {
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
    check_valid(p.validate(), {{"direction_deg", "--direction-deg"}, {"depth_m", "--depth-m"},
                               {"speed_mps", "--speed-mps"}}, "--preset");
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
  // A bad value of a flag names the flag; one from the preset or file names the field.
  const std::string source = a.scenario.empty() ? "--preset" : a.scenario;
  check_valid(sc.validate(),
              {{"measurement.pixel_sigma", a.pixel_sigma ? "--pixel-sigma" : ""},
               {"measurement.dropout_probability", a.dropout ? "--dropout" : ""}},
              source);
  return sc;
}

void add_scenario_flags(CLI::App& c, ScenarioArgs& a) {
  c.add_option("--preset", a.preset, "named scenario (see docs/simulator.md)")->capture_default_str();
  c.add_option("--scenario", a.scenario, "scenario JSON file instead of a preset");
  c.add_option("--seed", a.seed, "random seed");
  c.add_option("--pixel-sigma", a.pixel_sigma, "detection noise, px");
  c.add_option("--dropout", a.dropout, "probability of a missed detection");
  c.add_option("--direction-deg", a.direction_deg, "paper presets: direction from the flight line");
  c.add_option("--depth-m", a.depth_m, "paper presets: depth when straight ahead (frame 21)");
  c.add_option("--speed-mps", a.speed_mps, "paper presets: target speed");
  c.add_flag("--toward", a.toward, "paper presets: target walks toward the flight line");
  c.add_flag("--brief", a.brief, "paper presets: the AR.Drone's 11.11 m/s profile");
  c.add_option("--origin", a.origin, "geodetic origin lat,lon,alt: telemetry gets lat/lon too");
}

}  // namespace flyloc::cli
