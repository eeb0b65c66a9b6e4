// The tlog reader (docs/formats.md, "MAVLink tlog") on the three sample tlogs of
// ../shared/data/flightlogs (their README.md and CONTENTS.md give the expected values: the first
// records, message counts, the reboot, the pose at cuav's image times) and on hand-made records:
// v1 and v2 mixed with garbage, bad checksums, unknown ids, a truncated tail, the vehicle's
// choice, the boot clock across a reboot, gimbal frames, bad values.
#include "flyloc/flightlog/tlog.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "flyloc/core/error.hpp"
#include "flyloc/core/rotation.hpp"
#include "flyloc/mavlink/crc.hpp"
#include "flyloc/mavlink/messages.hpp"
#include "flyloc/vehicle/ned_enu.hpp"

namespace flyloc::flightlog {
namespace {

namespace fs = std::filesystem;
namespace mav = flyloc::mavlink;
using Bytes = std::vector<std::uint8_t>;

const fs::path kLogs = FLYLOC_FLIGHTLOGS_DIR;
const fs::path kCuav = kLogs / "datasets/cuav_cmac_2016-11-12/flight.tlog";
const fs::path kDronekit = kLogs / "tlog/dronekit_flight_replay_flight.tlog";
const fs::path kVtol = kLogs / "tlog/uavlogviewer_vtol.tlog";

constexpr double kRadToDeg = 180.0 / kPi;

// Aerospace Z-Y-X Euler angles (roll, pitch, yaw, rad) of q_ned_frd, the inverse of
// q_ned_frd_from_euler written out from the rotation matrix.
struct Euler {
  double roll, pitch, yaw;
};
Euler euler_of(const Quat& q) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  return {std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
          std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0)),
          std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))};
}

// UNIX seconds of a UTC civil time (days from civil: H. Hinnant's algorithm).
double unix_s(int y, int m, int d, int hh, int mm, double ss) {
  y -= m <= 2;
  const int era = (y >= 0 ? y : y - 399) / 400;
  const int yoe = y - era * 400;
  const int doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  const double days = era * 146097.0 + doe - 719468.0;
  return days * 86400.0 + hh * 3600.0 + mm * 60.0 + ss;
}

// The samples of `v` around time t: v[i].time_s <= t < v[i+1].time_s, and the weight of v[i+1].
template <class S>
std::pair<std::size_t, double> bracket(const std::vector<S>& v, double t) {
  const auto it = std::upper_bound(v.begin(), v.end(), t,
                                   [](double x, const S& s) { return x < s.time_s; });
  EXPECT_TRUE(it != v.begin() && it != v.end()) << "t = " << t << " is outside the stream";
  const auto i = static_cast<std::size_t>(it - v.begin()) - 1;
  return {i, (t - v[i].time_s) / (v[i + 1].time_s - v[i].time_s)};
}
double lerp(double a, double b, double w) { return a + w * (b - a); }

// --- hand-made records ---

void add_record(Bytes& out, std::uint64_t stamp_us, const Bytes& frame) {
  for (int i = 7; i >= 0; --i) out.push_back(static_cast<std::uint8_t>(stamp_us >> (8 * i)));
  out.insert(out.end(), frame.begin(), frame.end());
}

template <class M>
Bytes v2(const M& m, std::uint8_t sysid = 1, std::uint8_t compid = 1) {
  return mav::encode(m, {.seq = 0, .sysid = sysid, .compid = compid});
}

// A MAVLink 1 frame (the codec writes v2 only): the base fields, checksum with CRC_EXTRA.
template <class M>
Bytes v1(const M& m, std::uint8_t sysid = 1, std::uint8_t compid = 1) {
  const auto payload = mav::pack(m);
  Bytes f{mav::kStxV1, static_cast<std::uint8_t>(M::kBaseLength), 0, sysid, compid,
          static_cast<std::uint8_t>(M::kId)};
  f.insert(f.end(), payload.begin(), payload.begin() + M::kBaseLength);
  std::uint16_t crc = mav::crc_accumulate(std::span(f).subspan(1));
  crc = mav::crc_accumulate(M::kCrcExtra, crc);
  f.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  f.push_back(static_cast<std::uint8_t>(crc >> 8));
  return f;
}

// A v2 frame of an id flyloc does not know (SYS_STATUS, 1), 31 bytes of `fill`.
Bytes unknown_v2(std::uint8_t fill = 0x42) {
  return mav::encode_frame({}, 1, 124, Bytes(31, fill));
}

mav::GlobalPositionInt gpi(std::uint32_t t_ms, double lat, double lon, double alt_m,
                           double rel_m) {
  return {.time_boot_ms = t_ms,
          .lat = static_cast<std::int32_t>(std::lround(lat * 1e7)),
          .lon = static_cast<std::int32_t>(std::lround(lon * 1e7)),
          .alt = static_cast<std::int32_t>(std::lround(alt_m * 1e3)),
          .relative_alt = static_cast<std::int32_t>(std::lround(rel_m * 1e3)),
          .vx = 0, .vy = 0, .vz = 0, .hdg = 0};
}
mav::Attitude att(std::uint32_t t_ms, float roll, float pitch, float yaw) {
  return {.time_boot_ms = t_ms, .roll = roll, .pitch = pitch, .yaw = yaw,
          .rollspeed = 0, .pitchspeed = 0, .yawspeed = 0};
}

constexpr std::uint64_t kT0 = 1700000000000000ull;  // µs, 2023-11-14

FlightLog parse(const Bytes& b, const TlogOptions& o = {}, TlogStats* st = nullptr) {
  return parse_tlog(b, "mem.tlog", o, st);
}

// --- the cuav flight (README section 5) ---

TEST(TlogCuav, FirstRecordsAreTheReadmes) {
  TlogStats st;
  const FlightLog log = read_tlog(kCuav, {}, &st);
  EXPECT_EQ(log.format, "tlog");
  EXPECT_EQ(log.time_axis, LogTime::kUnix);
  EXPECT_EQ(st.sysid, 2);  // README: vehicle sysid 2; ground stations 254 and 255
  ASSERT_FALSE(log.attitudes.empty());
  ASSERT_FALSE(log.positions.empty());

  // ATTITUDE at record time 1478994346.665296 s: time_boot_ms 70563, roll -0.043143 rad,
  // pitch 0.019626 rad, yaw -0.544195 rad.
  const LogAttitude& a = log.attitudes.front();
  EXPECT_NEAR(a.time_s, 1478994346.665296, 1e-6);
  EXPECT_EQ(a.place.message, "ATTITUDE");
  const Euler e = euler_of(a.q_ned_frd);
  EXPECT_NEAR(e.roll, -0.043143, 5e-7);
  EXPECT_NEAR(e.pitch, 0.019626, 5e-7);
  EXPECT_NEAR(e.yaw, -0.544195, 5e-7);

  // GLOBAL_POSITION_INT at 1478994346.666760 s: time_boot_ms 70600, lat -353624264,
  // lon 1491653047, alt 594460 mm, relative_alt 89 mm.
  const LogPosition& p = log.positions.front();
  EXPECT_NEAR(p.time_s, 1478994346.666760, 1e-6);
  EXPECT_EQ(p.place.message, "GLOBAL_POSITION_INT");
  ASSERT_TRUE(p.geodetic.has_value());
  EXPECT_NEAR(p.geodetic->lat_deg, -35.3624264, 1e-12);
  EXPECT_NEAR(p.geodetic->lon_deg, 149.1653047, 1e-12);
  EXPECT_NEAR(p.geodetic->alt_m, 594.460, 1e-9);
  ASSERT_TRUE(p.relative_alt_m.has_value());
  EXPECT_NEAR(*p.relative_alt_m, 0.089, 1e-9);
  EXPECT_FALSE(p.local_ned.has_value());
  EXPECT_TRUE(log.gimbal.empty());  // no MOUNT_STATUS or gimbal messages in this log
}

TEST(TlogCuav, BootClockGivesTimeBootMs) {
  TlogStats st;
  const FlightLog log = read_tlog(kCuav, {.clock = TlogClock::kBoot}, &st);
  EXPECT_EQ(log.time_axis, LogTime::kBoot);
  ASSERT_FALSE(log.attitudes.empty());
  ASSERT_FALSE(log.positions.empty());
  EXPECT_DOUBLE_EQ(log.attitudes.front().time_s, 70.563);
  EXPECT_DOUBLE_EQ(log.positions.front().time_s, 70.600);
  EXPECT_EQ(st.boots, 1);
  EXPECT_EQ(st.boot_kept, 1);
}

TEST(TlogCuav, CountsAndVersionsAreContentsMds) {
  TlogStats st;
  const FlightLog log = read_tlog(kCuav, {}, &st);
  // CONTENTS.md: 32078 packets; MAVLink versions {2: 31987, 1: 91}.
  EXPECT_EQ(st.records, 32078);
  EXPECT_EQ(st.v2_records, 31987);
  EXPECT_EQ(st.v1_records, 91);
  EXPECT_EQ(st.decoded["GLOBAL_POSITION_INT"], 1098);
  EXPECT_EQ(st.decoded["ATTITUDE"], 1088);
  EXPECT_EQ(st.decoded["HOME_POSITION"], 3096);
  EXPECT_EQ(st.decoded["HEARTBEAT"], 1156);
  EXPECT_EQ(st.decoded["COMMAND_LONG"], 7);
  EXPECT_EQ(st.decoded["COMMAND_ACK"], 4);
  EXPECT_EQ(st.bad_crc, 0);
  EXPECT_EQ(st.garbage_bytes, 0);
  EXPECT_EQ(st.truncated_bytes, 0);
  EXPECT_EQ(st.positions_by_sysid, (std::map<int, std::int64_t>{{2, 1098}}));
  // Every GLOBAL_POSITION_INT and ATTITUDE of the vehicle is kept (fixed, with AMSL, in order).
  EXPECT_EQ(log.positions.size(), 1098u);
  EXPECT_EQ(log.attitudes.size(), 1088u);
  // Record times 2016-11-12T23:45:42.325199Z .. 23:47:54.414504Z.
  EXPECT_GE(log.positions.front().time_s, unix_s(2016, 11, 12, 23, 45, 42.325199) - 1e-6);
  EXPECT_LE(log.positions.back().time_s, unix_s(2016, 11, 12, 23, 47, 54.414504) + 1e-6);
  // CONTENTS.md value ranges: alt 592.51 .. 698.07 m, relative_alt 0.0 .. 105.39 m.
  const auto [lo, hi] = std::minmax_element(
      log.positions.begin(), log.positions.end(),
      [](const LogPosition& a, const LogPosition& b) {
        return a.geodetic->alt_m < b.geodetic->alt_m;
      });
  EXPECT_NEAR(lo->geodetic->alt_m, 592.51, 0.005);
  EXPECT_NEAR(hi->geodetic->alt_m, 698.07, 0.005);
}

TEST(TlogCuav, PoseAtTheImageTimesIsTheReadmesInterpolation) {
  // README section 5: linear interpolation of the tlog at the image names' UTC times.
  struct Row {
    double ss, lat, lon, alt, rel, roll, pitch, yaw;
  };
  const Row rows[] = {{51.20, -35.3623006, 149.1651794, 610.34, 17.66, -4.3, 6.7, -62.4},
                      {51.60, -35.3622880, 149.1651476, 611.29, 18.61, -3.5, 6.6, -66.1},
                      {52.13, -35.3622696, 149.1651034, 612.36, 19.68, -3.5, 6.7, -70.1}};
  const FlightLog log = read_tlog(kCuav);
  for (const Row& r : rows) {
    SCOPED_TRACE(r.ss);
    const double t = unix_s(2016, 11, 12, 23, 46, r.ss);
    const auto [i, w] = bracket(log.positions, t);
    const LogPosition &p0 = log.positions[i], &p1 = log.positions[i + 1];
    // To the printed precision: half a unit of the last digit (and a little for rounding).
    EXPECT_NEAR(lerp(p0.geodetic->lat_deg, p1.geodetic->lat_deg, w), r.lat, 0.51e-7);
    EXPECT_NEAR(lerp(p0.geodetic->lon_deg, p1.geodetic->lon_deg, w), r.lon, 0.51e-7);
    EXPECT_NEAR(lerp(p0.geodetic->alt_m, p1.geodetic->alt_m, w), r.alt, 0.0051);
    EXPECT_NEAR(lerp(*p0.relative_alt_m, *p1.relative_alt_m, w), r.rel, 0.0051);
    const auto [j, u] = bracket(log.attitudes, t);
    const Euler e0 = euler_of(log.attitudes[j].q_ned_frd);
    const Euler e1 = euler_of(log.attitudes[j + 1].q_ned_frd);
    EXPECT_NEAR(lerp(e0.roll, e1.roll, u) * kRadToDeg, r.roll, 0.051);
    EXPECT_NEAR(lerp(e0.pitch, e1.pitch, u) * kRadToDeg, r.pitch, 0.051);
    EXPECT_NEAR(lerp(e0.yaw, e1.yaw, u) * kRadToDeg, r.yaw, 0.051);
  }
}

// --- dronekit: three sources, msgid 142, MOUNT_STATUS, a reboot (README section 2) ---

TEST(TlogDronekit, CountsAreContentsMds) {
  TlogStats st;
  const FlightLog log = read_tlog(kDronekit, {}, &st);
  // 76,791 packets, MAVLink v1 only.
  EXPECT_EQ(st.records, 76791);
  EXPECT_EQ(st.v1_records, 76791);
  EXPECT_EQ(st.decoded["GLOBAL_POSITION_INT"], 2833);
  EXPECT_EQ(st.decoded["ATTITUDE"], 2829);
  EXPECT_EQ(st.decoded["MOUNT_STATUS"], 2825);  // all pass the checksum with CRC_EXTRA 134
  EXPECT_EQ(st.decoded["HEARTBEAT"], 2421);
  EXPECT_EQ(st.decoded["LOCAL_POSITION_NED"], 1161);
  EXPECT_EQ(st.decoded["COMMAND_LONG"], 4);
  EXPECT_EQ(st.decoded["COMMAND_ACK"], 2);
  // The ground station's 1314 frames of msgid 142 with a 5-byte payload: skipped by length.
  EXPECT_EQ(st.unknown_ids[142], 1314);
  EXPECT_EQ(st.bad_crc, 0);
  EXPECT_EQ(st.garbage_bytes, 0);
  // The file (2,723,840 bytes = 665 blocks of 4 KiB) ends 19 bytes into a HEARTBEAT record.
  EXPECT_EQ(st.truncated_bytes, 19);
  EXPECT_EQ(log.skipped.at("truncated"), 1);
  EXPECT_EQ(st.sysid, 1);
  EXPECT_EQ(st.compid, 1);
  EXPECT_EQ(st.boots, 2);
  EXPECT_EQ(st.boot_kept, 0);
  // Every position decoded is kept or counted. The skips, counted independently of this reader
  // (a Python scan of the file): lat = lon = 0 in 149, alt == relative_alt before the AMSL
  // origin in 266 (in both boots).
  EXPECT_EQ(log.skipped.at("no_fix"), 149);
  EXPECT_EQ(log.skipped.at("no_amsl"), 266);
  EXPECT_EQ(static_cast<std::int64_t>(log.positions.size()), 2833 - 149 - 266);
  EXPECT_EQ(log.attitudes.size(), 2829u);
  EXPECT_EQ(log.gimbal.size(), 2825u);
}

TEST(TlogDronekit, NoAmslSamplesAreSkippedSoTheAltitudeDoesNotJump) {
  const FlightLog log = read_tlog(kDronekit);
  // CONTENTS.md: alt 0.19 .. 602.94 m over all samples; the low ones are relative_alt before the
  // AMSL origin. What is kept is AMSL, over the CMAC field (about 585 m), without a jump.
  double max_step = 0;
  for (std::size_t i = 1; i < log.positions.size(); ++i) {
    max_step = std::max(max_step, std::abs(log.positions[i].geodetic->alt_m -
                                           log.positions[i - 1].geodetic->alt_m));
  }
  EXPECT_LT(max_step, 5.0);
  for (const LogPosition& p : log.positions) {
    EXPECT_GT(p.geodetic->alt_m, 580.0);
    EXPECT_NEAR(p.geodetic->lat_deg, -35.3622, 0.0005);  // README: around -35.3622 S 149.1657 E
    EXPECT_NEAR(p.geodetic->lon_deg, 149.1657, 0.0005);
  }
  EXPECT_NEAR(std::max_element(log.positions.begin(), log.positions.end(),
                               [](const LogPosition& a, const LogPosition& b) {
                                 return a.geodetic->alt_m < b.geodetic->alt_m;
                               })->geodetic->alt_m,
              602.94, 0.005);
}

TEST(TlogDronekit, MountStatusIsTheGimbalRelativeToTheAirframe) {
  const FlightLog log = read_tlog(kDronekit);
  ASSERT_EQ(log.gimbal.size(), 2825u);
  // README: pointing_a (pitch) -20.9 .. 48.6 deg, pointing_b (roll) -61.9 .. 15.8 deg.
  double roll_lo = 1e9, roll_hi = -1e9, pitch_lo = 1e9, pitch_hi = -1e9;
  for (const LogGimbal& g : log.gimbal) {
    EXPECT_EQ(g.reference, GimbalReference::kBody);
    EXPECT_EQ(g.place.message, "MOUNT_STATUS");
    const Euler e = euler_of(g.q);
    roll_lo = std::min(roll_lo, e.roll), roll_hi = std::max(roll_hi, e.roll);
    pitch_lo = std::min(pitch_lo, e.pitch), pitch_hi = std::max(pitch_hi, e.pitch);
    EXPECT_NEAR(e.yaw, 0.0, 1e-9);  // pointing_c is 0 throughout
  }
  EXPECT_NEAR(pitch_lo * kRadToDeg, -20.9, 0.051);
  EXPECT_NEAR(pitch_hi * kRadToDeg, 48.6, 0.051);
  EXPECT_NEAR(roll_lo * kRadToDeg, -61.9, 0.051);
  EXPECT_NEAR(roll_hi * kRadToDeg, 15.8, 0.051);
  EXPECT_FALSE(log.notes.empty());
  // The option says what a log's mount driver reports.
  const FlightLog earth =
      read_tlog(kDronekit, {.mount_status_reference = GimbalReference::kEarthVehicleYaw});
  EXPECT_EQ(earth.gimbal.front().reference, GimbalReference::kEarthVehicleYaw);
}

TEST(TlogDronekit, TheRebootKeepsReceiveTimeMonotonicAndOneBootOnTheBootClock) {
  // README: at 00:30:57 UTC time_boot_ms drops from 279402 to 18951 (ATTITUDE).
  const double reboot_s = unix_s(2015, 7, 5, 0, 30, 57);
  const FlightLog receive = read_tlog(kDronekit);
  ASSERT_FALSE(receive.attitudes.empty());
  EXPECT_LT(receive.attitudes.front().time_s, reboot_s - 60);  // both boots, one axis
  EXPECT_GT(receive.attitudes.back().time_s, reboot_s + 60);

  TlogStats st;
  const FlightLog boot = read_tlog(kDronekit, {.clock = TlogClock::kBoot}, &st);
  EXPECT_EQ(st.boots, 2);
  EXPECT_EQ(st.boot_kept, 2);  // the second boot has most positions (and is the later)
  ASSERT_FALSE(boot.attitudes.empty());
  EXPECT_DOUBLE_EQ(boot.attitudes.front().time_s, 18.951);
  for (std::size_t i = 1; i < boot.attitudes.size(); ++i) {
    ASSERT_GT(boot.attitudes[i].time_s, boot.attitudes[i - 1].time_s);
  }
  // The first boot's samples are counted, not mixed in: counted independently, boot 1 keeps 244
  // positions and 641 attitudes, boot 2 2174 and 2188.
  EXPECT_EQ(boot.positions.size(), 2174u);
  EXPECT_EQ(boot.attitudes.size(), 2188u);
  EXPECT_GE(boot.skipped.at("other_boot"), 244 + 641);
  const LogAttitude* after = nullptr;
  for (const LogAttitude& a : receive.attitudes) {
    if (a.place.index == boot.attitudes.front().place.index) after = &a;
  }
  ASSERT_NE(after, nullptr);
  EXPECT_GE(after->time_s, reboot_s);
  EXPECT_LT(after->time_s, reboot_s + 1);
  // The gimbal (MOUNT_STATUS has no time) is on the same boot clock.
  ASSERT_FALSE(boot.gimbal.empty());
  EXPECT_GT(boot.gimbal.front().time_s, 18.0);
  EXPECT_LT(boot.gimbal.back().time_s, boot.attitudes.back().time_s + 1.0);
  ASSERT_FALSE(boot.notes.empty());
  EXPECT_NE(boot.notes.front().find("boot 2 of 2"), std::string::npos) << boot.notes.front();
}

// --- the VTOL SITL log: a step back of 1.4 s is not a reboot ---

TEST(TlogVtol, ASmallStepBackIsDroppedNotABoot) {
  TlogStats st;
  const FlightLog receive = read_tlog(kVtol, {}, &st);
  EXPECT_EQ(st.records, 23894);
  EXPECT_EQ(st.v1_records, 23894);
  EXPECT_EQ(st.decoded["GLOBAL_POSITION_INT"], 807);
  EXPECT_EQ(st.decoded["ATTITUDE"], 888);
  EXPECT_EQ(st.decoded["HOME_POSITION"], 6);
  EXPECT_EQ(st.decoded["HEARTBEAT"], 199);
  EXPECT_EQ(st.decoded["COMMAND_ACK"], 6);
  EXPECT_EQ(receive.positions.size(), 807u);  // receive time does not step back
  EXPECT_EQ(receive.attitudes.size(), 888u);
  // CONTENTS.md value ranges.
  for (const LogPosition& p : receive.positions) {
    EXPECT_GE(p.geodetic->lat_deg, -35.364806 - 1e-7);
    EXPECT_LE(p.geodetic->lat_deg, -35.360757 + 1e-7);
    EXPECT_GE(p.geodetic->lon_deg, 149.163919 - 1e-7);
    EXPECT_LE(p.geodetic->lon_deg, 149.165879 + 1e-7);
    EXPECT_GE(*p.relative_alt_m, -2.679 - 1e-3);
    EXPECT_LE(*p.relative_alt_m, 63.35 + 1e-3);
  }
  for (const LogAttitude& a : receive.attitudes) {
    const Euler e = euler_of(a.q_ned_frd);
    EXPECT_GE(e.roll * kRadToDeg, -46.534461 - 1e-4);
    EXPECT_LE(e.roll * kRadToDeg, 48.25808 + 1e-4);
  }

  TlogStats bst;
  const FlightLog boot = read_tlog(kVtol, {.clock = TlogClock::kBoot}, &bst);
  EXPECT_EQ(bst.boots, 1);
  EXPECT_TRUE(boot.notes.empty());
  // 611.941 s -> 610.541 s: the samples until the clock passes its old value are dropped
  // (counted independently: 3 positions, 2 attitudes).
  EXPECT_EQ(boot.positions.size(), 804u);
  EXPECT_EQ(boot.attitudes.size(), 886u);
  EXPECT_EQ(boot.skipped.at("time_back"), 5);
}

// --- hand-made records ---

TEST(TlogParse, PairsEachFrameWithItsRecordStampThroughGarbage) {
  Bytes b;
  add_record(b, kT0 + 0, v1(att(1000, 0.1f, 0.0f, 0.0f)));
  b.insert(b.end(), {0x00, 0xFE, 0x13, 0xFD});  // garbage with start bytes
  add_record(b, kT0 + 10000, v2(gpi(1010, 45.0, 7.0, 300.0, 10.0)));
  Bytes bad = v2(att(1020, 0.2f, 0.0f, 0.0f));
  bad[12] ^= 0xFF;  // payload corrupted: the checksum no longer matches
  add_record(b, kT0 + 20000, bad);
  add_record(b, kT0 + 30000, unknown_v2(mav::kStxV2));  // skipped by length, start bytes inside
  add_record(b, kT0 + 40000, v2(att(1040, 0.4f, 0.0f, 0.0f)));
  add_record(b, kT0 + 50000, v1(gpi(1050, 45.0001, 7.0, 301.0, 11.0)));
  TlogStats st;
  const FlightLog log = parse(b, {}, &st);
  ASSERT_EQ(log.attitudes.size(), 2u);
  EXPECT_NEAR(log.attitudes[0].time_s, 1700000000.0, 1e-6);
  EXPECT_NEAR(euler_of(log.attitudes[0].q_ned_frd).roll, 0.1, 1e-7);
  EXPECT_NEAR(log.attitudes[1].time_s, 1700000000.04, 1e-6);
  EXPECT_NEAR(euler_of(log.attitudes[1].q_ned_frd).roll, 0.4, 1e-7);
  ASSERT_EQ(log.positions.size(), 2u);
  EXPECT_NEAR(log.positions[0].time_s, 1700000000.01, 1e-6);
  EXPECT_NEAR(log.positions[1].time_s, 1700000000.05, 1e-6);
  EXPECT_NEAR(log.positions[1].geodetic->lat_deg, 45.0001, 1e-9);
  EXPECT_EQ(st.records, 5);  // the corrupted one is not a record
  EXPECT_EQ(st.v1_records, 2);
  EXPECT_EQ(st.v2_records, 3);
  EXPECT_EQ(st.unknown_ids[1], 1);
  EXPECT_GE(st.bad_crc, 1);
  // Garbage: the 4 bytes, and the corrupted record's 8 + 38 bytes, a byte at a time.
  EXPECT_EQ(st.garbage_bytes, 4 + 8 + static_cast<std::int64_t>(bad.size()));
  EXPECT_EQ(st.truncated_bytes, 0);
  EXPECT_EQ(log.skipped.at("unknown_id"), 1);
  EXPECT_EQ(log.attitudes[1].place.index, 4);  // 1-based record number
}

TEST(TlogParse, AnUnknownIdInGarbageDoesNotSwallowTheRecordsAfterIt) {
  // A false record (a stamp's worth of noise, a v1 start byte, length 200, an unknown id) whose
  // length would jump over the real records: no record starts where it ends, so it is garbage.
  Bytes b(8, 0x11);
  b.insert(b.end(), {mav::kStxV1, 200, 0, 1, 1, 99});
  for (int i = 0; i < 5; ++i) add_record(b, kT0 + 1000u * i, v2(att(100u * i, 0.0f, 0.0f, 0.0f)));
  TlogStats st;
  const FlightLog log = parse(b, {}, &st);
  EXPECT_EQ(log.attitudes.size(), 5u);
  EXPECT_EQ(st.garbage_bytes, 14);
  EXPECT_TRUE(st.unknown_ids.empty());
}

TEST(TlogParse, SignedFramesAreRead) {
  Bytes f = v2(att(5, 0.3f, 0.0f, 0.0f));
  // Signed: the flag is in the checksummed header, so re-checksum, then 13 signature bytes.
  f[2] = mav::kIncompatFlagSigned;
  const std::size_t crc_at = f.size() - 2;
  std::uint16_t crc = mav::crc_accumulate(std::span(f).subspan(1, crc_at - 1));
  crc = mav::crc_accumulate(mav::Attitude::kCrcExtra, crc);
  f[crc_at] = static_cast<std::uint8_t>(crc & 0xFF);
  f[crc_at + 1] = static_cast<std::uint8_t>(crc >> 8);
  f.insert(f.end(), 13, 0xA5);
  Bytes b;
  add_record(b, kT0, f);
  add_record(b, kT0 + 1000, v2(gpi(6, 1.0, 2.0, 3.0, 0.5)));
  TlogStats st;
  const FlightLog log = parse(b, {}, &st);
  EXPECT_EQ(st.signed_records, 1);
  ASSERT_EQ(log.attitudes.size(), 1u);
  EXPECT_NEAR(euler_of(log.attitudes[0].q_ned_frd).roll, 0.3, 1e-7);
  EXPECT_EQ(log.positions.size(), 1u);
}

TEST(TlogParse, ALastRecordCutShortIsCountedAsTruncated) {
  Bytes b;
  add_record(b, kT0, v2(att(1, 0.0f, 0.0f, 0.0f)));
  add_record(b, kT0 + 1, v2(gpi(2, 1.0, 2.0, 3.0, 0.5)));
  const std::size_t whole = b.size();
  for (std::size_t cut = 1; cut < 8 + 20; ++cut) {  // inside the stamp, the header, the payload
    SCOPED_TRACE(cut);
    const Bytes c(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(whole - cut));
    TlogStats st;
    const FlightLog log = parse(c, {}, &st);
    EXPECT_EQ(log.attitudes.size(), 1u);
    EXPECT_TRUE(log.positions.empty());
    const std::size_t last = whole - cut - (8 + v2(att(1, 0.0f, 0.0f, 0.0f)).size());
    EXPECT_EQ(st.truncated_bytes, static_cast<std::int64_t>(last));
    EXPECT_EQ(st.garbage_bytes, 0);
  }
}

TEST(TlogParse, ALengthPastTheEndIsNeverRead) {
  Bytes b;
  add_record(b, kT0, v2(att(1, 0.0f, 0.0f, 0.0f)));
  add_record(b, kT0 + 1, {mav::kStxV2, 255, 0, 0, 0, 1, 1, 30, 0, 0, 1, 2, 3});  // says 255 bytes
  TlogStats st;
  const FlightLog log = parse(b, {}, &st);
  EXPECT_EQ(log.attitudes.size(), 1u);
  EXPECT_EQ(st.truncated_bytes, 8 + 13);
}

TEST(TlogParse, BadValuesAreSkippedAndCounted) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Bytes b;
  add_record(b, kT0 + 0, v2(att(1, nan, 0.0f, 0.0f)));
  add_record(b, kT0 + 1, v2(att(2, 0.0f, 0.0f, 0.0f)));
  add_record(b, kT0 + 2, v2(gpi(3, 0.0, 0.0, 0.0, 0.0)));   // no fix
  add_record(b, kT0 + 3, v2(gpi(4, 95.0, 7.0, 300.0, 0.0)));  // latitude past the pole
  add_record(b, kT0 + 4, v2(gpi(5, 45.0, 7.0, 300.0, 0.0)));
  add_record(b, kT0 + 4, v2(gpi(6, 45.0, 7.0, 300.0, 0.0)));  // the same receive time
  const FlightLog log = parse(b);
  EXPECT_EQ(log.attitudes.size(), 1u);
  EXPECT_EQ(log.positions.size(), 1u);
  EXPECT_EQ(log.skipped.at("bad_value"), 2);
  EXPECT_EQ(log.skipped.at("no_fix"), 1);
  EXPECT_EQ(log.skipped.at("time_back"), 1);
}

TEST(TlogParse, NoAmslUntilTheOriginAndASeaLevelHomeKeptWithANote) {
  Bytes b;  // alt == relative_alt until the origin arrives, then AMSL
  add_record(b, kT0 + 0, v2(gpi(100, 45.0, 7.0, 1.0, 1.0)));
  add_record(b, kT0 + 1, v2(gpi(200, 45.0, 7.0, 2.0, 2.0)));
  add_record(b, kT0 + 2, v2(gpi(300, 45.0, 7.0, 502.0, 2.0)));
  add_record(b, kT0 + 3, v2(gpi(400, 45.0, 7.0, 503.0, 3.0)));
  const FlightLog log = parse(b);
  ASSERT_EQ(log.positions.size(), 2u);
  EXPECT_NEAR(log.positions[0].geodetic->alt_m, 502.0, 1e-9);
  EXPECT_EQ(log.skipped.at("no_amsl"), 2);
  EXPECT_TRUE(log.notes.empty());

  Bytes sea;  // home at sea level: alt == relative_alt throughout, nothing to tell them apart
  add_record(sea, kT0 + 0, v2(gpi(100, 45.0, 7.0, 1.0, 1.0)));
  add_record(sea, kT0 + 1, v2(gpi(200, 45.0, 7.0, 2.0, 2.0)));
  const FlightLog kept = parse(sea);
  EXPECT_EQ(kept.positions.size(), 2u);
  EXPECT_EQ(kept.skipped.count("no_amsl"), 0u);
  ASSERT_EQ(kept.notes.size(), 1u);
  EXPECT_NE(kept.notes[0].find("sea level"), std::string::npos);
}

TEST(TlogParse, TheVehicleIsTheSystemWithMostPositionsOrTheOneAsked) {
  Bytes b;
  for (std::uint32_t i = 0; i < 3; ++i) {
    add_record(b, kT0 + 10 * i, v2(gpi(i, 45.0, 7.0, 300.0, 0.0), 7));
    add_record(b, kT0 + 10 * i + 1, v2(att(i, 0.0f, 0.0f, 1.0f), 7));
  }
  add_record(b, kT0 + 100, v2(gpi(50, -35.0, 149.0, 600.0, 0.0), 3));
  add_record(b, kT0 + 101, v2(att(50, 0.0f, 0.0f, -1.0f), 3));
  TlogStats st;
  const FlightLog log = parse(b, {}, &st);
  EXPECT_EQ(st.sysid, 7);
  EXPECT_EQ(log.positions.size(), 3u);
  EXPECT_EQ(st.positions_by_sysid, (std::map<int, std::int64_t>{{3, 1}, {7, 3}}));
  ASSERT_EQ(log.notes.size(), 1u);  // the choice is said
  const FlightLog three = parse(b, {.sysid = 3});
  ASSERT_EQ(three.positions.size(), 1u);
  EXPECT_NEAR(three.positions[0].geodetic->lat_deg, -35.0, 1e-9);
  EXPECT_NEAR(euler_of(three.attitudes.at(0).q_ned_frd).yaw, -1.0, 1e-7);
  EXPECT_TRUE(three.notes.empty());
  try {
    (void)parse(b, {.sysid = 9});
    FAIL() << "a system that sent nothing";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "sysid");
    EXPECT_NE(std::string(e.what()).find("7 (3)"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)parse(b, {.sysid = 0}), InputError);
  EXPECT_THROW((void)parse(b, {.sysid = 256}), InputError);
  EXPECT_FALSE((TlogOptions{.sysid = 0}).validate().empty());
  EXPECT_TRUE((TlogOptions{.sysid = 255}).validate().empty());
}

TEST(TlogParse, AttitudeQuaternionIsPreferredToAttitude) {
  const double h = std::sqrt(0.5);
  Bytes b;
  add_record(b, kT0 + 0, v2(att(10, 0.0f, 0.0f, 1.0f)));
  add_record(b, kT0 + 1, v2(mav::AttitudeQuaternion{.time_boot_ms = 11,
                                                    .q1 = static_cast<float>(h), .q2 = 0, .q3 = 0,
                                                    .q4 = static_cast<float>(h), .rollspeed = 0,
                                                    .pitchspeed = 0, .yawspeed = 0,
                                                    .repr_offset_q = {}}));
  add_record(b, kT0 + 2, v2(att(20, 0.0f, 0.0f, 1.0f)));
  const FlightLog log = parse(b);
  ASSERT_EQ(log.attitudes.size(), 1u);
  EXPECT_EQ(log.attitudes[0].place.message, "ATTITUDE_QUATERNION");
  EXPECT_NEAR(euler_of(log.attitudes[0].q_ned_frd).yaw, kPi / 2, 1e-6);  // nose east
}

TEST(TlogParse, AttitudeEulerIsZyxInNed) {
  // Yaw 90 deg then pitch 30 deg: the nose points east and up; body x in NED is (0, cos, -sin).
  Bytes b;
  add_record(b, kT0, v2(att(1, 0.0f, static_cast<float>(kPi / 6), static_cast<float>(kPi / 2))));
  const FlightLog log = parse(b);
  const Vec3 nose = log.attitudes.at(0).q_ned_frd * Vec3::UnitX();
  EXPECT_NEAR(nose.x(), 0.0, 1e-6);
  EXPECT_NEAR(nose.y(), std::cos(kPi / 6), 1e-6);
  EXPECT_NEAR(nose.z(), -0.5, 1e-6);
}

TEST(TlogParse, GimbalDeviceFlagsGiveTheReference) {
  const auto status = [](std::uint32_t t, std::uint16_t flags) {
    return mav::GimbalDeviceAttitudeStatus{.target_system = 0, .target_component = 0,
                                           .time_boot_ms = t, .flags = flags,
                                           .q = {1.0f, 0.0f, 0.0f, 0.0f},
                                           .angular_velocity_x = 0, .angular_velocity_y = 0,
                                           .angular_velocity_z = 0, .failure_flags = 0,
                                           .delta_yaw = 0, .delta_yaw_velocity = 0,
                                           .gimbal_device_id = 0};
  };
  Bytes b;
  add_record(b, kT0 + 0, v2(att(1, 0.0f, 0.0f, 0.0f)));
  add_record(b, kT0 + 1000, v2(status(1, 64), 1, 154));       // YAW_IN_EARTH_FRAME
  add_record(b, kT0 + 2000, v2(status(2, 32), 1, 154));       // YAW_IN_VEHICLE_FRAME
  add_record(b, kT0 + 3000, v2(status(3, 16), 1, 154));       // neither; YAW_LOCK: earth
  add_record(b, kT0 + 4000, v2(status(4, 0), 1, 154));        // neither: vehicle frame
  add_record(b, kT0 + 5000, v2(status(5, 64 | 32), 1, 154));  // both: not allowed
  mav::GimbalDeviceAttitudeStatus unknown = status(6, 32);
  unknown.q = {std::nanf(""), std::nanf(""), std::nanf(""), std::nanf("")};
  add_record(b, kT0 + 6000, v2(unknown, 1, 154));
  add_record(b, kT0 + 7000, v2(mav::MountStatus{}, 1, 1));  // ignored: the device says more
  const FlightLog log = parse(b);
  ASSERT_EQ(log.gimbal.size(), 4u);
  EXPECT_EQ(log.gimbal[0].reference, GimbalReference::kEarth);
  EXPECT_EQ(log.gimbal[1].reference, GimbalReference::kEarthVehicleYaw);
  EXPECT_EQ(log.gimbal[2].reference, GimbalReference::kEarth);
  EXPECT_EQ(log.gimbal[3].reference, GimbalReference::kEarthVehicleYaw);
  EXPECT_EQ(log.skipped.at("bad_value"), 2);
  EXPECT_EQ(log.gimbal[0].place.message, "GIMBAL_DEVICE_ATTITUDE_STATUS");
}

TEST(TlogParse, MountStatusAnglesAndTheBootClock) {
  Bytes b;
  add_record(b, kT0 + 500000, v2(mav::MountStatus{}, 1, 1));  // before any autopilot time
  add_record(b, kT0 + 1000000, v2(att(20000, 0.0f, 0.0f, 0.0f)));
  // pitch -30 deg (down), roll 10 deg, yaw 45 deg, received 0.25 s after the attitude.
  add_record(b, kT0 + 1250000, v2(mav::MountStatus{.target_system = 0, .target_component = 0,
                                                   .pointing_a = -3000, .pointing_b = 1000,
                                                   .pointing_c = 4500, .mount_mode = 0}));
  add_record(b, kT0 + 2000000, v2(att(21000, 0.0f, 0.0f, 0.0f)));
  const FlightLog boot = parse(b, {.clock = TlogClock::kBoot});
  ASSERT_EQ(boot.gimbal.size(), 1u);
  EXPECT_NEAR(boot.gimbal[0].time_s, 20.25, 1e-6);  // on the autopilot's clock
  EXPECT_EQ(boot.skipped.at("no_clock"), 1);
  const Euler e = euler_of(boot.gimbal[0].q);
  EXPECT_NEAR(e.pitch * kRadToDeg, -30.0, 1e-9);
  EXPECT_NEAR(e.roll * kRadToDeg, 10.0, 1e-9);
  EXPECT_NEAR(e.yaw * kRadToDeg, 45.0, 1e-9);
  EXPECT_EQ(boot.gimbal[0].reference, GimbalReference::kBody);
  const FlightLog receive = parse(b);
  ASSERT_EQ(receive.gimbal.size(), 2u);
  EXPECT_NEAR(receive.gimbal[1].time_s, 1700000001.25, 1e-6);
}

TEST(TlogParse, TheBootClockKeepsTheBootWithMostPositionsTheLaterOfEquals) {
  const auto flight = [](Bytes& b, std::uint64_t t0, std::uint32_t boot_ms, int n) {
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::uint32_t>(i);
      add_record(b, t0 + 100000u * k, v2(gpi(boot_ms + 100 * k, 45.0, 7.0, 300.0, 0.0)));
      add_record(b, t0 + 100000u * k + 1, v2(att(boot_ms + 100 * k, 0.0f, 0.0f, 0.0f)));
    }
  };
  Bytes b;
  flight(b, kT0, 600000, 5);             // boot 1: 5 positions from 600 s
  flight(b, kT0 + 10000000, 3000, 3);    // a reboot: 3 from 3 s
  TlogStats st;
  const FlightLog log = parse(b, {.clock = TlogClock::kBoot}, &st);
  EXPECT_EQ(st.boots, 2);
  EXPECT_EQ(st.boot_kept, 1);
  EXPECT_EQ(log.positions.size(), 5u);
  EXPECT_DOUBLE_EQ(log.positions.front().time_s, 600.0);
  EXPECT_EQ(log.skipped.at("other_boot"), 6);

  Bytes tie;
  flight(tie, kT0, 600000, 3);
  flight(tie, kT0 + 10000000, 3000, 3);
  const FlightLog later = parse(tie, {.clock = TlogClock::kBoot}, &st);
  EXPECT_EQ(st.boot_kept, 2);
  EXPECT_DOUBLE_EQ(later.positions.front().time_s, 3.0);
  // The receive clock keeps both.
  EXPECT_EQ(parse(tie).positions.size(), 6u);
}

TEST(TlogParse, WhatIsNotATlogIsAnInputError) {
  const auto expect_error = [](const Bytes& b) {
    try {
      (void)parse(b);
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), "mem.tlog");
      EXPECT_EQ(e.line(), 0);
    }
  };
  expect_error({});
  expect_error(Bytes(1000, 0x00));
  Bytes text(200, 'a');
  expect_error(text);
  Bytes heartbeat_only;  // frames, but no position or attitude from anyone
  add_record(heartbeat_only, kT0, v2(mav::Heartbeat{}));
  expect_error(heartbeat_only);
  EXPECT_THROW((void)read_tlog("/nonexistent/flight.tlog"), InputError);
}

TEST(TlogParse, AStreamWithoutStampsIsMostlyGarbage) {
  // Raw MAVLink frames back to back: a frame is read only where the 8 bytes before it (the end
  // of the frame before) pass for a stamp, so at most every other frame, with a meaningless
  // time; the bytes between are passed over. The reader does not guess that stamps are missing.
  Bytes frames;
  for (std::uint32_t i = 0; i < 20; ++i) {
    const Bytes f = v2(att(i, 0.0f, 0.0f, 0.0f));
    frames.insert(frames.end(), f.begin(), f.end());
  }
  TlogStats st;
  try {
    const FlightLog log = parse(frames, {}, &st);
    EXPECT_LE(st.records, 10);
    EXPECT_LE(log.attitudes.size(), 10u);
    EXPECT_GE(st.garbage_bytes, 9 * 5);  // 13-byte frames: 5 bytes passed over between two read
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "mem.tlog");
  }
}

TEST(TlogParse, FourMegabytesAreReadWhole) {
  Bytes b;
  std::uint32_t t = 0;
  while (b.size() < 4u << 20) {
    add_record(b, kT0 + 1000u * t, v2(att(t, 0.1f, 0.2f, 0.3f)));
    add_record(b, kT0 + 1000u * t + 1, v2(gpi(t, 45.0, 7.0, 300.0, 1.0)));
    add_record(b, kT0 + 1000u * t + 2, unknown_v2());
    ++t;
  }
  const FlightLog log = parse(b);
  EXPECT_EQ(log.attitudes.size(), t);
  EXPECT_EQ(log.positions.size(), t);
}

}  // namespace
}  // namespace flyloc::flightlog
