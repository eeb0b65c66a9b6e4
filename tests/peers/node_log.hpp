#pragma once
// What the peer tests share about tests/peers/node/autopilot.js (docs/mavlink.md, "The test
// autopilot"): the check that node and node-mavlink are installed, and reading its log of the
// messages it received (one JSON object per line: name, fields, time).
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "support/require_installed.hpp"

namespace flyloc::peers {

/// The pinned node package of the build tree (the fixture node_mavlink runs `npm ci` there).
inline const std::filesystem::path kNodePeerDir = FLYLOC_NODE_PEER_DIR;

#define FLYLOC_REQUIRE_NODE_MAVLINK()                                                                      \
  FLYLOC_REQUIRE_INSTALLED("node", "nodejs");                                                              \
  FLYLOC_REQUIRE_INSTALLED(::flyloc::peers::kNodePeerDir / "node_modules" / "node-mavlink" / "package.json", \
                           "npm: the fixture mavlink_peers_npm_ci runs `npm ci` in the build tree")

/// The log's entries of one message name.
inline std::vector<nlohmann::json> messages(const std::vector<nlohmann::json>& log, const std::string& name) {
  std::vector<nlohmann::json> out;
  for (const nlohmann::json& j : log) {
    if (j.is_object() && j.value("name", "") == name) out.push_back(j);
  }
  return out;
}

/// The COMMAND_LONGs of one MAV_CMD.
inline std::vector<nlohmann::json> commands(const std::vector<nlohmann::json>& log, int id) {
  std::vector<nlohmann::json> out;
  for (const nlohmann::json& j : messages(log, "COMMAND_LONG")) {
    if (j["fields"]["command"] == id) out.push_back(j);
  }
  return out;
}

}  // namespace flyloc::peers
