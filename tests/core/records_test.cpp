#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "flyloc/core/records.hpp"

namespace flyloc {
namespace {

TEST(GeodeticProblem, NamesTheFirstImpossibleField) {
  EXPECT_TRUE(geodetic_problem({47.0, 8.0, 500}).field.empty());
  EXPECT_TRUE(geodetic_problem({-90, 180, kMinAltitudeM}).field.empty());
  EXPECT_TRUE(geodetic_problem({90, -180, kMaxAltitudeM}).field.empty());
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(geodetic_problem({95, 8, 0}).field, "lat_deg");
  EXPECT_EQ(geodetic_problem({95, 8, 0}).message, "latitude 95 deg is outside [-90, 90]");
  EXPECT_EQ(geodetic_problem({nan, 8, 0}).field, "lat_deg");
  EXPECT_EQ(geodetic_problem({0, 180.5, 0}).field, "lon_deg");
  EXPECT_EQ(geodetic_problem({0, -inf, 0}).field, "lon_deg");
  EXPECT_EQ(geodetic_problem({0, 0, inf}).field, "alt_m");
  EXPECT_EQ(geodetic_problem({0, 0, nan}).field, "alt_m");
  EXPECT_EQ(geodetic_problem({0, 0, 2 * kMaxAltitudeM}).field, "alt_m");
}

}  // namespace
}  // namespace flyloc
