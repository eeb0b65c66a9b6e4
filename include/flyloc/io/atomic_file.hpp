#pragma once
/// Writing output files so that a reader never sees a partial one: the content goes to a
/// temporary file in the same directory, which is then renamed over the target (rename is
/// atomic within one file system). No fsync: this protects against crashes of flyloc, not of the
/// machine.
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace flyloc::io {

/// Writes `content` to `path` atomically. On failure removes the temporary file and throws
/// InputError(path, 0, "", "cannot write: <reason>"); the target is then left as it was.
void write_file_atomic(const std::string& path, std::string_view content);

/// Why `path` cannot be written as an output file, or empty when it can: its folder does not
/// exist, is not a folder or is not writable, or `path` itself is a folder. For checking every
/// output before any work; the write itself can still fail (a full disk).
[[nodiscard]] std::string output_file_problem(const std::string& path);
/// Why `path` cannot be an output folder (created if missing), or empty when it can: it exists
/// and is not a folder, or it is missing and its parent folder does not exist, is not a folder
/// or is not writable.
[[nodiscard]] std::string output_folder_problem(const std::string& path);

/// All the outputs of one run, which appear together or not at all. Three kinds of entry:
///  - add(): content in memory (each format has a *_to_* function that gives its text), written
///    to a temporary file now;
///  - stage(): a file that another writer produces (an image encoder, a video writer): the
///    writer writes the returned temporary path, which keeps the target's extension;
///  - create_directories(): folders for the outputs, created now.
/// commit() renames every temporary over its target and keeps the folders. Destroying an
/// uncommitted transaction (or rollback()) removes its temporaries and the folders it created
/// (deepest first; a folder that already existed is left alone). Temporaries are hidden files
/// (".name.tmp.<pid>.<n>.ext") in the target's folder, so every rename stays within one file
/// system.
/// If a rename fails during commit (rare: the temporaries are already written, in the target's
/// directory), the files already renamed, the remaining temporaries and the created folders are
/// removed, so a previous version of a renamed file is lost, but no mixture of old and new files
/// remains.
/// A target given twice (the same file for two outputs) is an InputError at add() or stage().
class OutputTransaction {
 public:
  OutputTransaction() = default;
  ~OutputTransaction();
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;

  /// Writes the temporary file now; throws InputError as write_file_atomic (then the
  /// transaction can only be abandoned).
  void add(const std::string& path, std::string_view content);
  /// Reserves `path` for a file another writer produces: returns the temporary path (in the
  /// same folder, with the same extension) for that writer; commit() renames it over `path`.
  /// Throws InputError(path, 0, "", ...) when `path` cannot be an output file
  /// (output_file_problem). A staged file the writer did not create fails commit().
  [[nodiscard]] std::string stage(const std::string& path);
  /// stage(path), then `write(temporary path)` now. An InputError the writer throws about the
  /// temporary is rethrown naming `path`; a writer that creates no file is an InputError too.
  void add_written(const std::string& path, const std::function<void(const std::string&)>& write);
  /// Creates the folder `path` and its missing parents now (mkdir -p); rollback removes the
  /// ones it created. Throws InputError(path, 0, "", "cannot create the folder: ...").
  void create_directories(const std::string& path);
  /// Renames every temporary over its target; throws InputError naming the file that failed.
  void commit();
  /// Abandons the transaction: removes its temporaries and the folders it created.
  void rollback() noexcept;

 private:
  struct Entry {
    std::string path, temp;
  };
  void claim(const std::string& path);  // throws when `path` is already a target
  std::vector<Entry> entries_;
  std::vector<std::string> targets_;       // normalized absolute target paths
  std::vector<std::string> created_dirs_;  // in creation order (parents first)
};

}  // namespace flyloc::io
