// Endpoints as MAVSDK spells them, and the UDP socket on the loopback interface (docs/mavlink.md,
// "Endpoints"). Every receive here is bounded by its timeout; nothing leaves 127.0.0.1.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "flyloc/mavlink/link.hpp"
#include "flyloc/mavlink/udp.hpp"

namespace flyloc::mavlink {
namespace {

using Bytes = std::vector<std::uint8_t>;

TEST(MavlinkEndpoint, ReadsMavsdkSpellings) {
  const struct {
    const char* text;
    UdpEndpoint expected;
    const char* canonical;
  } cases[] = {
      {"udp://:14540", {UdpMode::kListen, "", 14540}, "udp://:14540"},
      {"udp://0.0.0.0:14540", {UdpMode::kListen, "0.0.0.0", 14540}, "udp://0.0.0.0:14540"},
      {"udpin://127.0.0.1:0", {UdpMode::kListen, "127.0.0.1", 0}, "udp://127.0.0.1:0"},
      {"udp://192.168.1.255:65535", {UdpMode::kListen, "192.168.1.255", 65535},
       "udp://192.168.1.255:65535"},
      {"udpout://127.0.0.1:14580", {UdpMode::kSendTo, "127.0.0.1", 14580},
       "udpout://127.0.0.1:14580"},
      {"udpout://localhost:1", {UdpMode::kSendTo, "127.0.0.1", 1}, "udpout://127.0.0.1:1"},
      {"udpout://10.0.0.0:14550", {UdpMode::kSendTo, "10.0.0.0", 14550},
       "udpout://10.0.0.0:14550"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    const EndpointParse p = parse_endpoint(c.text);
    ASSERT_TRUE(p.ok()) << p.error;
    EXPECT_EQ(p.endpoint, c.expected);
    EXPECT_EQ(p.endpoint.to_string(), c.canonical);
    EXPECT_EQ(parse_endpoint(p.endpoint.to_string()).endpoint, p.endpoint);
  }
}

TEST(MavlinkEndpoint, NamesWhatIsWrong) {
  const struct {
    const char* text;
    const char* says;  // a part of the error sentence
  } cases[] = {
      {"", "no scheme"},
      {"14540", "no scheme"},
      {"tcp://:5760", "scheme 'tcp' is not supported"},
      {"serial:///dev/ttyUSB0:57600", "scheme 'serial' is not supported"},
      {"UDP://:14540", "scheme 'UDP' is not supported"},
      {"udp://", "no ':port'"},
      {"udp://127.0.0.1", "no ':port'"},
      {"udp://:", "the port '' is not a number from 0 to 65535"},
      {"udp://:abc", "the port 'abc' is not a number"},
      {"udp://:-1", "the port '-1' is not a number"},
      {"udp://:+5", "the port '+5' is not a number"},
      {"udp://:14540 ", "the port '14540 ' is not a number"},
      {"udp://:123456", "the port '123456' is not a number"},
      {"udp://:65536", "the port '65536' is not from 0 to 65535"},
      {"udpout://127.0.0.1:0", "the port '0' is not from 1 to 65535"},
      {"udpout://:14580", "udpout:// needs the host"},
      {"udp://[::1]:14540", "IPv6"},
      {"udp://::1:14540", "IPv6"},
      {"udpout://example.com:14580", "'example.com' is not an IPv4 address"},
      {"udp://256.0.0.1:1", "'256.0.0.1' is not an IPv4 address"},
      {"udp://01.2.3.4:1", "'01.2.3.4' is not an IPv4 address"},
      {"udp://1.2.3:1", "'1.2.3' is not an IPv4 address"},
      {"udp://1.2.3.4.5:1", "'1.2.3.4.5' is not an IPv4 address"},
      {"udp://1..3.4:1", "'1..3.4' is not an IPv4 address"},
      {"udp://1.2.3.4.:1", "'1.2.3.4.' is not an IPv4 address"},
      {"udp://1234.2.3.4:1", "'1234.2.3.4' is not an IPv4 address"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    const EndpointParse p = parse_endpoint(c.text);
    ASSERT_FALSE(p.ok());
    EXPECT_NE(p.error.find(c.says), std::string::npos) << p.error;
    const std::string named = std::string("'").append(c.text).append("': ");  // names the text
    EXPECT_EQ(p.error.rfind(named, 0), 0u) << p.error;
  }
}

UdpLink open_or_fail(const std::string& text) {
  const EndpointParse p = parse_endpoint(text);
  EXPECT_TRUE(p.ok()) << p.error;
  std::string error;
  std::optional<UdpLink> link = UdpLink::open(p.endpoint, &error);
  if (!link) {
    std::fprintf(stderr, "%s\n", error.c_str());
    std::abort();  // every test here needs its socket
  }
  return std::move(*link);
}

// Receives until `n` datagrams arrived or `timeout_s` passed (loopback delivers at once; the
// timeout only bounds a broken test).
std::vector<Datagram> receive_n(UdpLink& link, std::size_t n, double timeout_s = 2.0) {
  std::vector<Datagram> out;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (int pass = 0; pass < 1000 && out.size() < n && std::chrono::steady_clock::now() < end;
       ++pass) {
    for (Datagram& d : link.receive(0.05, n - out.size())) out.push_back(std::move(d));
  }
  return out;
}

TEST(MavlinkUdp, ListenRepliesToTheLastSender) {
  UdpLink server = open_or_fail("udp://127.0.0.1:0");
  ASSERT_NE(server.local_port(), 0);
  EXPECT_FALSE(server.peer().has_value());
  EXPECT_FALSE(server.send(Bytes{1}));  // nobody to send to yet
  EXPECT_EQ(server.stats().send_no_peer, 1u);

  const std::string to = "udpout://127.0.0.1:" + std::to_string(server.local_port());
  UdpLink a = open_or_fail(to), b = open_or_fail(to);
  EXPECT_EQ(a.peer(), "127.0.0.1:" + std::to_string(server.local_port()));
  ASSERT_TRUE(a.send(Bytes{1, 2, 3}));
  auto got = receive_n(server, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].bytes, (Bytes{1, 2, 3}));
  EXPECT_EQ(got[0].from, "127.0.0.1:" + std::to_string(a.local_port()));
  EXPECT_EQ(server.peer(), got[0].from);

  ASSERT_TRUE(server.send(Bytes{4, 5}));
  got = receive_n(a, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].bytes, (Bytes{4, 5}));

  ASSERT_TRUE(b.send(Bytes{6}));  // a new source: replies now go to b
  ASSERT_EQ(receive_n(server, 1).size(), 1u);
  EXPECT_EQ(server.peer(), "127.0.0.1:" + std::to_string(b.local_port()));
  EXPECT_EQ(server.stats().peer_changes, 1u);
  ASSERT_TRUE(server.send(Bytes{7}));
  got = receive_n(b, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].bytes, (Bytes{7}));
  EXPECT_TRUE(a.receive(0).empty());

  EXPECT_EQ(server.stats().datagrams_received, 2u);
  EXPECT_EQ(server.stats().bytes_received, 4u);
  EXPECT_EQ(server.stats().datagrams_sent, 2u);
  EXPECT_EQ(server.stats().bytes_sent, 3u);
  EXPECT_EQ(a.stats().datagrams_sent, 1u);
  EXPECT_EQ(a.stats().datagrams_received, 1u);
  EXPECT_EQ(server.stats().send_errors + server.stats().receive_errors, 0u);
}

// Each datagram carries the kernel's arrival time on the system clock: after it was sent, before
// it was read, even when it waited in the socket.
TEST(MavlinkUdp, DatagramsCarryTheirArrivalTime) {
  UdpLink server = open_or_fail("udp://127.0.0.1:0");
  UdpLink a = open_or_fail("udpout://127.0.0.1:" + std::to_string(server.local_port()));
  const auto unix_now = [] {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  };
  // Linux switches arrival stamps on shortly after the first socket asks (a deferred static key);
  // until then a datagram is stamped when it is read. One datagram and a pause let it switch.
  ASSERT_TRUE(a.send(Bytes{0}));
  ASSERT_EQ(receive_n(server, 1).size(), 1u);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double before = unix_now();
  ASSERT_TRUE(a.send(Bytes{1}));
  const double sent = unix_now();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // it waits in the socket
  const auto got = receive_n(server, 1);
  const double read = unix_now();
  ASSERT_EQ(got.size(), 1u);
  ASSERT_TRUE(std::isfinite(got[0].received_unix_s));
  EXPECT_GE(got[0].received_unix_s, before - 1e-6);  // the kernel's clock has microseconds
  EXPECT_LE(got[0].received_unix_s, sent + 1e-6);    // loopback delivers inside the send
  EXPECT_GE(read - got[0].received_unix_s, 0.09);
}

TEST(MavlinkUdp, ReceiveIsBoundedInTimeAndCount) {
  UdpLink server = open_or_fail("udp://127.0.0.1:0");
  UdpLink client = open_or_fail("udpout://127.0.0.1:" + std::to_string(server.local_port()));
  EXPECT_TRUE(server.receive(0).empty());
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(server.receive(0.05).empty());
  // It waited its timeout (poll rounds up to whole milliseconds), not less.
  EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0.05);

  for (std::uint8_t i = 0; i < 5; ++i) ASSERT_TRUE(client.send(Bytes{i}));
  std::vector<Datagram> first;
  for (int pass = 0; pass < 100 && first.empty(); ++pass) first = server.receive(0.05, 3);
  ASSERT_FALSE(first.empty());
  EXPECT_LE(first.size(), 3u);
  std::vector<Datagram> rest = receive_n(server, 5 - first.size());
  ASSERT_EQ(first.size() + rest.size(), 5u);
  first.insert(first.end(), rest.begin(), rest.end());
  for (std::uint8_t i = 0; i < 5; ++i) EXPECT_EQ(first[i].bytes, Bytes{i});  // loopback keeps order
  EXPECT_TRUE(server.receive(0, 0).empty());
}

TEST(MavlinkUdp, APortInUseIsAnErrorNamingTheEndpoint) {
  UdpLink server = open_or_fail("udp://127.0.0.1:0");
  const UdpEndpoint same{UdpMode::kListen, "127.0.0.1", server.local_port()};
  std::string error;
  EXPECT_FALSE(UdpLink::open(same, &error).has_value());
  EXPECT_NE(error.find(same.to_string() + ": bind: "), std::string::npos) << error;
}

TEST(MavlinkUdp, MovedLinkKeepsItsSocket) {
  UdpLink server = open_or_fail("udp://127.0.0.1:0");
  UdpLink client = open_or_fail("udpout://127.0.0.1:" + std::to_string(server.local_port()));
  UdpLink moved = std::move(client);
  ASSERT_TRUE(moved.send(Bytes{9}));
  EXPECT_EQ(receive_n(server, 1).size(), 1u);
  UdpLink assigned = open_or_fail("udp://127.0.0.1:0");
  assigned = std::move(moved);
  ASSERT_TRUE(assigned.send(Bytes{10}));
  EXPECT_EQ(receive_n(server, 1).size(), 1u);
  EXPECT_EQ(assigned.stats().datagrams_sent, 2u);
}

TEST(MavlinkLink, FramesOutWithOurIdsAndSequenceFramesIn) {
  UdpLink server_udp = open_or_fail("udp://127.0.0.1:0");
  Link client(open_or_fail("udpout://127.0.0.1:" + std::to_string(server_udp.local_port())), 7,
              191);
  Link server(std::move(server_udp), 1, 1);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(client.send(Heartbeat{.type = 18, .autopilot = 8}));
  EXPECT_EQ(client.frames_sent(), 3u);
  std::vector<Frame> frames;
  for (int pass = 0; pass < 100 && frames.size() < 3; ++pass) {
    for (Frame& f : server.receive(0.05)) frames.push_back(std::move(f));
  }
  ASSERT_EQ(frames.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(frames[i].header.sysid, 7);
    EXPECT_EQ(frames[i].header.compid, 191);
    EXPECT_EQ(frames[i].header.seq, i);
    EXPECT_EQ(decode<Heartbeat>(frames[i]), (Heartbeat{.type = 18, .autopilot = 8}));
  }
  EXPECT_EQ(server.parser_stats().frames, 3u);
  EXPECT_EQ(server.parser_stats().frames_lost, 0u);
  // The reply goes back to the client's socket.
  ASSERT_TRUE(server.send(CommandAck{.command = 400, .result = 0}));
  std::vector<Frame> acks;
  for (int pass = 0; pass < 100 && acks.empty(); ++pass) acks = client.receive(0.05);
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(decode<CommandAck>(acks[0])->command, 400);
}

}  // namespace
}  // namespace flyloc::mavlink
