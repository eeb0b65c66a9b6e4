// The MAVLink checksum on hand-computed cases and the CRC-16/MCRF4XX check value.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string_view>

#include "flyloc/mavlink/crc.hpp"

namespace flyloc::mavlink {
namespace {

std::span<const std::uint8_t> bytes_of(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(MavlinkCrc, EmptyInputLeavesTheInitialValue) {
  EXPECT_EQ(crc_accumulate(std::span<const std::uint8_t>{}), 0xFFFF);
}

TEST(MavlinkCrc, OneZeroByteByHand) {
  // tmp = 0x00 ^ 0xFF = 0xFF; tmp ^= (tmp << 4) & 0xFF -> 0x0F;
  // crc = 0x00FF ^ (0x0F << 8) ^ (0x0F << 3) ^ (0x0F >> 4) = 0x00FF ^ 0x0F00 ^ 0x0078 = 0x0F87.
  EXPECT_EQ(crc_accumulate(0x00, kCrcInit), 0x0F87);
  const std::array<std::uint8_t, 1> zero{0};
  EXPECT_EQ(crc_accumulate(zero), 0x0F87);
}

TEST(MavlinkCrc, CatalogueCheckValue) {
  // CRC-16/MCRF4XX of "123456789" (the CRC catalogue's check value).
  EXPECT_EQ(crc_accumulate(bytes_of("123456789")), 0x6F91);
}

TEST(MavlinkCrc, AccumulatesInPieces) {
  const std::uint16_t first = crc_accumulate(bytes_of("1234"));
  EXPECT_EQ(crc_accumulate(bytes_of("56789"), first), 0x6F91);
}

TEST(MavlinkCrc, HeartbeatFrameOfNodeMavlinkWithItsCrcExtra) {
  // Header and payload of the golden HEARTBEAT (messages_test.cpp) after the STX, then CRC_EXTRA 50;
  // the frame's last two bytes are e7 47.
  const std::array<std::uint8_t, 18> bytes{0x09, 0x00, 0x00, 0x07, 0x01, 0x01, 0x00, 0x00, 0x00,
                                           0x00, 0x00, 0x01, 0x00, 0x02, 0x0c, 0x51, 0x04, 0x03};
  EXPECT_EQ(crc_accumulate(50, crc_accumulate(bytes)), 0x47E7);
}

}  // namespace
}  // namespace flyloc::mavlink
