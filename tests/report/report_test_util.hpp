#pragma once
// Helpers of the report tests: counting markup, and golden files in tests/data/ compared after
// the version of flyloc is replaced by "VERSION". FLYLOC_UPDATE_GOLDEN=1 rewrites the goldens.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "flyloc/report/svg.hpp"

namespace flyloc::report::test {

inline std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

/// "flyloc 0.1.0" -> "flyloc VERSION", so that a release does not invalidate the goldens.
inline std::string normalize_version(std::string s) {
  const std::string from = "flyloc " + std::string(version()), to = "flyloc VERSION";
  for (auto p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
  return s;
}

/// tests/data/, found from this file's path so that the tests run from any folder.
inline std::filesystem::path data_dir() { return std::filesystem::path(__FILE__).parent_path().parent_path() / "data"; }

inline void expect_golden(const std::string& actual, const std::string& name) {
  const auto path = data_dir() / name;
  const std::string normalized = normalize_version(actual);
  if (const char* u = std::getenv("FLYLOC_UPDATE_GOLDEN"); u && std::string(u) == "1") {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << normalized;
    return;
  }
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << "missing golden " << path << " (run with FLYLOC_UPDATE_GOLDEN=1 to write it)";
  std::ostringstream golden;
  golden << in.rdbuf();
  // Line by line, so that a failure names the first line that differs.
  std::istringstream a(normalized), g(golden.str());
  std::string la, lg;
  for (int line = 1;; ++line) {
    const bool more_a = static_cast<bool>(std::getline(a, la)), more_g = static_cast<bool>(std::getline(g, lg));
    if (!more_a && !more_g) break;
    ASSERT_EQ(la, lg) << name << ":" << line << " differs from the golden (FLYLOC_UPDATE_GOLDEN=1 rewrites it "
                      << "after a deliberate change; look at the new picture first)";
    ASSERT_EQ(more_a, more_g) << name << ": different number of lines";
  }
}

}  // namespace flyloc::report::test
