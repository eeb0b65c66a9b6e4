#pragma once
/// A small strict CSV reader shared by the flyloc formats (docs/formats.md): comma-separated
/// fields, no quoting, spaces around fields trimmed, \r\n tolerated, a UTF-8 byte-order mark
/// skipped, blank lines allowed only at the end of the file. Every error is an InputError that
/// names the file, the 1-based line and the column.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace flyloc::io {

struct CsvRow {
  int line = 0;                     ///< 1-based line in the file
  std::vector<std::string> fields;  ///< trimmed
};

class CsvFile {
 public:
  /// Reads a file whose first line names the columns. Every row must have as many fields as
  /// the header. Throws InputError if the file is missing, unreadable or empty, if the first line
  /// looks like data (all numbers) or names a column twice, or on a row of the wrong length.
  [[nodiscard]] static CsvFile with_header(const std::string& path);

  /// Reads a file without a header (MOTChallenge); `names` name the columns in messages.
  /// Field counts are left to the caller (see require_fields).
  [[nodiscard]] static CsvFile without_header(const std::string& path,
                                              std::vector<std::string> names);

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const std::vector<std::string>& columns() const { return columns_; }
  [[nodiscard]] const std::vector<CsvRow>& rows() const { return rows_; }
  [[nodiscard]] int header_line() const { return header_line_; }  ///< 0 without a header

  /// Index of a named column, if present.
  [[nodiscard]] std::optional<std::size_t> find(std::string_view name) const;
  [[nodiscard]] bool has(std::string_view name) const { return find(name).has_value(); }
  /// Index of a named column; throws InputError naming it (at the header line) when absent,
  /// with `needs` (what the format requires) appended to the message.
  [[nodiscard]] std::size_t require(std::string_view name, std::string_view needs = {}) const;

  /// Throws InputError unless the row has between min and max fields.
  void require_fields(const CsvRow& row, std::size_t min, std::size_t max) const;

  /// The field as a finite double. Throws InputError(path, line, column, "not a number: 'abc'")
  /// or "... must be finite".
  [[nodiscard]] double number(const CsvRow& row, std::size_t col) const;
  /// The field as an int; integral decimals like "3.0" are accepted (some tools write them).
  /// Throws as number(), or "must be an integer".
  [[nodiscard]] int integer(const CsvRow& row, std::size_t col) const;

  /// Column name for messages ("column 7" past the named ones).
  [[nodiscard]] std::string column_name(std::size_t col) const;

 private:
  CsvFile() = default;
  std::string path_;
  std::vector<std::string> columns_;
  std::vector<CsvRow> rows_;
  int header_line_ = 0;
};

}  // namespace flyloc::io
