#pragma once
// Seeded random draws of the simulator (docs/simulator.md sec. 5). The engine is the standard
// mt19937_64; the uniform and normal transforms are ours, so the numbers do not depend on the
// standard library's distribution classes.
#include <cmath>
#include <cstdint>
#include <random>

#include "flyloc/core/hash.hpp"
#include "flyloc/core/rotation.hpp"

namespace flyloc::sim::detail {

using flyloc::mix64;

// One independent stream per purpose and target, so that adding a target or switching on one kind
// of noise leaves every other draw unchanged.
enum class Stream : std::uint64_t {
  kTelemetry = 1,
  kMotion = 2,
  kMeasurement = 3,
  kWind = 4,
  kFalseDetection = 5,
};

class Rng {
 public:
  Rng(std::uint64_t seed, Stream stream, int id)
      : engine_(mix64(seed ^ mix64((static_cast<std::uint64_t>(stream) << 32) ^
                                   static_cast<std::uint32_t>(id)))) {}

  // [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  // Standard normal by Box-Muller (cosine branch; two uniforms per draw).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace flyloc::sim::detail
