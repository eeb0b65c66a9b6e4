#include "flyloc/io/atomic_file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "flyloc/core/error.hpp"

namespace flyloc::io {
namespace fs = std::filesystem;
namespace {

// A name no other writer uses: hidden, in the target's directory (so that rename stays within
// one file system), unique per process and call.
std::string temp_path_for(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  const fs::path p(path);
  const auto name = fmt::format(".{}.tmp.{}.{}", p.filename().string(), ::getpid(), counter++);
  return (p.parent_path() / name).string();
}

void remove_quietly(const std::string& path) noexcept {
  std::error_code ec;
  fs::remove(path, ec);
}

// Writes a temporary copy of the content for `path`; returns its name.
std::string write_temp(const std::string& path, std::string_view content) {
  const std::string temp = temp_path_for(path);
  errno = 0;
  std::ofstream out(temp, std::ios::binary | std::ios::trunc);
  if (out) out.write(content.data(), static_cast<std::streamsize>(content.size()));
  if (out) out.close();
  if (!out) {
    const std::string reason = errno != 0 ? std::strerror(errno) : "write failed";
    remove_quietly(temp);
    throw InputError(path, 0, "", "cannot write: " + reason);
  }
  return temp;
}

void rename_over(const std::string& temp, const std::string& path) {
  std::error_code ec;
  fs::rename(temp, path, ec);
  if (ec) {
    remove_quietly(temp);
    throw InputError(path, 0, "", "cannot write: " + ec.message());
  }
}

}  // namespace

void write_file_atomic(const std::string& path, std::string_view content) {
  rename_over(write_temp(path, content), path);
}

OutputTransaction::~OutputTransaction() { discard(); }

void OutputTransaction::add(const std::string& path, std::string_view content) {
  entries_.push_back({path, write_temp(path, content)});
}

void OutputTransaction::commit() {
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    std::error_code ec;
    fs::rename(entries_[i].temp, entries_[i].path, ec);
    if (ec) {
      // Roll back so that no mixture of new and old outputs remains: remove the targets renamed
      // so far, then (discard) the remaining temporaries.
      for (std::size_t j = 0; j < i; ++j) remove_quietly(entries_[j].path);
      const std::string failed = entries_[i].path;
      discard();
      throw InputError(failed, 0, "", "cannot write: " + ec.message());
    }
  }
  entries_.clear();
}

void OutputTransaction::discard() noexcept {
  for (const Entry& e : entries_) remove_quietly(e.temp);
  entries_.clear();
}

}  // namespace flyloc::io
