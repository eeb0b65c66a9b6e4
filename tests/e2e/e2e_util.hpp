#pragma once
// Support for the end-to-end tests: run the real flyloc binary in a private temporary folder,
// capture its exit code, stdout and stderr, and read the files it writes.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#ifndef FLYLOC_BINARY
#error "FLYLOC_BINARY must name the flyloc executable (set by tests/CMakeLists.txt)"
#endif

namespace flyloc::e2e {

namespace fs = std::filesystem;
using Json = nlohmann::json;

/// What one run of the binary gave (not called Run: that is a member of ::testing::Test).
struct Outcome {
  int code = -1;  ///< exit status; 128 + signal when killed by a signal
  std::string out, err;
};

inline std::ostream& operator<<(std::ostream& os, const Outcome& r) {
  return os << "exit " << r.code << "\n--- stdout ---\n" << r.out << "\n--- stderr ---\n" << r.err;
}

inline std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const fs::path& path, const std::string& content) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << content;
}

/// Lines without their '\n' (a final newline does not start an extra line).
inline std::vector<std::string> read_lines(const fs::path& path) {
  std::vector<std::string> lines;
  std::istringstream in(read_text(path));
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

inline void write_lines(const fs::path& path, const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  write_text(path, text);
}

inline std::vector<std::string> split(const std::string& s, char sep = ',') {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto at = s.find(sep, start);
    out.push_back(s.substr(start, at - start));
    if (at == std::string::npos) return out;
    start = at + 1;
  }
}

inline std::string join(const std::vector<std::string>& items, char sep = ',') {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? std::string(1, sep) : "") + items[i];
  return s;
}

inline bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

/// Single-quoted for /bin/sh.
inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Names of everything in a folder (hidden temporaries included), sorted.
inline std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// A CSV file with a header, by column name (truth.csv, telemetry.csv).
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  static Table read(const fs::path& path) {
    Table t;
    const auto lines = read_lines(path);
    if (lines.empty()) return t;
    t.header = split(lines[0]);
    for (std::size_t i = 1; i < lines.size(); ++i) {
      if (!lines[i].empty()) t.rows.push_back(split(lines[i]));
    }
    return t;
  }
  [[nodiscard]] std::size_t column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << "no column " << name;
    return static_cast<std::size_t>(it - header.begin());
  }
  [[nodiscard]] double number(std::size_t row, const std::string& name) const {
    return std::stod(rows.at(row).at(column(name)));
  }
};

using Vec = std::array<double, 3>;

/// Position of target `id` at `frame` in a truth.csv; NaNs if absent.
inline Vec truth_position(const fs::path& truth_csv, int id, int frame) {
  const Table t = Table::read(truth_csv);
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (static_cast<int>(t.number(r, "frame")) == frame && static_cast<int>(t.number(r, "id")) == id) {
      return {t.number(r, "x_m"), t.number(r, "y_m"), t.number(r, "z_m")};
    }
  }
  ADD_FAILURE() << "no truth for target " << id << " at frame " << frame;
  return {NAN, NAN, NAN};
}

/// Frames in which a MOT detections file sees target `id`, ascending.
inline std::vector<int> detected_frames(const fs::path& detections, int id) {
  std::vector<int> frames;
  for (const auto& line : read_lines(detections)) {
    const auto f = split(line);
    if (f.size() >= 2 && std::stoi(f[1]) == id) frames.push_back(std::stoi(f[0]));
  }
  std::sort(frames.begin(), frames.end());
  return frames;
}

inline Vec vec(const Json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

inline double distance(const Vec& a, const Vec& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

inline double horizontal_distance(const Vec& a, const Vec& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

/// A private folder per test, removed afterwards: <tmp>/flyloc-e2e-<suite>-<test>-<pid>.
/// The binary runs with this folder as its working directory and every path absolute, so the
/// tests do not depend on where they are started from.
class Sandbox {
 public:
  Sandbox() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("flyloc-e2e-") + info->test_suite_name() + "-" + info->name() +
                       "-" + std::to_string(::getpid());
    std::replace(name.begin(), name.end(), '/', '_');  // parameterized test names
    root_ = fs::temp_directory_path() / name;
    fs::remove_all(root_);
    fs::create_directories(root_ / ".capture");
  }
  ~Sandbox() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  Sandbox(const Sandbox&) = delete;
  Sandbox& operator=(const Sandbox&) = delete;

  [[nodiscard]] const fs::path& root() const { return root_; }
  [[nodiscard]] std::string path(const std::string& name) const { return (root_ / name).string(); }
  /// An empty folder inside the sandbox.
  [[nodiscard]] std::string folder(const std::string& name) const {
    fs::create_directories(root_ / name);
    return path(name);
  }

  /// Runs `flyloc <args...>` (each argument quoted), stdin from /dev/null.
  [[nodiscard]] Outcome run(const std::vector<std::string>& args) const {
    std::string command = shell_quote(FLYLOC_BINARY);
    for (const auto& a : args) command.append(" ").append(shell_quote(a));
    return run_shell(command);
  }

  /// Runs a shell command line in this folder, stdin from /dev/null (a script a user runs).
  [[nodiscard]] Outcome run_shell(const std::string& command_line) const {
    const fs::path out = root_ / ".capture" / "stdout", err = root_ / ".capture" / "stderr";
    std::string command = "cd ";
    command.append(shell_quote(root_.string())).append(" && ").append(command_line);
    command.append(" </dev/null >").append(shell_quote(out.string()));
    command.append(" 2>").append(shell_quote(err.string()));
    const int status = std::system(command.c_str());
    Outcome r;
    if (status != -1 && WIFEXITED(status)) r.code = WEXITSTATUS(status);
    else if (status != -1 && WIFSIGNALED(status)) r.code = 128 + WTERMSIG(status);
    r.out = read_text(out);
    r.err = read_text(err);
    return r;
  }

  /// `flyloc simulate --preset <preset> --seed <seed> --out <root>/<folder> --quiet`; returns the
  /// folder. Fails the test (non-fatally; check with HasFailure) if simulate does not exit 0.
  std::string simulate(const std::string& preset, int seed, const std::string& folder = "sim") const {
    const Outcome r = run({"simulate", "--preset", preset, "--seed", std::to_string(seed), "--out",
                       path(folder), "--quiet"});
    EXPECT_EQ(r.code, 0) << r;
    return path(folder);
  }

 private:
  fs::path root_;
};

}  // namespace flyloc::e2e
