#pragma once
/// A streaming MAVLink parser (docs/mavlink.md, "Parser"): push bytes in any chunks, get the frames
/// they complete. Whatever is not a frame flyloc can read is dropped and counted, never thrown:
/// the bytes come from a radio link or a log file. It holds at most one frame's bytes.
#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include "flyloc/mavlink/frame.hpp"

namespace flyloc::mavlink {

struct ParserStats {
  std::uint64_t frames = 0;         ///< frames decoded (checksum matched), v1 and v2
  std::uint64_t signed_frames = 0;  ///< of those, v2 frames with a signature (not verified)
  std::uint64_t v1_frames = 0;      ///< of those, MAVLink 1 frames
  std::uint64_t bad_crc = 0;        ///< candidate frames whose checksum did not match
  std::uint64_t unknown_id = 0;     ///< frames of a message id without a known CRC_EXTRA: skipped
  std::uint64_t malformed = 0;      ///< impossible headers: unknown incompat flags, length too long
  std::uint64_t bytes_skipped = 0;  ///< bytes dropped while hunting for a start byte
  std::uint64_t frames_lost = 0;    ///< missing sequence numbers, per (sysid, compid)
  bool operator==(const ParserStats&) const = default;
};

class Parser {
 public:
  /// The frames that `bytes` complete, in stream order.
  [[nodiscard]] std::vector<Frame> push(std::span<const std::uint8_t> bytes);

  [[nodiscard]] const ParserStats& stats() const { return stats_; }
  /// Bytes held for a frame not complete yet (at most kMaxFrameLength - 1).
  [[nodiscard]] std::size_t buffered() const { return buffer_.size(); }

 private:
  enum class Step { kNeedMore, kConsumed };
  Step step(std::vector<Frame>& out);
  void consume(std::size_t n);
  void drop_start_byte();
  void count_sequence(const Header& header);

  std::vector<std::uint8_t> buffer_;  // starts with a start byte, or is empty
  ParserStats stats_;
  std::map<std::uint16_t, std::uint8_t> last_seq_;  // (sysid << 8 | compid) -> last seq seen
};

}  // namespace flyloc::mavlink
