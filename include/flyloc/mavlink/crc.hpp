#pragma once
/// The MAVLink checksum: CRC-16/MCRF4XX (X.25 polynomial 0x1021 reflected, initial 0xFFFF, no final
/// XOR), computed over the frame after its STX byte and then over the message's CRC_EXTRA byte
/// (docs/mavlink.md, "CRC").
#include <cstddef>
#include <cstdint>
#include <span>

namespace flyloc::mavlink {

inline constexpr std::uint16_t kCrcInit = 0xFFFF;

/// One byte into the running checksum, as MAVLink's crc_accumulate.
[[nodiscard]] constexpr std::uint16_t crc_accumulate(std::uint8_t byte, std::uint16_t crc) {
  auto tmp = static_cast<std::uint8_t>(byte ^ static_cast<std::uint8_t>(crc & 0xFF));
  tmp = static_cast<std::uint8_t>(tmp ^ static_cast<std::uint8_t>(tmp << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
}

/// The bytes into the running checksum `crc` (kCrcInit to start one).
[[nodiscard]] std::uint16_t crc_accumulate(std::span<const std::uint8_t> bytes,
                                           std::uint16_t crc = kCrcInit);

}  // namespace flyloc::mavlink
