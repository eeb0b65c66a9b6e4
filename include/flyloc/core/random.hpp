#pragma once
/// A seeded random stream: the standard mt19937_64 with our own uniform and normal transforms, so
/// that the numbers do not depend on the standard library's distribution classes (simulator,
/// synthetic control and evaluations alike; docs/simulator.md sec. 5).
#include <cmath>
#include <cstdint>
#include <random>

#include "flyloc/core/rotation.hpp"

namespace flyloc {

class SeededRandom {
 public:
  explicit SeededRandom(std::uint64_t seed) : engine_(seed) {}

  /// [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// Standard normal by Box-Muller (cosine branch; two uniforms per draw).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace flyloc
