#include "flyloc/io/case_truth.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "flyloc/core/error.hpp"
#include "text_file.hpp"

namespace flyloc::io {
namespace {

using Json = nlohmann::json;

std::string type_of(const Json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  return "an object";
}

// nlohmann's what() is "[json.exception.parse_error.101] parse error at ...": drop the prefix.
std::string detail_of(const Json::exception& e) {
  std::string d = e.what();
  if (const auto k = d.find("] "); k != std::string::npos) d = d.substr(k + 2);
  return d;
}

// Typed access; every error names the file and the key's path ("frames[3].position_m").
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    throw InputError(source_, 0, key, message);
  }

  // The member `key` of `object`, or nullptr when absent or null.
  static const Json* member(const Json& object, const std::string& key) {
    const auto it = object.find(key);
    return it == object.end() || it->is_null() ? nullptr : &*it;
  }
  const Json& required(const Json& object, const std::string& key, const std::string& path) const {
    const Json* v = member(object, key);
    if (!v) fail(path, object.contains(key) ? "must not be null" : "is missing");
    return *v;
  }

  [[nodiscard]] double number(const Json& v, const std::string& path) const {
    if (!v.is_number()) fail(path, "must be a number, not " + type_of(v));
    const auto x = v.get<double>();
    if (!std::isfinite(x)) fail(path, "must be a finite number");
    return x;
  }
  [[nodiscard]] int integer(const Json& v, const std::string& path) const {
    if (!v.is_number_integer()) fail(path, "must be an integer, not " + type_of(v));
    const bool fits = v.is_number_unsigned()
                          ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(INT_MAX)
                          : v.get<std::int64_t>() >= INT_MIN && v.get<std::int64_t>() <= INT_MAX;
    if (!fits) fail(path, "is out of range");
    return v.get<int>();
  }
  [[nodiscard]] bool boolean(const Json& v, const std::string& path) const {
    if (!v.is_boolean()) fail(path, "must be true or false, not " + type_of(v));
    return v.get<bool>();
  }
  [[nodiscard]] std::string string(const Json& v, const std::string& path) const {
    if (!v.is_string()) fail(path, "must be a string, not " + type_of(v));
    return v.get<std::string>();
  }
  [[nodiscard]] Vec3 vec3(const Json& v, const std::string& path) const {
    if (!v.is_array()) fail(path, "must be [x, y, z], not " + type_of(v));
    if (v.size() != 3) fail(path, "must be [x, y, z], not " + std::to_string(v.size()) + " numbers");
    return {number(v[0], path + "[0]"), number(v[1], path + "[1]"), number(v[2], path + "[2]")};
  }

 private:
  std::string source_;
};

CaseTruthFrame parse_frame(const Reader& r, const Json& j, const std::string& path) {
  if (!j.is_object()) r.fail(path, "must be an object, not " + type_of(j));
  CaseTruthFrame f;
  f.frame = r.integer(r.required(j, "frame", path + ".frame"), path + ".frame");
  f.position = r.vec3(r.required(j, "position_m", path + ".position_m"), path + ".position_m");
  if (const Json* v = Reader::member(j, "velocity_mps")) f.velocity = r.vec3(*v, path + ".velocity_mps");
  if (const Json* v = Reader::member(j, "camera_m")) f.camera_position = r.vec3(*v, path + ".camera_m");
  return f;
}

}  // namespace

const CaseTruthFrame* CaseTruth::find(int frame) const {
  const auto it = std::find_if(frames.begin(), frames.end(), [&](const CaseTruthFrame& f) { return f.frame == frame; });
  return it == frames.end() ? nullptr : &*it;
}

CaseTruth parse_case_truth(const std::string& text, const std::string& source_name) {
  Json doc;
  try {
    doc = Json::parse(text);
  } catch (const Json::parse_error& e) {
    const std::size_t byte = std::min<std::size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());  // 1-based
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(byte), '\n'));
    throw InputError(source_name, line, "", "invalid JSON at byte " + std::to_string(e.byte) + ": " + detail_of(e));
  } catch (const Json::exception& e) {  // e.g. out_of_range.406 for a number like 1e999
    throw InputError(source_name, 0, "", "invalid JSON: " + detail_of(e));
  }
  const Reader r(source_name);
  if (!doc.is_object()) r.fail("", "the document must be an object, not " + type_of(doc));

  CaseTruth t;
  t.schema = r.string(r.required(doc, "schema", "schema"), "schema");
  if (t.schema != kCaseTruthSchema && t.schema != kKittiTruthSchema) {
    r.fail("schema", "unsupported schema '" + t.schema + "' (this reader reads " + kCaseTruthSchema + " and " +
                         kKittiTruthSchema + ")");
  }
  if (const Json* v = Reader::member(doc, "target_id")) {
    t.target_id = r.integer(*v, "target_id");
    if (*t.target_id == 0) r.fail("target_id", "must be a detection id (>= 1, or -1)");
  }
  if (const Json* v = Reader::member(doc, "class")) t.object_class = r.string(*v, "class");
  if (const Json* v = Reader::member(doc, "pool")) t.pool = r.string(*v, "pool");
  if (const Json* v = Reader::member(doc, "static")) t.is_static = r.boolean(*v, "static");
  if (const Json* v = Reader::member(doc, "window_frames")) {
    t.window_frames = r.integer(*v, "window_frames");
    if (*t.window_frames < 1) r.fail("window_frames", "must be at least 1");
  }
  if (const Json* v = Reader::member(doc, "dimensions_hwl_m")) {
    t.dimensions_hwl_m = r.vec3(*v, "dimensions_hwl_m");
    if (!(t.dimensions_hwl_m->minCoeff() > 0)) r.fail("dimensions_hwl_m", "must be three sizes > 0 m");
  }
  if (const Json* ego = Reader::member(doc, "ego")) {
    if (!ego->is_object()) r.fail("ego", "must be an object, not " + type_of(*ego));
    if (const Json* v = Reader::member(*ego, "manoeuvre")) t.manoeuvre = r.boolean(*v, "ego.manoeuvre");
    if (const Json* v = Reader::member(*ego, "path_length_m")) {
      t.ego_path_length_m = r.number(*v, "ego.path_length_m");
      if (*t.ego_path_length_m < 0) r.fail("ego.path_length_m", "must be >= 0");
    }
  }

  const Json& frames = r.required(doc, "frames", "frames");
  if (!frames.is_array()) r.fail("frames", "must be an array, not " + type_of(frames));
  if (frames.empty()) r.fail("frames", "must hold at least one frame");
  std::map<int, std::size_t> seen;  // frame -> index
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string path = "frames[" + std::to_string(i) + "]";
    t.frames.push_back(parse_frame(r, frames[i], path));
    const auto [it, fresh] = seen.emplace(t.frames.back().frame, i);
    if (!fresh) {
      r.fail(path + ".frame", "frame " + std::to_string(it->first) + " is given twice (also frames[" +
                                  std::to_string(it->second) + "])");
    }
  }
  return t;
}

CaseTruth read_case_truth(const std::string& path) { return parse_case_truth(read_text_file(path), path); }

}  // namespace flyloc::io
