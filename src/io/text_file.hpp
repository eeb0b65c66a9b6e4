#pragma once
// Private to io: whole-file reading with the error messages every reader shares.
#include <string>

namespace flyloc::io {

/// The file's bytes. Throws InputError(path, 0, "", "cannot read: ...") if it is missing, a
/// directory or unreadable.
[[nodiscard]] std::string read_text_file(const std::string& path);

}  // namespace flyloc::io
