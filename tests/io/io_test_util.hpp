#pragma once
// Test support for the io tests: a private temporary directory per test, and a check that an
// InputError names the file, line and field (in its accessors and in what()).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "flyloc/core/error.hpp"

namespace flyloc::testing {

class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string name = std::string("flyloc-io-") + info->test_suite_name() + "-" +
                             info->name() + "-" + std::to_string(::getpid());
    dir_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  [[nodiscard]] std::string path(const std::string& name) const { return (dir_ / name).string(); }
  /// Writes a fixture file and returns its path.
  std::string write(const std::string& name, const std::string& content) const {
    std::ofstream(dir_ / name, std::ios::binary) << content;
    return path(name);
  }
  [[nodiscard]] std::string read(const std::string& name) const {
    std::ifstream in(dir_ / name, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  /// Names of everything in the directory (temporaries included), sorted.
  [[nodiscard]] std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir_)) {
      names.push_back(e.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

 private:
  std::filesystem::path dir_;
};

/// Runs `f`, which must throw an InputError from `source` at `line` about `field`; returns what().
template <typename F>
std::string expect_input_error(F&& f, const std::string& source, int line,
                               const std::string& field) {
  try {
    f();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.source(), source) << what;
    EXPECT_EQ(e.line(), line) << what;
    EXPECT_EQ(e.field(), field) << what;
    EXPECT_NE(what.find(source), std::string::npos) << what;
    if (line > 0) {
      EXPECT_NE(what.find(":" + std::to_string(line) + ":"), std::string::npos) << what;
    }
    if (!field.empty()) {
      EXPECT_NE(what.find("'" + field + "'"), std::string::npos) << what;
    }
    return what;
  }
  ADD_FAILURE() << "no InputError thrown (expected " << source << ":" << line << " " << field
                << ")";
  return {};
}

}  // namespace flyloc::testing
