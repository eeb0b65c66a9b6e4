#include "flyloc/io/scenario_json.hpp"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <nlohmann/json.hpp>
#include <utility>

#include "flyloc/core/error.hpp"
#include "text_file.hpp"

namespace flyloc::io {
namespace {

using Json = nlohmann::ordered_json;  // keys written in the documented order, not sorted
using sim::FlightPattern;
using sim::Side;
using sim::TargetMotion;

template <typename E>
using Names = std::array<std::pair<E, const char*>, 4>;
constexpr Names<FlightPattern> kPatterns{{{FlightPattern::kAccelerate, "accelerate"},
                                          {FlightPattern::kConstant, "constant"},
                                          {FlightPattern::kSine, "sine"},
                                          {FlightPattern::kHover, "hover"}}};
constexpr Names<TargetMotion> kMotions{{{TargetMotion::kStationary, "stationary"},
                                        {TargetMotion::kLinear, "linear"},
                                        {TargetMotion::kCurved, "curved"},
                                        {TargetMotion::kErratic, "erratic"}}};
constexpr Names<Side> kSides{{{Side::kLeft, "left"},
                              {Side::kRight, "right"},
                              {Side::kForward, "forward"},
                              {Side::kBackward, "backward"}}};

template <typename E, std::size_t N>
const char* name_of(const std::array<std::pair<E, const char*>, N>& names, E value) {
  for (const auto& [e, n] : names) {
    if (e == value) return n;
  }
  return "";
}

std::string joined(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : ", ") + w;
  return s;
}

// Typed access to the parsed document; every error names the key's path.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw InputError(source_, 0, field, message);
  }

  // Rejects keys outside `allowed`: a misspelt key would otherwise be silently ignored.
  void object(const Json& v, const std::string& path,
              const std::vector<std::string>& allowed) const {
    if (!v.is_object()) {
      fail(path, std::string(path.empty() ? "the document " : "") + "must be an object, not " +
                     type(v));
    }
    for (const auto& [key, value] : v.items()) {
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        fail(field(path, key), "unknown key (expected one of: " + joined(allowed) + ")");
      }
    }
  }

  static std::string field(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  [[nodiscard]] double number(const Json& v, const std::string& f) const {
    if (!v.is_number()) fail(f, "must be a number, not " + type(v));
    const auto x = v.get<double>();
    if (!std::isfinite(x)) fail(f, "must be a finite number");
    return x;
  }
  [[nodiscard]] int integer(const Json& v, const std::string& f) const {
    if (!v.is_number_integer()) fail(f, "must be an integer, not " + type(v));
    const bool fits = v.is_number_unsigned()
                          ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(INT_MAX)
                          : v.get<std::int64_t>() >= INT_MIN && v.get<std::int64_t>() <= INT_MAX;
    if (!fits) fail(f, "is out of range");
    return v.get<int>();
  }
  [[nodiscard]] std::uint64_t unsigned_integer(const Json& v, const std::string& f) const {
    if (!v.is_number_unsigned()) fail(f, "must be a non-negative integer, not " + type(v));
    return v.get<std::uint64_t>();
  }
  [[nodiscard]] bool boolean(const Json& v, const std::string& f) const {
    if (!v.is_boolean()) fail(f, "must be true or false, not " + type(v));
    return v.get<bool>();
  }
  [[nodiscard]] std::string string(const Json& v, const std::string& f) const {
    if (!v.is_string()) fail(f, "must be a string, not " + type(v));
    return v.get<std::string>();
  }
  [[nodiscard]] std::vector<double> numbers(const Json& v, const std::string& f) const {
    if (!v.is_array()) fail(f, "must be an array of numbers, not " + type(v));
    std::vector<double> xs;
    for (std::size_t i = 0; i < v.size(); ++i) {
      xs.push_back(number(v[i], f + "[" + std::to_string(i) + "]"));
    }
    return xs;
  }
  [[nodiscard]] Vec3 vec3(const Json& v, const std::string& f) const {
    const auto xs = numbers(v, f);
    if (xs.size() != 3) fail(f, "must be [x, y, z], not " + std::to_string(xs.size()) + " numbers");
    return {xs[0], xs[1], xs[2]};
  }
  template <typename E, std::size_t N>
  [[nodiscard]] E name(const Json& v, const std::string& f,
                       const std::array<std::pair<E, const char*>, N>& names) const {
    const std::string s = string(v, f);
    std::vector<std::string> known;
    for (const auto& [e, n] : names) {
      if (s == n) return e;
      known.emplace_back(n);
    }
    fail(f, "unknown value '" + s + "' (expected one of: " + joined(known) + ")");
  }

 private:
  static std::string type(const Json& v) {
    if (v.is_number_float()) return "a fractional number";
    if (v.is_number_unsigned()) return "an integer";
    if (v.is_number_integer()) return "a negative integer";
    if (v.is_null()) return "null";
    return (v.is_array() || v.is_object() ? "an " : "a ") + std::string(v.type_name());
  }
  std::string source_;
};

// Calls `apply(value, path)` if `key` is in `obj`.
template <typename F>
void with(const Json& obj, const std::string& path, const char* key, F&& apply) {
  if (const auto it = obj.find(key); it != obj.end()) apply(*it, Reader::field(path, key));
}

CameraModel parse_camera(const Reader& r, const Json& j, const CameraModel& base) {
  r.object(j, "camera", {"image_width", "image_height", "R_px", "camera_matrix",
                         "distortion_coefficients"});
  int w = base.width(), h = base.height();
  using V = const Json&;
  using F = const std::string&;
  with(j, "camera", "image_width", [&](V v, F f) { w = r.integer(v, f); });
  with(j, "camera", "image_height", [&](V v, F f) { h = r.integer(v, f); });
  if (j.contains("R_px") && j.contains("camera_matrix")) {
    r.fail("camera.R_px", "give R_px or camera_matrix, not both");
  }
  // Without new intrinsics the principal point keeps its offset from the image centre, so that
  // resizing the default (paper) camera keeps it centred.
  double fx = base.fx(), fy = base.fy();
  // In double: any int is a valid JSON integer here, and int differences could overflow.
  double cx = base.cx() + (1.0 * w - base.width()) / 2.0;
  double cy = base.cy() + (1.0 * h - base.height()) / 2.0;
  std::vector<double> distortion = base.distortion();
  with(j, "camera", "R_px", [&](V v, F f) {
    fx = fy = r.number(v, f);
    if (!(fx > 0)) r.fail(f, "must be positive");
    cx = (w - 1.0) / 2.0;
    cy = (h - 1.0) / 2.0;
    distortion.clear();  // the paper's model has none; distortion_coefficients may add some
  });
  with(j, "camera", "camera_matrix", [&](V v, F f) {
    const auto K = r.numbers(v, f);
    if (K.size() != 9 || K[1] != 0 || K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1) {
      r.fail(f, "must be 9 numbers [fx, 0, cx, 0, fy, cy, 0, 0, 1] (row-major, no skew)");
    }
    fx = K[0], cx = K[2], fy = K[4], cy = K[5];
  });
  with(j, "camera", "distortion_coefficients", [&](V v, F f) { distortion = r.numbers(v, f); });
  return {w, h, fx, fy, cx, cy, distortion};
}

void parse_flight(const Reader& r, const Json& j, sim::FlightOptions& o) {
  const std::string p = "flight";
  r.object(j, p, {"pattern", "num_frames", "first_frame", "frame_interval_s", "max_speed_mps",
                  "time_constant_s", "sine_period_s", "direction", "start_position_m",
                  "climb_rate_mps", "camera_yaw_deg", "camera_pitch_deg", "stabilised", "wind"});
  using V = const Json&;
  using F = const std::string&;
  with(j, p, "pattern", [&](V v, F f) { o.pattern = r.name(v, f, kPatterns); });
  with(j, p, "num_frames", [&](V v, F f) { o.num_frames = r.integer(v, f); });
  with(j, p, "first_frame", [&](V v, F f) { o.first_frame = r.integer(v, f); });
  with(j, p, "frame_interval_s", [&](V v, F f) { o.frame_interval_s = r.number(v, f); });
  with(j, p, "max_speed_mps", [&](V v, F f) { o.max_speed_mps = r.number(v, f); });
  with(j, p, "time_constant_s", [&](V v, F f) { o.time_constant_s = r.number(v, f); });
  with(j, p, "sine_period_s", [&](V v, F f) { o.sine_period_s = r.number(v, f); });
  with(j, p, "direction", [&](V v, F f) { o.direction = r.name(v, f, kSides); });
  with(j, p, "start_position_m", [&](V v, F f) { o.start_position = r.vec3(v, f); });
  with(j, p, "climb_rate_mps", [&](V v, F f) { o.climb_rate_mps = r.number(v, f); });
  with(j, p, "camera_yaw_deg", [&](V v, F f) { o.camera_yaw_deg = r.number(v, f); });
  with(j, p, "camera_pitch_deg", [&](V v, F f) { o.camera_pitch_deg = r.number(v, f); });
  with(j, p, "stabilised", [&](V v, F f) { o.stabilised = r.boolean(v, f); });
  with(j, p, "wind", [&](V w, F wp) {
    r.object(w, wp, {"steady_mps", "gust_sigma_mps", "gust_time_s", "seed"});
    with(w, wp, "steady_mps", [&](V v, F f) { o.wind.steady_mps = r.vec3(v, f); });
    with(w, wp, "gust_sigma_mps", [&](V v, F f) { o.wind.gust_sigma_mps = r.number(v, f); });
    with(w, wp, "gust_time_s", [&](V v, F f) { o.wind.gust_time_s = r.number(v, f); });
    with(w, wp, "seed", [&](V v, F f) { o.wind.seed = r.unsigned_integer(v, f); });
  });
}

// Each entry starts from the base target with the same id (default id: position + 1), so a file
// can adjust a preset's target; the list in the file is the final list.
std::vector<sim::TargetOptions> parse_targets(const Reader& r, const Json& j,
                                              const std::vector<sim::TargetOptions>& base) {
  if (!j.is_array()) r.fail("targets", "must be an array of objects");
  std::vector<sim::TargetOptions> targets;
  using V = const Json&;
  using F = const std::string&;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string p = "targets[" + std::to_string(i) + "]";
    const Json& t = j[i];
    r.object(t, p, {"id", "motion", "position_m", "velocity_mps", "reference_time_s",
                    "turn_rate_deg_s", "turn_start_s", "turn_end_s", "erratic_accel_mps2", "height_m",
                    "width_m"});
    int id = static_cast<int>(i) + 1;
    with(t, p, "id", [&](V v, F f) { id = r.integer(v, f); });
    const auto same = std::find_if(base.begin(), base.end(),
                                   [&](const sim::TargetOptions& b) { return b.id == id; });
    sim::TargetOptions o = same != base.end() ? *same : sim::TargetOptions{};
    o.id = id;
    with(t, p, "motion", [&](V v, F f) { o.motion = r.name(v, f, kMotions); });
    with(t, p, "position_m", [&](V v, F f) { o.position = r.vec3(v, f); });
    with(t, p, "velocity_mps", [&](V v, F f) { o.velocity = r.vec3(v, f); });
    with(t, p, "reference_time_s", [&](V v, F f) { o.reference_time_s = r.number(v, f); });
    with(t, p, "turn_rate_deg_s", [&](V v, F f) { o.turn_rate_deg_s = r.number(v, f); });
    // null: from or to any time (the turn throughout).
    const auto time_or_null = [&](V v, F f) { return v.is_null() ? std::nullopt : std::optional(r.number(v, f)); };
    with(t, p, "turn_start_s", [&](V v, F f) { o.turn_start_s = time_or_null(v, f); });
    with(t, p, "turn_end_s", [&](V v, F f) { o.turn_end_s = time_or_null(v, f); });
    with(t, p, "erratic_accel_mps2", [&](V v, F f) { o.erratic_accel_mps2 = r.number(v, f); });
    with(t, p, "height_m", [&](V v, F f) { o.height_m = r.number(v, f); });
    with(t, p, "width_m", [&](V v, F f) { o.width_m = r.number(v, f); });
    targets.push_back(o);
  }
  return targets;
}

void parse_measurement(const Reader& r, const Json& j, sim::MeasurementOptions& o) {
  const std::string p = "measurement";
  r.object(j, p, {"pixel_sigma", "box_size_sigma", "dropout_probability",
                  "false_detection_probability", "field_of_view", "position_noise_m",
                  "attitude_noise_deg", "edge_noise"});
  using V = const Json&;
  using F = const std::string&;
  with(j, p, "pixel_sigma", [&](V v, F f) { o.pixel_sigma = r.number(v, f); });
  with(j, p, "box_size_sigma", [&](V v, F f) { o.box_size_sigma = r.number(v, f); });
  with(j, p, "dropout_probability", [&](V v, F f) { o.dropout_probability = r.number(v, f); });
  with(j, p, "false_detection_probability",
       [&](V v, F f) { o.false_detection_probability = r.number(v, f); });
  with(j, p, "field_of_view", [&](V v, F f) { o.field_of_view = r.boolean(v, f); });
  with(j, p, "position_noise_m", [&](V v, F f) { o.position_noise_m = r.number(v, f); });
  with(j, p, "attitude_noise_deg", [&](V v, F f) { o.attitude_noise_deg = r.number(v, f); });
  with(j, p, "edge_noise", [&](V v, F f) { o.edge_noise = r.boolean(v, f); });
}

std::optional<Geodetic> parse_origin(const Reader& r, const Json& j,
                                     const std::optional<Geodetic>& base) {
  if (j.is_null()) return std::nullopt;  // lets a file drop a preset's origin
  r.object(j, "origin", {"lat_deg", "lon_deg", "alt_m"});
  Geodetic g = base.value_or(Geodetic{});
  using V = const Json&;
  using F = const std::string&;
  with(j, "origin", "lat_deg", [&](V v, F f) { g.lat_deg = r.number(v, f); });
  with(j, "origin", "lon_deg", [&](V v, F f) { g.lon_deg = r.number(v, f); });
  with(j, "origin", "alt_m", [&](V v, F f) { g.alt_m = r.number(v, f); });
  return g;
}

// nlohmann reports the byte offset of a syntax error; turn it into a line for the message.
int line_of_byte(const std::string& text, std::size_t byte) {
  const auto end = text.begin() + static_cast<std::ptrdiff_t>(std::min(byte, text.size()));
  return 1 + static_cast<int>(std::count(text.begin(), end, '\n'));
}

bool is_paper_model(const CameraModel& c) {
  return c.distortion().empty() && c.fx() == c.fy() && c.cx() == (c.width() - 1) / 2.0 &&
         c.cy() == (c.height() - 1) / 2.0;
}

Json vec_json(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }

}  // namespace

sim::Scenario parse_scenario_json(const std::string& text, const std::string& source_name) {
  Json doc;
  try {
    doc = Json::parse(text);
  } catch (const Json::parse_error& e) {
    // what() is "[json.exception.parse_error.101] parse error at line L, column C: <detail>".
    std::string detail = e.what();
    if (const auto k = detail.find("] "); k != std::string::npos) detail = detail.substr(k + 2);
    const std::size_t byte = e.byte > 0 ? e.byte - 1 : 0;  // e.byte is 1-based
    throw InputError(source_name, line_of_byte(text, byte), "",
                     "invalid JSON at byte " + std::to_string(e.byte) + ": " + detail);
  } catch (const Json::exception& e) {  // e.g. out_of_range.406 for a number like 1e999
    std::string detail = e.what();
    if (const auto k = detail.find("] "); k != std::string::npos) detail = detail.substr(k + 2);
    throw InputError(source_name, 0, "", "invalid JSON: " + detail);
  }
  const Reader r(source_name);
  r.object(doc, "", {"schema", "name", "seed", "preset", "camera", "flight", "targets",
                     "measurement", "origin"});
  using V = const Json&;
  using F = const std::string&;
  with(doc, "", "schema", [&](V v, F f) {
    if (const auto s = r.string(v, f); s != kScenarioSchema) {
      r.fail(f, "unsupported schema '" + s + "' (this reader reads " + kScenarioSchema + ")");
    }
  });
  sim::Scenario sc;
  with(doc, "", "preset", [&](V v, F f) {
    const auto name = r.string(v, f);
    auto p = sim::preset(name);
    if (!p) r.fail(f, "unknown preset '" + name + "' (known: " + joined(sim::preset_names()) + ")");
    sc = std::move(*p);
  });
  with(doc, "", "name", [&](V v, F f) { sc.name = r.string(v, f); });
  with(doc, "", "seed", [&](V v, F f) { sc.seed = r.unsigned_integer(v, f); });
  with(doc, "", "camera", [&](V v, F) { sc.camera = parse_camera(r, v, sc.camera); });
  with(doc, "", "flight", [&](V v, F) { parse_flight(r, v, sc.flight); });
  with(doc, "", "targets", [&](V v, F) { sc.targets = parse_targets(r, v, sc.targets); });
  with(doc, "", "measurement", [&](V v, F) { parse_measurement(r, v, sc.measurement); });
  with(doc, "", "origin", [&](V v, F) { sc.origin = parse_origin(r, v, sc.origin); });

  // validate() sentences start with the field's path: "flight.num_frames must be at least 2".
  if (const std::string problem = sc.validate(); !problem.empty()) {
    const auto space = problem.find(' ');
    r.fail(problem.substr(0, space),
           space == std::string::npos ? "is invalid" : problem.substr(space + 1));
  }
  return sc;
}

sim::Scenario read_scenario_file(const std::string& path) {
  return parse_scenario_json(read_text_file(path), path);
}

std::string scenario_to_json(const sim::Scenario& sc) {
  Json j;
  j["schema"] = kScenarioSchema;
  j["name"] = sc.name;
  j["seed"] = sc.seed;

  const CameraModel& c = sc.camera;
  Json cam;
  cam["image_width"] = c.width();
  cam["image_height"] = c.height();
  if (is_paper_model(c)) {
    cam["R_px"] = c.fx();
  } else {
    cam["camera_matrix"] = Json::array({c.fx(), 0.0, c.cx(), 0.0, c.fy(), c.cy(), 0.0, 0.0, 1.0});
    cam["distortion_coefficients"] = c.distortion();
  }
  j["camera"] = std::move(cam);

  const sim::FlightOptions& f = sc.flight;
  Json fl;
  fl["pattern"] = name_of(kPatterns, f.pattern);
  fl["num_frames"] = f.num_frames;
  fl["first_frame"] = f.first_frame;
  fl["frame_interval_s"] = f.frame_interval_s;
  fl["max_speed_mps"] = f.max_speed_mps;
  fl["time_constant_s"] = f.time_constant_s;
  fl["sine_period_s"] = f.sine_period_s;
  fl["direction"] = name_of(kSides, f.direction);
  fl["start_position_m"] = vec_json(f.start_position);
  fl["climb_rate_mps"] = f.climb_rate_mps;
  fl["camera_yaw_deg"] = f.camera_yaw_deg;
  fl["camera_pitch_deg"] = f.camera_pitch_deg;
  fl["stabilised"] = f.stabilised;
  fl["wind"] = {{"steady_mps", vec_json(f.wind.steady_mps)},
                {"gust_sigma_mps", f.wind.gust_sigma_mps},
                {"gust_time_s", f.wind.gust_time_s},
                {"seed", f.wind.seed}};
  j["flight"] = std::move(fl);

  Json targets = Json::array();
  for (const auto& t : sc.targets) {
    Json tj;
    tj["id"] = t.id;
    tj["motion"] = name_of(kMotions, t.motion);
    tj["position_m"] = vec_json(t.position);
    tj["velocity_mps"] = vec_json(t.velocity);
    tj["reference_time_s"] = t.reference_time_s;
    tj["turn_rate_deg_s"] = t.turn_rate_deg_s;
    tj["turn_start_s"] = t.turn_start_s ? Json(*t.turn_start_s) : Json(nullptr);
    tj["turn_end_s"] = t.turn_end_s ? Json(*t.turn_end_s) : Json(nullptr);
    tj["erratic_accel_mps2"] = t.erratic_accel_mps2;
    tj["height_m"] = t.height_m;
    tj["width_m"] = t.width_m;
    targets.push_back(std::move(tj));
  }
  j["targets"] = std::move(targets);

  const sim::MeasurementOptions& m = sc.measurement;
  Json mj;
  mj["pixel_sigma"] = m.pixel_sigma;
  mj["box_size_sigma"] = m.box_size_sigma;
  mj["dropout_probability"] = m.dropout_probability;
  mj["false_detection_probability"] = m.false_detection_probability;
  mj["field_of_view"] = m.field_of_view;
  mj["position_noise_m"] = m.position_noise_m;
  mj["attitude_noise_deg"] = m.attitude_noise_deg;
  mj["edge_noise"] = m.edge_noise;
  j["measurement"] = std::move(mj);

  if (sc.origin) {
    j["origin"] = {{"lat_deg", sc.origin->lat_deg}, {"lon_deg", sc.origin->lon_deg},
                   {"alt_m", sc.origin->alt_m}};
  }
  return j.dump(2) + "\n";
}

}  // namespace flyloc::io
