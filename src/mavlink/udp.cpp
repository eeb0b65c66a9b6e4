#include "flyloc/mavlink/udp.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/uio.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <utility>

namespace flyloc::mavlink {
namespace {

bool all_digits(std::string_view s) {
  if (s.empty()) return false;
  for (const char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

// A dotted quad of decimal numbers 0..255 without leading zeros (which some readers take as octal).
bool is_ipv4(std::string_view s) {
  int parts = 0;
  std::size_t begin = 0;
  while (begin <= s.size()) {
    const std::size_t dot = std::min(s.find('.', begin), s.size());
    const std::string_view part = s.substr(begin, dot - begin);
    if (!all_digits(part) || part.size() > 3 || (part.size() > 1 && part[0] == '0')) return false;
    if (std::stoi(std::string(part)) > 255) return false;
    ++parts;
    begin = dot + 1;
  }
  return parts == 4;
}

std::string quoted(std::string_view s) {
  std::string out;  // appended, not "'" + s + "'", which GCC 12 wrongly warns about (-Wrestrict)
  out.reserve(s.size() + 2);
  out += '\'';
  out += s;
  out += '\'';
  return out;
}

std::string address_text(std::uint32_t addr_net, std::uint16_t port_net) {
  std::array<char, INET_ADDRSTRLEN> buf{};
  in_addr a{};
  a.s_addr = addr_net;
  ::inet_ntop(AF_INET, &a, buf.data(), buf.size());
  return std::string(buf.data()) + ":" + std::to_string(ntohs(port_net));
}

std::string system_error(const std::string& what) {
  return what + ": " + std::strerror(errno);
}

}  // namespace

std::string UdpEndpoint::to_string() const {
  const char* scheme = mode == UdpMode::kListen ? "udp://" : "udpout://";
  return scheme + host + ":" + std::to_string(port);
}

EndpointParse parse_endpoint(std::string_view text) {
  EndpointParse out;
  const auto fail = [&](const std::string& why) {
    out.error = quoted(text) + ": " + why;
    return out;
  };
  const std::size_t sep = text.find("://");
  if (sep == std::string_view::npos) {
    return fail("no scheme; expected udp://[bind_host]:port or udpout://host:port");
  }
  const std::string_view scheme = text.substr(0, sep);
  if (scheme == "udp" || scheme == "udpin") {
    out.endpoint.mode = UdpMode::kListen;
  } else if (scheme == "udpout") {
    out.endpoint.mode = UdpMode::kSendTo;
  } else {
    return fail("the scheme " + quoted(scheme) +
                " is not supported; expected udp:// (or udpin://) to listen, udpout:// to send");
  }
  const std::string_view rest = text.substr(sep + 3);
  if (!rest.empty() && rest.front() == '[') return fail("IPv6 addresses are not supported (IPv4 only)");
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string_view::npos) return fail("no ':port' after the host");
  const std::string_view host = rest.substr(0, colon), port = rest.substr(colon + 1);
  if (host.find(':') != std::string_view::npos) {
    return fail("the host " + quoted(host) + " is not an IPv4 address (IPv6 is not supported)");
  }
  if (host.empty()) {
    if (out.endpoint.mode == UdpMode::kSendTo) return fail("udpout:// needs the host to send to");
  } else if (host == "localhost") {
    out.endpoint.host = "127.0.0.1";
  } else if (is_ipv4(host)) {
    out.endpoint.host = std::string(host);
  } else {
    return fail("the host " + quoted(host) +
                " is not an IPv4 address a.b.c.d (names other than localhost are not resolved)");
  }
  const int min_port = out.endpoint.mode == UdpMode::kListen ? 0 : 1;
  const std::string range = std::to_string(min_port) + " to 65535";
  if (!all_digits(port) || port.size() > 5) {
    return fail("the port " + quoted(port) + " is not a number from " + range);
  }
  const int p = std::stoi(std::string(port));
  if (p < min_port || p > 65535) return fail("the port " + quoted(port) + " is not from " + range);
  out.endpoint.port = static_cast<std::uint16_t>(p);
  return out;
}

std::optional<UdpLink> UdpLink::open(const UdpEndpoint& endpoint, std::string* error) {
  const auto fail = [&](const std::string& why) -> std::optional<UdpLink> {
    if (error != nullptr) *error = endpoint.to_string() + ": " + why;
    return std::nullopt;
  };
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(endpoint.port);
  addr.sin_addr.s_addr = htonl(INADDR_ANY);
  if (!endpoint.host.empty() && ::inet_pton(AF_INET, endpoint.host.c_str(), &addr.sin_addr) != 1) {
    return fail("the host is not an IPv4 address");
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail(system_error("socket"));
  UdpLink link(fd, endpoint);  // closes fd on the failures below
  // The kernel's arrival time of each datagram (Datagram::received_unix_s); best effort.
  const int on = 1;
  (void)::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on);
  if (endpoint.mode == UdpMode::kListen) {
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      return fail(system_error("bind"));
    }
  } else {
    link.has_peer_ = true;
    link.peer_addr_ = addr.sin_addr.s_addr;
    link.peer_port_ = addr.sin_port;
  }
  return link;
}

UdpLink::UdpLink(int fd, UdpEndpoint endpoint) : fd_(fd), endpoint_(std::move(endpoint)) {}

std::uint16_t UdpLink::local_port() const {
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  if (fd_ < 0 || ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len) != 0) return 0;
  return ntohs(bound.sin_port);
}

UdpLink::UdpLink(UdpLink&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      endpoint_(std::move(other.endpoint_)),
      has_peer_(other.has_peer_),
      peer_addr_(other.peer_addr_),
      peer_port_(other.peer_port_),
      stats_(other.stats_),
      buffer_(std::move(other.buffer_)) {}

UdpLink& UdpLink::operator=(UdpLink&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    endpoint_ = std::move(other.endpoint_);
    has_peer_ = other.has_peer_;
    peer_addr_ = other.peer_addr_;
    peer_port_ = other.peer_port_;
    stats_ = other.stats_;
    buffer_ = std::move(other.buffer_);
  }
  return *this;
}

UdpLink::~UdpLink() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpLink::send(std::span<const std::uint8_t> bytes) {
  if (!has_peer_) {
    ++stats_.send_no_peer;
    return false;
  }
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = peer_addr_;
  to.sin_port = peer_port_;
  const ssize_t n = ::sendto(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL,
                             reinterpret_cast<const sockaddr*>(&to), sizeof to);
  if (n < 0 || static_cast<std::size_t>(n) != bytes.size()) {
    ++stats_.send_errors;
    return false;
  }
  ++stats_.datagrams_sent;
  stats_.bytes_sent += bytes.size();
  return true;
}

std::vector<Datagram> UdpLink::receive(double timeout_s, std::size_t max_datagrams) {
  std::vector<Datagram> out;
  if (max_datagrams == 0) return out;
  using Clock = std::chrono::steady_clock;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(std::max(0.0, timeout_s)));
  // One poll, then read what is queued. poll() waits in whole milliseconds: round up, so that a
  // caller looping until a deadline sleeps instead of spinning on a sub-millisecond remainder.
  // EINTR polls again for what is left (bounded: the deadline does not move).
  for (int attempt = 0; attempt < 16; ++attempt) {
    const double left_s = std::chrono::duration<double>(deadline - Clock::now()).count();
    const int timeout_ms = left_s <= 0 ? 0 : static_cast<int>(std::ceil(left_s * 1e3));
    pollfd pfd{.fd = fd_, .events = POLLIN, .revents = 0};
    const int ready = ::poll(&pfd, 1, timeout_ms);
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) ++stats_.receive_errors;
    if (ready <= 0) return out;
    break;
  }
  std::vector<std::uint8_t>& buffer = buffer_;
  buffer.resize(65536);  // the largest UDP payload, so nothing is truncated
  while (out.size() < max_datagrams) {
    sockaddr_in from{};
    iovec iov{.iov_base = buffer.data(), .iov_len = buffer.size()};
    alignas(cmsghdr) std::array<char, CMSG_SPACE(sizeof(timeval))> control{};
    msghdr msg{};
    msg.msg_name = &from;
    msg.msg_namelen = sizeof from;
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control.data();
    msg.msg_controllen = control.size();
    const ssize_t n = ::recvmsg(fd_, &msg, 0);
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) ++stats_.receive_errors;
      break;
    }
    ++stats_.datagrams_received;
    stats_.bytes_received += static_cast<std::uint64_t>(n);
    if (endpoint_.mode == UdpMode::kListen) {
      if (has_peer_ && (from.sin_addr.s_addr != peer_addr_ || from.sin_port != peer_port_)) {
        ++stats_.peer_changes;
      }
      has_peer_ = true;
      peer_addr_ = from.sin_addr.s_addr;
      peer_port_ = from.sin_port;
    }
    double received_unix_s = std::nan("");
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMP) {
        timeval tv{};
        std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
        received_unix_s = static_cast<double>(tv.tv_sec) + static_cast<double>(tv.tv_usec) * 1e-6;
      }
    }
    out.push_back({std::vector<std::uint8_t>(buffer.begin(), buffer.begin() + n),
                   address_text(from.sin_addr.s_addr, from.sin_port), received_unix_s});
  }
  return out;
}

std::optional<std::string> UdpLink::peer() const {
  if (!has_peer_) return std::nullopt;
  return address_text(peer_addr_, peer_port_);
}

}  // namespace flyloc::mavlink
