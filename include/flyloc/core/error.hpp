#pragma once
/// Errors for bad external input: they name the file, line and field so a user can fix the input.
#include <stdexcept>
#include <string>

namespace flyloc {

/// Thrown by io/ and apps/ for input a user can fix. The CLI maps it to exit code 2.
/// what() reads like "telemetry.csv:12: column 'x_m': not a number: 'abc'".
class InputError : public std::runtime_error {
 public:
  /// @param source  file name or flag ("--frames"); empty if unknown
  /// @param line    1-based line, 0 when the error is not about one line
  /// @param field   column, key or flag name; empty if none
  InputError(std::string source, int line, std::string field, const std::string& message);
  explicit InputError(const std::string& message) : InputError("", 0, "", message) {}

  [[nodiscard]] const std::string& source() const { return source_; }
  [[nodiscard]] int line() const { return line_; }
  [[nodiscard]] const std::string& field() const { return field_; }

 private:
  std::string source_;
  int line_ = 0;
  std::string field_;
};

}  // namespace flyloc
