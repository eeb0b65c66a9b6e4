// The MAVLink stream parser (docs/mavlink.md, "Parser"). The first byte picks the chunk size the
// rest is pushed in (1 + byte % 64; the parser must not care), the rest is the stream. Nothing may
// throw or abort; beyond the sanitizers the target checks the parser's promises: it holds less
// than one frame, its counters add up, and every frame it hands out re-packs to its own payload.
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <variant>

#include "flyloc/mavlink/messages.hpp"
#include "flyloc/mavlink/parser.hpp"

namespace {

void fail(const char* what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what);
  std::abort();
}

// Packing the decoded message gives back the payload padded with zeros, bit for bit (NaNs too).
void check_repack(const flyloc::mavlink::Frame& frame) {
  const auto message = flyloc::mavlink::decode_message(frame);
  if (!message) fail("a frame of a known id did not decode");
  std::visit(
      [&](const auto& m) {
        const auto packed = flyloc::mavlink::pack(m);
        if (frame.payload.size() > packed.size()) fail("payload longer than its message");
        if (!std::equal(frame.payload.begin(), frame.payload.end(), packed.begin())) {
          fail("re-packed payload differs");
        }
        if (!std::all_of(packed.begin() + static_cast<std::ptrdiff_t>(frame.payload.size()),
                         packed.end(), [](std::uint8_t b) { return b == 0; })) {
          fail("padding did not decode as zero");
        }
      },
      *message);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 64;
  const std::span<const std::uint8_t> stream(data + 1, size - 1);
  flyloc::mavlink::Parser parser;
  std::uint64_t frames = 0;
  for (std::size_t at = 0; at < stream.size(); at += chunk) {
    const auto out = parser.push(stream.subspan(at, std::min(chunk, stream.size() - at)));
    for (const auto& frame : out) check_repack(frame);
    frames += out.size();
    if (parser.buffered() >= flyloc::mavlink::kMaxFrameLength) fail("parser holds a whole frame");
  }
  const auto& s = parser.stats();
  if (s.frames != frames) fail("frames counter differs from the frames handed out");
  if (s.signed_frames > s.frames || s.v1_frames > s.frames) fail("sub-counters exceed frames");
  // Every byte is in a frame, skipped, buffered, or the start byte of a rejected candidate.
  if (s.bytes_skipped + parser.buffered() > stream.size()) fail("more bytes skipped than pushed");
  return 0;
}
