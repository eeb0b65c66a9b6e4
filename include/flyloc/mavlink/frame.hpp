#pragma once
/// MAVLink frames, v2 and v1 (docs/mavlink.md, "Framing"). Encoding writes v2 only; the parser
/// (parser.hpp) reads both, because flight-log tlogs are often v1.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace flyloc::mavlink {

inline constexpr std::uint8_t kStxV2 = 0xFD;
inline constexpr std::uint8_t kStxV1 = 0xFE;
inline constexpr std::size_t kHeaderLengthV2 = 10;  ///< STX .. msgid, before the payload
inline constexpr std::size_t kHeaderLengthV1 = 6;
inline constexpr std::size_t kChecksumLength = 2;
inline constexpr std::size_t kSignatureLength = 13;  ///< link id, 48-bit timestamp, 48-bit signature
inline constexpr std::size_t kMaxPayloadLength = 255;
inline constexpr std::size_t kMaxFrameLength =
    kHeaderLengthV2 + kMaxPayloadLength + kChecksumLength + kSignatureLength;
/// incompat_flags bit of a signed v2 frame; any other incompat bit makes a frame unreadable.
inline constexpr std::uint8_t kIncompatFlagSigned = 0x01;

enum class Version { kV1, kV2 };

/// Who sends a frame and its place in the sender's sequence.
struct Header {
  std::uint8_t seq = 0;
  std::uint8_t sysid = 1;
  std::uint8_t compid = 1;
};

/// One frame whose checksum matched, as the parser hands it out.
struct Frame {
  Version version = Version::kV2;
  std::uint8_t incompat_flags = 0;  ///< v2 only
  std::uint8_t compat_flags = 0;    ///< v2 only
  Header header;
  std::uint32_t msgid = 0;  ///< 24 bits in v2, 8 in v1
  /// As on the wire: a v2 payload may be shorter than the message (trailing zeros truncated);
  /// the message decoders pad it with zeros.
  std::vector<std::uint8_t> payload;
  /// The 13 bytes after the checksum of a signed v2 frame, not verified (flyloc holds no key).
  std::optional<std::array<std::uint8_t, kSignatureLength>> signature;
};

/// What the codec knows of one message: its id, CRC_EXTRA and payload lengths.
struct MessageInfo {
  std::uint32_t id = 0;
  const char* name = "";
  std::uint8_t crc_extra = 0;
  std::uint8_t base_length = 0;  ///< the fields before the extensions (a v1 frame's full payload)
  std::uint8_t length = 0;       ///< with the extension fields
};

/// The message of `msgid` among those flyloc knows (messages.hpp), or nullptr.
[[nodiscard]] const MessageInfo* find_message_info(std::uint32_t msgid);

/// A v2 frame of `payload` (the message's full length), its trailing zero bytes truncated (at least
/// one byte kept), no signature. `msgid` must fit in 24 bits.
[[nodiscard]] std::vector<std::uint8_t> encode_frame(const Header& header, std::uint32_t msgid,
                                                     std::uint8_t crc_extra,
                                                     std::span<const std::uint8_t> payload);

/// The payload length a v2 frame carries for `payload`: without its trailing zeros, at least 1.
[[nodiscard]] std::size_t truncated_length(std::span<const std::uint8_t> payload);

}  // namespace flyloc::mavlink
