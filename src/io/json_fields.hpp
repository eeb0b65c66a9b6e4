#pragma once
// Private to io: typed access to the fields of a parsed JSON file, with errors that name the
// file, the line and the key's path ("targets[1].range_m").
#include <Eigen/Core>
#include <climits>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "flyloc/core/error.hpp"
#include "flyloc/core/types.hpp"

namespace flyloc::io {

using Json = nlohmann::ordered_json;  // keys in the documented order, not sorted

/// nlohmann's message without its "[json.exception.parse_error.101] " prefix.
inline std::string json_error_text(const Json::exception& e) {
  std::string_view what = e.what();
  if (const auto p = what.find("] "); p != std::string_view::npos) what.remove_prefix(p + 2);
  return std::string(what);
}

/// Every error names `path` and `line` (0: the whole file).
class JsonFields {
 public:
  JsonFields(const std::string& path, int line) : path_(path), line_(line) {}

  [[nodiscard]] InputError error(const std::string& field, const std::string& message) const {
    return InputError(path_, line_, field, message);
  }
  [[nodiscard]] const Json& at(const Json& obj, const std::string& key, const std::string& where) const {
    const auto it = obj.find(key);
    if (it == obj.end()) throw error(where + key, "missing");
    return *it;
  }
  [[nodiscard]] bool present(const Json& obj, const std::string& key) const {
    const auto it = obj.find(key);
    return it != obj.end() && !it->is_null();
  }
  [[nodiscard]] double number(const Json& v, const std::string& field) const {
    if (!v.is_number()) throw error(field, "must be a number");
    return v.get<double>();
  }
  [[nodiscard]] int integer(const Json& v, const std::string& field) const {
    if (!v.is_number_integer()) throw error(field, "must be an integer");
    // get<int>() would silently wrap a larger integer (4294967297 -> 1).
    const bool fits = v.is_number_unsigned()
                          ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(INT_MAX)
                          : v.get<std::int64_t>() >= INT_MIN && v.get<std::int64_t>() <= INT_MAX;
    if (!fits) throw error(field, "is out of range");
    return v.get<int>();
  }
  [[nodiscard]] std::string string(const Json& v, const std::string& field) const {
    if (!v.is_string()) throw error(field, "must be a string");
    return v.get<std::string>();
  }
  template <int R, int C>
  [[nodiscard]] Eigen::Matrix<double, R, C> matrix(const Json& v, const std::string& field) const {
    Eigen::Matrix<double, R, C> m;
    const auto bad = [&] {
      return error(field, "must be " + std::to_string(R) + "x" + std::to_string(C) + " nested arrays of numbers");
    };
    if (!v.is_array() || v.size() != R) throw bad();
    for (int r = 0; r < R; ++r) {
      if (!v[r].is_array() || v[r].size() != C) throw bad();
      for (int c = 0; c < C; ++c) m(r, c) = number(v[r][c], field);
    }
    return m;
  }
  [[nodiscard]] Vec3 vec3(const Json& v, const std::string& field) const {
    if (!v.is_array() || v.size() != 3) throw error(field, "must be [x, y, z]");
    return {number(v[0], field), number(v[1], field), number(v[2], field)};
  }

 private:
  const std::string& path_;
  int line_ = 0;
};

}  // namespace flyloc::io
