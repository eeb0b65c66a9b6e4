// flyloc's MAVLink codec against node-mavlink 2.3.0 (tests/peers/node, docs/mavlink.md "Cross
// tests"), both ways, for every message flyloc reads or sends (common.xml, and ardupilotmega.xml
// for MOUNT_STATUS), with extension fields set and zero: node-mavlink encodes and flyloc decodes
// (and must produce the same bytes), flyloc encodes and node-mavlink decodes. The fixture
// mavlink_peers_npm_ci installs node-mavlink into the build tree.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "flyloc/mavlink/messages.hpp"
#include "flyloc/mavlink/parser.hpp"
#include "mavlink/message_samples.hpp"
#include "support/require_installed.hpp"

namespace flyloc::mavlink {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Bytes = std::vector<std::uint8_t>;

const fs::path kPeerDir = FLYLOC_NODE_PEER_DIR;

// The fields of each message under their MAVLink names, as the peer script reads and writes them.
json fields_of(const Heartbeat& m) {
  return {{"type", m.type}, {"autopilot", m.autopilot}, {"base_mode", m.base_mode},
          {"custom_mode", m.custom_mode}, {"system_status", m.system_status},
          {"mavlink_version", m.mavlink_version}};
}
json fields_of(const Attitude& m) {
  return {{"time_boot_ms", m.time_boot_ms}, {"roll", m.roll}, {"pitch", m.pitch}, {"yaw", m.yaw},
          {"rollspeed", m.rollspeed}, {"pitchspeed", m.pitchspeed}, {"yawspeed", m.yawspeed}};
}
json fields_of(const AttitudeQuaternion& m) {
  return {{"time_boot_ms", m.time_boot_ms}, {"q1", m.q1}, {"q2", m.q2}, {"q3", m.q3}, {"q4", m.q4},
          {"rollspeed", m.rollspeed}, {"pitchspeed", m.pitchspeed}, {"yawspeed", m.yawspeed},
          {"repr_offset_q", m.repr_offset_q}};
}
json fields_of(const LocalPositionNed& m) {
  return {{"time_boot_ms", m.time_boot_ms}, {"x", m.x}, {"y", m.y}, {"z", m.z},
          {"vx", m.vx}, {"vy", m.vy}, {"vz", m.vz}};
}
json fields_of(const GlobalPositionInt& m) {
  return {{"time_boot_ms", m.time_boot_ms}, {"lat", m.lat}, {"lon", m.lon}, {"alt", m.alt},
          {"relative_alt", m.relative_alt}, {"vx", m.vx}, {"vy", m.vy}, {"vz", m.vz},
          {"hdg", m.hdg}};
}
json fields_of(const CommandLong& m) {
  return {{"target_system", m.target_system}, {"target_component", m.target_component},
          {"command", m.command}, {"confirmation", m.confirmation}, {"param1", m.param1},
          {"param2", m.param2}, {"param3", m.param3}, {"param4", m.param4},
          {"param5", m.param5}, {"param6", m.param6}, {"param7", m.param7}};
}
json fields_of(const CommandAck& m) {
  return {{"command", m.command}, {"result", m.result}, {"progress", m.progress},
          {"result_param2", m.result_param2}, {"target_system", m.target_system},
          {"target_component", m.target_component}};
}
json fields_of(const SetPositionTargetLocalNed& m) {
  return {{"time_boot_ms", m.time_boot_ms}, {"target_system", m.target_system},
          {"target_component", m.target_component}, {"coordinate_frame", m.coordinate_frame},
          {"type_mask", m.type_mask}, {"x", m.x}, {"y", m.y}, {"z", m.z}, {"vx", m.vx},
          {"vy", m.vy}, {"vz", m.vz}, {"afx", m.afx}, {"afy", m.afy}, {"afz", m.afz},
          {"yaw", m.yaw}, {"yaw_rate", m.yaw_rate}};
}
json fields_of(const HomePosition& m) {
  return {{"latitude", m.latitude}, {"longitude", m.longitude}, {"altitude", m.altitude},
          {"x", m.x}, {"y", m.y}, {"z", m.z}, {"q", m.q}, {"approach_x", m.approach_x},
          {"approach_y", m.approach_y}, {"approach_z", m.approach_z},
          {"time_usec", std::to_string(m.time_usec)}};  // a string: JSON numbers are doubles
}
json fields_of(const CameraTrackingGeoStatus& m) {
  return {{"tracking_status", m.tracking_status}, {"lat", m.lat}, {"lon", m.lon},
          {"alt", m.alt}, {"h_acc", m.h_acc}, {"v_acc", m.v_acc}, {"vel_n", m.vel_n},
          {"vel_e", m.vel_e}, {"vel_d", m.vel_d}, {"vel_acc", m.vel_acc}, {"dist", m.dist},
          {"hdg", m.hdg}, {"hdg_acc", m.hdg_acc}, {"camera_device_id", m.camera_device_id}};
}
json fields_of(const GimbalDeviceAttitudeStatus& m) {
  return {{"target_system", m.target_system}, {"target_component", m.target_component},
          {"time_boot_ms", m.time_boot_ms}, {"flags", m.flags}, {"q", m.q},
          {"angular_velocity_x", m.angular_velocity_x},
          {"angular_velocity_y", m.angular_velocity_y},
          {"angular_velocity_z", m.angular_velocity_z}, {"failure_flags", m.failure_flags},
          {"delta_yaw", m.delta_yaw}, {"delta_yaw_velocity", m.delta_yaw_velocity},
          {"gimbal_device_id", m.gimbal_device_id}};
}
json fields_of(const MountStatus& m) {
  return {{"target_system", m.target_system}, {"target_component", m.target_component},
          {"pointing_a", m.pointing_a}, {"pointing_b", m.pointing_b},
          {"pointing_c", m.pointing_c}, {"mount_mode", m.mount_mode}};
}

json fields_of(const ExtendedSysState& m) {
  return {{"vtol_state", m.vtol_state}, {"landed_state", m.landed_state}};
}

std::string to_hex(const Bytes& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (const std::uint8_t b : bytes) s += {digits[b >> 4], digits[b & 0xF]};
  return s;
}

Bytes from_hex(const std::string& s) {
  Bytes out;
  for (std::size_t i = 0; i + 1 < s.size(); i += 2) {
    out.push_back(static_cast<std::uint8_t>(std::stoi(s.substr(i, 2), nullptr, 16)));
  }
  return out;
}

// Runs the peer script on `input`; its output lines. Fails the test on a non-zero exit.
std::vector<std::string> run_peer(const std::string& mode, const std::string& input) {
  const fs::path dir = fs::temp_directory_path() /
                       ("flyloc-mavlink-peer-" + std::to_string(::getpid()) + "-" + mode);
  fs::create_directories(dir);
  const fs::path in = dir / "in", out = dir / "out", err = dir / "err";
  std::ofstream(in) << input;
  const std::string command = "node '" + (kPeerDir / "mavlink_peer.js").string() + "' " + mode +
                              " < '" + in.string() + "' > '" + out.string() + "' 2> '" +
                              err.string() + "'";
  const int rc = std::system(command.c_str());
  std::ifstream out_stream(out), err_stream(err);
  std::stringstream err_text;
  err_text << err_stream.rdbuf();
  std::vector<std::string> lines;
  for (std::string line; std::getline(out_stream, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  fs::remove_all(dir);
  EXPECT_EQ(rc, 0) << command << "\n" << err_text.str();
  return lines;
}

#define FLYLOC_REQUIRE_NODE_MAVLINK()                                                      \
  FLYLOC_REQUIRE_INSTALLED("node", "nodejs");                                              \
  FLYLOC_REQUIRE_INSTALLED(kPeerDir / "node_modules" / "node-mavlink" / "package.json",    \
                           "npm: the fixture mavlink_peers_npm_ci runs `npm ci` in the build tree")

// One message of each case the cross tests cover.
struct Case {
  json request;      // for the peer's encode
  Message expected;  // what flyloc must decode
  Header header;
  int version = 2;
  bool is_signed = false;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  std::uint8_t seq = 0;
  const auto add = [&](const auto& m, int version, bool is_signed) {
    using M = std::decay_t<decltype(m)>;
    const Header header{.seq = seq++, .sysid = 1, .compid = 1};
    json request = {{"name", M::kName}, {"version", version}, {"seq", header.seq},
                    {"sysid", header.sysid}, {"compid", header.compid}, {"fields", fields_of(m)}};
    if (is_signed) request["signed"] = {{"link_id", 3}, {"timestamp_ms", 1700000000000}};
    out.push_back({request, Message(m), header, version, is_signed});
  };
  std::apply(
      [&](const auto&... m) {
        (add(m, 2, false), ...);
        (add(testing::without_extensions(m), 2, false), ...);
        // node-mavlink's v1 writes the whole payload, extensions too, and 8-bit ids only.
        ((std::decay_t<decltype(m)>::kId < 256 ? add(m, 1, false) : void()), ...);
      },
      testing::all_samples());
  add(testing::full_heartbeat(), 2, true);
  add(testing::full_gimbal_device_attitude_status(), 2, true);
  return out;
}

TEST(MavlinkNodePeer, FlylocDecodesWhatNodeMavlinkEncodes) {
  FLYLOC_REQUIRE_NODE_MAVLINK();
  const std::vector<Case> all = cases();
  json requests = json::array();
  for (const Case& c : all) requests.push_back(c.request);
  const auto lines = run_peer("encode", requests.dump());
  ASSERT_EQ(lines.size(), all.size());

  Parser stream_parser;  // all frames as one stream: nothing lost, nothing skipped
  std::size_t streamed = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Case& c = all[i];
    SCOPED_TRACE(c.request.dump());
    const Bytes bytes = from_hex(lines[i]);
    Parser parser;
    const auto frames = parser.push(bytes);
    streamed += stream_parser.push(bytes).size();
    ASSERT_EQ(frames.size(), 1u) << lines[i];
    const Frame& f = frames[0];
    EXPECT_EQ(f.version == Version::kV1 ? 1 : 2, c.version);
    EXPECT_EQ(f.header.seq, c.header.seq);
    EXPECT_EQ(f.signature.has_value(), c.is_signed);
    EXPECT_EQ(decode_message(f), c.expected);
    if (c.version == 2 && !c.is_signed) {
      // Same bytes, truncation included, when flyloc encodes the message itself.
      const Bytes ours = std::visit([&](const auto& m) { return encode(m, c.header); }, c.expected);
      EXPECT_EQ(to_hex(ours), lines[i]);
    }
  }
  EXPECT_EQ(streamed, all.size());
  EXPECT_EQ(stream_parser.stats().frames_lost, 0u);
  EXPECT_EQ(stream_parser.stats().bytes_skipped, 0u);
  EXPECT_EQ(stream_parser.stats().signed_frames, 2u);
}

TEST(MavlinkNodePeer, NodeMavlinkDecodesWhatFlylocEncodes) {
  FLYLOC_REQUIRE_NODE_MAVLINK();
  std::vector<Case> all;
  for (const Case& c : cases()) {
    if (c.version == 2 && !c.is_signed) all.push_back(c);  // flyloc encodes unsigned v2 only
  }
  std::string hex;
  std::vector<Bytes> frames;
  for (const Case& c : all) {
    frames.push_back(std::visit([&](const auto& m) { return encode(m, c.header); }, c.expected));
    hex += to_hex(frames.back()) + "\n";
  }
  const auto lines = run_peer("decode", hex);
  ASSERT_EQ(lines.size(), all.size() + 1);  // one per frame, then the summary
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Case& c = all[i];
    SCOPED_TRACE(c.request.dump());
    const json got = json::parse(lines[i]);
    EXPECT_EQ(got["name"], c.request["name"]);
    EXPECT_EQ(got["seq"], c.header.seq);
    EXPECT_EQ(got["version"], 2);
    EXPECT_EQ(got["signed"], false);
    EXPECT_EQ(got["payload_length"], frames[i][1]) << "node-mavlink read the truncated length";
    EXPECT_EQ(got["fields"], c.request["fields"]) << lines[i];
  }
  const json summary = json::parse(lines.back());
  EXPECT_EQ(summary["crc_errors"], 0);
  EXPECT_EQ(summary["unknown"], 0);
}

}  // namespace
}  // namespace flyloc::mavlink
