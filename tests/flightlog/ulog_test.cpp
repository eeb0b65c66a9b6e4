#include "flyloc/flightlog/ulog.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <regex>
#include <string>
#include <string_view>
#include <vector>

#include "flyloc/core/error.hpp"

namespace flyloc::flightlog {
namespace {

const std::string kDir = std::string(FLYLOC_FLIGHTLOGS_DIR) + "/ulog/";
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// ---- the sample files against CONTENTS.md -------------------------------------------------------

/// What CONTENTS.md says about one ULog file: version, header timestamp, message counts by type,
/// data samples per subscribed topic (all multi_ids together).
struct Inventory {
  int version = -1;
  std::uint64_t start_us = 0;
  std::map<char, std::int64_t> messages;
  std::map<std::string, std::int64_t> samples;
};

Inventory inventory(const std::string& file) {
  std::ifstream in(std::string(FLYLOC_FLIGHTLOGS_DIR) + "/CONTENTS.md");
  EXPECT_TRUE(in) << "CONTENTS.md";
  Inventory inv;
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line.rfind("### ", 0) == 0) inside = line == "### ulog/" + file;
    if (!inside) continue;
    std::smatch m;
    if (std::regex_search(line, m, std::regex(R"(ULog version (\d+), \d+ bytes; header timestamp (\d+) us)"))) {
      inv.version = std::stoi(m[1]);
      inv.start_us = std::stoull(m[2]);
    } else if (line.rfind("- message types (count):", 0) == 0) {
      const std::regex entry(R"('(.)'=(\d+))");
      for (auto it = std::sregex_iterator(line.begin(), line.end(), entry); it != std::sregex_iterator(); ++it) {
        inv.messages[(*it)[1].str()[0]] = std::stoll((*it)[2]);
      }
    } else if (line.rfind("- subscribed topics (samples):", 0) == 0) {
      const std::regex entry(R"(([a-z0-9_]+) \((\d+))");
      for (auto it = std::sregex_iterator(line.begin(), line.end(), entry); it != std::sregex_iterator(); ++it) {
        inv.samples[(*it)[1]] = std::stoll((*it)[2]);
      }
    }
  }
  return inv;
}

class UlogSampleFile : public ::testing::TestWithParam<const char*> {};

TEST_P(UlogSampleFile, ReadsAndHoldsWhatContentsMdLists) {
  const std::string file = GetParam();
  const Inventory expected = inventory(file);
  ASSERT_GE(expected.version, 0) << "no CONTENTS.md section for " << file;
  ASSERT_FALSE(expected.messages.empty());
  ASSERT_FALSE(expected.samples.empty());
  UlogSummary summary;
  const FlightLog log = read_ulog(kDir + file, {}, &summary);
  EXPECT_EQ(log.format, "ulog");
  EXPECT_EQ(log.source, kDir + file);
  EXPECT_EQ(summary.version, expected.version);
  EXPECT_EQ(summary.start_time_us, expected.start_us);
  EXPECT_EQ(summary.messages, expected.messages);
  std::map<std::string, std::int64_t> samples;
  for (const auto& [topic, n] : summary.samples) samples[topic.first] += n;
  EXPECT_EQ(samples, expected.samples);
  // Every file has vehicle_attitude samples, all with increasing times (nothing skipped).
  EXPECT_EQ(static_cast<std::int64_t>(log.attitudes.size()), expected.samples.at("vehicle_attitude"));
  EXPECT_EQ(log.skipped.count("time_back"), 0u);
}

INSTANTIATE_TEST_SUITE_P(AllSevenFiles, UlogSampleFile,
                         ::testing::Values("px4-ulog-rs_corrupt_actuator_armed_wrong_size.ulg",
                                           "px4-ulog-rs_esc_status_log.ulg", "pyulog_sample.ulg",
                                           "pyulog_sample_appended_multiple.ulg",
                                           "pyulog_sample_log_small.ulg",
                                           "pyulog_sample_logging_tagged_and_default_params.ulg",
                                           "pyulog_sample_px4_events.ulg"));

TEST(UlogFile, EscStatusFirstRecordsAreTheReadmes) {
  const FlightLog log = read_ulog(kDir + "px4-ulog-rs_esc_status_log.ulg");
  EXPECT_EQ(log.time_axis, LogTime::kBoot);
  ASSERT_EQ(log.attitudes.size(), 1099u);
  const LogAttitude& a = log.attitudes.front();
  EXPECT_DOUBLE_EQ(a.time_s, 5080.903927);
  EXPECT_EQ(a.place.message, "vehicle_attitude");
  EXPECT_NEAR(a.q_ned_frd.w(), 0.600740, 1e-6);
  EXPECT_NEAR(a.q_ned_frd.x(), 0.016678, 1e-6);
  EXPECT_NEAR(a.q_ned_frd.y(), -0.007988, 1e-6);
  EXPECT_NEAR(a.q_ned_frd.z(), -0.799231, 1e-6);
  // The README's Euler angles of that sample (aerospace Z-Y-X of R_ned_frd): the order (w first)
  // and the direction (body into NED) are right.
  const Mat3 R = a.q_ned_frd.toRotationMatrix();
  EXPECT_NEAR(std::atan2(R(2, 1), R(2, 2)) / kDeg, 1.88, 0.005);
  EXPECT_NEAR(-std::asin(R(2, 0)) / kDeg, 0.98, 0.005);
  EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)) / kDeg, -106.12, 0.005);

  ASSERT_EQ(log.positions.size(), 95u);  // vehicle_global_position, preferred to the local one
  const LogPosition& p = log.positions.front();
  ASSERT_TRUE(p.geodetic.has_value());
  EXPECT_FALSE(p.local_ned.has_value());
  EXPECT_NEAR(p.geodetic->lat_deg, 47.35657614, 5e-9);
  EXPECT_NEAR(p.geodetic->lon_deg, 8.51891098, 5e-9);
  EXPECT_NEAR(p.geodetic->alt_m, 432.047, 5e-4);
  EXPECT_EQ(p.place.message, "vehicle_global_position");
  for (const LogPosition& q : log.positions) {  // README: 47.3563–47.3566 N, 8.5187–8.5190 E, 426–437 m
    EXPECT_GE(q.geodetic->lat_deg, 47.3563 - 5e-5);
    EXPECT_LE(q.geodetic->lat_deg, 47.3566 + 5e-5);
    EXPECT_GE(q.geodetic->lon_deg, 8.5187 - 5e-5);
    EXPECT_LE(q.geodetic->lon_deg, 8.5190 + 5e-5);
    EXPECT_GE(q.geodetic->alt_m, 426 - 0.5);
    EXPECT_LE(q.geodetic->alt_m, 437 + 0.5);
  }
  // The estimator's local origin (vehicle_local_position.ref_*) lies where the vehicle flew.
  ASSERT_TRUE(log.local_origin.has_value());
  EXPECT_NEAR(log.local_origin->lat_deg, 47.3565, 1e-3);
  EXPECT_NEAR(log.local_origin->lon_deg, 8.5189, 1e-3);
  EXPECT_TRUE(log.gimbal.empty());
  EXPECT_TRUE(log.skipped.empty());
}

TEST(UlogFile, Px4EventsSitlHopWithWallClockTimestamps) {
  const FlightLog log = read_ulog(kDir + "pyulog_sample_px4_events.ulg");
  ASSERT_EQ(log.positions.size(), 109u);
  EXPECT_EQ(log.attitudes.size(), 622u);
  for (const LogPosition& p : log.positions) {  // README: 47.397742 N 8.545594 E, 487.5–490.1 m
    ASSERT_TRUE(p.geodetic.has_value());
    EXPECT_NEAR(p.geodetic->lat_deg, 47.397742, 1e-4);
    EXPECT_NEAR(p.geodetic->lon_deg, 8.545594, 1e-4);
    EXPECT_GE(p.geodetic->alt_m, 487.5 - 0.05);
    EXPECT_LE(p.geodetic->alt_m, 490.1 + 0.05);
  }
  EXPECT_GT(log.attitudes.front().time_s, 1.7e9);  // ≈1.71e15 µs
  bool noted = false;
  for (const auto& n : log.notes) noted = noted || n.find("wall-clock") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(UlogFile, TaggedSitlGroundTruthTopics) {
  // The estimator's topics: vehicle_global_position has no samples, and no vehicle_local_position
  // sample has a valid horizontal position (xy_valid false in all 1268: the estimator never got
  // GPS in these 11 s), so there is attitude and no position.
  const FlightLog est = read_ulog(kDir + "pyulog_sample_logging_tagged_and_default_params.ulg");
  EXPECT_EQ(est.attitudes.size(), 1730u);
  EXPECT_TRUE(est.positions.empty());
  EXPECT_EQ(est.skipped.at("not_valid"), 1268);

  UlogSummary summary;
  const FlightLog truth = read_ulog(kDir + "pyulog_sample_logging_tagged_and_default_params.ulg",
                                    {.ground_truth = true}, &summary);
  EXPECT_EQ(truth.attitudes.size(), 1078u);
  EXPECT_EQ(truth.attitudes.front().place.message, "vehicle_attitude_groundtruth");
  ASSERT_EQ(truth.positions.size(), 109u);  // vehicle_global_position_groundtruth
  EXPECT_EQ(truth.positions.front().place.message, "vehicle_global_position_groundtruth");
  for (const LogPosition& p : truth.positions) {  // the default simulator home
    EXPECT_NEAR(p.geodetic->lat_deg, 47.397742, 1e-4);
    EXPECT_NEAR(p.geodetic->lon_deg, 8.545594, 1e-4);
  }
  EXPECT_EQ(summary.samples.at({"vehicle_local_position_groundtruth", 0}), 540);
}

TEST(UlogFile, VersionZeroWithoutFlagBits) {
  UlogSummary summary;
  const FlightLog log = read_ulog(kDir + "pyulog_sample.ulg", {}, &summary);
  EXPECT_EQ(summary.version, 0);
  EXPECT_EQ(summary.messages.count('B'), 0u);
  EXPECT_EQ(log.attitudes.size(), 6461u);
  EXPECT_EQ(summary.dropouts, 4);  // README: 4 dropouts
  EXPECT_EQ(summary.samples.at({"sensor_combined", 0}), 17070);
}

TEST(UlogFile, AppendedDataSectionsAreRead) {
  UlogSummary summary;
  const FlightLog log = read_ulog(kDir + "pyulog_sample_appended_multiple.ulg", {}, &summary);
  EXPECT_EQ(summary.appended_sections, 3);  // README: three appended-data offsets
  EXPECT_EQ(summary.messages.at('M'), 3);   // CONTENTS.md: the three live in the appended sections
  EXPECT_EQ(log.attitudes.size(), 306u);
  EXPECT_EQ(log.skipped.count("truncated"), 0u);  // each section ends where the next begins
}

TEST(UlogFile, CorruptFixtureReadsWithItsZeroTailCounted) {
  // Its oversized payloads are actuator_armed, a topic not read here; its zero-filled tail is not
  // ULog messages: one counted corrupt run, the README's 710,999 bytes from byte 751,530.
  UlogSummary summary;
  const FlightLog log = read_ulog(kDir + "px4-ulog-rs_corrupt_actuator_armed_wrong_size.ulg", {}, &summary);
  EXPECT_EQ(log.attitudes.size(), 297u);
  EXPECT_EQ(log.skipped.at("corrupt"), 1);
  EXPECT_EQ(summary.corrupt_bytes, 710999);
  EXPECT_EQ(summary.first_corrupt_byte, 751530);
}

TEST(UlogFile, GroundTruthOfAFileWithoutItIsAnError) {
  try {
    (void)read_ulog(kDir + "px4-ulog-rs_esc_status_log.ulg", {.ground_truth = true});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vehicle_attitude_groundtruth"), std::string::npos) << e.what();
  }
}

// ---- hand-made logs -----------------------------------------------------------------------------

/// Little-endian bytes of a data payload.
struct Bytes {
  std::vector<std::uint8_t> v;
  template <typename T>
  Bytes& put(T x) {
    std::array<std::uint8_t, sizeof(T)> b{};
    std::memcpy(b.data(), &x, sizeof(T));  // the test hosts are little-endian, like ULog
    v.insert(v.end(), b.begin(), b.end());
    return *this;
  }
  Bytes& u8(std::uint8_t x) { return put(x); }
  Bytes& u16(std::uint16_t x) { return put(x); }
  Bytes& u64(std::uint64_t x) { return put(x); }
  Bytes& f32(float x) { return put(x); }
  Bytes& f64(double x) { return put(x); }
  Bytes& text(std::string_view s) {
    v.insert(v.end(), s.begin(), s.end());
    return *this;
  }
};

/// A ULog file, message by message.
class Ulog {
 public:
  explicit Ulog(std::uint8_t version = 1) {
    bytes_ = {0x55, 0x4C, 0x6F, 0x67, 0x01, 0x12, 0x35, version};
    Bytes t;
    t.u64(1000);
    bytes_.insert(bytes_.end(), t.v.begin(), t.v.end());
  }
  Ulog& message(char type, const std::vector<std::uint8_t>& body) {
    Bytes h;
    h.u16(static_cast<std::uint16_t>(body.size())).u8(static_cast<std::uint8_t>(type));
    bytes_.insert(bytes_.end(), h.v.begin(), h.v.end());
    bytes_.insert(bytes_.end(), body.begin(), body.end());
    return *this;
  }
  Ulog& flag_bits(std::uint8_t incompat0 = 0, std::array<std::uint64_t, 3> offsets = {}) {
    Bytes b;
    for (int i = 0; i < 8; ++i) b.u8(0);
    b.u8(incompat0);
    for (int i = 1; i < 8; ++i) b.u8(0);
    for (const auto o : offsets) b.u64(o);
    return message('B', b.v);
  }
  Ulog& format(std::string_view definition) { return message('F', Bytes{}.text(definition).v); }
  Ulog& add(std::uint16_t msg_id, std::string_view topic, std::uint8_t multi_id = 0) {
    return message('A', Bytes{}.u8(multi_id).u16(msg_id).text(topic).v);
  }
  Ulog& data(std::uint16_t msg_id, const Bytes& payload) {
    Bytes b;
    b.u16(msg_id);
    b.v.insert(b.v.end(), payload.v.begin(), payload.v.end());
    return message('D', b.v);
  }
  Ulog& raw(const std::vector<std::uint8_t>& b) {
    bytes_.insert(bytes_.end(), b.begin(), b.end());
    return *this;
  }
  [[nodiscard]] std::size_t size() const { return bytes_.size(); }
  [[nodiscard]] const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

constexpr std::string_view kAttitudeFormat =
    "vehicle_attitude:uint64_t timestamp;float[4] q;uint8_t quat_reset_counter;uint8_t[3] _padding0;";
constexpr std::string_view kGlobalFormat =
    "vehicle_global_position:uint64_t timestamp;double lat;double lon;float alt;bool lat_lon_valid;"
    "bool alt_valid;uint8_t[2] _padding0;";
constexpr std::string_view kLocalFormat =
    "vehicle_local_position:uint64_t timestamp;double ref_lat;double ref_lon;float ref_alt;float x;"
    "float y;float z;bool xy_valid;bool z_valid;bool xy_global;bool z_global;";
constexpr std::string_view kGimbalFormat =
    "gimbal_device_attitude_status:uint64_t timestamp;uint8_t target_system;uint8_t target_component;"
    "uint16_t device_flags;float[4] q;uint8_t[4] _padding0;";

Bytes attitude(std::uint64_t t_us, std::array<float, 4> q = {1, 0, 0, 0}, bool padding = true) {
  Bytes b;
  b.u64(t_us);
  for (const float c : q) b.f32(c);
  b.u8(0);
  if (padding) b.u8(0).u8(0).u8(0);
  return b;
}

Bytes global(std::uint64_t t_us, double lat, double lon, float alt, bool valid = true) {
  return Bytes{}.u64(t_us).f64(lat).f64(lon).f32(alt).u8(valid).u8(valid).u8(0).u8(0);
}

Bytes local(std::uint64_t t_us, float x, float y, float z, bool valid, bool global_ref, double ref_lat = 45,
            double ref_lon = 7, float ref_alt = 300) {
  return Bytes{}.u64(t_us).f64(ref_lat).f64(ref_lon).f32(ref_alt).f32(x).f32(y).f32(z)
      .u8(valid).u8(valid).u8(global_ref).u8(global_ref);
}

/// A valid log with two attitudes on msg_id 0.
Ulog attitude_log() {
  Ulog u;
  u.flag_bits().format(kAttitudeFormat).add(0, "vehicle_attitude");
  u.data(0, attitude(1'000'000)).data(0, attitude(2'000'000, {0, 1, 0, 0}));
  return u;
}

FlightLog parse(const Ulog& u, const UlogOptions& options = {}, UlogSummary* summary = nullptr) {
  return parse_ulog(u.bytes(), "test.ulg", options, summary);
}

/// The InputError parsing `bytes` throws (fails the test when none).
InputError error_of(std::span<const std::uint8_t> bytes, const UlogOptions& options = {}) {
  try {
    (void)parse_ulog(bytes, "test.ulg", options);
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "test.ulg");
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("none");
}

TEST(UlogParse, AttitudeTimeAndPlace) {
  const FlightLog log = parse(attitude_log());
  ASSERT_EQ(log.attitudes.size(), 2u);
  EXPECT_EQ(log.attitudes[0].time_s, 1.0);
  EXPECT_TRUE(log.attitudes[0].q_ned_frd.isApprox(Quat::Identity()));
  EXPECT_EQ(log.attitudes[1].time_s, 2.0);
  EXPECT_TRUE(log.attitudes[1].q_ned_frd.isApprox(Quat(0, 1, 0, 0)));  // (w, x, y, z) order
  EXPECT_EQ(log.attitudes[1].place.message, "vehicle_attitude");
  EXPECT_EQ(log.attitudes[1].place.index, 5);  // B F A D D
  EXPECT_TRUE(log.skipped.empty());
}

TEST(UlogParse, BadMagicAndShortHeaderAreErrors) {
  std::vector<std::uint8_t> bytes = attitude_log().bytes();
  bytes[1] = 'X';
  EXPECT_EQ(error_of(bytes).field(), "header");
  const std::vector<std::uint8_t> header(bytes.begin(), bytes.begin() + 10);
  EXPECT_EQ(error_of(header).field(), "header");
  EXPECT_EQ(error_of(std::vector<std::uint8_t>{}).field(), "header");
  std::vector<std::uint8_t> v2 = attitude_log().bytes();
  v2[7] = 2;
  EXPECT_EQ(error_of(v2).field(), "version");
}

TEST(UlogParse, MessagePastTheEndIsACountedCut) {
  Ulog u = attitude_log();
  u.raw(Bytes{}.u16(1000).u8('D').u16(0).v);  // says 1000 bytes, has 2
  const FlightLog log = parse(u);
  EXPECT_EQ(log.attitudes.size(), 2u);
  EXPECT_EQ(log.skipped.at("truncated"), 1);
  // A file cut inside a message header, too.
  Ulog v = attitude_log();
  v.raw({0x05});
  EXPECT_EQ(parse(v).skipped.at("truncated"), 1);
}

TEST(UlogParse, DefinitionsCutOffLeaveNoSamplesAndSayWhy) {
  const std::vector<std::uint8_t> all = attitude_log().bytes();
  const std::vector<std::uint8_t> cut(all.begin(), all.begin() + 70);  // inside the F
  const InputError e = error_of(cut);
  EXPECT_NE(std::string(e.what()).find("truncated 1"), std::string::npos) << e.what();
}

TEST(UlogParse, FlagBitsIncompatibleAndShortAreErrors) {
  Ulog u;
  u.flag_bits(0x02).format(kAttitudeFormat).add(0, "vehicle_attitude").data(0, attitude(1));
  const InputError e = error_of(u.bytes());
  EXPECT_EQ(e.field(), "incompat_flags");
  EXPECT_EQ(e.line(), 1);
  Ulog s;
  s.message('B', std::vector<std::uint8_t>(16, 0));
  EXPECT_EQ(error_of(s.bytes()).field(), "flag_bits");
}

TEST(UlogParse, RecursiveFormatOfATopicReadIsAnError) {
  Ulog u;
  u.flag_bits().format("vehicle_attitude:uint64_t timestamp;vehicle_attitude inner;float[4] q;");
  u.add(0, "vehicle_attitude");
  const InputError e = error_of(u.bytes());
  EXPECT_EQ(e.field(), "vehicle_attitude");
  EXPECT_EQ(e.line(), 3);  // the A
  EXPECT_NE(std::string(e.what()).find("contains itself"), std::string::npos);
  Ulog mutual;
  mutual.flag_bits().format("a_t:uint8_t x;b_t y;").format("b_t:a_t z;");
  mutual.format("vehicle_attitude:uint64_t timestamp;a_t nested;float[4] q;").add(0, "vehicle_attitude");
  EXPECT_NE(std::string(error_of(mutual.bytes()).what()).find("contains itself"), std::string::npos);
}

TEST(UlogParse, UnknownTypeOrBadFieldOfATopicReadIsAnError) {
  for (const std::string_view def :
       {"vehicle_attitude:uint64_t timestamp;quux_t[2] extra;float[4] q;",
        "vehicle_attitude:uint64_t timestamp;float[x] q;", "vehicle_attitude:uint64_t timestamp;floatq;",
        "vehicle_attitude:uint64_t timestamp;float q;",                   // not [4]
        "vehicle_attitude:uint64_t timestamp;int32_t[4] q;",              // not a real
        "vehicle_attitude:float timestamp;float[4] q;",                   // not an integer
        "vehicle_attitude:uint64_t timestamp;"}) {                        // no q
    Ulog u;
    u.flag_bits().format(def).add(0, "vehicle_attitude").data(0, attitude(1));
    const InputError e = error_of(u.bytes());
    EXPECT_EQ(e.line(), 3) << def;
    EXPECT_EQ(e.field().rfind("vehicle_attitude", 0), 0u) << def << ": " << e.what();
  }
}

TEST(UlogParse, BrokenFormatsOfTopicsNotReadAreIgnored) {
  Ulog u = attitude_log();
  u.format("sensor_x:uint64_t timestamp;sensor_x again;").add(7, "sensor_x").data(7, Bytes{}.u64(5));
  u.add(8, "undefined_topic").data(8, Bytes{}.u64(5));
  u.format("no colon here");
  UlogSummary summary;
  const FlightLog log = parse(u, {}, &summary);
  EXPECT_EQ(log.attitudes.size(), 2u);
  EXPECT_EQ(summary.samples.at({"sensor_x", 0}), 1);
  EXPECT_EQ(summary.samples.at({"undefined_topic", 0}), 1);
  EXPECT_EQ(log.skipped.at("bad_format"), 1);
}

TEST(UlogParse, AddForAnUndefinedFormatOfATopicReadIsAnError) {
  Ulog u;
  u.flag_bits().add(0, "vehicle_attitude").data(0, attitude(1));
  const InputError e = error_of(u.bytes());
  EXPECT_EQ(e.field(), "vehicle_attitude");
  EXPECT_NE(std::string(e.what()).find("not defined"), std::string::npos);
}

TEST(UlogParse, DataForAnUnknownMsgIdIsCounted) {
  Ulog u = attitude_log();
  u.data(9, attitude(3'000'000));
  u.message('R', Bytes{}.u16(0).v).data(0, attitude(4'000'000));  // removed: unknown from now on
  const FlightLog log = parse(u);
  EXPECT_EQ(log.attitudes.size(), 2u);
  EXPECT_EQ(log.skipped.at("unknown_msg_id"), 2);
}

TEST(UlogParse, NestedTypesShiftTheFieldsAfterThem) {
  Ulog u;
  u.flag_bits().format("inner_t:uint16_t a;uint8_t b;");
  u.format("vehicle_attitude:uint64_t timestamp;inner_t[2] extra;float[4] q;").add(0, "vehicle_attitude");
  Bytes p;
  p.u64(1'500'000).u16(0xFFFF).u8(0xFF).u16(0xFFFF).u8(0xFF).f32(0).f32(0).f32(0).f32(1);
  u.data(0, p);
  const FlightLog log = parse(u);
  ASSERT_EQ(log.attitudes.size(), 1u);
  EXPECT_TRUE(log.attitudes[0].q_ned_frd.isApprox(Quat(0, 0, 0, 1)));
}

TEST(UlogParse, PaddingMayBeMissingNeededFieldsMayNot) {
  Ulog u;
  u.flag_bits().format(kAttitudeFormat).add(0, "vehicle_attitude");
  u.data(0, attitude(1'000'000, {1, 0, 0, 0}, false));  // no _padding0: decoded
  Bytes cut;
  cut.u64(2'000'000).f32(1).f32(0);  // q cut after two components
  u.data(0, cut);
  Bytes longer = attitude(3'000'000);
  longer.u64(0xDEADBEEF);  // longer than the format: its fields are decoded
  u.data(0, longer);
  const FlightLog log = parse(u);
  ASSERT_EQ(log.attitudes.size(), 2u);
  EXPECT_EQ(log.attitudes[1].time_s, 3.0);
  EXPECT_EQ(log.skipped.at("short_payload"), 1);
  bool noted = false;
  for (const auto& n : log.notes) noted = noted || n.find("longer than the format") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(UlogParse, NanZeroTimeAndStepsBackAreCounted) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Ulog u;
  u.flag_bits().format(kAttitudeFormat).add(0, "vehicle_attitude");
  u.data(0, attitude(0));                               // never stamped
  u.data(0, attitude(1'000'000, {nan, 0, 0, 0}));       // NaN
  u.data(0, attitude(1'000'000, {0, 0, 0, 0}));         // not a rotation
  u.data(0, attitude(2'000'000));
  u.data(0, attitude(1'500'000));                       // back in time
  u.format(kGlobalFormat).add(1, "vehicle_global_position");
  u.data(1, global(2'000'000, std::nan(""), 7, 300));
  u.data(1, global(2'100'000, 95, 7, 300));
  u.data(1, global(2'200'000, 45, 7, 300, false));      // lat_lon_valid false
  u.data(1, global(2'300'000, 45, 7, 300));
  const FlightLog log = parse(u);
  EXPECT_EQ(log.attitudes.size(), 1u);
  ASSERT_EQ(log.positions.size(), 1u);
  EXPECT_EQ(log.skipped.at("zero_time"), 1);
  EXPECT_EQ(log.skipped.at("bad_quaternion"), 2);
  EXPECT_EQ(log.skipped.at("time_back"), 1);
  EXPECT_EQ(log.skipped.at("bad_position"), 2);
  EXPECT_EQ(log.skipped.at("not_valid"), 1);
}

TEST(UlogParse, GlobalPositionIsPreferredAndLocalGivesTheOrigin) {
  Ulog u;
  u.flag_bits().format(kGlobalFormat).format(kLocalFormat);
  u.add(1, "vehicle_global_position").add(2, "vehicle_local_position");
  u.data(2, local(1'000'000, 1, 2, -3, true, true));
  u.data(1, global(1'000'000, 45.001, 7.002, 310.5f));
  const FlightLog log = parse(u);
  ASSERT_EQ(log.positions.size(), 1u);
  ASSERT_TRUE(log.positions[0].geodetic.has_value());
  EXPECT_EQ(log.positions[0].geodetic->lat_deg, 45.001);
  EXPECT_EQ(log.positions[0].geodetic->lon_deg, 7.002);
  EXPECT_EQ(log.positions[0].geodetic->alt_m, 310.5);
  ASSERT_TRUE(log.local_origin.has_value());
  EXPECT_EQ(log.local_origin->lat_deg, 45.0);
  EXPECT_EQ(log.local_origin->alt_m, 300.0);
}

TEST(UlogParse, LocalPositionWithoutGlobalOneOriginChangesAreSkipped) {
  Ulog u;
  u.flag_bits().format(kLocalFormat).add(2, "vehicle_local_position");
  u.data(2, local(1'000'000, 1, 2, -3, true, false));   // before the origin is known: same frame
  u.data(2, local(2'000'000, 4, 5, -6, true, true));
  u.data(2, local(3'000'000, 7, 8, -9, false, true));   // xy/z not valid
  u.data(2, local(4'000'000, 7, 8, -9, true, true, 45.5));  // a new origin: another frame
  u.data(2, local(5'000'000, 1, 1, -1, true, true));
  const FlightLog log = parse(u);
  ASSERT_EQ(log.positions.size(), 3u);
  ASSERT_TRUE(log.positions[1].local_ned.has_value());
  EXPECT_FALSE(log.positions[1].geodetic.has_value());
  EXPECT_TRUE(log.positions[1].local_ned->isApprox(Vec3(4, 5, -6)));
  ASSERT_TRUE(log.local_origin.has_value());
  EXPECT_EQ(log.local_origin->lat_deg, 45.0);
  EXPECT_EQ(log.local_origin->lon_deg, 7.0);
  EXPECT_EQ(log.skipped.at("not_valid"), 1);
  EXPECT_EQ(log.skipped.at("origin_changed"), 1);
}

TEST(UlogParse, GimbalReferenceFromDeviceFlags) {
  Ulog u;
  u.flag_bits().format(kAttitudeFormat).format(kGimbalFormat);
  u.add(0, "vehicle_attitude").add(3, "gimbal_device_attitude_status");
  u.data(0, attitude(1'000'000));
  const std::array<std::uint16_t, 5> flags{16, 0, 16 | 32, 64, 4 | 8};
  for (std::size_t i = 0; i < flags.size(); ++i) {
    Bytes p;
    p.u64(1'000'000 + 100'000 * i).u8(1).u8(154).u16(flags[i]);
    p.f32(0.9238795f).f32(0).f32(-0.3826834f).f32(0);  // pitched 45° down
    p.u8(0).u8(0).u8(0).u8(0);
    u.data(3, p);
  }
  const FlightLog log = parse(u);
  ASSERT_EQ(log.gimbal.size(), 5u);
  EXPECT_EQ(log.gimbal[0].reference, GimbalReference::kEarth);           // YAW_LOCK
  EXPECT_EQ(log.gimbal[1].reference, GimbalReference::kEarthVehicleYaw); // follow the vehicle
  EXPECT_EQ(log.gimbal[2].reference, GimbalReference::kEarthVehicleYaw); // YAW_IN_VEHICLE_FRAME wins
  EXPECT_EQ(log.gimbal[3].reference, GimbalReference::kEarth);           // YAW_IN_EARTH_FRAME
  EXPECT_EQ(log.gimbal[4].reference, GimbalReference::kEarthVehicleYaw);
  EXPECT_TRUE(log.gimbal[0].q.isApprox(Quat(0.9238795, 0, -0.3826834, 0), 1e-6));
  EXPECT_EQ(log.gimbal[0].place.message, "gimbal_device_attitude_status");
}

TEST(UlogParse, InstanceOptionPicksTheMultiId) {
  Ulog u;
  u.flag_bits().format(kAttitudeFormat).add(0, "vehicle_attitude", 0).add(1, "vehicle_attitude", 1);
  u.data(0, attitude(1'000'000)).data(1, attitude(1'000'000, {0, 0, 1, 0})).data(1, attitude(2'000'000));
  EXPECT_EQ(parse(u).attitudes.size(), 1u);
  const FlightLog second = parse(u, {.instance = 1});
  ASSERT_EQ(second.attitudes.size(), 2u);
  EXPECT_TRUE(second.attitudes[0].q_ned_frd.isApprox(Quat(0, 0, 1, 0)));
  EXPECT_THROW((void)parse(u, {.instance = 256}), InputError);
  EXPECT_FALSE(UlogOptions{.instance = -1}.validate().empty());
  EXPECT_TRUE(UlogOptions{}.validate().empty());
}

TEST(UlogParse, AppendedDataAfterACutOffMessage) {
  Ulog u;
  u.flag_bits(0x01, {0, 0, 0});  // offsets patched below
  u.format(kAttitudeFormat).add(0, "vehicle_attitude").data(0, attitude(1'000'000));
  u.raw(Bytes{}.u16(27).u8('D').u16(0).u64(1'500'000).v);  // the log stopped inside this message
  const std::size_t offset = u.size();
  u.data(0, attitude(2'000'000));
  std::vector<std::uint8_t> bytes = u.bytes();
  const std::uint64_t o = offset;
  std::memcpy(bytes.data() + 16 + 3 + 16, &o, 8);  // appended_offsets[0]
  UlogSummary summary;
  const FlightLog log = parse_ulog(bytes, "test.ulg", {}, &summary);
  ASSERT_EQ(log.attitudes.size(), 2u);
  EXPECT_EQ(log.attitudes[1].time_s, 2.0);
  EXPECT_EQ(log.skipped.at("truncated"), 1);
  EXPECT_EQ(summary.appended_sections, 1);
  // An offset past the end is counted and ignored.
  const std::uint64_t past = bytes.size() + 1;
  std::memcpy(bytes.data() + 16 + 3 + 16, &past, 8);
  EXPECT_EQ(parse_ulog(bytes, "test.ulg").skipped.at("bad_appended_offset"), 1);
}

TEST(UlogParse, CorruptionResumesAfterTheNextSyncMessage) {
  Ulog u = attitude_log();
  u.raw({0x00, 0x00, 0x00, 0x13, 0x37, 0x00});  // not a message
  u.message('S', {0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12});
  u.data(0, attitude(3'000'000));
  UlogSummary summary;
  const FlightLog log = parse(u, {}, &summary);
  EXPECT_EQ(log.attitudes.size(), 3u);
  EXPECT_EQ(log.skipped.at("corrupt"), 1);
  EXPECT_EQ(summary.corrupt_bytes, 6 + 3 + 8);  // up to the end of the sync magic
}

TEST(UlogParse, UnknownMessageTypesAreSkipped) {
  Ulog u = attitude_log();
  u.message('Z', {1, 2, 3});
  u.data(0, attitude(3'000'000));
  const FlightLog log = parse(u);
  EXPECT_EQ(log.attitudes.size(), 3u);
  EXPECT_EQ(log.skipped.at("unknown_type"), 1);
}

TEST(UlogParse, VersionZeroHasNoFlagBits) {
  Ulog u(0);
  u.format(kAttitudeFormat).add(0, "vehicle_attitude").data(0, attitude(1'000'000));
  UlogSummary summary;
  EXPECT_EQ(parse(u, {}, &summary).attitudes.size(), 1u);
  EXPECT_EQ(summary.version, 0);
}

TEST(UlogParse, GarbageNeverCrashes) {
  // Seeded byte noise after a valid start, and every prefix of a valid log: a log or an InputError.
  const std::vector<std::uint8_t> base = attitude_log().bytes();
  std::uint32_t state = 12345;
  for (int round = 0; round < 300; ++round) {
    std::vector<std::uint8_t> bytes = base;
    for (int i = 0; i < 40; ++i) {
      state = state * 1664525u + 1013904223u;
      bytes[16 + (state >> 8) % (bytes.size() - 16)] = static_cast<std::uint8_t>(state >> 24);
    }
    try {
      (void)parse_ulog(bytes, "noise.ulg");
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), "noise.ulg");
    }
  }
  for (std::size_t n = 0; n <= base.size(); ++n) {
    try {
      (void)parse_ulog(std::span(base.data(), n), "prefix.ulg");
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), "prefix.ulg");
    }
  }
}

}  // namespace
}  // namespace flyloc::flightlog
