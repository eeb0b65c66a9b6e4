#include "flyloc/mavlink/parser.hpp"

#include <algorithm>

#include "flyloc/core/check.hpp"
#include "flyloc/mavlink/crc.hpp"

namespace flyloc::mavlink {
namespace {

bool is_start(std::uint8_t b) { return b == kStxV2 || b == kStxV1; }

}  // namespace

std::vector<Frame> Parser::push(std::span<const std::uint8_t> bytes) {
  std::vector<Frame> out;
  // Byte by byte into the buffer, so it never holds more than one frame: every complete frame is
  // taken out before the next byte goes in.
  for (const std::uint8_t b : bytes) {
    if (buffer_.empty() && !is_start(b)) {
      ++stats_.bytes_skipped;
      continue;
    }
    buffer_.push_back(b);
    while (!buffer_.empty() && step(out) == Step::kConsumed) {
    }
    FLYLOC_CHECK(buffer_.size() < kMaxFrameLength, "the parser holds at most one partial frame");
  }
  return out;
}

void Parser::consume(std::size_t n) {
  // The bytes after a consumed frame (or a dropped start byte) may hold more than the next frame's
  // start, so they are scanned again, up to the next start byte.
  const auto it = std::find_if(buffer_.begin() + static_cast<std::ptrdiff_t>(n), buffer_.end(),
                               is_start);
  stats_.bytes_skipped += static_cast<std::uint64_t>(it - buffer_.begin()) - n;
  buffer_.erase(buffer_.begin(), it);
}

void Parser::drop_start_byte() {
  // Resynchronise one byte later: a false start byte in noise must not swallow a real frame
  // that begins inside what looked like its payload.
  consume(1);
}

void Parser::count_sequence(const Header& header) {
  const auto key = static_cast<std::uint16_t>(header.sysid << 8 | header.compid);
  const auto [it, first] = last_seq_.try_emplace(key, header.seq);
  if (!first) {
    stats_.frames_lost += static_cast<std::uint8_t>(header.seq - it->second - 1);
    it->second = header.seq;
  }
}

Parser::Step Parser::step(std::vector<Frame>& out) {
  const bool v2 = buffer_[0] == kStxV2;
  const std::size_t header_length = v2 ? kHeaderLengthV2 : kHeaderLengthV1;
  if (buffer_.size() < header_length) return Step::kNeedMore;

  const std::size_t length = buffer_[1];
  Frame frame;
  frame.version = v2 ? Version::kV2 : Version::kV1;
  if (v2) {
    frame.incompat_flags = buffer_[2];
    frame.compat_flags = buffer_[3];
    frame.header = {buffer_[4], buffer_[5], buffer_[6]};
    frame.msgid = static_cast<std::uint32_t>(buffer_[7] | buffer_[8] << 8 | buffer_[9] << 16);
    if ((frame.incompat_flags & ~kIncompatFlagSigned) != 0) {
      // A flag this parser does not know changes the frame's layout: it cannot be read.
      ++stats_.malformed;
      drop_start_byte();
      return Step::kConsumed;
    }
  } else {
    frame.header = {buffer_[2], buffer_[3], buffer_[4]};
    frame.msgid = buffer_[5];
  }
  const MessageInfo* info = find_message_info(frame.msgid);
  if (info != nullptr && length > info->length) {
    ++stats_.malformed;  // longer than the message can be
    drop_start_byte();
    return Step::kConsumed;
  }
  const bool is_signed = (frame.incompat_flags & kIncompatFlagSigned) != 0;
  const std::size_t total =
      header_length + length + kChecksumLength + (is_signed ? kSignatureLength : 0);
  if (buffer_.size() < total) return Step::kNeedMore;

  if (info == nullptr) {
    // Without its CRC_EXTRA the checksum cannot be checked; a real frame of a message flyloc does
    // not know is the common case (autopilots stream dozens), so skip it whole.
    ++stats_.unknown_id;
    consume(total);
    return Step::kConsumed;
  }
  const std::size_t crc_at = header_length + length;
  std::uint16_t crc = crc_accumulate(std::span(buffer_).subspan(1, crc_at - 1));
  crc = crc_accumulate(info->crc_extra, crc);
  const auto wire_crc = static_cast<std::uint16_t>(buffer_[crc_at] | buffer_[crc_at + 1] << 8);
  if (crc != wire_crc) {
    ++stats_.bad_crc;
    drop_start_byte();
    return Step::kConsumed;
  }

  frame.payload.assign(buffer_.begin() + static_cast<std::ptrdiff_t>(header_length),
                       buffer_.begin() + static_cast<std::ptrdiff_t>(crc_at));
  if (is_signed) {
    std::array<std::uint8_t, kSignatureLength> signature{};
    std::copy_n(buffer_.begin() + static_cast<std::ptrdiff_t>(crc_at + kChecksumLength),
                kSignatureLength, signature.begin());
    frame.signature = signature;
    ++stats_.signed_frames;
  }
  ++stats_.frames;
  if (!v2) ++stats_.v1_frames;
  count_sequence(frame.header);
  consume(total);
  out.push_back(std::move(frame));
  return Step::kConsumed;
}

}  // namespace flyloc::mavlink
