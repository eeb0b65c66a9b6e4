// The streaming parser: garbage between frames, every split of a stream, bad checksums, unknown
// ids, impossible lengths, sequence gaps, v1 and signed v2 frames. Frames from node-mavlink 2.3.0
// where noted.
#include <gtest/gtest.h>

#include <vector>

#include "flyloc/mavlink/crc.hpp"
#include "flyloc/mavlink/messages.hpp"
#include "flyloc/mavlink/parser.hpp"
#include "mavlink/message_samples.hpp"

namespace flyloc::mavlink {
namespace {

using Bytes = std::vector<std::uint8_t>;

// node-mavlink: MavLinkProtocolV1(1, 1).serialize(heartbeat, 8), fields as in messages_test.cpp.
const Bytes kV1Heartbeat{0xfe, 0x09, 0x08, 0x01, 0x01, 0x00, 0x00, 0x00, 0x01,
                         0x00, 0x02, 0x0c, 0x51, 0x04, 0x03, 0x5d, 0xd9};
// node-mavlink: MavLinkProtocolV2(1, 1, IFLAG_SIGNED), serialize(heartbeat type 6, autopilot 8,
// seq 10), sign(link 3, key sha256("flyloc cross test"), 2023-11-14T22:13:20Z).
const Bytes kSignedHeartbeat{0xfd, 0x09, 0x01, 0x00, 0x0a, 0x01, 0x01, 0x00, 0x00, 0x00, 0x00,
                             0x00, 0x00, 0x00, 0x06, 0x08, 0x00, 0x00, 0x03, 0x79, 0x5f, 0x03,
                             0x00, 0xe0, 0x6f, 0x9e, 0x75, 0x19, 0xba, 0x77, 0xf4, 0xa6, 0x55,
                             0x66};

void append(Bytes& to, const Bytes& from) { to.insert(to.end(), from.begin(), from.end()); }

// A v2 frame of any id and payload, with the CRC_EXTRA given (for ids flyloc does not know).
Bytes raw_v2(std::uint32_t msgid, const Bytes& payload, std::uint8_t crc_extra) {
  return encode_frame({.seq = 0, .sysid = 1, .compid = 1}, msgid, crc_extra, payload);
}

// Two frames of every message, some garbage between: what the split test pushes.
Bytes mixed_stream(std::size_t* frame_count) {
  Bytes s{0x00, 0x55, 0xAA};  // noise before the first frame
  std::uint8_t seq = 0;
  std::size_t n = 0;
  std::apply(
      [&](const auto&... m) {
        ((append(s, encode(m, {.seq = seq++, .sysid = 1, .compid = 1})), s.push_back(0x42), ++n,
          append(s, encode(testing::without_extensions(m), {.seq = seq++, .sysid = 1, .compid = 1})),
          ++n),
         ...);
      },
      testing::all_samples());
  *frame_count = n;
  return s;
}

TEST(MavlinkParser, SkipsGarbageBetweenFrames) {
  std::size_t n = 0;
  const Bytes stream = mixed_stream(&n);
  Parser parser;
  const auto frames = parser.push(stream);
  EXPECT_EQ(frames.size(), n);
  EXPECT_EQ(parser.stats().frames, n);
  EXPECT_EQ(parser.stats().bytes_skipped, 3 + n / 2);
  EXPECT_EQ(parser.stats().bad_crc, 0u);
  EXPECT_EQ(parser.stats().frames_lost, 0u);
  std::size_t decoded = 0;
  for (const Frame& f : frames) decoded += decode_message(f).has_value() ? 1 : 0;
  EXPECT_EQ(decoded, n);
}

TEST(MavlinkParser, SameFramesAtEverySplitOfTheStream) {
  std::size_t n = 0;
  const Bytes stream = mixed_stream(&n);
  Parser whole;
  const auto expected = whole.push(stream);
  for (std::size_t cut = 0; cut <= stream.size(); ++cut) {
    Parser parser;
    auto frames = parser.push(std::span(stream).first(cut));
    auto rest = parser.push(std::span(stream).subspan(cut));
    frames.insert(frames.end(), rest.begin(), rest.end());
    ASSERT_EQ(frames.size(), expected.size()) << "cut at " << cut;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      EXPECT_EQ(frames[i].msgid, expected[i].msgid);
      EXPECT_EQ(frames[i].payload, expected[i].payload);
    }
    EXPECT_EQ(parser.stats(), whole.stats()) << "cut at " << cut;
  }
  // And one byte at a time.
  Parser bytewise;
  std::size_t count = 0;
  for (const std::uint8_t b : stream) count += bytewise.push(std::span(&b, 1)).size();
  EXPECT_EQ(count, n);
  EXPECT_EQ(bytewise.stats(), whole.stats());
}

TEST(MavlinkParser, BadCrcIsCountedAndTheNextFrameStillRead) {
  Bytes bad = encode(testing::full_attitude(), {});
  bad[12] ^= 0x01;  // one payload bit
  Bytes stream = bad;
  append(stream, encode(testing::full_heartbeat(), {.seq = 1}));
  Parser parser;
  const auto frames = parser.push(stream);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].msgid, Heartbeat::kId);
  EXPECT_EQ(parser.stats().bad_crc, 1u);
  EXPECT_EQ(parser.stats().bytes_skipped, bad.size() - 1);  // all but its start byte
}

TEST(MavlinkParser, FrameInsideAFalseStartIsFound) {
  // A stray STX whose "frame" would swallow the real one: the bad checksum resyncs one byte on.
  Bytes stream{kStxV2, 20, 0x00, 0x00, 0x00, 0x01, 0x01, 30, 0x00, 0x00};  // ATTITUDE, 20 bytes
  append(stream, encode(testing::full_heartbeat(), {}));
  stream.resize(stream.size() + 20, 0x33);
  Parser parser;
  const auto frames = parser.push(stream);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].msgid, Heartbeat::kId);
  EXPECT_EQ(parser.stats().bad_crc, 1u);
}

TEST(MavlinkParser, UnknownIdIsSkippedWhole) {
  // SYS_STATUS (1): real, but no CRC_EXTRA here; its payload holds a start byte that must not be
  // taken for a frame.
  Bytes stream = raw_v2(1, Bytes(31, kStxV2), 124);
  append(stream, encode(testing::full_heartbeat(), {.seq = 1}));
  Parser parser;
  const auto frames = parser.push(stream);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(parser.stats().unknown_id, 1u);
  EXPECT_EQ(parser.stats().bad_crc, 0u);
  EXPECT_EQ(parser.stats().frames, 1u);
}

TEST(MavlinkParser, ImpossibleLengthAndUnknownFlagsAreMalformed) {
  // HEARTBEAT says 10 payload bytes (it has 9); then a frame with an unknown incompat flag.
  Bytes stream{kStxV2, 10, 0x00, 0x00, 0x00, 0x01, 0x01, 0x00, 0x00, 0x00};
  Bytes flagged = encode(testing::full_heartbeat(), {});
  flagged[2] = 0x02;
  append(stream, flagged);
  append(stream, encode(testing::full_heartbeat(), {}));
  Parser parser;
  const auto frames = parser.push(stream);
  EXPECT_EQ(frames.size(), 1u);
  EXPECT_EQ(parser.stats().malformed, 2u);
  EXPECT_EQ(parser.buffered(), 0u);
}

TEST(MavlinkParser, SequenceGapsPerSender) {
  Parser parser;
  Bytes stream;
  const auto heartbeat = [&](int seq, std::uint8_t compid) {
    append(stream, encode(testing::full_heartbeat(),
                          {.seq = static_cast<std::uint8_t>(seq), .sysid = 1, .compid = compid}));
  };
  for (const int seq : {250, 251, 254, 255, 0, 3}) heartbeat(seq, 1);  // lost 252, 253, 1, 2
  for (const int seq : {7, 8, 9}) heartbeat(seq, 154);  // another component: its own sequence
  append(stream, encode(testing::full_heartbeat(), {.seq = 4, .sysid = 1, .compid = 1}));
  EXPECT_EQ(parser.push(stream).size(), 10u);
  EXPECT_EQ(parser.stats().frames_lost, 4u);
}

TEST(MavlinkParser, ReadsV1Frames) {
  Parser parser;
  const auto frames = parser.push(kV1Heartbeat);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].version, Version::kV1);
  EXPECT_EQ(frames[0].header.seq, 8);
  EXPECT_EQ(decode<Heartbeat>(frames[0]),
            (Heartbeat{.type = 2, .autopilot = 12, .base_mode = 0x51, .custom_mode = 0x10000,
                       .system_status = 4, .mavlink_version = 3}));
  EXPECT_EQ(parser.stats().v1_frames, 1u);
}

TEST(MavlinkParser, V1FrameWithoutExtensionsReadsThemAsZero) {
  // A v1 COMMAND_ACK carries only its 3 base bytes.
  Bytes frame{kStxV1, 3, 0, 1, 1, 77, 0x90, 0x01, 0x00};
  const std::uint16_t crc =
      crc_accumulate(CommandAck::kCrcExtra, crc_accumulate(std::span(frame).subspan(1)));
  frame.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  frame.push_back(static_cast<std::uint8_t>(crc >> 8));
  Parser parser;
  const auto frames = parser.push(frame);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(decode<CommandAck>(frames[0]), (CommandAck{.command = 400}));
}

TEST(MavlinkParser, SignedFrameIsReadAndCountedNotVerified) {
  Parser parser;
  Bytes stream = kSignedHeartbeat;
  append(stream, kSignedHeartbeat);
  stream[stream.size() - 1] ^= 0xFF;  // a wrong signature is still read: flyloc holds no key
  const auto frames = parser.push(stream);
  ASSERT_EQ(frames.size(), 2u);
  ASSERT_TRUE(frames[0].signature.has_value());
  EXPECT_EQ((*frames[0].signature)[0], 3);  // link id
  EXPECT_EQ(frames[0].incompat_flags, kIncompatFlagSigned);
  EXPECT_EQ(decode<Heartbeat>(frames[0])->type, 6);
  EXPECT_EQ(parser.stats().signed_frames, 2u);
  EXPECT_EQ(parser.stats().bytes_skipped, 0u);
}

TEST(MavlinkParser, ZeroLengthPayloadOfNodeMavlinkReads) {
  // node-mavlink truncates an all-zero payload to nothing (MAVLink keeps one byte); read it anyway.
  const Bytes frame{0xfd, 0x00, 0x00, 0x00, 0x00, 0x01, 0x01, 0x00, 0x00, 0x00, 0x79, 0x81};
  Parser parser;
  const auto frames = parser.push(frame);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(decode<Heartbeat>(frames[0]), Heartbeat{.mavlink_version = 0});
}

TEST(MavlinkParser, NeverHoldsMoreThanOneFrame) {
  // A start byte followed by the longest possible unknown frame, fed slowly, then noise.
  Parser parser;
  Bytes stream{kStxV2, 255, 0x00, 0x00, 0x00, 0x01, 0x01, 0x99, 0x99, 0x00};
  stream.resize(kMaxFrameLength - kSignatureLength - 1, 0x11);
  for (const std::uint8_t b : stream) {
    (void)parser.push(std::span(&b, 1));
    EXPECT_LT(parser.buffered(), kMaxFrameLength);
  }
  EXPECT_EQ(parser.buffered(), stream.size());
  const std::uint8_t last = 0x11;
  (void)parser.push(std::span(&last, 1));
  EXPECT_EQ(parser.buffered(), 0u);
  EXPECT_EQ(parser.stats().unknown_id, 1u);
}

}  // namespace
}  // namespace flyloc::mavlink
