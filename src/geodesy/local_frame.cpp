#include "flyloc/geodesy/local_frame.hpp"

#include <GeographicLib/LocalCartesian.hpp>

namespace flyloc {

// LocalCartesian defaults to the WGS84 ellipsoid; its x, y, z are east, north, up.
struct LocalFrame::Impl {
  GeographicLib::LocalCartesian lc;
};

LocalFrame::LocalFrame(const Geodetic& origin)
    : origin_(origin),
      impl_(std::make_unique<Impl>(
          Impl{GeographicLib::LocalCartesian(origin.lat_deg, origin.lon_deg, origin.alt_m)})) {}

LocalFrame::~LocalFrame() = default;
LocalFrame::LocalFrame(const LocalFrame& other)
    : origin_(other.origin_), impl_(std::make_unique<Impl>(*other.impl_)) {}
LocalFrame& LocalFrame::operator=(const LocalFrame& other) {
  if (this != &other) {
    origin_ = other.origin_;
    impl_ = std::make_unique<Impl>(*other.impl_);
  }
  return *this;
}

Vec3 LocalFrame::to_enu(const Geodetic& g) const {
  Vec3 p;
  impl_->lc.Forward(g.lat_deg, g.lon_deg, g.alt_m, p.x(), p.y(), p.z());
  return p;
}

Geodetic LocalFrame::to_geodetic(const Vec3& p_enu) const {
  Geodetic g;
  impl_->lc.Reverse(p_enu.x(), p_enu.y(), p_enu.z(), g.lat_deg, g.lon_deg, g.alt_m);
  return g;
}

}  // namespace flyloc
