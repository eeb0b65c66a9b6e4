#pragma once
// Shared harness of the libFuzzer targets (fuzz/README.md). The readers take paths, so the input
// bytes go to an in-memory file (memfd) read back through /proc/self/fd/N: nothing is left behind
// when a target crashes. A reader may reject its input only with flyloc::InputError, and that
// error must name the file it read and a line the file has; anything else that escapes (another
// exception, an abort, FLYLOC_CHECK, a sanitizer report, a leak) is a finding.
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <utility>

#include "flyloc/core/error.hpp"

namespace flyloc::fuzz {

/// The input as text.
inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// The first byte picks a variant of the reader ('0' picks 0, '1' picks 1, ..., so that seed
/// files stay readable); the rest of the input is the file.
struct Variant {
  unsigned index = 0;
  std::string_view rest;
};
inline Variant split_variant(std::string_view input, unsigned count) {
  if (input.empty()) return {0, input};
  const auto first = static_cast<unsigned char>(input.front() - '0');
  return {first % count, input.substr(1)};
}

/// Two files in one input, separated by the first "\n===\n" (all of it the first file without one).
inline std::pair<std::string_view, std::string_view> split_two(std::string_view input) {
  constexpr std::string_view kSeparator = "\n===\n";
  const auto at = input.find(kSeparator);
  if (at == std::string_view::npos) return {input, {}};
  return {input.substr(0, at + 1), input.substr(at + kSeparator.size())};
}

[[noreturn]] inline void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz finding: %s: %s\n", what, detail.c_str());
  std::abort();
}

/// An in-memory file, one per name for the life of the process, rewritten for each input.
class MemFile {
 public:
  explicit MemFile(const char* name) : fd_(memfd_create(name, 0)) {
    if (fd_ < 0) fail("memfd_create failed", name);
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  MemFile(const MemFile&) = delete;
  MemFile& operator=(const MemFile&) = delete;

  /// Replaces the content; returns the path a reader opens.
  const std::string& write(std::string_view bytes) {
    if (ftruncate(fd_, 0) != 0) fail("ftruncate failed", path_);
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = pwrite(fd_, bytes.data() + done, bytes.size() - done,
                               static_cast<off_t>(done));
      if (n <= 0) fail("pwrite failed", path_);
      done += static_cast<std::size_t>(n);
    }
    return path_;
  }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  int fd_;
  std::string path_;
};

/// Lines a reader may name in `text`: 1 .. (newlines + 1), or 0 for "not one line".
inline int max_line(std::string_view text) {
  return 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

/// Runs `read`, accepting only success or an InputError from `source` at a line `text` has.
template <typename F>
void expect_only_input_error(F&& read, const std::string& source, std::string_view text) {
  try {
    read();
  } catch (const InputError& e) {
    if (e.source() != source) fail("InputError names another source", e.what());
    if (e.line() < 0 || e.line() > max_line(text)) {
      fail("InputError names a line the file lacks", e.what());
    }
  }
}

/// The same for a reader of two files: the error names one of them, at a line that file has.
template <typename F>
void expect_only_input_error(F&& read, const std::string& source_a, std::string_view text_a,
                             const std::string& source_b, std::string_view text_b) {
  try {
    read();
  } catch (const InputError& e) {
    const bool a = e.source() == source_a, b = e.source() == source_b;
    if (!a && !b) fail("InputError names another source", e.what());
    if (e.line() < 0 || e.line() > max_line(a ? text_a : text_b)) {
      fail("InputError names a line the file lacks", e.what());
    }
  }
}

}  // namespace flyloc::fuzz
