#pragma once
/// MAVLink over UDP (docs/mavlink.md, "Endpoints"): endpoints spelled as MAVSDK spells them, and a
/// non-blocking IPv4 UDP socket that waits with poll(). POSIX only; IPv4 only (a.b.c.d literals and
/// "localhost"; names are not resolved, so parsing never blocks and never touches the network).
///
///   udp://[bind_host]:port    listen: bind there, send to the source of the last datagram
///                             received (nothing can be sent before one arrives)
///   udpin://[bind_host]:port  the same (MAVSDK 2's spelling)
///   udpout://host:port        send to host:port; replies arrive on the same socket
///
/// An empty bind_host (or 0.0.0.0) listens on every interface. A listening port of 0 lets the
/// system pick one (UdpLink::local_port() says which), for tests.
#include <cstddef>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace flyloc::mavlink {

enum class UdpMode {
  kListen,  ///< udp:// and udpin://
  kSendTo,  ///< udpout://
};

struct UdpEndpoint {
  UdpMode mode = UdpMode::kListen;
  std::string host;  ///< dotted quad; listen: the bind address ("" = every interface)
  std::uint16_t port = 0;
  /// The endpoint as parse_endpoint reads it ("udp://:14540", "udpout://127.0.0.1:14580").
  [[nodiscard]] std::string to_string() const;
  bool operator==(const UdpEndpoint&) const = default;
};

/// parse_endpoint's answer: the endpoint, or a sentence saying what is wrong with the text.
struct EndpointParse {
  UdpEndpoint endpoint;  ///< meaningful only when ok()
  std::string error;     ///< empty when the text is a valid endpoint
  [[nodiscard]] bool ok() const { return error.empty(); }
};

/// Reads "udp://[host]:port", "udpin://[host]:port" or "udpout://host:port". Never throws.
[[nodiscard]] EndpointParse parse_endpoint(std::string_view text);

/// One datagram as received, and where it came from.
struct Datagram {
  std::vector<std::uint8_t> bytes;
  std::string from;  ///< "a.b.c.d:port"
  /// When the datagram reached the socket: the kernel's stamp (SO_TIMESTAMP), UNIX s on the
  /// system clock; NaN when the system gave none.
  double received_unix_s = std::nan("");
};

struct UdpStats {
  std::uint64_t datagrams_sent = 0, bytes_sent = 0;
  std::uint64_t datagrams_received = 0, bytes_received = 0;
  std::uint64_t send_no_peer = 0;    ///< listen mode: sends before any datagram named a peer
  std::uint64_t send_errors = 0;     ///< sendto failed (a full buffer included: UDP drops, never waits)
  std::uint64_t receive_errors = 0;  ///< recvfrom or poll failed (EINTR not counted)
  std::uint64_t peer_changes = 0;    ///< listen mode: the last datagram came from a new source
};

/// A UDP socket for one endpoint. Non-blocking: send() never waits; receive() waits at most its
/// timeout. Move-only; closes its socket when destroyed.
class UdpLink {
 public:
  /// Opens (and in listen mode binds) the socket. nullopt with `error` set (a sentence naming the
  /// endpoint and the system's reason) when the system refuses, e.g. a port already in use.
  [[nodiscard]] static std::optional<UdpLink> open(const UdpEndpoint& endpoint, std::string* error);

  UdpLink(UdpLink&& other) noexcept;
  UdpLink& operator=(UdpLink&& other) noexcept;
  UdpLink(const UdpLink&) = delete;
  UdpLink& operator=(const UdpLink&) = delete;
  ~UdpLink();

  /// Sends one datagram to the peer. False (and counted) when there is no peer yet or the system
  /// did not take it.
  bool send(std::span<const std::uint8_t> bytes);
  /// The datagrams that arrive within `timeout_s` (0: only those already queued), at most
  /// `max_datagrams`: returns as soon as at least one is there, with all that are queued then.
  [[nodiscard]] std::vector<Datagram> receive(double timeout_s, std::size_t max_datagrams = 64);

  /// Where send() sends: udpout's host, or the source of the last datagram received.
  [[nodiscard]] std::optional<std::string> peer() const;
  /// The port the socket is bound to: listen, the one asked for or the system's pick for 0;
  /// udpout, the system's pick once the first datagram went out (0 before).
  [[nodiscard]] std::uint16_t local_port() const;
  [[nodiscard]] const UdpEndpoint& endpoint() const { return endpoint_; }
  [[nodiscard]] const UdpStats& stats() const { return stats_; }

 private:
  UdpLink(int fd, UdpEndpoint endpoint);

  int fd_ = -1;
  UdpEndpoint endpoint_;
  bool has_peer_ = false;
  std::uint32_t peer_addr_ = 0;  // network byte order
  std::uint16_t peer_port_ = 0;  // network byte order
  UdpStats stats_;
  std::vector<std::uint8_t> buffer_;  // 64 KiB once the first receive needs it
};

}  // namespace flyloc::mavlink
