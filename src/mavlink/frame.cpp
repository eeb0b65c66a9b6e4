#include "flyloc/mavlink/frame.hpp"

#include "flyloc/core/check.hpp"
#include "flyloc/mavlink/crc.hpp"

namespace flyloc::mavlink {

std::size_t truncated_length(std::span<const std::uint8_t> payload) {
  std::size_t n = payload.size();
  while (n > 1 && payload[n - 1] == 0) --n;
  return n;
}

std::vector<std::uint8_t> encode_frame(const Header& header, std::uint32_t msgid,
                                       std::uint8_t crc_extra,
                                       std::span<const std::uint8_t> payload) {
  FLYLOC_CHECK(msgid <= 0xFFFFFF, "a v2 message id has 24 bits");
  FLYLOC_CHECK(!payload.empty() && payload.size() <= kMaxPayloadLength,
               "a payload has 1 to 255 bytes");
  const std::size_t n = truncated_length(payload);
  std::vector<std::uint8_t> out;
  out.reserve(kHeaderLengthV2 + n + kChecksumLength);
  out.push_back(kStxV2);
  out.push_back(static_cast<std::uint8_t>(n));
  out.push_back(0);  // incompat_flags: never signed
  out.push_back(0);  // compat_flags
  out.push_back(header.seq);
  out.push_back(header.sysid);
  out.push_back(header.compid);
  out.push_back(static_cast<std::uint8_t>(msgid & 0xFF));
  out.push_back(static_cast<std::uint8_t>((msgid >> 8) & 0xFF));
  out.push_back(static_cast<std::uint8_t>((msgid >> 16) & 0xFF));
  out.insert(out.end(), payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(n));
  std::uint16_t crc = crc_accumulate(std::span(out).subspan(1));
  crc = crc_accumulate(crc_extra, crc);
  out.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  out.push_back(static_cast<std::uint8_t>(crc >> 8));
  return out;
}

}  // namespace flyloc::mavlink
