// The tiled wall (docs/renderer.md sec. 2.1).
#include "wall.hpp"

#include <algorithm>
#include <cmath>

#include "flyloc/core/hash.hpp"

namespace flyloc::render::detail {
namespace {

// Uniform in [0, 1) from a hashed integer lattice point.
double hash01(long long i, long long j, std::uint64_t seed) {
  const auto x = static_cast<std::uint64_t>(i), y = static_cast<std::uint64_t>(j);
  return static_cast<double>(mix64(seed ^ mix64(x * 0x9E3779B97F4A7C15ULL ^ mix64(y))) >> 11) * 0x1.0p-53;
}

// Smoothstep-interpolated value noise in [0, 1); (x, y) in lattice units.
double value_noise(double x, double y, std::uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<long long>(fx), iy = static_cast<long long>(fy);
  auto s = [](double t) { return t * t * (3 - 2 * t); };
  const double tx = s(x - fx), ty = s(y - fy);
  const double a = hash01(ix, iy, seed), b = hash01(ix + 1, iy, seed);
  const double c = hash01(ix, iy + 1, seed), d = hash01(ix + 1, iy + 1, seed);
  const double top = a + (b - a) * tx, bot = c + (d - c) * tx;
  return top + (bot - top) * ty;
}

// Length of mortar in [0, x) for stripes of width g centred on the multiples of the period P.
double mortar_measure(double x, double P, double g) {
  const double k = std::floor(x / P), r = x - k * P;
  return k * g + std::min(r, g / 2) + std::max(0.0, r - (P - g / 2));
}

// Fraction of [x - w/2, x + w/2] covered by the stripes (w = 0: point sample).
double mortar_coverage(double x, double w, double P, double g) {
  if (w <= 1e-9) {
    const double r = x - std::floor(x / P) * P;
    return (r < g / 2 || r >= P - g / 2) ? 1.0 : 0.0;
  }
  return std::clamp((mortar_measure(x + w / 2, P, g) - mortar_measure(x - w / 2, P, g)) / w, 0.0, 1.0);
}

}  // namespace

std::optional<WallGeometry> wall_geometry(const WallOptions& options, const Telemetry& true_telemetry) {
  if (!options.enabled || true_telemetry.samples.empty()) return std::nullopt;
  const Pose3& first = true_telemetry.samples.front().T_world_cam;
  WallGeometry g;
  g.c0 = first.t;
  Vec3 fwd = first.R.col(2);
  fwd.z() = 0;
  if (fwd.norm() < 1e-6) fwd = Vec3(0, 1, 0);  // looking straight up or down: face north
  g.normal = fwd.normalized();
  g.along = Vec3(g.normal.y(), -g.normal.x(), 0);
  g.distance_m = options.distance_m;
  g.height_m = options.height_m;
  return g;
}

std::optional<WallHit> intersect_wall(const WallGeometry& g, const Vec3& c, const Vec3& d) {
  const double nd = g.normal.dot(d);
  if (nd <= 1e-12) return std::nullopt;
  const double t = g.in_front(c) / nd;
  if (t <= 0) return std::nullopt;
  const Vec3 p = c + t * d;
  if (p.z() < 0 || p.z() > g.height_m) return std::nullopt;
  return WallHit{t, g.along.dot(p - g.c0), p.z(), nd / d.norm()};
}

WallTexture::WallTexture(const WallOptions& options, std::uint64_t seed)
    : o_(options),
      s_row_(mix64(seed ^ 0x77616c6c726f77ULL)),
      s_tile_(mix64(seed ^ 0x77616c6c74696cULL)),
      s_fine_(mix64(seed ^ 0x77616c6c66696eULL)),
      s_coarse_(mix64(seed ^ 0x77616c6c636f61ULL)) {}

void WallTexture::sample(double a, double z, double footprint_m, float out[3]) const {
  const double W = o_.tile_width_m, H = o_.tile_height_m, g = o_.joint_m;
  // Rows from the ground up; odd rows are offset by half a tile, every row by its own jitter.
  const auto row = static_cast<long long>(std::floor(z / H));
  const double offset = ((row & 1) ? W / 2 : 0.0) + (2 * hash01(row, 0, s_row_) - 1) * o_.joint_jitter * W;
  const double u = a - offset;
  const auto col = static_cast<long long>(std::floor(u / W));
  // Brick colour (BGR): a red-brown, scaled by the tile's shade and tinted a little.
  const double shade = 1 + o_.shade_variation * (2 * hash01(col, row, s_tile_) - 1);
  const double tint = 0.08 * (2 * hash01(col, row, s_tile_ ^ 0x5bd1e995ULL) - 1);
  // Surface noise at 1.5 cm and 6 cm, faded out where the footprint exceeds the lattice cell.
  auto fade = [&](double cell) { return std::clamp(cell / std::max(footprint_m, 1e-9) - 1.0, 0.0, 1.0); };
  constexpr double kFine = 0.015, kCoarse = 0.06;
  const double fine = (value_noise(a / kFine, z / kFine, s_fine_) - 0.5) * fade(kFine);
  const double coarse = (value_noise(a / kCoarse, z / kCoarse, s_coarse_) - 0.5) * fade(kCoarse);
  const double tex = 1 + 0.25 * fine + 0.30 * coarse;
  const double brick[3] = {58 * shade * (1 - tint) * tex, 78 * shade * tex, 150 * shade * (1 + tint) * tex};
  const double mortar[3] = {172 * (1 + 0.15 * fine), 178 * (1 + 0.15 * fine), 184 * (1 + 0.15 * fine)};
  // Box-filtered joints: horizontal ones at the row boundaries, vertical ones at the tile
  // boundaries of the pixel's row.
  const double mh = mortar_coverage(z, footprint_m, H, g);
  const double mv = mortar_coverage(u, footprint_m, W, g);
  const double m = 1 - (1 - mh) * (1 - mv);
  for (int k = 0; k < 3; ++k) out[k] = static_cast<float>(brick[k] + (mortar[k] - brick[k]) * m);
}

}  // namespace flyloc::render::detail
