// Messages and frames: golden bytes from node-mavlink, the wire order by hand, round trips with
// extension fields set and zero (v2 truncation), and the payload padding of short frames.
#include <gtest/gtest.h>

#include <vector>

#include "flyloc/mavlink/messages.hpp"
#include "flyloc/mavlink/parser.hpp"
#include "mavlink/message_samples.hpp"

namespace flyloc::mavlink {
namespace {

using Bytes = std::vector<std::uint8_t>;

// node-mavlink 2.3.0: new MavLinkProtocolV2(1, 1).serialize(heartbeat, 7) with type 2 (quadrotor),
// autopilot 12 (PX4), base_mode 0x51, custom_mode 0x10000, system_status 4, mavlink_version 3.
const Bytes kGoldenHeartbeat{0xfd, 0x09, 0x00, 0x00, 0x07, 0x01, 0x01, 0x00, 0x00, 0x00, 0x00,
                             0x00, 0x01, 0x00, 0x02, 0x0c, 0x51, 0x04, 0x03, 0xe7, 0x47};
Heartbeat golden_heartbeat() {
  return {.type = 2, .autopilot = 12, .base_mode = 0x51, .custom_mode = 0x10000,
          .system_status = 4, .mavlink_version = 3};
}

// One complete frame through a fresh parser.
Frame parse_one(const Bytes& bytes) {
  Parser parser;
  auto frames = parser.push(bytes);
  EXPECT_EQ(frames.size(), 1u);
  EXPECT_EQ(parser.buffered(), 0u);
  return frames.empty() ? Frame{} : frames.front();
}

TEST(MavlinkMessages, HeartbeatEncodesToNodeMavlinksBytes) {
  EXPECT_EQ(encode(golden_heartbeat(), {.seq = 7, .sysid = 1, .compid = 1}), kGoldenHeartbeat);
}

TEST(MavlinkMessages, HeartbeatDecodesFromNodeMavlinksBytes) {
  const Frame frame = parse_one(kGoldenHeartbeat);
  EXPECT_EQ(frame.version, Version::kV2);
  EXPECT_EQ(frame.header.seq, 7);
  EXPECT_EQ(frame.msgid, 0u);
  EXPECT_EQ(decode<Heartbeat>(frame), golden_heartbeat());
  EXPECT_FALSE(decode<Attitude>(frame).has_value());
}

TEST(MavlinkMessages, GlobalPositionIntWireOrderByHand) {
  // uint32/int32 first (time_boot_ms, lat, lon, alt, relative_alt), then int16/uint16.
  const auto p = pack(GlobalPositionInt{.time_boot_ms = 0x04030201, .lat = 0x14131211, .lon = 0,
                                        .alt = 0, .relative_alt = 0, .vx = 0, .vy = 0, .vz = 0,
                                        .hdg = 0x1A19});
  EXPECT_EQ(p.size(), 28u);
  EXPECT_EQ((Bytes{p.begin(), p.begin() + 8}), (Bytes{1, 2, 3, 4, 0x11, 0x12, 0x13, 0x14}));
  EXPECT_EQ(p[26], 0x19);
  EXPECT_EQ(p[27], 0x1A);
}

TEST(MavlinkMessages, ExtensionsFollowTheBaseFieldsUnsorted) {
  // HOME_POSITION's only 8-byte field is an extension: last, not first.
  HomePosition home{};
  home.latitude = 1;
  home.time_usec = 0x0807060504030201ull;
  const auto p = pack(home);
  EXPECT_EQ(p[0], 1);
  EXPECT_EQ((Bytes{p.begin() + 52, p.end()}), (Bytes{1, 2, 3, 4, 5, 6, 7, 8}));
  // COMMAND_ACK: base command (u16), result; then progress, result_param2 (i32) as declared.
  const auto a = pack(CommandAck{.command = 0x0201, .result = 3, .progress = 4,
                                 .result_param2 = 0x08070605, .target_system = 9,
                                 .target_component = 10});
  EXPECT_EQ((Bytes{a.begin(), a.end()}), (Bytes{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
}

TEST(MavlinkMessages, MountStatusWireOrderByHand) {
  // ardupilotmega.xml: the three int32 pointing angles, then the target ids; mount_mode extends.
  const auto p = pack(MountStatus{.target_system = 0x0D, .target_component = 0x0E,
                                  .pointing_a = 0x04030201, .pointing_b = 0x08070605,
                                  .pointing_c = 0x0C0B0A09, .mount_mode = 0x0F});
  EXPECT_EQ((Bytes{p.begin(), p.end()}),
            (Bytes{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15}));
}

TEST(MavlinkMessages, FloatsAreLittleEndianIeee) {
  const auto p = pack(Attitude{.time_boot_ms = 0, .roll = 1.0f});  // 0x3F800000
  EXPECT_EQ((Bytes{p.begin() + 4, p.begin() + 8}), (Bytes{0x00, 0x00, 0x80, 0x3F}));
}

template <class M>
void expect_round_trip(const M& m, const Header& header) {
  SCOPED_TRACE(M::kName);
  const Bytes bytes = encode(m, header);
  ASSERT_GE(bytes.size(), kHeaderLengthV2 + 1 + kChecksumLength);
  const std::size_t length = bytes[1];
  EXPECT_EQ(bytes.size(), kHeaderLengthV2 + length + kChecksumLength);
  EXPECT_GE(length, 1u);
  EXPECT_LE(length, M::kLength);
  EXPECT_NE(bytes[kHeaderLengthV2 + length - 1], 0) << "trailing zeros are truncated";
  const Frame frame = parse_one(bytes);
  EXPECT_EQ(frame.msgid, M::kId);
  EXPECT_EQ(frame.header.seq, header.seq);
  EXPECT_EQ(frame.header.sysid, header.sysid);
  EXPECT_EQ(frame.header.compid, header.compid);
  EXPECT_EQ(decode<M>(frame), m);
  const auto any = decode_message(frame);
  ASSERT_TRUE(any.has_value());
  ASSERT_TRUE(std::holds_alternative<M>(*any));
  EXPECT_EQ(std::get<M>(*any), m);
}

TEST(MavlinkMessages, EveryMessageRoundTripsWithExtensionsSet) {
  std::apply(
      [](const auto&... m) { (expect_round_trip(m, {.seq = 200, .sysid = 7, .compid = 9}), ...); },
      testing::all_samples());
}

template <class M>
void expect_extensions_truncated(const M& full) {
  SCOPED_TRACE(M::kName);
  const M m = testing::without_extensions(full);
  expect_round_trip(m, {});
  const Bytes bytes = encode(m, {});
  EXPECT_LE(bytes[1], M::kBaseLength) << "zero extensions never reach the wire";
  if (M::kBaseLength < M::kLength) {
    EXPECT_GT(encode(full, {})[1], M::kBaseLength) << "set extensions reach the wire";
  }
}

TEST(MavlinkMessages, EveryMessageRoundTripsWithExtensionsZero) {
  std::apply([](const auto&... m) { (expect_extensions_truncated(m), ...); },
             testing::all_samples());
}

TEST(MavlinkMessages, AllZeroPayloadKeepsOneByte) {
  const Bytes bytes = encode(Heartbeat{.mavlink_version = 0}, {});
  EXPECT_EQ(bytes[1], 1);
  EXPECT_EQ(bytes.size(), kHeaderLengthV2 + 1 + kChecksumLength);
  EXPECT_EQ(decode<Heartbeat>(parse_one(bytes)), Heartbeat{.mavlink_version = 0});
}

TEST(MavlinkMessages, TruncatedMiddleFieldsDecodeAsZero) {
  // COMMAND_LONG with its last bytes (target ids, confirmation) zero: 28 bytes on the wire.
  CommandLong c{.command = 0x0190, .param1 = 1.0f};
  const Bytes bytes = encode(c, {});
  EXPECT_EQ(bytes[1], 30);  // the command's high byte 0x01 is the last non-zero one
  EXPECT_EQ(decode<CommandLong>(parse_one(bytes)), c);
}

TEST(MavlinkMessages, ShortAndLongPayloadsUnpack) {
  const std::vector<std::uint8_t> two{0x90, 0x01};
  EXPECT_EQ(unpack<CommandAck>(two), (CommandAck{.command = 400}));
  EXPECT_EQ(unpack<CommandAck>(std::span<const std::uint8_t>{}), CommandAck{});
  std::vector<std::uint8_t> long_payload(40, 0);
  long_payload[0] = 0x90, long_payload[1] = 0x01, long_payload[39] = 0xFF;
  EXPECT_EQ(unpack<CommandAck>(long_payload), (CommandAck{.command = 400}));
}

TEST(MavlinkMessages, InfoTableMatchesTheStructs) {
  const MessageInfo* info = find_message_info(GimbalDeviceAttitudeStatus::kId);
  ASSERT_NE(info, nullptr);
  EXPECT_STREQ(info->name, "GIMBAL_DEVICE_ATTITUDE_STATUS");
  EXPECT_EQ(info->crc_extra, 137);
  EXPECT_EQ(info->base_length, 40);
  EXPECT_EQ(info->length, 49);
  EXPECT_EQ(find_message_info(1), nullptr);  // SYS_STATUS: not one flyloc knows
  const MessageInfo* mount = find_message_info(MountStatus::kId);
  ASSERT_NE(mount, nullptr);
  EXPECT_STREQ(mount->name, "MOUNT_STATUS");
  EXPECT_EQ(mount->crc_extra, 134);  // ardupilotmega.xml; the dronekit tlog's frames pass with it
  EXPECT_EQ(mount->base_length, 14);
  EXPECT_EQ(mount->length, 15);
}

// EXTENDED_SYS_STATE: two uint8 fields in declaration order; CRC_EXTRA 130 from common.xml (the
// same as node-mavlink's MAGIC_NUMBER, which the cross tests check on the wire).
TEST(MavlinkMessages, ExtendedSysStateByHand) {
  const auto p = pack(ExtendedSysState{.vtol_state = 3, .landed_state = 1});
  EXPECT_EQ((std::vector<std::uint8_t>{p.begin(), p.end()}), (std::vector<std::uint8_t>{3, 1}));
  const MessageInfo* info = find_message_info(ExtendedSysState::kId);
  ASSERT_NE(info, nullptr);
  EXPECT_STREQ(info->name, "EXTENDED_SYS_STATE");
  EXPECT_EQ(info->crc_extra, 130);
  EXPECT_EQ(info->length, 2);
  // Truncated on the wire to the last non-zero byte: ON_GROUND alone leaves {0, 1}.
  EXPECT_EQ(unpack<ExtendedSysState>(std::vector<std::uint8_t>{0, 1}), (ExtendedSysState{.landed_state = 1}));
}

}  // namespace
}  // namespace flyloc::mavlink
