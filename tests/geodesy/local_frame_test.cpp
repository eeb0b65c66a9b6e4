#include "flyloc/geodesy/local_frame.hpp"

#include <gtest/gtest.h>

#include <random>

namespace flyloc {
namespace {

TEST(LocalFrame, OriginMapsToZero) {
  const LocalFrame frame({45.0, 7.0, 300.0});
  EXPECT_LT(frame.to_enu({45.0, 7.0, 300.0}).norm(), 1e-9);
  const Geodetic g = frame.to_geodetic(Vec3::Zero());
  EXPECT_NEAR(g.lat_deg, 45.0, 1e-12);
  EXPECT_NEAR(g.lon_deg, 7.0, 1e-12);
  EXPECT_NEAR(g.alt_m, 300.0, 1e-6);
}

// Meridian arc at 45 deg on WGS84: M = a (1 - e^2) / (1 - e^2 sin^2 phi)^1.5 = 6367381.8 m, so
// 0.001 deg of latitude is M * pi / 180e3 = 111.132 m north. (0.001 deg of longitude at 45 deg:
// N cos phi * pi / 180e3 = 78.847 m east, N = a / sqrt(1 - e^2 sin^2 phi) = 6388838.3 m.)
TEST(LocalFrame, KnownOffsets) {
  const LocalFrame frame({45.0, 0.0, 0.0});
  const Vec3 north = frame.to_enu({45.001, 0.0, 0.0});
  EXPECT_NEAR(north.y(), 111.132, 111.132 * 1e-3);
  EXPECT_NEAR(north.x(), 0.0, 1e-9);
  const Vec3 east = frame.to_enu({45.0, 0.001, 0.0});
  EXPECT_NEAR(east.x(), 78.847, 78.847 * 1e-3);
  EXPECT_NEAR(east.y(), 0.0, 1e-3);  // the parallel curves away from the tangent plane: ~mm
  const Vec3 up = frame.to_enu({45.0, 0.0, 10.0});
  EXPECT_NEAR(up.z(), 10.0, 1e-9);
}

TEST(LocalFrame, RoundTripWithinFiveKilometres) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-5000.0, 5000.0), z(-200.0, 2000.0);
  // Hand-picked corners plus random points, at a few origins including near a pole and the
  // antimeridian.
  for (const Geodetic origin : {Geodetic{45.0, 7.0, 300.0}, Geodetic{-33.9, 151.2, 0.0},
                                Geodetic{89.9, 179.99, 10.0}, Geodetic{0.0, -180.0, -50.0}}) {
    const LocalFrame frame(origin);
    std::vector<Vec3> points{{5000, 5000, 0}, {-5000, -5000, 2000}, {5000, -5000, -200}};
    for (int i = 0; i < 200; ++i) points.emplace_back(xy(rng), xy(rng), z(rng));
    for (const Vec3& p : points) {
      const Vec3 back = frame.to_enu(frame.to_geodetic(p));
      EXPECT_LT((back - p).norm(), 1e-3)
          << "origin lat " << origin.lat_deg << " p " << p.transpose();
    }
  }
}

TEST(LocalFrame, CopyKeepsOrigin) {
  const LocalFrame a({10.0, 20.0, 30.0});
  LocalFrame b({0.0, 0.0, 0.0});
  b = a;
  const LocalFrame c(b);
  EXPECT_EQ(c.origin().lat_deg, 10.0);
  EXPECT_LT((c.to_enu({10.001, 20.0, 30.0}) - a.to_enu({10.001, 20.0, 30.0})).norm(), 1e-12);
}

}  // namespace
}  // namespace flyloc
