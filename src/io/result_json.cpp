#include "flyloc/io/result_json.hpp"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "flyloc/core/error.hpp"
#include "flyloc/estimation/estimators.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "json_fields.hpp"
#include "text_file.hpp"

namespace flyloc::io {
namespace {

constexpr std::array kStatuses{Status::kOk, Status::kUnobservable, Status::kInsufficient,
                               Status::kFailed};

template <typename M>
Json rows_of(const M& m) {
  Json rows = Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}

Json target_json(const TargetResult& t) {
  const Estimate& e = t.estimate;
  // A state that is not ok is not a number anyone should use: null, never a confident value.
  const auto if_ok = [&](Json value) { return e.ok() ? std::move(value) : Json(nullptr); };
  const TargetState& s = e.state;
  Json j;
  j["id"] = t.id;
  j["status"] = std::string(to_string(e.status));
  j["message"] = e.message;
  j["method"] = e.method;
  j["frame"] = s.frame;
  j["time_s"] = s.time_s;
  j["position_m"] = if_ok(rows_of(s.position.transpose())[0]);
  j["velocity_mps"] = if_ok(rows_of(s.velocity.transpose())[0]);
  j["position_cov_m2"] = if_ok(rows_of(s.covariance.topLeftCorner<3, 3>()));
  j["range_m"] = if_ok(e.range_m);
  j["frames_used"] = e.frames_used;
  if (e.ok() && t.geodetic) {
    j["lat_deg"] = t.geodetic->lat_deg;
    j["lon_deg"] = t.geodetic->lon_deg;
    j["alt_m"] = t.geodetic->alt_m;
  }
  j["state_cov"] = if_ok(rows_of(s.covariance));
  j["iterations"] = e.iterations;
  j["cost"] = e.cost;
  j["detections"] = t.detections;
  j["model"] = e.model;
  j["cues"] = Json::object();
  for (const CueShare& c : e.cues) j["cues"][c.cue] = c.share;
  j["size_m"] = e.size_m ? Json{{"value", e.size_m->value_m}, {"sigma", e.size_m->sigma_m}} : Json(nullptr);
  if (e.turn_rate) j["turn_rate_deg_s"] = {{"value", e.turn_rate->value_deg_s}, {"sigma", e.turn_rate->sigma_deg_s}};
  j["rejected_frames"] = e.rejected_frames;
  if (e.fit) {
    j["fit"] = {{"chi2", e.fit->chi2},
                {"dof", e.fit->dof},
                {"p_value", e.fit->p_value},
                {"noise_scale", e.fit->noise_scale ? Json(*e.fit->noise_scale) : Json(nullptr)},
                {"loss", e.fit->loss}};
  } else {
    j["fit"] = nullptr;
  }
  j["covariance_first_order"] = e.covariance_first_order;
  return j;
}

// What the run assumed (docs/formats.md, "Result JSON", assumptions); optional fields as null.
Json assumptions_json(const RunAssumptions& a) {
  const auto opt = [](const auto& v) { return v ? Json(*v) : Json(nullptr); };
  Json j;
  j["method"] = a.method;
  j["pixel_sigma_px"] = a.pixel_sigma_px;
  j["loss"] = a.loss;
  j["loss_scale"] = a.loss_scale;
  j["max_range_sigma_ratio"] = a.max_range_sigma_ratio;
  j["frames"] = a.frames;
  j["at_frame"] = opt(a.at_frame);
  j["ground"] = a.ground;
  j["agl_m"] = opt(a.agl_m);
  j["ground_slope_sigma_rad"] = a.ground_slope_sigma_rad;
  j["size_prior_m"] = a.size_prior_m ? Json{{"mean", a.size_prior_m->x()}, {"sigma", a.size_prior_m->y()}}
                                     : Json(nullptr);
  j["speed_sigma_mps"] = opt(a.speed_sigma_mps);
  j["velocity_change_sigma_mps"] = opt(a.velocity_change_sigma_mps);
  j["manoeuvre_windows"] = opt(a.manoeuvre_windows);
  j["pose_sync"] = a.pose_sync;
  j["time_offset_s"] = a.time_offset_s;
  j["wind_mps"] = opt(a.wind_mps);
  j["detector"] = a.detector.empty() ? Json(nullptr) : Json(a.detector);
  j["sources"] = Json::array();
  for (const RunSource& s : a.sources) j["sources"].push_back({{"role", s.role}, {"name", s.name}});
  if (!a.pose_notes.empty()) j["pose_notes"] = a.pose_notes;
  return j;
}

// The result file's fields; errors name the key's path ("targets[1].range_m").
class Reader : public JsonFields {
 public:
  explicit Reader(const std::string& path) : JsonFields(path, 0), path_(path) {}

  [[nodiscard]] TargetResult target(const Json& j, const std::string& where) const {
    if (!j.is_object()) throw InputError(path_, 0, where, "must be an object");
    TargetResult t;
    Estimate& e = t.estimate;
    const auto get = [&](const std::string& key) -> const Json& { return at(j, key, where + "."); };
    const auto f = [&](const std::string& key) { return where + "." + key; };
    t.id = integer(get("id"), f("id"));
    const std::string status = string(get("status"), f("status"));
    const auto it = std::find_if(kStatuses.begin(), kStatuses.end(),
                                 [&](Status s) { return to_string(s) == status; });
    if (it == kStatuses.end()) {
      throw InputError(path_, 0, f("status"),
                       "unknown status '" + status + "' (ok, unobservable, insufficient, failed)");
    }
    e.status = *it;
    e.message = string(get("message"), f("message"));
    e.method = string(get("method"), f("method"));
    e.state.frame = integer(get("frame"), f("frame"));
    e.state.time_s = number(get("time_s"), f("time_s"));
    const Json& frames = get("frames_used");
    if (!frames.is_array()) throw InputError(path_, 0, f("frames_used"), "must be an array");
    for (const Json& frame : frames) e.frames_used.push_back(integer(frame, f("frames_used")));
    if (e.ok()) {
      e.state.position = vec3(get("position_m"), f("position_m"));
      e.state.velocity = vec3(get("velocity_mps"), f("velocity_mps"));
      e.range_m = number(get("range_m"), f("range_m"));
      // state_cov is an extension: without it only the position block is known.
      if (present(j, "state_cov")) {
        e.state.covariance = matrix<6, 6>(j["state_cov"], f("state_cov"));
      } else {
        e.state.covariance.topLeftCorner<3, 3>() =
            matrix<3, 3>(get("position_cov_m2"), f("position_cov_m2"));
      }
    }
    if (present(j, "lat_deg")) {
      t.geodetic = Geodetic{number(get("lat_deg"), f("lat_deg")),
                            number(get("lon_deg"), f("lon_deg")), number(get("alt_m"), f("alt_m"))};
      if (const auto bad = geodetic_problem(*t.geodetic); !bad.field.empty()) {
        throw InputError(path_, 0, f(bad.field), bad.message);
      }
    }
    if (present(j, "iterations")) e.iterations = integer(j["iterations"], f("iterations"));
    if (present(j, "cost")) e.cost = number(j["cost"], f("cost"));
    if (present(j, "detections")) t.detections = integer(j["detections"], f("detections"));
    // The additions of issue 10; a file written before them has none.
    if (present(j, "model")) e.model = string(j["model"], f("model"));
    if (present(j, "cues")) e.cues = cues(j["cues"], f("cues"));
    if (present(j, "size_m")) {
      const Json& v = j["size_m"];
      if (!v.is_object()) throw InputError(path_, 0, f("size_m"), "must be an object or null");
      const std::string w = f("size_m") + ".";
      e.size_m = SizeEstimate{number(at(v, "value", w), w + "value"), number(at(v, "sigma", w), w + "sigma")};
      if (!(e.size_m->value_m > 0)) throw InputError(path_, 0, w + "value", "must be positive");
      if (!(e.size_m->sigma_m >= 0)) throw InputError(path_, 0, w + "sigma", "must not be negative");
    }
    if (present(j, "turn_rate_deg_s")) {
      const Json& v = j["turn_rate_deg_s"];
      if (!v.is_object()) throw InputError(path_, 0, f("turn_rate_deg_s"), "must be an object or null");
      const std::string w = f("turn_rate_deg_s") + ".";
      e.turn_rate = TurnRateEstimate{number(at(v, "value", w), w + "value"), number(at(v, "sigma", w), w + "sigma")};
      if (!(e.turn_rate->sigma_deg_s >= 0)) throw InputError(path_, 0, w + "sigma", "must not be negative");
    }
    if (present(j, "rejected_frames")) {
      const Json& v = j["rejected_frames"];
      if (!v.is_array()) throw InputError(path_, 0, f("rejected_frames"), "must be an array");
      for (const Json& frame : v) e.rejected_frames.push_back(integer(frame, f("rejected_frames")));
    }
    if (present(j, "fit")) e.fit = fit(j["fit"], f("fit"));
    if (present(j, "covariance_first_order")) {
      const Json& v = j["covariance_first_order"];
      if (!v.is_boolean()) throw InputError(path_, 0, f("covariance_first_order"), "must be true or false");
      e.covariance_first_order = v.get<bool>();
    }
    return t;
  }

  // {"bearings": 0.7, "size": 0.3}: each share a number in [0, 1].
  [[nodiscard]] std::vector<CueShare> cues(const Json& v, const std::string& field) const {
    if (!v.is_object()) throw InputError(path_, 0, field, "must be an object of cue: share");
    std::vector<CueShare> out;
    for (const auto& [cue, share] : v.items()) {
      const std::string w = field + "." + cue;
      const double x = number(share, w);
      if (!(x >= 0 && x <= 1)) throw InputError(path_, 0, w, "must be a share in [0, 1]");
      out.push_back({cue, x});
    }
    return out;
  }

  [[nodiscard]] FitTest fit(const Json& v, const std::string& field) const {
    if (!v.is_object()) throw InputError(path_, 0, field, "must be an object or null");
    const std::string w = field + ".";
    FitTest t;
    t.chi2 = number(at(v, "chi2", w), w + "chi2");
    if (!(t.chi2 >= 0)) throw InputError(path_, 0, w + "chi2", "must not be negative");
    t.dof = integer(at(v, "dof", w), w + "dof");
    if (t.dof < 0) throw InputError(path_, 0, w + "dof", "must not be negative");
    t.p_value = number(at(v, "p_value", w), w + "p_value");
    if (!(t.p_value >= 0 && t.p_value <= 1)) throw InputError(path_, 0, w + "p_value", "must be in [0, 1]");
    if (present(v, "noise_scale")) {
      t.noise_scale = number(v["noise_scale"], w + "noise_scale");
      if (!(*t.noise_scale > 0)) throw InputError(path_, 0, w + "noise_scale", "must be positive");
    }
    if (present(v, "loss")) {
      t.loss = string(v["loss"], w + "loss");
      if (!parse_loss(t.loss)) throw InputError(path_, 0, w + "loss", "must be \"none\", \"huber\" or \"cauchy\"");
    }
    return t;
  }

  [[nodiscard]] RunAssumptions assumptions(const Json& v) const {
    const std::string w = "assumptions.";
    if (!v.is_object()) throw InputError(path_, 0, "assumptions", "must be an object or null");
    RunAssumptions a;
    const auto positive = [&](const std::string& key) {
      const double x = number(at(v, key, w), w + key);
      if (!(x > 0 && std::isfinite(x))) throw InputError(path_, 0, w + key, "must be positive");
      return x;
    };
    const auto non_negative = [&](const std::string& key) {
      const double x = number(at(v, key, w), w + key);
      if (!(x >= 0 && std::isfinite(x))) throw InputError(path_, 0, w + key, "must not be negative");
      return x;
    };
    a.method = string(at(v, "method", w), w + "method");
    a.pixel_sigma_px = positive("pixel_sigma_px");
    if (present(v, "loss")) {
      a.loss = string(v["loss"], w + "loss");
      if (!parse_loss(a.loss)) throw InputError(path_, 0, w + "loss", "must be \"none\", \"huber\" or \"cauchy\"");
    }
    if (present(v, "loss_scale")) a.loss_scale = positive("loss_scale");
    if (present(v, "max_range_sigma_ratio")) a.max_range_sigma_ratio = positive("max_range_sigma_ratio");
    if (present(v, "frames")) {
      if (!v["frames"].is_array()) throw InputError(path_, 0, w + "frames", "must be an array");
      for (const Json& f : v["frames"]) a.frames.push_back(integer(f, w + "frames"));
    }
    if (present(v, "at_frame")) a.at_frame = integer(v["at_frame"], w + "at_frame");
    if (present(v, "ground")) {
      a.ground = string(v["ground"], w + "ground");
      if (a.ground != "none" && a.ground != "constant" && a.ground != "telemetry") {
        throw InputError(path_, 0, w + "ground", "must be \"none\", \"constant\" or \"telemetry\"");
      }
    }
    if (present(v, "agl_m")) a.agl_m = positive("agl_m");
    if (present(v, "ground_slope_sigma_rad")) a.ground_slope_sigma_rad = non_negative("ground_slope_sigma_rad");
    if (present(v, "size_prior_m")) {
      const Json& p = v["size_prior_m"];
      const std::string ws = w + "size_prior_m.";
      if (!p.is_object()) throw InputError(path_, 0, w + "size_prior_m", "must be {\"mean\", \"sigma\"} or null");
      const double mean = number(at(p, "mean", ws), ws + "mean"), sigma = number(at(p, "sigma", ws), ws + "sigma");
      if (!(mean > 0 && std::isfinite(mean))) throw InputError(path_, 0, ws + "mean", "must be positive");
      if (!(sigma > 0 && std::isfinite(sigma))) throw InputError(path_, 0, ws + "sigma", "must be positive");
      a.size_prior_m = Vec2(mean, sigma);
    }
    if (present(v, "speed_sigma_mps")) a.speed_sigma_mps = non_negative("speed_sigma_mps");
    if (present(v, "velocity_change_sigma_mps")) a.velocity_change_sigma_mps = non_negative("velocity_change_sigma_mps");
    if (present(v, "manoeuvre_windows")) {
      if (!v["manoeuvre_windows"].is_boolean()) {
        throw InputError(path_, 0, w + "manoeuvre_windows", "must be true, false or null");
      }
      a.manoeuvre_windows = v["manoeuvre_windows"].get<bool>();
    }
    if (present(v, "pose_sync")) {
      a.pose_sync = string(v["pose_sync"], w + "pose_sync");
      if (a.pose_sync != "frame" && a.pose_sync != "time") {
        throw InputError(path_, 0, w + "pose_sync", "must be \"frame\" or \"time\"");
      }
    }
    if (present(v, "time_offset_s")) {
      a.time_offset_s = number(v["time_offset_s"], w + "time_offset_s");
      if (!std::isfinite(a.time_offset_s)) throw InputError(path_, 0, w + "time_offset_s", "must be finite");
    }
    if (present(v, "wind_mps")) a.wind_mps = number(v["wind_mps"], w + "wind_mps");
    if (present(v, "detector")) a.detector = string(v["detector"], w + "detector");
    if (present(v, "sources")) {
      const Json& list = v["sources"];
      if (!list.is_array()) throw InputError(path_, 0, w + "sources", "must be an array");
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string ws = w + "sources[" + std::to_string(i) + "]";
        if (!list[i].is_object()) throw InputError(path_, 0, ws, "must be {\"role\", \"name\"}");
        a.sources.push_back({string(at(list[i], "role", ws + "."), ws + ".role"),
                             string(at(list[i], "name", ws + "."), ws + ".name")});
      }
    }
    if (present(v, "pose_notes")) {
      const Json& list = v["pose_notes"];
      if (!list.is_array()) throw InputError(path_, 0, w + "pose_notes", "must be an array of strings");
      for (std::size_t i = 0; i < list.size(); ++i) {
        a.pose_notes.push_back(string(list[i], w + "pose_notes[" + std::to_string(i) + "]"));
      }
    }
    return a;
  }

  [[nodiscard]] LocalizeResult result(const Json& root) const {
    if (!root.is_object()) throw InputError(path_, 0, "", "must be a JSON object");
    const std::string schema = string(at(root, "schema", ""), "schema");
    if (schema != kResultSchema) {
      throw InputError(path_, 0, "schema",
                       "expected \"" + std::string(kResultSchema) + "\", found \"" + schema + "\"");
    }
    LocalizeResult r;
    if (present(root, "origin")) {
      const Json& o = root["origin"];
      r.origin = Geodetic{number(at(o, "lat_deg", "origin."), "origin.lat_deg"),
                          number(at(o, "lon_deg", "origin."), "origin.lon_deg"),
                          number(at(o, "alt_m", "origin."), "origin.alt_m")};
      if (const auto bad = geodetic_problem(*r.origin); !bad.field.empty()) {
        throw InputError(path_, 0, "origin." + bad.field, bad.message);
      }
    }
    const Json& targets = at(root, "targets", "");
    if (!targets.is_array()) throw InputError(path_, 0, "targets", "must be an array");
    for (std::size_t i = 0; i < targets.size(); ++i) {
      r.targets.push_back(target(targets[i], "targets[" + std::to_string(i) + "]"));
    }
    if (present(root, "assumptions")) r.assumptions = assumptions(root["assumptions"]);
    return r;
  }

 private:
  const std::string& path_;
};

}  // namespace

std::string result_to_json(const LocalizeResult& result) {
  Json j;
  j["schema"] = kResultSchema;
  if (result.origin) {
    j["origin"] = {{"lat_deg", result.origin->lat_deg},
                   {"lon_deg", result.origin->lon_deg},
                   {"alt_m", result.origin->alt_m}};
  }
  j["targets"] = Json::array();
  for (const TargetResult& t : result.targets) j["targets"].push_back(target_json(t));
  if (result.assumptions) j["assumptions"] = assumptions_json(*result.assumptions);
  return j.dump(2) + "\n";
}

void write_result_file(const std::string& path, const LocalizeResult& result) {
  write_file_atomic(path, result_to_json(result));
}

LocalizeResult read_result_file(const std::string& path) { return parse_result(read_text_file(path), path); }

LocalizeResult parse_result(const std::string& text, const std::string& path) {
  Json root;
  try {
    root = Json::parse(text);
  } catch (const Json::parse_error& e) {
    // e.byte counts from 1; the line of the offending character is what a user looks for.
    const auto before = std::string_view(text).substr(0, e.byte > 0 ? e.byte - 1 : 0);
    const int line = 1 + static_cast<int>(std::count(before.begin(), before.end(), '\n'));
    std::string_view what = e.what();  // "[json.exception.parse_error.101] parse error at ..."
    if (const auto p = what.find("] "); p != std::string_view::npos) what.remove_prefix(p + 2);
    throw InputError(path, line, "", "not valid JSON: " + std::string(what));
  } catch (const Json::exception& e) {
    // out_of_range.406, a number beyond a double ("1e999"): no byte offset, but the number is
    // quoted in the message, and its first occurrence gives the line.
    std::string_view what = e.what();
    if (const auto p = what.find("] "); p != std::string_view::npos) what.remove_prefix(p + 2);
    int line = 0;
    const auto q = what.find('\''), r = what.rfind('\'');
    if (q != std::string_view::npos && r > q) {
      if (const auto at = text.find(what.substr(q + 1, r - q - 1)); at != std::string::npos) {
        const auto before = std::string_view(text).substr(0, at);
        line = 1 + static_cast<int>(std::count(before.begin(), before.end(), '\n'));
      }
    }
    throw InputError(path, line, "", "not valid JSON: " + std::string(what));
  }
  return Reader(path).result(root);
}

}  // namespace flyloc::io
