#include "flyloc/io/atomic_file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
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
// one file system), unique per process and call, with the target's extension (image and video
// writers choose the format by it).
std::string temp_path_for(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  const fs::path p(path);
  const auto name = fmt::format(".{}.tmp.{}.{}{}", p.stem().string(), ::getpid(), counter++,
                                p.extension().string());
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

// The folder a relative path lives in: "." for a bare name.
fs::path folder_of(const fs::path& p) { return p.has_parent_path() ? p.parent_path() : fs::path("."); }

// Why files cannot be created in `dir`, or empty.
std::string folder_problem(const fs::path& dir) {
  std::error_code ec;
  const auto st = fs::status(dir, ec);
  if (!fs::exists(st)) return fmt::format("folder '{}' does not exist", dir.string());
  if (!fs::is_directory(st)) return fmt::format("'{}' is not a folder", dir.string());
  if (::access(dir.c_str(), W_OK | X_OK) != 0) return fmt::format("folder '{}' is not writable", dir.string());
  return {};
}

std::string normalized(const std::string& path) {
  std::error_code ec;
  const fs::path abs = fs::absolute(path, ec);
  return (ec ? fs::path(path) : abs).lexically_normal().string();
}

}  // namespace

void write_file_atomic(const std::string& path, std::string_view content) {
  rename_over(write_temp(path, content), path);
}

std::string output_file_problem(const std::string& path) {
  if (path.empty()) return "no file name given";
  const fs::path p(path);
  if (!p.has_filename()) return fmt::format("'{}' names a folder, not a file", path);
  std::error_code ec;
  if (fs::is_directory(p, ec)) return fmt::format("'{}' is a folder, not a file", path);
  return folder_problem(folder_of(p));
}

std::string output_folder_problem(const std::string& path) {
  if (path.empty()) return "no folder name given";
  fs::path p = fs::path(path).lexically_normal();
  if (!p.has_filename() && p.has_parent_path()) p = p.parent_path();  // "run/" -> "run"
  std::error_code ec;
  const auto st = fs::status(p, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) return fmt::format("'{}' exists and is not a folder", path);
    if (::access(p.c_str(), W_OK | X_OK) != 0) return fmt::format("folder '{}' is not writable", path);
    return {};
  }
  return folder_problem(folder_of(p));
}

OutputTransaction::~OutputTransaction() { rollback(); }

void OutputTransaction::claim(const std::string& path) {
  const std::string key = normalized(path);
  if (std::find(targets_.begin(), targets_.end(), key) != targets_.end()) {
    throw InputError(path, 0, "", "is given twice as an output");
  }
  targets_.push_back(key);
}

void OutputTransaction::add(const std::string& path, std::string_view content) {
  claim(path);
  entries_.push_back({path, write_temp(path, content)});
}

std::string OutputTransaction::stage(const std::string& path) {
  if (const std::string bad = output_file_problem(path); !bad.empty()) {
    throw InputError(path, 0, "", "cannot write: " + bad);
  }
  claim(path);
  entries_.push_back({path, temp_path_for(path)});
  return entries_.back().temp;
}

void OutputTransaction::add_written(const std::string& path,
                                    const std::function<void(const std::string&)>& write) {
  const std::string temp = stage(path);
  try {
    write(temp);
  } catch (const InputError& e) {
    if (e.source() != temp) throw;
    std::string what = e.what();
    const std::string prefix = temp + ": ";
    if (what.compare(0, prefix.size(), prefix) == 0) throw InputError(path, 0, "", what.substr(prefix.size()));
    for (auto at = what.find(temp); at != std::string::npos; at = what.find(temp, at + path.size())) {
      what.replace(at, temp.size(), path);
    }
    throw InputError(what);
  }
  std::error_code ec;
  if (!fs::is_regular_file(temp, ec)) throw InputError(path, 0, "", "cannot write: nothing was written");
}

void OutputTransaction::create_directories(const std::string& path) {
  // Walk down from the root, creating (and remembering) each missing component.
  fs::path p;
  for (const auto& part : fs::path(path).lexically_normal()) {
    if (part.empty()) continue;  // the empty name after a trailing '/'
    p /= part;
    std::error_code ec;
    if (fs::is_directory(p, ec)) continue;
    if (fs::create_directory(p, ec)) {
      created_dirs_.push_back(p.string());
    } else if (ec || !fs::is_directory(p)) {
      const std::string reason = ec ? ec.message() : "a file of that name exists";
      throw InputError(path, 0, "", fmt::format("cannot create the folder '{}': {}", p.string(), reason));
    }
  }
}

void OutputTransaction::commit() {
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    std::error_code ec;
    fs::rename(entries_[i].temp, entries_[i].path, ec);
    if (ec) {
      // Roll back so that no mixture of new and old outputs remains: remove the targets renamed
      // so far, then the remaining temporaries and the created folders.
      for (std::size_t j = 0; j < i; ++j) remove_quietly(entries_[j].path);
      entries_.erase(entries_.begin(), entries_.begin() + static_cast<std::ptrdiff_t>(i));
      const std::string failed = entries_.front().path;
      rollback();
      throw InputError(failed, 0, "", "cannot write: " + ec.message());
    }
  }
  entries_.clear();
  targets_.clear();
  created_dirs_.clear();
}

void OutputTransaction::rollback() noexcept {
  for (const Entry& e : entries_) remove_quietly(e.temp);
  entries_.clear();
  targets_.clear();
  // Deepest first; a folder someone else has put a file in since is not empty and stays.
  for (auto it = created_dirs_.rbegin(); it != created_dirs_.rend(); ++it) remove_quietly(*it);
  created_dirs_.clear();
}

}  // namespace flyloc::io
