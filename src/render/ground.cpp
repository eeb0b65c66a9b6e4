// Procedural ground texture (docs/renderer.md sec. 2).
#include "ground.hpp"

#include <algorithm>
#include <cmath>

namespace flyloc::render::detail {
namespace {

// Lattice value in [0, 1) at integer point (ix, iy) of a grid that repeats every `period`.
float lattice(int ix, int iy, int period, std::uint64_t seed) {
  const auto x = static_cast<std::uint64_t>(((ix % period) + period) % period);
  const auto y = static_cast<std::uint64_t>(((iy % period) + period) % period);
  return static_cast<float>(mix64(seed ^ mix64((x << 32) ^ y)) >> 40) * 0x1.0p-24f;
}

// Tileable value noise, smoothstep-interpolated; (x, y) in lattice units.
float value_noise(double x, double y, int period, std::uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  auto s = [](double t) { return static_cast<float>(t * t * (3 - 2 * t)); };
  const float tx = s(x - fx), ty = s(y - fy);
  const float a = lattice(ix, iy, period, seed), b = lattice(ix + 1, iy, period, seed);
  const float c = lattice(ix, iy + 1, period, seed), d = lattice(ix + 1, iy + 1, period, seed);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

// Fractal sum of `octaves` value noises over a tile of `size` texels, `base` cells per tile at
// the first octave; in [0, 1].
float fbm(int tx, int ty, int size, int base, int octaves, std::uint64_t seed) {
  float sum = 0, norm = 0, amp = 1;
  int cells = base;
  for (int o = 0; o < octaves; ++o) {
    const double scale = static_cast<double>(cells) / size;
    sum += amp * value_noise(tx * scale, ty * scale, cells, mix64(seed + static_cast<std::uint64_t>(o)));
    norm += amp;
    amp *= 0.5f;
    cells *= 2;
  }
  return sum / norm;
}

float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3 - 2 * t);
}

}  // namespace

GroundTexture::GroundTexture(std::uint64_t seed) {
  const std::uint64_t s_detail = mix64(seed ^ 0x67726173ULL), s_patch = mix64(seed ^ 0x64697274ULL),
                      s_speck = mix64(seed ^ 0x73706563ULL), s_macro = mix64(seed ^ 0x6d616372ULL);
  std::vector<float> base(static_cast<std::size_t>(kSize) * kSize * 3);
  // Grass (dark to light green) and dirt patches (brown), BGR.
  const float grass_dark[3] = {28, 78, 48}, grass_light[3] = {62, 148, 98};
  const float dirt_dark[3] = {58, 88, 112}, dirt_light[3] = {98, 136, 160};
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const float detail = fbm(x, y, kSize, 16, 6, s_detail);
      const float patch = fbm(x, y, kSize, 3, 4, s_patch);
      const float speck = lattice(x, y, kSize, s_speck);
      const float dirt = smoothstep(0.52f, 0.64f, patch + 0.15f * (detail - 0.5f));
      const float t = std::clamp(0.5f + 1.6f * (detail - 0.5f) + 0.25f * (speck - 0.5f), 0.0f, 1.0f);
      float* px = &base[(static_cast<std::size_t>(y) * kSize + x) * 3];
      for (int c = 0; c < 3; ++c) {
        const float g = grass_dark[c] + (grass_light[c] - grass_dark[c]) * t;
        const float d = dirt_dark[c] + (dirt_light[c] - dirt_dark[c]) * t;
        px[c] = g + (d - g) * dirt;
      }
    }
  }
  levels_.push_back(std::move(base));
  for (int n = kSize / 2; n >= 1; n /= 2) {  // 2x2 box mip chain
    const std::vector<float>& src = levels_.back();
    std::vector<float> dst(static_cast<std::size_t>(n) * n * 3);
    const int m = 2 * n;
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        for (int c = 0; c < 3; ++c) {
          auto at = [&](int yy, int xx) { return src[(static_cast<std::size_t>(yy) * m + xx) * 3 + c]; };
          dst[(static_cast<std::size_t>(y) * n + x) * 3 + c] =
              0.25f * (at(2 * y, 2 * x) + at(2 * y, 2 * x + 1) + at(2 * y + 1, 2 * x) + at(2 * y + 1, 2 * x + 1));
        }
      }
    }
    levels_.push_back(std::move(dst));
  }
  macro_.resize(static_cast<std::size_t>(kMacroSize) * kMacroSize);
  for (int y = 0; y < kMacroSize; ++y) {
    for (int x = 0; x < kMacroSize; ++x) {
      macro_[static_cast<std::size_t>(y) * kMacroSize + x] = 0.75f + 0.5f * fbm(x, y, kMacroSize, 4, 4, s_macro);
    }
  }
}

void GroundTexture::bilinear(int level, double u, double v, float out[3]) const {
  const int n = kSize >> level;
  const int mask = n - 1;
  const double fu = std::floor(u), fv = std::floor(v);
  const float tu = static_cast<float>(u - fu), tv = static_cast<float>(v - fv);
  const int x0 = static_cast<int>(static_cast<long long>(fu) & mask), y0 = static_cast<int>(static_cast<long long>(fv) & mask);
  const int x1 = (x0 + 1) & mask, y1 = (y0 + 1) & mask;
  const float* L = levels_[level].data();
  const float* a = L + (static_cast<std::size_t>(y0) * n + x0) * 3;
  const float* b = L + (static_cast<std::size_t>(y0) * n + x1) * 3;
  const float* c = L + (static_cast<std::size_t>(y1) * n + x0) * 3;
  const float* d = L + (static_cast<std::size_t>(y1) * n + x1) * 3;
  for (int k = 0; k < 3; ++k) {
    const float top = a[k] + (b[k] - a[k]) * tu, bot = c[k] + (d[k] - c[k]) * tu;
    out[k] = top + (bot - top) * tv;
  }
}

double GroundTexture::lod(double footprint_m) const {
  const int top = static_cast<int>(levels_.size()) - 1;
  return std::clamp(std::log2(std::max(footprint_m / kTexelM, 1e-6)), 0.0, static_cast<double>(top));
}

void GroundTexture::sample_lod(double x, double y, double lod, float out[3]) const {
  const int top = static_cast<int>(levels_.size()) - 1;
  const int l0 = std::min(static_cast<int>(lod), top), l1 = std::min(l0 + 1, top);
  const float w = static_cast<float>(lod - l0);
  // Texel centres of level l sit at (i + 0.5) * 2^l texels of level 0.
  auto coord = [](double t, int l) { return t / static_cast<double>(1 << l) - 0.5; };
  const double u = x / kTexelM, v = y / kTexelM;
  float c0[3], c1[3];
  bilinear(l0, coord(u, l0), coord(v, l0), c0);
  if (w > 0 && l1 != l0) {
    bilinear(l1, coord(u, l1), coord(v, l1), c1);
    for (int k = 0; k < 3; ++k) c0[k] += (c1[k] - c0[k]) * w;
  }
  // Macro brightness, bilinear, tile kMacroSize.
  const double mu = x / kMacroTexelM - 0.5, mv = y / kMacroTexelM - 0.5;
  const double fu = std::floor(mu), fv = std::floor(mv);
  const float tu = static_cast<float>(mu - fu), tv = static_cast<float>(mv - fv);
  const int msk = kMacroSize - 1;
  const int x0 = static_cast<int>(static_cast<long long>(fu) & msk), y0 = static_cast<int>(static_cast<long long>(fv) & msk);
  const int x1 = (x0 + 1) & msk, y1 = (y0 + 1) & msk;
  auto M = [&](int yy, int xx) { return macro_[static_cast<std::size_t>(yy) * kMacroSize + xx]; };
  const float top_m = M(y0, x0) + (M(y0, x1) - M(y0, x0)) * tu;
  const float bot_m = M(y1, x0) + (M(y1, x1) - M(y1, x0)) * tu;
  const float b = top_m + (bot_m - top_m) * tv;
  for (int k = 0; k < 3; ++k) out[k] = c0[k] * b;
}

}  // namespace flyloc::render::detail
