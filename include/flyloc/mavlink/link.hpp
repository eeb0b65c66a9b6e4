#pragma once
/// A MAVLink link over UDP (docs/mavlink.md, "Endpoints"): messages out as v2 frames from one
/// system and component with their own sequence counter, datagrams in through one Parser.
#include <cstdint>
#include <utility>
#include <vector>

#include "flyloc/mavlink/messages.hpp"
#include "flyloc/mavlink/parser.hpp"
#include "flyloc/mavlink/udp.hpp"

namespace flyloc::mavlink {

class Link {
 public:
  /// Frames go out from (sysid, compid), their sequence numbers counting from 0.
  Link(UdpLink udp, std::uint8_t sysid, std::uint8_t compid)
      : udp_(std::move(udp)), sysid_(sysid), compid_(compid) {}

  /// Sends `message` as one datagram. False when the socket did not take it (udp().stats()).
  template <class M>
  bool send(const M& message) {
    const Header header{.seq = seq_++, .sysid = sysid_, .compid = compid_};
    ++frames_sent_;
    return udp_.send(encode(message, header));
  }

  /// The frames of the datagrams that arrive within `timeout_s` (UdpLink::receive), in order.
  /// Whatever is not a frame is counted in parser_stats().
  [[nodiscard]] std::vector<Frame> receive(double timeout_s) {
    std::vector<Frame> out;
    for (const Datagram& d : udp_.receive(timeout_s)) {
      for (Frame& f : parser_.push(d.bytes)) out.push_back(std::move(f));
    }
    return out;
  }

  [[nodiscard]] std::uint8_t sysid() const { return sysid_; }
  [[nodiscard]] std::uint8_t compid() const { return compid_; }
  [[nodiscard]] std::uint64_t frames_sent() const { return frames_sent_; }
  [[nodiscard]] const ParserStats& parser_stats() const { return parser_.stats(); }
  [[nodiscard]] UdpLink& udp() { return udp_; }
  [[nodiscard]] const UdpLink& udp() const { return udp_; }

 private:
  UdpLink udp_;
  Parser parser_;
  std::uint8_t sysid_, compid_;
  std::uint8_t seq_ = 0;
  std::uint64_t frames_sent_ = 0;
};

}  // namespace flyloc::mavlink
