#include "flyloc/eval/case_eval.hpp"

#include <fnmatch.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "flyloc/core/check.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/estimation/metrics.hpp"
#include "flyloc/eval/synthetic_control.hpp"
#include "flyloc/io/camera_file.hpp"
#include "flyloc/io/case_truth.hpp"
#include "flyloc/io/detections.hpp"
#include "flyloc/io/telemetry.hpp"
#include "parallel.hpp"
#include "quantile.hpp"

namespace flyloc::eval {

namespace fs = std::filesystem;

double chi_square_quantile(double dof, double p) {
  FLYLOC_CHECK(dof > 0 && std::isfinite(dof) && p > 0 && p < 1, "chi_square_quantile: dof > 0, 0 < p < 1");
  return boost::math::quantile(boost::math::chi_squared_distribution<double>(dof), p);
}

std::string CaseEvalOptions::validate() const {
  if (limit && *limit < 1) return "limit must be at least 1";
  if (threads < 0) return "threads must be >= 0 (0: every core)";
  if (!(moved_threshold_m >= 0) || !std::isfinite(moved_threshold_m)) {
    return "moved_threshold_m must be a finite distance >= 0";
  }
  return localize.validate();
}

namespace {

constexpr const char* kCaseFiles[] = {"camera.yaml", "telemetry.csv", "detections.csv", "truth.json"};
constexpr const char* kResultSchema = "flyloc.eval.cases/1";

bool is_case_folder(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_directory(p, ec)) return false;
  return std::any_of(std::begin(kCaseFiles), std::end(kCaseFiles),
                     [&](const char* f) { return fs::exists(p / f, ec); });
}

using detail::quantile;

double mean(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  double s = 0;
  for (const double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// d^T C^-1 d; +inf when C is not positive definite (a covariance that claims certainty in some
// direction covers nothing off it).
template <int N>
double nees(const Eigen::Matrix<double, N, 1>& d, const Eigen::Matrix<double, N, N>& C) {
  if (!C.allFinite()) return INFINITY;
  const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(C);
  if (llt.info() != Eigen::Success) return INFINITY;
  const double v = d.dot(llt.solve(d));
  return std::isfinite(v) && v >= 0 ? v : INFINITY;
}

CaseLabels labels_of(const io::CaseTruth& t) {
  return {.object_class = t.object_class, .pool = t.pool, .is_static = t.is_static, .manoeuvre = t.manoeuvre,
          .window_frames = t.window_frames, .ego_path_length_m = t.ego_path_length_m};
}

GroupStats stats_of(std::string name, const std::vector<const CaseRow*>& rows) {
  GroupStats g;
  g.name = std::move(name);
  g.cases = static_cast<int>(rows.size());
  std::vector<double> range_err, pos_err, nees3, neesh;
  int cov3 = 0, covh = 0;
  for (const CaseRow* r : rows) {
    switch (r->status) {
      case Status::kOk: ++g.ok; break;
      case Status::kUnobservable: ++g.unobservable; break;
      case Status::kInsufficient: ++g.insufficient; break;
      case Status::kFailed: ++g.failed; break;
    }
    if (!r->ok()) continue;
    range_err.push_back(r->range_error_rel);
    pos_err.push_back(r->position_error_m);
    nees3.push_back(r->nees_3d);
    neesh.push_back(r->nees_h);
    cov3 += r->covered95_3d ? 1 : 0;
    covh += r->covered95_h ? 1 : 0;
  }
  if (g.cases > 0) g.answered = static_cast<double>(g.ok) / g.cases;
  if (g.ok == 0) return g;
  const double n = g.ok;
  g.range_error_rel_median = quantile(range_err, 0.5);
  g.range_error_rel_p90 = quantile(range_err, 0.9);
  g.position_error_median_m = quantile(pos_err, 0.5);
  g.coverage_3d = cov3 / n;
  g.coverage_h = covh / n;
  g.nees_3d_mean = mean(nees3);
  g.nees_3d_low = chi_square_quantile(3 * n, 0.025) / n;
  g.nees_3d_high = chi_square_quantile(3 * n, 0.975) / n;
  g.nees_h_mean = mean(neesh);
  g.nees_h_low = chi_square_quantile(2 * n, 0.025) / n;
  g.nees_h_high = chi_square_quantile(2 * n, 0.975) / n;
  return g;
}

}  // namespace

std::vector<std::string> case_folders(const std::string& dir, const CaseEvalOptions& options) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw InputError(dir, 0, "", "cannot read the folder of cases: it does not exist");
  if (!fs::is_directory(dir, ec)) throw InputError(dir, 0, "", "cannot read the folder of cases: it is not a folder");
  fs::directory_iterator it(dir, ec);
  if (ec) throw InputError(dir, 0, "", "cannot read the folder of cases: " + ec.message());
  std::vector<std::string> names;
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) throw InputError(dir, 0, "", "cannot read the folder of cases: " + ec.message());
    const std::string name = it->path().filename().string();
    if (!options.cases_glob.empty() && fnmatch(options.cases_glob.c_str(), name.c_str(), 0) != 0) continue;
    if (is_case_folder(it->path())) names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  if (options.limit && names.size() > static_cast<std::size_t>(*options.limit)) {
    names.resize(static_cast<std::size_t>(*options.limit));
  }
  return names;
}

std::vector<CaseRow> evaluate_case(const std::string& folder, const LocalizeOptions& options,
                                   const std::optional<SyntheticControlOptions>& control) {
  const fs::path dir(folder);
  const std::string name = dir.filename().empty() ? dir.parent_path().filename().string() : dir.filename().string();
  const std::string camera_path = (dir / "camera.yaml").string(), telemetry_path = (dir / "telemetry.csv").string(),
                    detections_path = (dir / "detections.csv").string(), truth_path = (dir / "truth.json").string();
  const CameraModel camera = io::read_camera_file(camera_path);
  const Telemetry telemetry = io::read_telemetry(telemetry_path);
  const std::vector<Detection> detections = io::read_detections(detections_path);
  const io::CaseTruth truth = io::read_case_truth(truth_path);

  LocalizeOptions o = options;
  if (truth.target_id) {
    o.target = truth.target_id;
    const bool seen = std::any_of(detections.begin(), detections.end(),
                                  [&](const Detection& d) { return d.id == *truth.target_id; });
    if (!seen) {
      throw InputError(truth_path, 0, "target_id",
                       fmt::format("no detection in {} has the id {}", detections_path, *truth.target_id));
    }
  } else {
    std::set<int> ids;
    for (const auto& d : detections) ids.insert(d.id);
    if (ids.size() > 1) {
      throw InputError(truth_path, 0, "target_id",
                       fmt::format("is missing, and {} holds {} target ids: target_id must say which one the "
                                   "truth is for",
                                   detections_path, ids.size()));
    }
  }
  // The synthetic control: the case's data replaced by draws from the estimator's model, scored
  // against the model trajectory; the true camera is the case's telemetry either way.
  std::optional<ControlCase> synthetic;
  if (control && !detections.empty()) {
    const int id = truth.target_id ? *truth.target_id : detections.front().id;
    synthetic = make_control_case(name, camera, telemetry, detections, id, truth, o, control->seed, truth_path);
    if (synthetic->detections.empty()) {
      throw InputError(detections_path, 0, "",
                       fmt::format("the synthetic control has no box in view ({} frames behind the camera or "
                                   "outside the image)",
                                   synthetic->skipped_frames));
    }
  }
  const LocalizeResult result =
      synthetic ? localize({camera, synthetic->telemetry, synthetic->detections, detections_path + " (synthetic)"}, o)
                : localize({camera, telemetry, detections, detections_path}, o);
  // The true centre at a frame, or nullopt.
  const auto truth_at = [&](int frame) -> std::optional<Vec3> {
    if (synthetic) {
      const CameraSample* s = telemetry.find(frame);
      return s ? std::optional<Vec3>(synthetic->trajectory.at(s->time_s)) : std::nullopt;
    }
    const io::CaseTruthFrame* f = truth.find(frame);
    return f ? std::optional<Vec3>(f->position) : std::nullopt;
  };

  std::vector<CaseRow> rows;
  for (const TargetResult& t : result.targets) {
    const Estimate& e = t.estimate;
    CaseRow r;
    r.case_name = name;
    r.target_id = t.id;
    r.labels = labels_of(truth);
    r.status = e.status;
    r.method = e.method;
    r.model = e.model;
    r.message = e.message;
    r.frame = e.state.frame;
    r.detections = t.detections;
    if (synthetic) r.skipped_frames = synthetic->skipped_frames;
    const std::optional<Vec3> tf = truth_at(e.state.frame);
    const CameraSample* cam = telemetry.find(e.state.frame);
    if (tf && cam) r.true_range_m = (*tf - cam->T_world_cam.t).norm();
    if (e.ok()) {
      if (!tf) {
        throw InputError(truth_path, 0, "frames",
                         fmt::format("has no entry for frame {}, the reference frame of the estimate", e.state.frame));
      }
      if (!cam) {
        throw InputError(telemetry_path, 0, "frame",
                         fmt::format("has no row for frame {}, the reference frame of the estimate", e.state.frame));
      }
      const Vec3 d = e.state.position - *tf;
      const Mat3 C = e.state.covariance.topLeftCorner<3, 3>();
      r.range_m = e.range_m;
      r.range_error_rel = std::abs(e.range_m - r.true_range_m) / r.true_range_m;
      r.position_error_m = d.norm();
      r.horizontal_error_m = horizontal_error(e.state.position, *tf);
      r.nees_3d = nees<3>(d, C);
      r.nees_h = nees<2>(d.head<2>(), C.topLeftCorner<2, 2>());
      r.covered95_3d = r.nees_3d <= kChi2Dof3P95;
      r.covered95_h = r.nees_h <= kChi2Dof2P95;
    }
    rows.push_back(std::move(r));
  }
  if (rows.empty()) throw InputError(detections_path, 0, "", "no target to localize");
  return rows;
}

std::vector<GroupStats> group_stats(const std::vector<CaseRow>& rows, double moved_threshold_m) {
  std::vector<GroupStats> groups;
  const auto add = [&](std::string name, auto pick) {
    std::vector<const CaseRow*> sel;
    for (const auto& r : rows) {
      if (pick(r)) sel.push_back(&r);
    }
    if (!sel.empty() || groups.empty()) groups.push_back(stats_of(std::move(name), sel));
  };
  add("all", [](const CaseRow&) { return true; });
  add("static", [](const CaseRow& r) { return r.labels.is_static == true; });
  add("moving", [](const CaseRow& r) { return r.labels.is_static == false; });
  add(fmt::format("static, camera moved >= {:g} m", moved_threshold_m), [&](const CaseRow& r) {
    return r.labels.is_static == true && r.labels.ego_path_length_m && *r.labels.ego_path_length_m >= moved_threshold_m;
  });
  std::set<std::string> pools;
  std::set<int> windows;
  for (const auto& r : rows) {
    if (r.labels.pool) pools.insert(*r.labels.pool);
    if (r.labels.window_frames) windows.insert(*r.labels.window_frames);
  }
  for (const auto& p : pools) add("pool: " + p, [&](const CaseRow& r) { return r.labels.pool == p; });
  for (const int w : windows) {
    add(fmt::format("window: {} frames", w), [&](const CaseRow& r) { return r.labels.window_frames == w; });
  }
  add("manoeuvre: yes", [](const CaseRow& r) { return r.labels.manoeuvre == true; });
  add("manoeuvre: no", [](const CaseRow& r) { return r.labels.manoeuvre == false; });
  // The model choice's misses among the answers: what a wrong motion model costs.
  add("static, answered with a moving model", [](const CaseRow& r) {
    return r.labels.is_static == true && r.ok() && !r.model.empty() && r.model != "static";
  });
  add("moving, answered with the static model",
      [](const CaseRow& r) { return r.labels.is_static == false && r.ok() && r.model == "static"; });
  return groups;
}

CaseEvalResult run_case_eval(const std::string& dir, const CaseEvalOptions& options) {
  if (const std::string problem = options.validate(); !problem.empty()) throw InputError(problem);
  CaseEvalResult res;
  res.dir = dir;
  res.options = options;
  res.options.progress = nullptr;
  res.case_names = case_folders(dir, options);
  if (res.case_names.empty()) {
    throw InputError(dir, 0, "",
                     options.cases_glob.empty()
                         ? "holds no case folders (folders with camera.yaml, telemetry.csv, detections.csv, "
                           "truth.json)"
                         : fmt::format("holds no case folder whose name matches '{}'", options.cases_glob));
  }
  const int total = static_cast<int>(res.case_names.size());
  // Each case into its own slot (rows, or the input error), gathered in case order.
  struct Slot {
    std::vector<CaseRow> rows;
    std::optional<CaseInputError> error;
  };
  std::vector<Slot> slots(res.case_names.size());
  int done = 0;  // under parallel_for's mutex
  detail::parallel_for(
      total, options.threads,
      [&](int i) {
        const std::string& name = res.case_names[static_cast<std::size_t>(i)];
        Slot& slot = slots[static_cast<std::size_t>(i)];
        try {
          slot.rows = evaluate_case((fs::path(dir) / name).string(), options.localize, options.synthetic_control);
        } catch (const InputError& e) {
          slot.error = CaseInputError{name, e.source(), e.field(), e.what()};
        }
      },
      [&] {
        if (options.progress) options.progress(++done, total);
      });
  for (Slot& slot : slots) {
    res.rows.insert(res.rows.end(), std::make_move_iterator(slot.rows.begin()),
                    std::make_move_iterator(slot.rows.end()));
    if (slot.error) res.input_errors.push_back(std::move(*slot.error));
  }
  res.groups = group_stats(res.rows, options.moved_threshold_m);
  return res;
}

// ---- Output ------------------------------------------------------------------------------------

namespace {

std::string pct(double fraction) { return std::isfinite(fraction) ? fmt::format("{:.1f} %", 100 * fraction) : "–"; }
std::string fixed(double v, int digits) {
  if (std::isnan(v)) return "–";
  if (std::isinf(v)) return "inf";
  return fmt::format("{:.{}f}", v, digits);
}
std::string nees_cell(double m, double lo, double hi) {
  if (std::isnan(m)) return "–";
  // A mean far outside its interval reads better as 1.1e+10 than as eleven digits.
  const std::string mean = std::isfinite(m) && std::abs(m) >= 1e4 ? fmt::format("{:.2g}", m) : fixed(m, 2);
  return fmt::format("{} [{}, {}]", mean, fixed(lo, 2), fixed(hi, 2));
}

using Json = nlohmann::ordered_json;

template <class T>
Json opt(const std::optional<T>& v) {
  return v ? Json(*v) : Json(nullptr);
}

Json options_json(const CaseEvalOptions& o) {
  const LocalizeOptions& l = o.localize;
  Json j;
  j["method"] = std::string(to_string(l.method));
  j["pixel_sigma_px"] = l.pixel_sigma;
  j["frames"] = l.estimate.frames;
  j["at_frame"] = opt(l.at_frame);
  j["loss"] = to_string(l.estimate.loss);
  j["loss_scale"] = l.estimate.loss_scale;
  j["max_range_sigma_ratio"] = l.estimate.max_range_sigma_ratio;
  j["agl_m"] = opt(l.agl_m);
  j["size_prior_m"] =
      l.estimate.size_prior_m ? Json::array({l.estimate.size_prior_m->x(), l.estimate.size_prior_m->y()}) : Json(nullptr);
  j["ground_slope_sigma_rad"] = l.estimate.ground_slope_sigma_rad;
  j["speed_sigma_mps"] = l.estimate.speed_sigma_mps;
  j["velocity_change_sigma_mps"] = l.estimate.velocity_change_sigma_mps;
  j["manoeuvre_windows"] = l.estimate.manoeuvre_windows;
  j["cases_glob"] = o.cases_glob;
  j["limit"] = opt(o.limit);
  j["moved_threshold_m"] = o.moved_threshold_m;
  j["synthetic_control"] = o.synthetic_control ? Json({{"seed", o.synthetic_control->seed}}) : Json(nullptr);
  return j;
}

}  // namespace

std::string to_markdown(const CaseEvalResult& r) {
  const LocalizeOptions& l = r.options.localize;
  std::string s = fmt::format("flyloc eval cases {}: {} cases, {} targets; method {}, pixel sigma {:g} px{}; {} input "
                              "error{}\n\n",
                              r.dir, r.case_names.size(), r.rows.size(), to_string(l.method), l.pixel_sigma,
                              l.agl_m ? fmt::format(", camera {:g} m above the ground", *l.agl_m) : "",
                              r.input_errors.size(), r.input_errors.size() == 1 ? "" : "s");
  if (r.options.synthetic_control) {
    int skipped = 0, skipped_cases = 0;
    for (const auto& row : r.rows) {
      skipped += row.skipped_frames;
      skipped_cases += row.skipped_frames > 0 ? 1 : 0;
    }
    s += fmt::format("Synthetic control (seed {}): each case's camera and telemetry poses with telemetry and boxes "
                     "drawn from the estimator's model, scored against the model trajectory, not the truth{}.\n\n",
                     r.options.synthetic_control->seed,
                     skipped > 0 ? fmt::format("; {} frame{} of {} case{} left out (box behind the camera or outside "
                                               "the image)",
                                               skipped, skipped == 1 ? "" : "s", skipped_cases,
                                               skipped_cases == 1 ? "" : "s")
                                 : "");
  }
  s += "| group | cases | ok | unobservable | insufficient | failed | range err median | range err p90 | "
       "pos err median m | 95 % covers 3D | 95 % covers horiz. | mean NEES 3D [95 % interval] | "
       "mean NEES horiz. [95 % interval] |\n";
  s += "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& g : r.groups) {
    s += fmt::format("| {} | {} | {} ({}) | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", g.name, g.cases, g.ok,
                     pct(g.answered), g.unobservable, g.insufficient, g.failed, pct(g.range_error_rel_median),
                     pct(g.range_error_rel_p90), fixed(g.position_error_median_m, 2), pct(g.coverage_3d),
                     pct(g.coverage_h), nees_cell(g.nees_3d_mean, g.nees_3d_low, g.nees_3d_high),
                     nees_cell(g.nees_h_mean, g.nees_h_low, g.nees_h_high));
  }
  s += "\nrange err: |range - true range| / true range at the estimate's reference frame; 95 % covers: the share of "
       "the answers (ok) whose 95 % ellipsoid (3D) or horizontal ellipse contains the truth; NEES interval: where "
       "the mean of that many answers of a consistent estimator lies with 95 % probability.\n";
  if (!r.input_errors.empty()) {
    s += fmt::format("\nInput errors ({}):\n\n", r.input_errors.size());
    for (const auto& e : r.input_errors) s += fmt::format("- {}: {}\n", e.case_name, e.message);
  }
  return s;
}

std::string to_json(const CaseEvalResult& r) {
  Json j;
  j["schema"] = kResultSchema;
  j["dir"] = r.dir;
  j["options"] = options_json(r.options);
  j["chi2_95"] = {{"dof3", kChi2Dof3P95}, {"dof2", kChi2Dof2P95}};
  Json groups = Json::array();
  for (const auto& g : r.groups) {
    groups.push_back({{"name", g.name},
                      {"cases", g.cases},
                      {"ok", g.ok},
                      {"unobservable", g.unobservable},
                      {"insufficient", g.insufficient},
                      {"failed", g.failed},
                      {"answered", g.answered},
                      {"range_error_rel_median", g.range_error_rel_median},
                      {"range_error_rel_p90", g.range_error_rel_p90},
                      {"position_error_median_m", g.position_error_median_m},
                      {"coverage95_3d", g.coverage_3d},
                      {"coverage95_h", g.coverage_h},
                      {"nees_3d", {{"mean", g.nees_3d_mean}, {"low", g.nees_3d_low}, {"high", g.nees_3d_high}}},
                      {"nees_h", {{"mean", g.nees_h_mean}, {"low", g.nees_h_low}, {"high", g.nees_h_high}}}});
  }
  j["groups"] = std::move(groups);
  Json cases = Json::array();
  for (const auto& c : r.rows) {
    const CaseLabels& b = c.labels;
    cases.push_back({{"case", c.case_name},
                     {"id", c.target_id},
                     {"class", opt(b.object_class)},
                     {"pool", opt(b.pool)},
                     {"static", opt(b.is_static)},
                     {"window_frames", opt(b.window_frames)},
                     {"manoeuvre", opt(b.manoeuvre)},
                     {"ego_path_length_m", opt(b.ego_path_length_m)},
                     {"status", std::string(to_string(c.status))},
                     {"method", c.method},
                     {"model", c.model},
                     {"message", c.message},
                     {"frame", c.frame},
                     {"detections", c.detections},
                     {"true_range_m", c.true_range_m},
                     {"range_m", c.range_m},
                     {"range_error_rel", c.range_error_rel},
                     {"position_error_m", c.position_error_m},
                     {"horizontal_error_m", c.horizontal_error_m},
                     {"nees_3d", c.nees_3d},
                     {"nees_h", c.nees_h},
                     {"covered95_3d", c.ok() ? Json(c.covered95_3d) : Json(nullptr)},
                     {"covered95_h", c.ok() ? Json(c.covered95_h) : Json(nullptr)}});
    if (r.options.synthetic_control) cases.back()["skipped_frames"] = c.skipped_frames;
  }
  j["cases"] = std::move(cases);
  Json errors = Json::array();
  for (const auto& e : r.input_errors) {
    errors.push_back({{"case", e.case_name}, {"file", e.source}, {"key", e.field}, {"message", e.message}});
  }
  j["input_errors"] = std::move(errors);
  return j.dump(1) + "\n";
}

}  // namespace flyloc::eval
