#pragma once
/// Writing output files so that a reader never sees a partial one: the content goes to a
/// temporary file in the same directory, which is then renamed over the target (rename is
/// atomic within one file system). No fsync: this protects against crashes of flyloc, not of the
/// machine.
#include <string>
#include <string_view>
#include <vector>

namespace flyloc::io {

/// Writes `content` to `path` atomically. On failure removes the temporary file and throws
/// InputError(path, 0, "", "cannot write: <reason>"); the target is then left as it was.
void write_file_atomic(const std::string& path, std::string_view content);

/// Several files that appear together or not at all (each format has a *_to_* function that
/// gives its text for this): add() writes each to a temporary file,
/// commit() renames them all. Destroying an uncommitted transaction removes its temporaries.
/// If a rename fails during commit (rare: the temporaries are already written, in the target's
/// directory), the files already renamed and the remaining temporaries are removed, so a
/// previous version of a renamed file is lost, but no mixture of old and new files remains.
class OutputTransaction {
 public:
  OutputTransaction() = default;
  ~OutputTransaction();
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;

  /// Writes the temporary file now; throws InputError as write_file_atomic (then the
  /// transaction can only be abandoned).
  void add(const std::string& path, std::string_view content);
  /// Renames every temporary over its target; throws InputError naming the file that failed.
  void commit();

 private:
  struct Entry {
    std::string path, temp;
  };
  void discard() noexcept;
  std::vector<Entry> entries_;
};

}  // namespace flyloc::io
