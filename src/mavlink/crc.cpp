#include "flyloc/mavlink/crc.hpp"

namespace flyloc::mavlink {

std::uint16_t crc_accumulate(std::span<const std::uint8_t> bytes, std::uint16_t crc) {
  for (const std::uint8_t b : bytes) crc = crc_accumulate(b, crc);
  return crc;
}

}  // namespace flyloc::mavlink
