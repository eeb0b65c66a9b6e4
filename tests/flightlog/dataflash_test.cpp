#include "flyloc/flightlog/dataflash.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "flyloc/core/error.hpp"
#include "flyloc/core/rotation.hpp"
#include "flyloc/flightlog/flight_log.hpp"
#include "flyloc/vehicle/ned_enu.hpp"

namespace flyloc::flightlog {
namespace {

const std::string kDir = std::string(FLYLOC_FLIGHTLOGS_DIR) + "/dataflash/";
const std::string kSpark = kDir + "spark404_dataflashlog_log.bin";
const std::string kErle = kDir + "erlerobot_pxf_plane_4-12-2014_329.BIN";

// Z-Y-X Euler angles of q_ned_frd in degrees (yaw in [0, 360) as ArduPilot logs it), written
// here from the rotation matrix rather than taken from the reader.
struct Euler {
  double roll, pitch, yaw;
};
Euler euler_deg(const Quat& q) {
  const Mat3 R = q.toRotationMatrix();
  double yaw = rad2deg(std::atan2(R(1, 0), R(0, 0)));
  if (yaw < 0) yaw += 360;
  return {rad2deg(std::atan2(R(2, 1), R(2, 2))), rad2deg(std::asin(-R(2, 0))), yaw};
}

// ---- An independent decode of the samples' first records ------------------------------------
// The offsets and layouts below were found once with a few lines of Python's `struct` over each
// file's own FMT records (the FMT bytes at the offsets in the comments), not with the reader;
// the test reads the same bytes again here and checks the reader against them.

struct Raw {
  std::vector<std::uint8_t> bytes;
  [[nodiscard]] std::uint64_t le(std::size_t at, std::size_t n) const {
    std::uint64_t v = 0;
    for (std::size_t k = 0; k < n; ++k) v |= std::uint64_t{bytes.at(at + k)} << (8 * k);
    return v;
  }
  [[nodiscard]] double i16(std::size_t at) const { return static_cast<std::int16_t>(le(at, 2)); }
  [[nodiscard]] double u16(std::size_t at) const { return static_cast<double>(le(at, 2)); }
  [[nodiscard]] double i32(std::size_t at) const { return static_cast<std::int32_t>(le(at, 4)); }
  [[nodiscard]] double u32(std::size_t at) const { return static_cast<double>(le(at, 4)); }
  [[nodiscard]] double u64(std::size_t at) const { return static_cast<double>(le(at, 8)); }
  [[nodiscard]] double f32(std::size_t at) const {
    const auto u = static_cast<std::uint32_t>(le(at, 4));
    float f = 0;
    std::memcpy(&f, &u, 4);
    return f;
  }
  void expect_header(std::size_t at, std::uint8_t type) const {
    ASSERT_EQ(bytes.at(at), 0xA3);
    ASSERT_EQ(bytes.at(at + 1), 0x95);
    ASSERT_EQ(bytes.at(at + 2), type);
  }
};

TEST(DataflashSpark404, CountsEveryMessageAsContentsSays) {
  DataflashCounts counts;
  const FlightLog log = read_dataflash(kSpark, {}, &counts);
  EXPECT_EQ(log.format, "dataflash");
  EXPECT_EQ(log.time_axis, LogTime::kBoot);
  EXPECT_EQ(counts.bytes, 699280);
  EXPECT_EQ(counts.fmt_definitions, 129);
  EXPECT_EQ(counts.records.at("FMT"), 129);
  EXPECT_EQ(counts.records.at("ATT"), 504);
  EXPECT_EQ(counts.records.at("GPS"), 254);
  EXPECT_EQ(counts.records.at("POS"), 504);
  EXPECT_EQ(counts.records.at("AHR2"), 504);
  EXPECT_EQ(counts.records.at("PARM"), 797);
  EXPECT_EQ(counts.records.at("IMU"), 1258);
  EXPECT_EQ(counts.records.at("MODE"), 1);
  EXPECT_EQ(counts.records.count("CAM"), 0u);  // defined, never logged
  EXPECT_EQ(counts.records.count("GMB1"), 0u);
  std::int64_t total = 0;
  for (const auto& [name, n] : counts.records) total += n;
  EXPECT_EQ(total, 17707);  // CONTENTS.md: 17707 records
  EXPECT_TRUE(log.skipped.empty());  // a clean file: nothing to resync, nothing out of order
  EXPECT_TRUE(log.gimbal.empty());
}

TEST(DataflashSpark404, PositionsComeFromPosAndMatchAnIndependentDecode) {
  const FlightLog log = read_dataflash(kSpark);
  ASSERT_EQ(log.positions.size(), 504u);
  // FMT at byte 2759: POS type 180, 'QLLfff' TimeUS,Lat,Lng,Alt,RelHomeAlt,RelOriginAlt.
  // The first POS starts at byte 36730.
  Raw raw{read_file_bytes(kSpark)};
  raw.expect_header(36730, 180);
  EXPECT_EQ(raw.u64(36730 + 3), 402617674.0);
  EXPECT_EQ(raw.i32(36730 + 11), 520381719.0);
  EXPECT_EQ(raw.i32(36730 + 15), 51448220.0);
  EXPECT_NEAR(raw.f32(36730 + 19), 3.35, 1e-6);
  EXPECT_NEAR(raw.f32(36730 + 23), 7.20302, 1e-5);
  const LogPosition& p = log.positions.front();
  EXPECT_NEAR(p.time_s, 402.617674, 1e-9);
  ASSERT_TRUE(p.geodetic.has_value());
  EXPECT_NEAR(p.geodetic->lat_deg, 52.0381719, 1e-10);
  EXPECT_NEAR(p.geodetic->lon_deg, 5.1448220, 1e-10);
  EXPECT_NEAR(p.geodetic->alt_m, raw.f32(36730 + 19), 1e-12);
  ASSERT_TRUE(p.relative_alt_m.has_value());
  EXPECT_NEAR(*p.relative_alt_m, raw.f32(36730 + 23), 1e-12);  // RelHomeAlt, not RelOriginAlt
  EXPECT_FALSE(p.local_ned.has_value());
  EXPECT_EQ(p.place.message, "POS");
  // README: near 52.0382 N 5.1449 E; every POS within a few tens of metres of it.
  for (const auto& q : log.positions) {
    EXPECT_NEAR(q.geodetic->lat_deg, 52.0382, 0.0005);
    EXPECT_NEAR(q.geodetic->lon_deg, 5.1452, 0.0006);
  }
  ASSERT_FALSE(log.notes.empty());
  EXPECT_NE(log.notes.front().find("POS"), std::string::npos);
}

TEST(DataflashSpark404, AttitudeIsAttAndMatchesAnIndependentDecodeAndTheReadmeRanges) {
  const FlightLog log = read_dataflash(kSpark);
  ASSERT_EQ(log.attitudes.size(), 504u);
  // FMT at byte 1958: ATT type 163, 'QccccCCCC' TimeUS,DesRoll,Roll,DesPitch,Pitch,DesYaw,Yaw,...
  // The first ATT starts at byte 36197.
  Raw raw{read_file_bytes(kSpark)};
  raw.expect_header(36197, 163);
  EXPECT_EQ(raw.u64(36197 + 3), 402617284.0);
  EXPECT_EQ(raw.i16(36197 + 13), -126.0);   // Roll, cdeg
  EXPECT_EQ(raw.i16(36197 + 17), -274.0);   // Pitch
  EXPECT_EQ(raw.u16(36197 + 21), 25584.0);  // Yaw
  const LogAttitude& a = log.attitudes.front();
  EXPECT_NEAR(a.time_s, 402.617284, 1e-9);
  const Euler e = euler_deg(a.q_ned_frd);
  EXPECT_NEAR(e.roll, -1.26, 1e-9);
  EXPECT_NEAR(e.pitch, -2.74, 1e-9);
  EXPECT_NEAR(e.yaw, 255.84, 1e-9);
  EXPECT_EQ(a.place.message, "ATT");
  // CONTENTS.md: ATT.Roll -5.15 .. 2.25; ATT.Pitch -9.4 .. 7.0; ATT.Yaw 250.32 .. 260.36.
  double roll_min = 1e9, roll_max = -1e9, pitch_min = 1e9, pitch_max = -1e9, yaw_min = 1e9, yaw_max = -1e9;
  for (const auto& s : log.attitudes) {
    const Euler x = euler_deg(s.q_ned_frd);
    roll_min = std::min(roll_min, x.roll), roll_max = std::max(roll_max, x.roll);
    pitch_min = std::min(pitch_min, x.pitch), pitch_max = std::max(pitch_max, x.pitch);
    yaw_min = std::min(yaw_min, x.yaw), yaw_max = std::max(yaw_max, x.yaw);
  }
  EXPECT_NEAR(roll_min, -5.15, 1e-6);
  EXPECT_NEAR(roll_max, 2.25, 1e-6);
  EXPECT_NEAR(pitch_min, -9.4, 1e-6);
  EXPECT_NEAR(pitch_max, 7.0, 1e-6);
  EXPECT_NEAR(yaw_min, 250.32, 1e-6);
  EXPECT_NEAR(yaw_max, 260.36, 1e-6);
}

TEST(DataflashSpark404, TheEulerConventionMatchesTheLogsOwnQuaternion) {
  // AHR2 carries its attitude twice: Roll/Pitch/Yaw (cdeg) and Q1..Q4 (w, x, y, z). The reader's
  // Z-Y-X Euler to q_ned_frd must give the log's quaternion (to the cdeg rounding). FMT at byte
  // 2670: AHR2 type 141, 'QccCfLLffff' TimeUS,Roll,Pitch,Yaw,Alt,Lat,Lng,Q1,Q2,Q3,Q4; the first
  // AHR2 starts at byte 36685.
  const FlightLog log = read_dataflash(kSpark, {.attitude = DataflashAttitudeSource::kAhr2});
  ASSERT_EQ(log.attitudes.size(), 504u);
  Raw raw{read_file_bytes(kSpark)};
  raw.expect_header(36685, 141);
  const Quat logged(raw.f32(36685 + 29), raw.f32(36685 + 33), raw.f32(36685 + 37), raw.f32(36685 + 41));
  EXPECT_NEAR(logged.norm(), 1.0, 1e-6);
  const LogAttitude& a = log.attitudes.front();
  EXPECT_NEAR(a.time_s, 402.617648, 1e-9);
  EXPECT_LT(a.q_ned_frd.angularDistance(logged), deg2rad(0.01));
  const Euler e = euler_deg(a.q_ned_frd);
  EXPECT_NEAR(e.roll, raw.i16(36685 + 11) * 0.01, 1e-9);  // -1.62
  EXPECT_NEAR(e.yaw, raw.u16(36685 + 15) * 0.01, 1e-9);   // 263.07
  EXPECT_EQ(a.place.message, "AHR2");
  EXPECT_EQ(log.notes.size(), 2u);  // the position source, and that AHR2 was used
}

TEST(DataflashSpark404, GpsOnRequestWithItsOwnFirstRecord) {
  const FlightLog log = read_dataflash(kSpark, {.position = DataflashPositionSource::kGps});
  ASSERT_EQ(log.positions.size(), 254u);  // all with Status 4
  EXPECT_EQ(log.skipped.count("no_fix"), 0u);
  // FMT at byte 178: GPS type 130, 'QBIHBcLLefffB' TimeUS,Status,GMS,GWk,NSats,HDop,Lat,Lng,Alt,...
  // The first GPS starts at byte 38309.
  Raw raw{read_file_bytes(kSpark)};
  raw.expect_header(38309, 130);
  EXPECT_EQ(raw.bytes.at(38309 + 11), 4);  // Status
  EXPECT_EQ(raw.u64(38309 + 3), 402735374.0);
  EXPECT_EQ(raw.i32(38309 + 21), 520381699.0);
  EXPECT_EQ(raw.i32(38309 + 25), 51448234.0);
  EXPECT_EQ(raw.i32(38309 + 29), 352.0);  // Alt, cm
  const LogPosition& p = log.positions.front();
  EXPECT_NEAR(p.time_s, 402.735374, 1e-9);
  EXPECT_NEAR(p.geodetic->lat_deg, 52.0381699, 1e-10);
  EXPECT_NEAR(p.geodetic->lon_deg, 5.1448234, 1e-10);
  EXPECT_NEAR(p.geodetic->alt_m, 3.52, 1e-9);
  EXPECT_FALSE(p.relative_alt_m.has_value());  // this layout's GPS has no RelAlt
  EXPECT_EQ(p.place.message, "GPS");
  // CONTENTS.md: GPS.Lat 52.0381699 .. 52.0384286; GPS.Lng 5.144822 .. 5.1456111; Alt -2.73 .. 11.89.
  double lat_min = 1e9, lat_max = -1e9, lon_min = 1e9, lon_max = -1e9, alt_min = 1e9, alt_max = -1e9;
  for (const auto& q : log.positions) {
    lat_min = std::min(lat_min, q.geodetic->lat_deg), lat_max = std::max(lat_max, q.geodetic->lat_deg);
    lon_min = std::min(lon_min, q.geodetic->lon_deg), lon_max = std::max(lon_max, q.geodetic->lon_deg);
    alt_min = std::min(alt_min, q.geodetic->alt_m), alt_max = std::max(alt_max, q.geodetic->alt_m);
  }
  EXPECT_NEAR(lat_min, 52.0381699, 1e-10);
  EXPECT_NEAR(lat_max, 52.0384286, 1e-10);
  EXPECT_NEAR(lon_min, 5.144822, 1e-10);
  EXPECT_NEAR(lon_max, 5.1456111, 1e-10);
  EXPECT_NEAR(alt_min, -2.73, 1e-9);
  EXPECT_NEAR(alt_max, 11.89, 1e-9);
}

TEST(DataflashErlerobot, OldLayoutCountsAndTheTruncatedLastRecord) {
  DataflashCounts counts;
  const FlightLog log = read_dataflash(kErle, {}, &counts);
  EXPECT_EQ(counts.bytes, 1437696);
  EXPECT_EQ(counts.fmt_definitions, 39);
  EXPECT_EQ(counts.records.at("ATT"), 6145);
  EXPECT_EQ(counts.records.at("GPS"), 3291);
  EXPECT_EQ(counts.records.at("AHR2"), 5973);
  EXPECT_EQ(counts.records.at("EKF4"), 6144);
  EXPECT_EQ(counts.records.at("MSG"), 8);
  EXPECT_EQ(counts.records.count("POS"), 0u);
  std::int64_t total = 0;
  for (const auto& [name, n] : counts.records) total += n;
  EXPECT_EQ(total, 51235);  // CONTENTS.md
  // The file ends in the first 7 bytes (header + 4) of a 24-byte EKF4 record (the README says a
  // "2-byte partial record"; the bytes say 7): one truncated record, no resync.
  EXPECT_EQ(log.skipped.at("truncated"), 1);
  EXPECT_EQ(log.skipped.count("resync_bytes"), 0u);
}

TEST(DataflashErlerobot, AttitudeOnTheBootClockFromTimeMs) {
  const FlightLog log = read_dataflash(kErle);
  ASSERT_EQ(log.attitudes.size(), 6145u);
  // FMT at byte 2225: ATT type 9, 'IccCCC' TimeMS,Roll,Pitch,Yaw,ErrorRP,ErrorYaw; the first
  // ATT starts at byte 13768.
  Raw raw{read_file_bytes(kErle)};
  raw.expect_header(13768, 9);
  EXPECT_EQ(raw.u32(13768 + 3), 9739.0);
  EXPECT_EQ(raw.i16(13768 + 7), 25.0);
  EXPECT_EQ(raw.i16(13768 + 9), 116.0);
  EXPECT_EQ(raw.u16(13768 + 11), 27181.0);
  const LogAttitude& a = log.attitudes.front();
  EXPECT_NEAR(a.time_s, 9.739, 1e-12);
  const Euler e = euler_deg(a.q_ned_frd);
  EXPECT_NEAR(e.roll, 0.25, 1e-9);
  EXPECT_NEAR(e.pitch, 1.16, 1e-9);
  EXPECT_NEAR(e.yaw, 271.81, 1e-9);
  // CONTENTS.md: ATT.Roll -65.99 .. 76.52; ATT.Pitch -44.65 .. 39.4.
  double roll_min = 1e9, roll_max = -1e9, pitch_min = 1e9, pitch_max = -1e9;
  for (const auto& s : log.attitudes) {
    const Euler x = euler_deg(s.q_ned_frd);
    roll_min = std::min(roll_min, x.roll), roll_max = std::max(roll_max, x.roll);
    pitch_min = std::min(pitch_min, x.pitch), pitch_max = std::max(pitch_max, x.pitch);
  }
  EXPECT_NEAR(roll_min, -65.99, 1e-6);
  EXPECT_NEAR(roll_max, 76.52, 1e-6);
  EXPECT_NEAR(pitch_min, -44.65, 1e-6);
  EXPECT_NEAR(pitch_max, 39.4, 1e-6);
  EXPECT_NEAR(log.attitudes.back().time_s, 624.139, 1e-12);  // about 614 s of attitude
}

TEST(DataflashErlerobot, GpsWithoutPosUsesTheBootTimeColumnAndSkipsNoFix) {
  const FlightLog log = read_dataflash(kErle);
  // No POS in this firmware: GPS. Its first record has Status 1 (no fix): 3291 - 1.
  ASSERT_EQ(log.positions.size(), 3290u);
  EXPECT_EQ(log.skipped.at("no_fix"), 1);
  // FMT at byte 178: GPS type 130, 'BIHBcLLeeEefI'
  // Status,TimeMS,Week,NSats,HDop,Lat,Lng,RelAlt,Alt,Spd,GCrs,VZ,T. The first GPS with a fix
  // starts at byte 25628; TimeMS there is the GPS time of week (399793000), T the ms since boot.
  Raw raw{read_file_bytes(kErle)};
  raw.expect_header(25628, 130);
  EXPECT_EQ(raw.bytes.at(25628 + 3), 3);
  EXPECT_EQ(raw.u32(25628 + 4), 399793000.0);
  EXPECT_EQ(raw.i32(25628 + 13), 428539031.0);
  EXPECT_EQ(raw.i32(25628 + 17), -26451317.0);
  EXPECT_EQ(raw.i32(25628 + 21), 4.0);      // RelAlt, cm
  EXPECT_EQ(raw.i32(25628 + 25), 51053.0);  // Alt, cm
  EXPECT_EQ(raw.u32(25628 + 41), 16738.0);  // T
  const LogPosition& p = log.positions.front();
  EXPECT_NEAR(p.time_s, 16.738, 1e-12);
  EXPECT_NEAR(p.geodetic->lat_deg, 42.8539031, 1e-10);
  EXPECT_NEAR(p.geodetic->lon_deg, -2.6451317, 1e-10);
  EXPECT_NEAR(p.geodetic->alt_m, 510.53, 1e-9);
  ASSERT_TRUE(p.relative_alt_m.has_value());
  EXPECT_NEAR(*p.relative_alt_m, 0.04, 1e-12);
  // On the same clock as ATT: GPS spans the same minutes (CONTENTS.md ranges below).
  EXPECT_LT(log.positions.back().time_s, log.attitudes.back().time_s + 1);
  double lat_min = 1e9, lat_max = -1e9, lon_min = 1e9, lon_max = -1e9, alt_min = 1e9, alt_max = -1e9;
  for (const auto& q : log.positions) {
    lat_min = std::min(lat_min, q.geodetic->lat_deg), lat_max = std::max(lat_max, q.geodetic->lat_deg);
    lon_min = std::min(lon_min, q.geodetic->lon_deg), lon_max = std::max(lon_max, q.geodetic->lon_deg);
    alt_min = std::min(alt_min, q.geodetic->alt_m), alt_max = std::max(alt_max, q.geodetic->alt_m);
  }
  EXPECT_NEAR(lat_min, 42.8528939, 1e-10);
  EXPECT_NEAR(lat_max, 42.8539144, 1e-10);
  EXPECT_NEAR(lon_min, -2.6456877, 1e-10);
  EXPECT_NEAR(lon_max, -2.6442528, 1e-10);
  EXPECT_NEAR(alt_min, 508.46, 1e-9);
  EXPECT_NEAR(alt_max, 543.71, 1e-9);
}

TEST(DataflashErlerobot, PosOnlyGivesNoPositionsButStillTheAttitude) {
  const FlightLog log = read_dataflash(kErle, {.position = DataflashPositionSource::kPos});
  EXPECT_TRUE(log.positions.empty());
  EXPECT_EQ(log.attitudes.size(), 6145u);
  EXPECT_EQ(log.skipped.count("no_fix"), 0u);  // GPS was not read
}

// ---- Hand-made logs -------------------------------------------------------------------------

class LogBuilder {
 public:
  LogBuilder& fmt(std::uint8_t type, std::uint8_t length, const std::string& name, const std::string& format,
                  const std::string& columns) {
    header(128);
    bytes.push_back(type);
    bytes.push_back(length);
    text(name, 4);
    text(format, 16);
    text(columns, 64);
    return *this;
  }
  /// FMT with the Length its Format needs.
  LogBuilder& define(std::uint8_t type, const std::string& name, const std::string& format,
                     const std::string& columns) {
    std::size_t size = 3;
    for (const char c : format) size += std::string("bBM").find(c) != std::string::npos        ? 1
                                        : std::string("hHcCg").find(c) != std::string::npos    ? 2
                                        : std::string("iIfeELn").find(c) != std::string::npos  ? 4
                                        : std::string("dqQ").find(c) != std::string::npos      ? 8
                                        : c == 'N'                                             ? 16
                                                                                               : 64;
    return fmt(type, static_cast<std::uint8_t>(size), name, format, columns);
  }
  LogBuilder& header(std::uint8_t type) {
    bytes.insert(bytes.end(), {0xA3, 0x95, type});
    return *this;
  }
  LogBuilder& le(std::uint64_t v, std::size_t n) {
    // Bytes past the 8 of a uint64 are zeros (a wide field, padding).
    for (std::size_t k = 0; k < n; ++k) bytes.push_back(k < 8 ? static_cast<std::uint8_t>(v >> (8 * k)) : 0);
    return *this;
  }
  LogBuilder& f32(float f) {
    std::uint32_t u = 0;
    std::memcpy(&u, &f, 4);
    return le(u, 4);
  }
  LogBuilder& f64(double d) {
    std::uint64_t u = 0;
    std::memcpy(&u, &d, 8);
    return le(u, 8);
  }
  LogBuilder& text(const std::string& s, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) bytes.push_back(k < s.size() ? static_cast<std::uint8_t>(s[k]) : 0);
    return *this;
  }
  LogBuilder& raw(std::initializer_list<std::uint8_t> b) {
    bytes.insert(bytes.end(), b);
    return *this;
  }
  // ATT as spark404 has it, trimmed: 'QccC' TimeUS,Roll,Pitch,Yaw.
  LogBuilder& define_att() { return define(1, "ATT", "QccC", "TimeUS,Roll,Pitch,Yaw"); }
  LogBuilder& att(std::uint64_t time_us, int roll_cdeg, int pitch_cdeg, unsigned yaw_cdeg) {
    return header(1)
        .le(time_us, 8)
        .le(static_cast<std::uint16_t>(roll_cdeg), 2)
        .le(static_cast<std::uint16_t>(pitch_cdeg), 2)
        .le(yaw_cdeg, 2);
  }
  // POS: 'QLLff' TimeUS,Lat,Lng,Alt,RelHomeAlt.
  LogBuilder& define_pos() { return define(2, "POS", "QLLff", "TimeUS,Lat,Lng,Alt,RelHomeAlt"); }
  LogBuilder& pos(std::uint64_t time_us, std::int32_t lat_e7, std::int32_t lon_e7, float alt, float rel) {
    return header(2)
        .le(time_us, 8)
        .le(static_cast<std::uint32_t>(lat_e7), 4)
        .le(static_cast<std::uint32_t>(lon_e7), 4)
        .f32(alt)
        .f32(rel);
  }
  // GPS as ArduPilot 4.x logs it, trimmed: 'QBBLLe' TimeUS,I,Status,Lat,Lng,Alt.
  LogBuilder& define_gps() { return define(3, "GPS", "QBBLLe", "TimeUS,I,Status,Lat,Lng,Alt"); }
  LogBuilder& gps(std::uint64_t time_us, std::uint8_t instance, std::uint8_t status, std::int32_t lat_e7,
                  std::int32_t lon_e7, std::int32_t alt_cm) {
    return header(3)
        .le(time_us, 8)
        .raw({instance, status})
        .le(static_cast<std::uint32_t>(lat_e7), 4)
        .le(static_cast<std::uint32_t>(lon_e7), 4)
        .le(static_cast<std::uint32_t>(alt_cm), 4);
  }
  LogBuilder& fmt_of_fmt() { return fmt(128, 89, "FMT", "BBnNZ", "Type,Length,Name,Format,Columns"); }

  std::vector<std::uint8_t> bytes;
};

FlightLog parse(const std::vector<std::uint8_t>& bytes, const DataflashOptions& options = {},
                DataflashCounts* counts = nullptr) {
  return parse_dataflash(bytes, "test.bin", options, counts);
}

InputError parse_error(const std::vector<std::uint8_t>& bytes, const DataflashOptions& options = {}) {
  try {
    (void)parse(bytes, options);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("");
}

TEST(DataflashParse, AMinimalLogEveryWhichWay) {
  LogBuilder b;
  b.fmt_of_fmt().define_att().define_pos().define_gps();
  b.att(1'000'000, 100, -200, 9000).pos(1'000'100, 450000000, 70000000, 300.5f, 10.25f);
  b.gps(1'000'200, 0, 3, 450000010, 70000010, 30100);
  b.att(1'100'000, 0, 0, 35999);
  DataflashCounts counts;
  const FlightLog log = parse(b.bytes, {}, &counts);
  EXPECT_EQ(log.source, "test.bin");
  EXPECT_EQ(counts.fmt_definitions, 4);
  EXPECT_EQ(counts.records.at("ATT"), 2);
  ASSERT_EQ(log.attitudes.size(), 2u);
  EXPECT_DOUBLE_EQ(log.attitudes[0].time_s, 1.0);
  EXPECT_EQ(log.attitudes[0].place.index, 5);  // 4 FMT records before it
  EXPECT_LT(log.attitudes[0].q_ned_frd.angularDistance(
                vehicle::q_ned_frd_from_euler(deg2rad(1), deg2rad(-2), deg2rad(90))),
            1e-12);
  ASSERT_EQ(log.positions.size(), 1u);  // POS wins over GPS
  EXPECT_DOUBLE_EQ(log.positions[0].time_s, 1.0001);
  EXPECT_NEAR(log.positions[0].geodetic->lat_deg, 45.0, 1e-12);
  EXPECT_NEAR(log.positions[0].geodetic->lon_deg, 7.0, 1e-12);
  EXPECT_DOUBLE_EQ(log.positions[0].geodetic->alt_m, 300.5);
  EXPECT_DOUBLE_EQ(log.positions[0].relative_alt_m.value(), 10.25);
  EXPECT_TRUE(log.skipped.empty());

  const FlightLog gps = parse(b.bytes, {.position = DataflashPositionSource::kGps});
  ASSERT_EQ(gps.positions.size(), 1u);
  EXPECT_NEAR(gps.positions[0].geodetic->alt_m, 301.0, 1e-12);
  EXPECT_DOUBLE_EQ(gps.positions[0].time_s, 1.0002);
}

TEST(DataflashParse, GpsKeepsTheFirstReceiverWithA3dFix) {
  LogBuilder b;
  b.define_att().define_gps().att(1, 0, 0, 0);
  b.gps(10, 0, 2, 450000000, 70000000, 0);  // 2D fix
  b.gps(20, 1, 3, 450000000, 70000000, 0);  // the second receiver
  b.gps(30, 0, 3, 450000000, 70000000, 0);
  b.gps(40, 0, 6, 450000000, 70000000, 0);  // RTK fixed
  const FlightLog log = parse(b.bytes);
  ASSERT_EQ(log.positions.size(), 2u);
  EXPECT_DOUBLE_EQ(log.positions[0].time_s, 30e-6);
  EXPECT_EQ(log.skipped.at("no_fix"), 1);
  EXPECT_EQ(log.skipped.at("gps_instance"), 1);
}

TEST(DataflashParse, PosAtTheNullIslandFallsBackToGps) {
  LogBuilder b;
  b.define_att().define_pos().define_gps().att(1, 0, 0, 0);
  b.pos(10, 0, 0, 0.0f, 0.0f);  // before the EKF has an origin
  b.gps(20, 0, 3, 450000000, 70000000, 0);
  const FlightLog log = parse(b.bytes);
  ASSERT_EQ(log.positions.size(), 1u);
  EXPECT_EQ(log.positions[0].place.message, "GPS");
  EXPECT_EQ(log.skipped.count("no_position"), 0u);  // POS was not used: its skips are not this log's

  const FlightLog pos = parse(b.bytes, {.position = DataflashPositionSource::kPos});
  EXPECT_TRUE(pos.positions.empty());
  EXPECT_EQ(pos.skipped.at("no_position"), 1);
}

TEST(DataflashParse, EveryNumericFormatCharacterDecodesWithItsScale) {
  // ATT redefined once per format character of Roll, after a string/array of every width so that
  // the offsets count them: Roll is 12 degrees in each.
  struct Case {
    char type;
    std::vector<std::uint8_t> roll;  // the value's bytes, little-endian
  };
  const std::vector<Case> cases = {
      {'b', {12}}, {'B', {12}}, {'M', {12}}, {'h', {12, 0}}, {'H', {12, 0}},
      {'c', {0xB0, 0x04}},  // 1200 × 0.01
      {'C', {0xB0, 0x04}}, {'g', {0x00, 0x4A}},  // half float 12.0
      {'i', {12, 0, 0, 0}}, {'I', {12, 0, 0, 0}},
      {'e', {0xB0, 0x04, 0, 0}}, {'E', {0xB0, 0x04, 0, 0}},
      {'L', {0x00, 0x0E, 0x27, 0x07}},  // 120000000 × 1e-7
      {'f', {0x00, 0x00, 0x40, 0x41}},  // 12.0f
      {'d', {0, 0, 0, 0, 0, 0, 0x28, 0x40}},  // 12.0
      {'q', {12, 0, 0, 0, 0, 0, 0, 0}}, {'Q', {12, 0, 0, 0, 0, 0, 0, 0}},
  };
  for (const auto& c : cases) {
    LogBuilder b;
    b.define(1, "ATT", std::string("nNZa") + c.type + "hhI", "Tag,Label,Text,Array,Roll,Pitch,Yaw,TimeMS");
    b.header(1).text("x", 4).text("y", 16).text("z", 64).text("", 64);
    b.bytes.insert(b.bytes.end(), c.roll.begin(), c.roll.end());
    b.le(static_cast<std::uint16_t>(-5), 2).le(270, 2).le(1500, 4);  // 'h': raw degrees
    const FlightLog log = parse(b.bytes);
    ASSERT_EQ(log.attitudes.size(), 1u) << c.type;
    EXPECT_DOUBLE_EQ(log.attitudes[0].time_s, 1.5) << c.type;
    const Euler e = euler_deg(log.attitudes[0].q_ned_frd);
    EXPECT_NEAR(e.roll, 12.0, 1e-9) << c.type;
    EXPECT_NEAR(e.pitch, -5.0, 1e-9) << c.type;
    EXPECT_NEAR(e.yaw, 270.0, 1e-9) << c.type;
  }
}

TEST(DataflashParse, AFmtRedefinitionReplacesTheLayout) {
  LogBuilder b;
  b.define_att().att(1'000'000, 100, 0, 0);
  b.define(1, "ATT", "IccC", "TimeMS,Roll,Pitch,Yaw");  // the old layout, same type
  b.header(1).le(2000, 4).le(200, 2).le(0, 2).le(0, 2);
  DataflashCounts counts;
  const FlightLog log = parse(b.bytes, {}, &counts);
  ASSERT_EQ(log.attitudes.size(), 2u);
  EXPECT_DOUBLE_EQ(log.attitudes[1].time_s, 2.0);
  EXPECT_NEAR(euler_deg(log.attitudes[1].q_ned_frd).roll, 2.0, 1e-9);
  EXPECT_EQ(counts.records.at("ATT"), 2);
}

TEST(DataflashParse, GarbageAndUndefinedTypesAreSkippedAndCounted) {
  LogBuilder b;
  b.raw({0x00, 0xA3, 0x12});                 // 3 bytes of noise
  b.define_att();
  b.raw({0xA3, 0x95, 0x77, 0x01, 0x02});     // a header of a type no FMT defines: 5 bytes
  b.att(1, 0, 0, 0);
  b.raw({0xA3});                             // a lone first header byte
  b.att(2, 0, 0, 0);
  const FlightLog log = parse(b.bytes);
  EXPECT_EQ(log.attitudes.size(), 2u);
  EXPECT_EQ(log.skipped.at("resync_bytes"), 3 + 5 + 1);
  EXPECT_EQ(log.skipped.at("unknown_type"), 1);
}

TEST(DataflashParse, TruncatedRecordsAtTheEnd) {
  LogBuilder b;
  b.define_att().att(1, 0, 0, 0).att(2, 0, 0, 0);
  const std::size_t whole = b.bytes.size();
  // Every cut inside the last record (header included) is one truncated record; inside the first
  // ATT, the log still has its FMT but no attitude left: an InputError.
  for (std::size_t cut = whole - 16; cut < whole; ++cut) {
    const std::vector<std::uint8_t> part(b.bytes.begin(), b.bytes.begin() + static_cast<std::ptrdiff_t>(cut));
    const FlightLog log = parse(part);
    EXPECT_EQ(log.attitudes.size(), 1u) << cut;
    EXPECT_EQ(log.skipped.at("truncated"), 1) << cut;
  }
  // Every prefix of the log at all: a log, or an InputError that names it, never anything else.
  for (std::size_t cut = 0; cut <= whole; ++cut) {
    const std::vector<std::uint8_t> part(b.bytes.begin(), b.bytes.begin() + static_cast<std::ptrdiff_t>(cut));
    try {
      (void)parse(part);
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), "test.bin");
    }
  }
  // A FMT whose Length points past the end of the file: its one record is truncated.
  LogBuilder c;
  c.define_att().att(1, 0, 0, 0).fmt(9, 255, "BIG", "Z", "X").header(9).text("", 40);
  const FlightLog log = parse(c.bytes);
  EXPECT_EQ(log.skipped.at("truncated"), 1);
}

TEST(DataflashParse, NonFiniteAndOutOfRangeValuesAreSkipped) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  LogBuilder b;
  b.define(1, "ATT", "Qfff", "TimeUS,Roll,Pitch,Yaw").define_pos();
  b.header(1).le(1, 8).f32(nan).f32(0).f32(0);
  b.header(1).le(2, 8).f32(0).f32(91).f32(0);  // pitch past the vertical
  b.header(1).le(3, 8).f32(0).f32(0).f32(0);
  b.pos(10, 450000000, 70000000, nan, 0);
  b.pos(20, 950000000, 70000000, 0, 0);  // latitude 95
  b.pos(30, 450000000, 70000000, 1, nan);  // a NaN relative altitude is only left out
  const FlightLog log = parse(b.bytes);
  EXPECT_EQ(log.attitudes.size(), 1u);
  EXPECT_EQ(log.skipped.at("bad_attitude"), 2);
  ASSERT_EQ(log.positions.size(), 1u);
  EXPECT_FALSE(log.positions[0].relative_alt_m.has_value());
  EXPECT_EQ(log.skipped.at("bad_position"), 2);

  // A NaN time (a float time column) and a step back are the shared append's skips.
  LogBuilder t;
  t.define(1, "ATT", "fccC", "TimeUS,Roll,Pitch,Yaw");
  t.header(1).f32(nan).le(0, 6).header(1).f32(2).le(0, 6).header(1).f32(1).le(0, 6);
  const FlightLog times = parse(t.bytes);
  EXPECT_EQ(times.attitudes.size(), 1u);
  EXPECT_EQ(times.skipped.at("bad_time"), 1);
  EXPECT_EQ(times.skipped.at("time_back"), 1);
}

TEST(DataflashParse, BadFmtRecordsOfUsedMessagesAreInputErrors) {
  // Length below the header (Length is one byte, so never above 255).
  {
    LogBuilder b;
    b.fmt_of_fmt().fmt(1, 2, "ATT", "", "");
    const InputError e = parse_error(b.bytes);
    EXPECT_EQ(e.source(), "test.bin");
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.field(), "Length");
  }
  {  // FMT's own definition with another length
    LogBuilder b;
    b.fmt(128, 90, "FMT", "BBnNZ", "Type,Length,Name,Format,Columns");
    EXPECT_EQ(parse_error(b.bytes).field(), "Length");
  }
  struct Case {
    const char* what;
    std::uint8_t length;
    const char* format;
    const char* columns;
    const char* field;
  };
  const Case cases[] = {
      {"unknown format character", 17, "QccX", "TimeUS,Roll,Pitch,Yaw", "Format"},
      {"Length is not the Format's size", 16, "QccC", "TimeUS,Roll,Pitch,Yaw", "Length"},
      {"fewer column names", 18, "QccCB", "TimeUS,Roll,Pitch,Yaw", "Columns"},
      {"more column names", 18, "QccCB", "TimeUS,Roll,Pitch,Yaw,A,B", "Columns"},
      {"no Yaw", 17, "QccC", "TimeUS,Roll,Pitch,Heading", "Columns"},
      {"no time", 17, "QccC", "Time,Roll,Pitch,Yaw", "Columns"},
      {"a text Roll", 19, "QncC", "TimeUS,Roll,Pitch,Yaw", "Format"},
  };
  for (const auto& c : cases) {
    LogBuilder b;
    b.fmt_of_fmt().define_pos().fmt(1, c.length, "ATT", c.format, c.columns);
    b.pos(1, 450000000, 70000000, 0, 0).header(1).le(0, c.length - 3);
    const InputError e = parse_error(b.bytes);
    EXPECT_EQ(e.source(), "test.bin") << c.what;
    EXPECT_EQ(e.line(), 3) << c.what;  // the FMT record
    EXPECT_EQ(e.field(), c.field) << c.what;
    // Unused (no ATT record), the same FMT is harmless.
    LogBuilder unused;
    unused.fmt_of_fmt()
        .define_pos()
        .fmt(1, c.length, "ATT", c.format, c.columns)
        .pos(1, 450000000, 70000000, 0, 0);
    EXPECT_EQ(parse(unused.bytes).positions.size(), 1u) << c.what;
  }
  {  // GPS of the TimeMS era without `T`: its TimeMS is the GPS time of week, not the boot clock
    LogBuilder b;
    b.define_att().define(3, "GPS", "BILLe", "Status,TimeMS,Lat,Lng,Alt").att(1, 0, 0, 0);
    b.header(3).raw({3}).le(0, 4).le(450000000, 4).le(70000000, 4).le(0, 4);
    const InputError e = parse_error(b.bytes);
    EXPECT_EQ(e.field(), "Columns");
    EXPECT_NE(std::string(e.what()).find("'T'"), std::string::npos) << e.what();
  }
}

TEST(DataflashParse, BadFmtRecordsOfUnusedMessagesOnlyCountTheirRecords) {
  LogBuilder b;
  b.define_att().fmt(7, 8, "NEW", "Xh", "A,B").att(1, 0, 0, 0).header(7).le(0, 5).att(2, 0, 0, 0);
  DataflashCounts counts;
  const FlightLog log = parse(b.bytes, {}, &counts);
  EXPECT_EQ(log.attitudes.size(), 2u);
  EXPECT_EQ(log.skipped.at("bad_format"), 1);
  EXPECT_EQ(counts.records.at("NEW"), 1);  // framed by its Length all the same
}

TEST(DataflashParse, NothingUsableIsAnInputError) {
  EXPECT_EQ(parse_error({}).line(), 0);
  EXPECT_NE(std::string(parse_error({1, 2, 3, 4, 5}).what()).find("no FMT"), std::string::npos);
  LogBuilder b;
  b.fmt_of_fmt().define_att().define_gps().gps(1, 0, 1, 0, 0, 0);
  const InputError e = parse_error(b.bytes);
  EXPECT_EQ(e.line(), 0);
  EXPECT_NE(std::string(e.what()).find("no usable position"), std::string::npos) << e.what();
}

TEST(DataflashRead, AMissingFileNamesIt) {
  try {
    (void)read_dataflash("/nonexistent/x.bin");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "/nonexistent/x.bin");
  }
}

}  // namespace
}  // namespace flyloc::flightlog
