#pragma once
// Seeded random draws of the simulator (docs/simulator.md sec. 5): one SeededRandom per stream.
#include <cstdint>

#include "flyloc/core/hash.hpp"
#include "flyloc/core/random.hpp"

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

class Rng : public SeededRandom {
 public:
  Rng(std::uint64_t seed, Stream stream, int id)
      : SeededRandom(mix64(seed ^ mix64((static_cast<std::uint64_t>(stream) << 32) ^
                                        static_cast<std::uint32_t>(id)))) {}
};

}  // namespace flyloc::sim::detail
