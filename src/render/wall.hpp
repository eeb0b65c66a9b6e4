#pragma once
// The tiled wall of baseline calibration (docs/renderer.md sec. 2.1): its placement from the
// flight's first pose, ray intersection, and a procedural brick texture with per-tile shade,
// per-row joint jitter and fine surface noise, box-filtered over the pixel footprint.
// Internal to render.
#include <cstdint>
#include <optional>

#include "flyloc/core/records.hpp"
#include "flyloc/render/renderer.hpp"

namespace flyloc::render::detail {

struct WallGeometry {
  Vec3 c0 = Vec3::Zero();                 // camera centre at the first image
  Vec3 normal = Vec3(0, 1, 0);            // horizontal unit, from the camera towards the wall
  Vec3 along = Vec3(1, 0, 0);             // horizontal unit along the wall (camera right at zero roll)
  double distance_m = 0;                  // c0 to the wall plane along `normal`
  double height_m = 0;                    // top of the wall (z)

  // Signed distance of a point in front of the wall plane (> 0: between camera side and wall,
  // <= 0: on or behind it).
  [[nodiscard]] double in_front(const Vec3& p) const { return distance_m - normal.dot(p - c0); }
};

// Wall placement for a flight (its first true pose); empty when the wall is off or the flight
// has no samples.
[[nodiscard]] std::optional<WallGeometry> wall_geometry(const WallOptions& options, const Telemetry& true_telemetry);

struct WallHit {
  double t = 0;      // ray parameter: hit = c + t d
  double a = 0;      // along-wall coordinate, m
  double z = 0;      // height, m
  double cos_incidence = 1;  // n . d / |d|
};

// Intersection of the ray c + t d (t > 0) with the wall rectangle (0 <= z <= height), if any.
[[nodiscard]] std::optional<WallHit> intersect_wall(const WallGeometry& g, const Vec3& c, const Vec3& d);

class WallTexture {
 public:
  WallTexture(const WallOptions& options, std::uint64_t seed);
  // Colour (B, G, R, 0..255) at wall coordinates (a, z), averaged over a footprint of
  // `footprint_m` (the pixel's size on the wall).
  void sample(double a, double z, double footprint_m, float out[3]) const;

 private:
  WallOptions o_;
  std::uint64_t s_row_, s_tile_, s_fine_, s_coarse_;
};

}  // namespace flyloc::render::detail
