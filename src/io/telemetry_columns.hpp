#pragma once
// Internal to io: the column groups of the telemetry formats and their parsing, shared by the
// per-frame reader (telemetry.cpp) and the stream readers (telemetry_streams.cpp).
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>

#include "flyloc/core/error.hpp"
#include "flyloc/core/records.hpp"
#include "flyloc/core/rotation.hpp"
#include "flyloc/core/types.hpp"
#include "flyloc/io/csv.hpp"

namespace flyloc::io::detail {

using Group3 = std::array<const char*, 3>;
using Group4 = std::array<const char*, 4>;
inline constexpr Group3 kXyz{"x_m", "y_m", "z_m"};
inline constexpr Group3 kLla{"lat_deg", "lon_deg", "alt_m"};
inline constexpr Group3 kYpr{"yaw_deg", "pitch_deg", "roll_deg"};
inline constexpr Group4 kQuat{"qw", "qx", "qy", "qz"};
inline constexpr double kMaxQuaternionNormError = 1e-3;
/// Optional column: the camera's height above the ground below it, m (the ground cue).
inline constexpr const char* kAgl = "agl_m";
inline constexpr double kMaxAglM = 100000;

/// Indices of all the named columns, or empty when one is missing.
template <std::size_t N>
std::optional<std::array<std::size_t, N>> find_all(const CsvFile& csv,
                                                   const std::array<const char*, N>& names) {
  std::array<std::size_t, N> cols{};
  for (std::size_t i = 0; i < N; ++i) {
    const auto c = csv.find(names[i]);
    if (!c) return std::nullopt;
    cols[i] = *c;
  }
  return cols;
}

/// Neither form of a quantity is complete: the first missing column of the form the user seems
/// to have attempted (the first form if neither is started), for the error message.
template <std::size_t N, std::size_t M>
std::string first_missing(const CsvFile& csv, const std::array<const char*, N>& a,
                          const std::array<const char*, M>& b) {
  const auto started = [&](const auto& g) {
    return std::any_of(g.begin(), g.end(), [&](const char* n) { return csv.has(n); });
  };
  const auto missing_in = [&](const auto& g) {
    return *std::find_if(g.begin(), g.end(), [&](const char* n) { return !csv.has(n); });
  };
  return !started(a) && started(b) ? missing_in(b) : missing_in(a);
}

/// How many of the columns are empty in the row.
template <std::size_t N>
std::size_t count_empty(const CsvRow& row, const std::array<std::size_t, N>& cols) {
  return static_cast<std::size_t>(std::count_if(
      cols.begin(), cols.end(), [&](std::size_t c) { return row.fields[c].empty(); }));
}

/// The first empty column of the row among `cols` (there must be one).
template <std::size_t N>
std::size_t first_empty(const CsvRow& row, const std::array<std::size_t, N>& cols) {
  return *std::find_if(cols.begin(), cols.end(), [&](std::size_t c) { return row.fields[c].empty(); });
}

inline Vec3 read_vec3(const CsvFile& csv, const CsvRow& row, const std::array<std::size_t, 3>& cols) {
  return {csv.number(row, cols[0]), csv.number(row, cols[1]), csv.number(row, cols[2])};
}

/// A lat/lon/alt triple, range-checked (geodetic_problem); throws InputError naming the column.
inline Geodetic read_geodetic(const CsvFile& csv, const CsvRow& row, const std::array<std::size_t, 3>& cols) {
  const Geodetic g{csv.number(row, cols[0]), csv.number(row, cols[1]), csv.number(row, cols[2])};
  if (const auto bad = geodetic_problem(g); !bad.field.empty()) {
    const std::size_t col = bad.field == "lat_deg" ? cols[0] : bad.field == "lon_deg" ? cols[1] : cols[2];
    throw InputError(csv.path(), row.line, csv.column_name(col), bad.message);
  }
  return g;
}

/// The unit quaternion of the row; throws InputError (column qw) when its norm is off 1 by more
/// than kMaxQuaternionNormError.
inline Quat read_quaternion(const CsvFile& csv, const CsvRow& row, const std::array<std::size_t, 4>& cols) {
  const Quat q(csv.number(row, cols[0]), csv.number(row, cols[1]), csv.number(row, cols[2]),
               csv.number(row, cols[3]));
  if (std::abs(q.norm() - 1) > kMaxQuaternionNormError) {
    throw InputError(csv.path(), row.line, "qw",
                     fmt::format("(qw,qx,qy,qz) has norm {}; must be a unit quaternion", q.norm()));
  }
  return q.normalized();
}

/// The agl_m field of the row: a height above the ground in [0, kMaxAglM] m. Throws InputError
/// naming agl_m when it is empty (the column exists, so every row needs it), not a number, not
/// finite, negative or larger.
inline double read_agl(const CsvFile& csv, const CsvRow& row, std::size_t col) {
  if (row.fields[col].empty()) {
    throw InputError(csv.path(), row.line, csv.column_name(col),
                     "empty field: with an agl_m column every row needs the camera's height above "
                     "the ground, m");
  }
  const double h = csv.number(row, col);  // "not a number" or "must be finite", naming agl_m
  if (!(h >= 0 && h <= kMaxAglM)) {
    throw InputError(csv.path(), row.line, csv.column_name(col),
                     fmt::format("{} m is not a height above the ground (0 to {} m)", h, kMaxAglM));
  }
  return h;
}

/// R_world_cam from yaw/pitch/roll columns in degrees.
inline Mat3 read_ypr(const CsvFile& csv, const CsvRow& row, const std::array<std::size_t, 3>& cols) {
  const Vec3 a = read_vec3(csv, row, cols);
  return R_world_cam_from_ypr(deg2rad(a.x()), deg2rad(a.y()), deg2rad(a.z()));
}

}  // namespace flyloc::io::detail
