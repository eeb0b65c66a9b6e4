#pragma once
/// WGS84 <-> local ENU (x east, y north, z up) tangent frame at an origin, via GeographicLib.
#include <memory>

#include "flyloc/core/records.hpp"
#include "flyloc/core/types.hpp"

namespace flyloc {

class LocalFrame {
 public:
  explicit LocalFrame(const Geodetic& origin);
  ~LocalFrame();
  LocalFrame(const LocalFrame&);
  LocalFrame& operator=(const LocalFrame&);

  [[nodiscard]] const Geodetic& origin() const { return origin_; }
  [[nodiscard]] Vec3 to_enu(const Geodetic& g) const;
  [[nodiscard]] Geodetic to_geodetic(const Vec3& p_enu) const;

 private:
  struct Impl;
  Geodetic origin_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flyloc
