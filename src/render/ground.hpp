#pragma once
// Procedural ground texture (tileable multi-octave value noise, grass and dirt) with a mip
// pyramid for distance-dependent filtering (docs/renderer.md sec. 2). Internal to render.
#include <array>
#include <cstdint>
#include <vector>

#include "flyloc/core/hash.hpp"

namespace flyloc::render::detail {

using flyloc::mix64;

class GroundTexture {
 public:
  static constexpr int kSize = 512;              // texels per tile side (power of two)
  static constexpr double kTexelM = 0.02;        // metres per texel: the tile repeats every 10.24 m
  static constexpr int kMacroSize = 128;         // brightness variation, tile of 128 * 1 m
  static constexpr double kMacroTexelM = 1.0;

  explicit GroundTexture(std::uint64_t seed);

  // Colour (B, G, R in 0..255) at ground point (x, y) metres, with footprint (pixel size on the
  // ground) in metres: trilinear mip lookup, times the macro brightness.
  void sample(double x, double y, double footprint_m, float out[3]) const {
    sample_lod(x, y, lod(footprint_m), out);
  }
  // The same with the mip level given: lod = log2(footprint_m / kTexelM), clamped.
  void sample_lod(double x, double y, double lod, float out[3]) const;
  [[nodiscard]] double lod(double footprint_m) const;

 private:
  std::vector<std::vector<float>> levels_;  // level l: (kSize >> l)^2 texels, 3 floats each
  std::vector<float> macro_;                // kMacroSize^2 brightness factors
  void bilinear(int level, double u, double v, float out[3]) const;
};

}  // namespace flyloc::render::detail
