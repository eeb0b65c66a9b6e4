#include "flyloc/flightlog/flight_log.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "flyloc/core/error.hpp"

namespace flyloc::flightlog {
namespace {

TEST(FlightLogAppend, KeepsStrictlyIncreasingTimesAndCountsTheRest) {
  FlightLog log;
  EXPECT_TRUE(append(log, LogAttitude{.time_s = 1.0}));
  EXPECT_FALSE(append(log, LogAttitude{.time_s = 1.0}));  // a repeat
  EXPECT_FALSE(append(log, LogAttitude{.time_s = 0.5}));  // a step back (reboot)
  EXPECT_FALSE(append(log, LogAttitude{.time_s = std::numeric_limits<double>::quiet_NaN()}));
  EXPECT_TRUE(append(log, LogAttitude{.time_s = 2.0}));
  EXPECT_TRUE(append(log, LogPosition{.time_s = 0.1}));  // each kind has its own order
  ASSERT_EQ(log.attitudes.size(), 2u);
  EXPECT_EQ(log.attitudes[1].time_s, 2.0);
  EXPECT_EQ(log.positions.size(), 1u);
  EXPECT_EQ(log.skipped.at("time_back"), 2);
  EXPECT_EQ(log.skipped.at("bad_time"), 1);
}

TEST(FlightLogRead, AMissingFileNamesIt) {
  try {
    (void)read_file_bytes("/nonexistent/x.tlog");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "/nonexistent/x.tlog");
  }
}

}  // namespace
}  // namespace flyloc::flightlog
