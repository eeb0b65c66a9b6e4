#pragma once
// Tests that need a file or program that scripts/install-deps.sh installs (opencv-doc's videos and
// chessboards, opencv-data's cascades, chromium, gdal-bin's ogrinfo, libxml2-utils' xmllint).
// Without it such a test is skipped, with a message naming the package, on a developer's machine;
// in CI (environment variable CI=true) it fails instead: there a missing package is the project's
// fault, and a skipped test would hide it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

namespace flyloc::testing {

/// True when the environment variable CI is exactly "true" (.ci/run sets it, as CI services do).
inline bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string_view(ci) == "true";
}

/// A path (anything with a '/') must exist; a bare name must be an executable file in a PATH
/// directory, as the shell would find it.
inline bool is_installed(const std::filesystem::path& path_or_tool) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path_or_tool.string().find('/') != std::string::npos) return fs::exists(path_or_tool, ec);
  const char* env = std::getenv("PATH");
  const std::string dirs = env != nullptr ? env : "";
  for (std::size_t begin = 0; begin <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', begin), dirs.size());
    const fs::path candidate = fs::path(dirs.substr(begin, end - begin)) / path_or_tool;
    if (end > begin && fs::is_regular_file(candidate, ec) &&
        (fs::status(candidate, ec).permissions() & fs::perms::others_exec) != fs::perms::none) {
      return true;
    }
    begin = end + 1;
  }
  return false;
}

/// "" when `path_or_tool` is installed; otherwise a sentence naming it and its Debian package.
inline std::string missing_message(const std::filesystem::path& path_or_tool, std::string_view package) {
  if (is_installed(path_or_tool)) return "";
  return path_or_tool.string() + " is missing: scripts/install-deps.sh installs it (Debian package " +
         std::string(package) + ")";
}

}  // namespace flyloc::testing

/// Ends the current test when `path_or_tool` (a path, or a program looked up on PATH) is missing:
/// a failure when CI=true, a skip otherwise, with a message that names `package`. A macro because
/// it must return from the test body, as GTEST_SKIP does; use it there (or in a void helper).
#define FLYLOC_REQUIRE_INSTALLED(path_or_tool, package)                                                \
  do {                                                                                                 \
    const std::string flyloc_missing_ = ::flyloc::testing::missing_message((path_or_tool), (package)); \
    if (!flyloc_missing_.empty()) {                                                                    \
      if (::flyloc::testing::in_ci()) {                                                                \
        GTEST_FAIL() << flyloc_missing_ << "; CI=true, where no test may skip";                       \
      }                                                                                                \
      GTEST_SKIP() << flyloc_missing_;                                                                 \
    }                                                                                                  \
  } while (false)
