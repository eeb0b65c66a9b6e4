// flyloc eval families: docs/cli.md, "eval families"; the families: docs/simulator.md,
// "Evaluation families".
#include "flyloc/eval/family_eval.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <functional>

#include "flyloc/core/check.hpp"
#include "flyloc/core/hash.hpp"
#include "flyloc/core/random.hpp"
#include "flyloc/estimation/crlb.hpp"
#include "flyloc/estimation/estimators.hpp"
#include "flyloc/eval/case_eval.hpp"
#include "flyloc/pipeline/localize.hpp"
#include "flyloc/sim/scenario.hpp"
#include "parallel.hpp"
#include "quantile.hpp"

namespace flyloc::eval {
namespace {

using detail::quantile;

constexpr double kSizePriorMean = 1.7, kSizePriorSigma = 0.1;

// One family: a scenario and the cues the estimators get.
struct Family {
  std::string name, description;
  std::function<sim::Scenario()> scenario;
  bool agl = false;           // every observation carries the camera's height above the ground
  bool size_prior = false;    // size prior N(1.7, 0.1) given, and each trial's height drawn from it
  bool robust_rows = false;   // + mle+cauchy, auto+cauchy, and the rejection counts
  // With agl, the truth is a draw from the ground cue's own model: the ground is a plane through
  // the target's base whose slope is drawn per trial from the estimator's prior, the agl has a
  // common error drawn from its prior, and the box edges have independent noise. Without it the
  // ground is flat and the agl exact, and the estimator is given those priors (slope and agl
  // sigma 0).
  bool ground_draw = false;
};

sim::Scenario preset_or_die(const std::string& name) {
  auto sc = sim::preset(name);
  FLYLOC_CHECK(sc.has_value(), "a simulator preset of the families is missing");
  return *sc;
}

// The descending preset at another pitch and start altitude: the pedestrian is where the optical
// axis meets the plane z = height/2 at frame 21, as in the preset.
sim::Scenario descending(double pitch_deg, double altitude_m) {
  sim::Scenario sc = preset_or_die("descending");
  sc.name = fmt::format("descending-p{:.0f}-a{:.0f}", pitch_deg, altitude_m);
  sc.flight.camera_pitch_deg = -pitch_deg;
  sc.flight.start_position.z() = altitude_m;
  sim::TargetOptions& target = sc.targets.front();
  const double t = sim::frame_time(sc.flight, 21);
  const double z = target.height_m / 2;
  const Pose3 T_world_cam = sim::camera_pose_at(sc.flight, t).T_world_cam;
  const Vec3 axis = T_world_cam.R.col(2);
  target.position = T_world_cam.t + (z - T_world_cam.t.z()) / axis.z() * axis;
  target.position.z() = z;
  target.reference_time_s = t;
  return sc;
}

// The paper's accelerating profile flown straight at the target: a level camera at the
// pedestrian's centre height, the pedestrian walking away along the flight line (0.5 m/s), 27 m
// ahead at the first image. Every bearing is the optical axis: only the
// box's growth under the camera's acceleration fixes the range (math.md sec. 11.12).
sim::Scenario forward_line_of_sight() {
  sim::Scenario sc = preset_or_die("forward-accelerating");
  sc.name = "forward-line-of-sight";
  sim::TargetOptions& target = sc.targets.front();
  sc.flight.start_position = Vec3(0, 0, target.height_m / 2);
  sc.flight.camera_pitch_deg = 0;
  target.position = Vec3(0, 27, target.height_m / 2);
  target.velocity = Vec3(0, 0.5, 0);
  target.reference_time_s = sim::frame_time(sc.flight, sc.flight.first_frame);
  sc.measurement.box_size_sigma = 0.05;
  return sc;
}

const std::vector<Family>& families() {
  static const std::vector<Family> all = [] {
    std::vector<Family> f;
    f.push_back({"constant-speed", "preset constant-speed (2.65 m/s, paper-45 target at camera height), no cue",
                 [] { return preset_or_die("constant-speed"); }});
    f.push_back({"constant-speed-ground",
                 "constant-speed with the target on the ground (centre 0.85 m) and agl = 1.5 m",
                 [] {
                   sim::Scenario sc = preset_or_die("constant-speed");
                   sc.targets.front().position.z() = sc.targets.front().height_m / 2;
                   return sc;
                 },
                 true});
    f.push_back({"constant-speed-size-prior",
                 "constant-speed, size prior N(1.7, 0.1) m and each trial's true height drawn from it",
                 [] { return preset_or_die("constant-speed"); }, false, true});
    f.push_back({"box-noise", "preset paper with box_size_sigma 0.05",
                 [] {
                   sim::Scenario sc = preset_or_die("paper");
                   sc.measurement.box_size_sigma = 0.05;
                   return sc;
                 }});
    f.push_back({"false-detections", "preset false-detections (10 % false boxes)",
                 [] { return preset_or_die("false-detections"); }, false, false, true});
    f.push_back({"turn", "preset curved (paper-45 target turning at -20 deg/s throughout)",
                 [] { return preset_or_die("curved"); }});
    f.push_back({"turn-once",
                 "the paper-45 target walks straight, turns 90 deg clockwise from 3 to 5 s (-45 deg/s), then walks "
                 "straight again",
                 [] {
                   sim::Scenario sc = preset_or_die("curved");
                   sc.name = "turn-once";
                   sim::TargetOptions& target = sc.targets.front();
                   target.turn_rate_deg_s = -45.0;
                   target.turn_start_s = 3.0;
                   target.turn_end_s = 5.0;
                   return sc;
                 }});
    f.push_back({"forward-accelerating", "preset forward-accelerating, no cue",
                 [] { return preset_or_die("forward-accelerating"); }});
    f.push_back({"forward-line-of-sight",
                 "forward-accelerating with a level camera at 0.85 m and a pedestrian walking away on the flight "
                 "line, 27 m ahead at the first image, box-height noise 5 %, no cue",
                 [] { return forward_line_of_sight(); }});
    f.push_back({"descending", "preset descending (pitch 45, from 50 m), no cue",
                 [] { return preset_or_die("descending"); }});
    for (const double pitch : {30.0, 45.0, 60.0}) {
      for (const double alt : {20.0, 50.0, 100.0}) {
        f.push_back({fmt::format("descending-p{:.0f}-a{:.0f}", pitch, alt),
                     fmt::format("descending at pitch {:.0f} from {:.0f} m; agl over a ground of drawn slope, with a drawn error",
                                 pitch, alt),
                     [pitch, alt] { return descending(pitch, alt); }, true, false, false, true});
      }
    }
    return f;
  }();
  return all;
}

const Family* find_family(const std::string& name) {
  for (const auto& f : families()) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

// Seed of a trial from (seed, family name, trial): a family's numbers do not depend on which
// other families run.
std::uint64_t trial_seed(std::uint64_t seed, const std::string& family, int trial) {
  return mix64(mix64(seed) ^ mix64(fnv1a(family)) ^ static_cast<std::uint64_t>(trial));
}

struct MethodSpec {
  std::string name;
  Method method;
  RobustLoss loss = RobustLoss::kNone;
};

std::vector<MethodSpec> methods_for(const Family& f) {
  std::vector<MethodSpec> m{{"paper", Method::kPaper},   {"linear", Method::kLinear},
                            {"mle", Method::kMle},       {"static", Method::kStatic},
                            {"bearing-angle", Method::kBearingAngle}};
  if (f.agl) m.push_back({"ground", Method::kGround});
  m.push_back({"auto", Method::kAuto});
  if (f.robust_rows) {
    m.push_back({"mle+cauchy", Method::kMle, RobustLoss::kCauchy});
    m.push_back({"auto+cauchy", Method::kAuto, RobustLoss::kCauchy});
  }
  return m;
}

bool upright(Method m) {
  return m == Method::kStatic || m == Method::kBearingAngle || m == Method::kGround || m == Method::kAuto;
}

// d^T C^-1 d; +inf when C is not positive definite.
double nees3(const Vec3& d, const Mat3& C) {
  if (!C.allFinite()) return INFINITY;
  const Eigen::LLT<Mat3> llt(C);
  if (llt.info() != Eigen::Success) return INFINITY;
  const double v = d.dot(llt.solve(d));
  return std::isfinite(v) && v >= 0 ? v : INFINITY;
}

// sqrt(trace) of the position block of a CRLB; NaN where the information is singular (crlb and
// upright_crlb return none then).
double crlb_position_m(const std::optional<Mat6>& C) {
  return C ? std::sqrt(C->topLeftCorner<3, 3>().trace()) : NAN;
}

// One method in one trial; the errors are set only for an answer (status ok).
struct MethodTrial {
  Status status = Status::kFailed;
  double crlb_m = NAN;  // crlb_position_m of the method's model; NaN without truth or where singular
  double sq_err = NAN, range_err = NAN, nees = NAN;
  int rejected = 0, false_frames = 0, false_rejected = 0;  // robust rows
};

struct Tally {
  int trials = 0, ok = 0, unobservable = 0, insufficient = 0, failed = 0;
  std::vector<double> sq_err, range_err, nees;
  std::vector<double> trial_sq_err;  // per trial, NaN where not answered: for the paired comparison
  int covered = 0, nees_infinite = 0;
  double crlb_sum = 0;
  int crlb_regular = 0;
  double rejected_sum = 0;
  int false_frames = 0, false_rejected = 0;

  // Trials must be added in trial order: the sums are then the same for any thread count.
  void add(const MethodTrial& k) {
    ++trials;
    trial_sq_err.push_back(NAN);
    if (std::isfinite(k.crlb_m)) {
      crlb_sum += k.crlb_m;
      ++crlb_regular;
    }
    switch (k.status) {
      case Status::kOk: break;
      case Status::kUnobservable: ++unobservable; return;
      case Status::kInsufficient: ++insufficient; return;
      case Status::kFailed: ++failed; return;
    }
    ++ok;
    sq_err.push_back(k.sq_err);
    trial_sq_err.back() = k.sq_err;
    range_err.push_back(k.range_err);
    nees.push_back(k.nees);
    if (std::isinf(k.nees)) ++nees_infinite;
    if (k.nees <= kChi2Dof3P95) ++covered;
    rejected_sum += static_cast<double>(k.rejected);
    false_frames += k.false_frames;
    false_rejected += k.false_rejected;
  }
};

double mean(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  double s = 0;
  for (const double x : v) s += x;
  return s / static_cast<double>(v.size());
}

}  // namespace

std::vector<std::string> family_names() {
  std::vector<std::string> names;
  for (const auto& f : families()) names.push_back(f.name);
  return names;
}

std::string FamilyEvalOptions::validate() const {
  if (trials < 1) return "trials must be at least 1";
  if (threads < 0) return "threads must be >= 0 (0: every core)";
  if (!(pixel_sigma > 0) || !std::isfinite(pixel_sigma)) return "pixel_sigma must be a positive number";
  if (const std::string why = estimate.validate(); !why.empty()) return "estimate." + why;
  for (const auto& name : families) {
    if (!find_family(name)) {
      std::string list;
      for (const auto& n : family_names()) list += (list.empty() ? "" : ", ") + n;
      return fmt::format("families has no family '{}'; the families are: {}", name, list);
    }
  }
  return {};
}

FamilyEvalResult run_family_eval(const FamilyEvalOptions& opt) {
  FLYLOC_CHECK(opt.validate().empty(), "run_family_eval needs valid options (FamilyEvalOptions::validate)");
  FamilyEvalResult result;
  result.options = opt;
  result.options.progress = nullptr;
  if (result.options.families.empty()) result.options.families = family_names();
  const auto& names = result.options.families;
  const int total = opt.trials * static_cast<int>(names.size());
  int done = 0;  // under parallel_for's mutex
  const auto trial_done = [&] {
    if (opt.progress) opt.progress(++done, total);
  };

  for (const auto& name : names) {
    const Family& fam = *find_family(name);
    const std::vector<MethodSpec> methods = methods_for(fam);
    sim::Scenario sc = fam.scenario();
    sc.measurement.pixel_sigma = opt.pixel_sigma;
    sc.measurement.edge_noise = fam.agl;  // the ground cue reads the box bottom
    const int id = sc.targets.front().id;
    EstimateOptions base = opt.estimate;
    if (fam.size_prior) base.size_prior_m = Vec2(kSizePriorMean, kSizePriorSigma);
    // A flat ground and an exact agl: the ground cue is told so, and its bound is that model's.
    if (fam.agl && !fam.ground_draw) {
      base.ground_slope_sigma_rad = 0;
      base.agl_sigma_m = 0;
    }
    std::vector<EstimateOptions> est(methods.size(), base);
    for (std::size_t m = 0; m < methods.size(); ++m) est[m].loss = methods[m].loss;
    std::vector<std::vector<MethodTrial>> trials(static_cast<std::size_t>(opt.trials));
    detail::parallel_for(
        opt.trials, opt.threads,
        [&](int t) {
          std::vector<MethodTrial>& out = trials[static_cast<std::size_t>(t)];
          out.resize(methods.size());
          sim::Scenario trial = sc;
          trial.seed = trial_seed(opt.seed, name, t);
          if (fam.size_prior) {
            SeededRandom rng(mix64(trial.seed ^ 0x5a5a5a5aULL));
            trial.targets.front().height_m = std::max(0.5, kSizePriorMean + kSizePriorSigma * rng.normal());
          }
          // The ground: z = g . (xy - base_xy) through the target's base at its reference time, and
          // the agl's common error (both zero without ground_draw).
          Vec2 g = Vec2::Zero(), base_xy = Vec2::Zero();
          double agl_error = 0;
          if (fam.ground_draw) {
            SeededRandom rng(mix64(trial.seed ^ 0x6a09e667f3bcc909ULL));
            const double ts = std::tan(base.ground_slope_sigma_rad);
            g = Vec2(ts * rng.normal(), ts * rng.normal());
            agl_error = base.agl_sigma_m * rng.normal();
            sim::TargetOptions& target = trial.targets.front();
            base_xy = target.position.head<2>();
            target.velocity.z() = g.dot(target.velocity.head<2>());
          }
          const sim::SimulationOutput sim_out = sim::simulate(trial);
          Telemetry telemetry = sim_out.telemetry;
          if (fam.agl) {
            for (std::size_t i = 0; i < telemetry.samples.size(); ++i) {
              const Vec3 c = sim_out.true_telemetry.samples[i].T_world_cam.t;
              telemetry.samples[i].agl_m = c.z() - g.dot(c.head<2>() - base_xy) + agl_error;
            }
          }
          std::vector<Observation> obs =
              observations_for({sim_out.camera, telemetry, sim_out.detections, "simulated"}, id, opt.pixel_sigma);
          std::sort(obs.begin(), obs.end(),
                    [](const Observation& a, const Observation& b) { return a.frame < b.frame; });
          std::map<int, const TruthRow*> truth;
          for (const auto& r : sim_out.truth) {
            if (r.id == id) truth[r.frame] = &r;
          }
          std::set<int> false_frames;
          for (const auto& [frame, fid] : sim_out.false_detections) {
            if (fid == id) false_frames.insert(frame);
          }

          // The CRLBs of this trial's geometry: at the last observation's time, the truth there.
          std::optional<Mat6> crlb_all, crlb_paper4;
          std::map<Method, std::optional<Mat6>> crlb_upright;
          TargetState truth_last;
          double turn_at_last = 0;  // rad/s
          const bool have_truth = !obs.empty() && truth.count(obs.back().frame);
          if (have_truth) {
            const TruthRow& r = *truth.at(obs.back().frame);
            truth_last.frame = r.frame;
            truth_last.time_s = r.time_s;
            truth_last.position = r.p_world;
            truth_last.velocity = r.v_world;
            crlb_all = crlb(truth_last, obs);
            // A target turning at the last observation: auto's bound is its turning model's.
            const sim::TargetOptions& target = trial.targets.front();
            if (target.motion == sim::TargetMotion::kCurved && r.time_s >= target.turn_start_s.value_or(-INFINITY) &&
                r.time_s <= target.turn_end_s.value_or(INFINITY)) {
              turn_at_last = deg2rad(target.turn_rate_deg_s);
            }
            if (obs.size() >= 4) {
              const std::vector<Observation> four{obs[0], obs[1], obs[obs.size() - 2], obs.back()};
              crlb_paper4 = crlb(truth_last, four);
            }
          }

          for (std::size_t m = 0; m < methods.size(); ++m) {
            const MethodSpec& spec = methods[m];
            MethodTrial& k = out[m];
            if (have_truth) {
              std::optional<Mat6> c;
              if (upright(spec.method)) {
                if (!crlb_upright.count(spec.method)) {
                  crlb_upright[spec.method] =
                      upright_crlb(spec.method, truth_last, trial.targets.front().height_m, obs, base,
                                   spec.method == Method::kAuto ? turn_at_last : 0.0);
                }
                c = crlb_upright.at(spec.method);
              } else {
                c = spec.method == Method::kPaper ? crlb_paper4 : crlb_all;
              }
              k.crlb_m = crlb_position_m(c);
            }
            const Estimate e = estimate(spec.method, obs, est[m]);
            k.status = e.status;
            if (e.status != Status::kOk) continue;
            const auto tr = truth.find(e.state.frame);
            const auto cam = std::find_if(obs.begin(), obs.end(),
                                          [&](const Observation& o) { return o.frame == e.state.frame; });
            if (tr == truth.end() || cam == obs.end()) {  // not expected: the reference is a frame used
              k.status = Status::kFailed;
              continue;
            }
            const Vec3 d = e.state.position - tr->second->p_world;
            k.sq_err = d.squaredNorm();
            const double true_range = (tr->second->p_world - cam->camera_position()).norm();
            const double range = (e.state.position - cam->camera_position()).norm();
            k.range_err = std::abs(range - true_range) / true_range;
            k.nees = nees3(d, e.state.covariance.topLeftCorner<3, 3>());
            if (fam.robust_rows) {
              k.rejected = static_cast<int>(e.rejected_frames.size());
              k.false_frames = static_cast<int>(false_frames.size());
              for (const int f : e.rejected_frames) k.false_rejected += static_cast<int>(false_frames.count(f));
            }
          }
        },
        trial_done);

    std::vector<Tally> tally(methods.size());
    for (const auto& t : trials) {  // in trial order
      for (std::size_t m = 0; m < methods.size(); ++m) tally[m].add(t[m]);
    }

    FamilyRow row;
    row.name = fam.name;
    row.description = fam.description;
    row.agl = fam.agl;
    if (fam.size_prior) {
      row.size_prior_mean_m = kSizePriorMean;
      row.size_prior_sigma_m = kSizePriorSigma;
    }
    const auto auto_at = std::find_if(methods.begin(), methods.end(), [](const MethodSpec& ms) {
      return ms.method == Method::kAuto && ms.loss == RobustLoss::kNone;
    });
    const Tally& auto_tally = tally[static_cast<std::size_t>(auto_at - methods.begin())];
    for (std::size_t m = 0; m < methods.size(); ++m) {
      const Tally& k = tally[m];
      MethodStats s;
      // Against auto on the trials both answered: RMSEs over different trial sets do not compare.
      double own = 0, other = 0;
      for (std::size_t t = 0; t < k.trial_sq_err.size(); ++t) {
        if (std::isnan(k.trial_sq_err[t]) || std::isnan(auto_tally.trial_sq_err[t])) continue;
        own += k.trial_sq_err[t];
        other += auto_tally.trial_sq_err[t];
        ++s.shared_with_auto;
      }
      s.rmse_shared_m = s.shared_with_auto ? std::sqrt(own / s.shared_with_auto) : NAN;
      s.auto_rmse_shared_m = s.shared_with_auto ? std::sqrt(other / s.shared_with_auto) : NAN;
      s.method = methods[m].name;
      s.trials = k.trials;
      s.ok = k.ok;
      s.unobservable = k.unobservable;
      s.insufficient = k.insufficient;
      s.failed = k.failed;
      s.rmse_m = k.ok ? std::sqrt(mean(k.sq_err)) : NAN;
      s.range_err_median = quantile(k.range_err, 0.5);
      s.coverage95 = k.ok ? static_cast<double>(k.covered) / k.ok : NAN;
      s.nees_mean = mean(k.nees);
      s.nees_infinite = k.nees_infinite;
      s.crlb_m = k.crlb_regular ? k.crlb_sum / k.crlb_regular : NAN;
      s.crlb_regular = k.crlb_regular;
      const Method mm = methods[m].method;
      if (fam.robust_rows && (mm == Method::kMle || mm == Method::kAuto)) {
        s.rejections = RejectionStats{.rejected_mean = k.ok ? k.rejected_sum / k.ok : NAN,
                                      .false_frames = k.false_frames,
                                      .false_rejected = k.false_rejected};
      }
      row.methods.push_back(s);
    }
    result.families.push_back(row);
  }
  return result;
}

namespace {

std::string pct(double f) { return std::isfinite(f) ? fmt::format("{:.1f}", 100 * f) : "–"; }
std::string num(double v, int digits = 2) {
  if (std::isinf(v)) return "inf";
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "–";
}

}  // namespace

std::string to_markdown(const FamilyEvalResult& r) {
  const auto& o = r.options;
  std::string s;
  s += fmt::format("## Evaluation families ({} trials, {} px noise, seed {})\n\n", o.trials, o.pixel_sigma, o.seed);
  s += "answered: status ok; unobservable: status unobservable (the rest of the trials failed or had too few "
       "frames). RMSE: 3D position at the reference frame over the answered trials. CRLB: sqrt(trace) of the "
       "position block of the Cramer-Rao bound of the model the method fits (bearing-only constant velocity for "
       "paper (its 4 frames), linear and mle; upright_crlb for static, bearing-angle, ground and auto), mean over "
       "the trials where it is regular, – where it is singular in every trial. Range error: |range − true| / "
       "true, median. Coverage: the 95 % ellipsoid (chi-square 3 dof, 7.8147) covers the truth. NEES: 3D "
       "position, mean (3 when the covariance is honest).\n\n";
  for (const auto& f : r.families) s += fmt::format("- **{}**: {}\n", f.name, f.description);
  s += "\n| family | method | answered % | unobservable % | RMSE m | CRLB m | RMSE/CRLB | median range error % "
       "| coverage % | mean NEES |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& f : r.families) {
    for (const auto& m : f.methods) {
      const double ratio = m.rmse_m / m.crlb_m;
      s += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", f.name, m.method,
                       pct(double(m.ok) / m.trials), pct(double(m.unobservable) / m.trials), num(m.rmse_m),
                       num(m.crlb_m), num(ratio), pct(m.range_err_median), pct(m.coverage95), num(m.nees_mean));
    }
  }
  s += "\n### auto against each method on the same trials\n\nRMSE over the trials both answered (a method "
       "that answers fewer trials leaves out the hard ones, so its RMSE in the table above is not comparable "
       "with auto's). auto / method above 1.05: auto is more than 5 % worse there.\n\n| family | method | trials "
       "both answered | RMSE m | auto's RMSE m | auto / method |\n|---|---|---|---|---|---|\n";
  for (const auto& f : r.families) {
    for (const auto& m : f.methods) {
      if (m.method == "auto" || !m.shared_with_auto) continue;
      s += fmt::format("| {} | {} | {} | {} | {} | {} |\n", f.name, m.method, m.shared_with_auto,
                       num(m.rmse_shared_m), num(m.auto_rmse_shared_m), num(m.auto_rmse_shared_m / m.rmse_shared_m));
    }
  }
  bool any = false;
  for (const auto& f : r.families) {
    for (const auto& m : f.methods) {
      if (!m.rejections) continue;
      if (!any) {
        s += "\n### Rejected frames\n\nMean count of each answer's rejected_frames, and the false boxes (among "
             "the answered trials' observations) that were rejected.\n\n| family | method | rejected frames, mean "
             "| false boxes | false boxes rejected |\n|---|---|---|---|---|\n";
        any = true;
      }
      s += fmt::format("| {} | {} | {} | {} | {} ({}) |\n", f.name, m.method, num(m.rejections->rejected_mean),
                       m.rejections->false_frames, m.rejections->false_rejected,
                       m.rejections->false_frames
                           ? pct(double(m.rejections->false_rejected) / m.rejections->false_frames) + " %"
                           : "–");
    }
  }
  return s;
}

std::string to_json(const FamilyEvalResult& r) {
  using nlohmann::json;
  auto fin = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json j;
  j["schema"] = "flyloc.eval.families/1";
  const auto& o = r.options;
  j["options"] = {{"trials", o.trials}, {"seed", o.seed}, {"pixel_sigma", o.pixel_sigma}, {"families", o.families}};
  j["families"] = json::array();
  for (const auto& f : r.families) {
    json jf{{"name", f.name}, {"description", f.description}, {"agl", f.agl}, {"methods", json::array()}};
    if (f.size_prior_mean_m) jf["size_prior_m"] = {*f.size_prior_mean_m, *f.size_prior_sigma_m};
    for (const auto& m : f.methods) {
      json jm{{"method", m.method},
              {"trials", m.trials},
              {"ok", m.ok},
              {"unobservable", m.unobservable},
              {"insufficient", m.insufficient},
              {"failed", m.failed},
              {"rmse_m", fin(m.rmse_m)},
              {"range_err_median", fin(m.range_err_median)},
              {"coverage95", fin(m.coverage95)},
              {"nees_mean", fin(m.nees_mean)},
              {"nees_infinite", m.nees_infinite},
              {"crlb_m", fin(m.crlb_m)},
              {"crlb_regular", m.crlb_regular},
              {"shared_with_auto", m.shared_with_auto},
              {"rmse_shared_m", fin(m.rmse_shared_m)},
              {"auto_rmse_shared_m", fin(m.auto_rmse_shared_m)}};
      if (m.rejections) {
        jm["rejections"] = {{"rejected_mean", fin(m.rejections->rejected_mean)},
                            {"false_frames", m.rejections->false_frames},
                            {"false_rejected", m.rejections->false_rejected}};
      }
      jf["methods"].push_back(jm);
    }
    j["families"].push_back(jf);
  }
  return j.dump(2) + "\n";
}

}  // namespace flyloc::eval
