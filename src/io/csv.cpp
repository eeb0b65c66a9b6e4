#include "flyloc/io/csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <unordered_set>

#include "flyloc/core/error.hpp"
#include "text_file.hpp"

namespace flyloc::io {
namespace {

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::vector<std::string> split(std::string_view line) {
  std::vector<std::string> fields;
  for (std::size_t start = 0;;) {
    const auto comma = line.find(',', start);
    fields.emplace_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

// Parses the whole of `s`; nullopt if it is not a number at all (range errors give +-inf, so
// that the caller reports them as "must be finite").
std::optional<double> parse_double(std::string_view s) {
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (end != s.data() + s.size() || s.empty()) return std::nullopt;
  if (ec == std::errc::result_out_of_range) return std::numeric_limits<double>::infinity();
  if (ec != std::errc()) return std::nullopt;
  return v;
}

// The lines of the file as rows (trailing blank lines dropped; any other blank line is an error).
std::vector<CsvRow> read_rows(const std::string& path) {
  std::string text = read_text_file(path);
  if (text.starts_with("\xEF\xBB\xBF")) text.erase(0, 3);  // spreadsheet tools add a BOM
  std::vector<std::pair<int, std::string_view>> lines;
  std::string_view rest = text;
  for (int number = 1; !rest.empty(); ++number) {
    const auto nl = rest.find('\n');
    std::string_view line = rest.substr(0, nl);
    if (line.ends_with('\r')) line.remove_suffix(1);
    lines.emplace_back(number, line);
    rest = nl == std::string_view::npos ? std::string_view{} : rest.substr(nl + 1);
  }
  while (!lines.empty() && trim(lines.back().second).empty()) lines.pop_back();
  if (lines.empty()) throw InputError(path, 0, "", "empty file");
  std::vector<CsvRow> rows;
  for (const auto& [number, line] : lines) {
    if (trim(line).empty()) {
      throw InputError(path, number, "", "blank line (blank lines are allowed only at the end)");
    }
    rows.push_back({number, split(line)});
  }
  return rows;
}

}  // namespace

CsvFile CsvFile::with_header(const std::string& path) {
  CsvFile f;
  f.path_ = path;
  f.rows_ = read_rows(path);
  const CsvRow header = f.rows_.front();
  f.rows_.erase(f.rows_.begin());
  f.header_line_ = header.line;
  if (std::all_of(header.fields.begin(), header.fields.end(),
                  [](const std::string& name) { return parse_double(name).has_value(); })) {
    throw InputError(path, header.line, "",
                     "no header: the first line must name the columns (see docs/formats.md)");
  }
  // A set, not has(): a linear search per column made a 200000-column header take over a minute.
  std::unordered_set<std::string> seen;
  for (const std::string& name : header.fields) {
    if (name.empty()) throw InputError(path, header.line, "", "empty column name in the header");
    if (!seen.insert(name).second) {
      throw InputError(path, header.line, name, "column named twice in the header");
    }
    f.columns_.push_back(name);
  }
  if (f.rows_.empty()) throw InputError(path, 0, "", "no data rows after the header");
  for (const CsvRow& row : f.rows_) f.require_fields(row, f.columns_.size(), f.columns_.size());
  return f;
}

CsvFile CsvFile::without_header(const std::string& path, std::vector<std::string> names) {
  CsvFile f;
  f.path_ = path;
  f.columns_ = std::move(names);
  f.rows_ = read_rows(path);
  return f;
}

std::optional<std::size_t> CsvFile::find(std::string_view name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (columns_[i] == name) return i;
  }
  return std::nullopt;
}

std::size_t CsvFile::require(std::string_view name, std::string_view needs) const {
  if (const auto i = find(name)) return *i;
  throw InputError(path_, header_line_, std::string(name),
                   needs.empty() ? "missing column" : fmt::format("missing column; {}", needs));
}

void CsvFile::require_fields(const CsvRow& row, std::size_t min, std::size_t max) const {
  const std::size_t n = row.fields.size();
  if (n >= min && n <= max) return;
  const std::string expected =
      min == max ? fmt::format("{}", min) : fmt::format("{} to {}", min, max);
  throw InputError(path_, row.line, "",
                   fmt::format("expected {} fields{}, found {}", expected,
                               header_line_ > 0 ? " (as in the header)" : "", n));
}

double CsvFile::number(const CsvRow& row, std::size_t col) const {
  const std::string& s = row.fields.at(col);
  const auto v = parse_double(s);
  if (!v) throw InputError(path_, row.line, column_name(col), fmt::format("not a number: '{}'", s));
  if (!std::isfinite(*v)) {
    throw InputError(path_, row.line, column_name(col), fmt::format("must be finite: '{}'", s));
  }
  return *v;
}

int CsvFile::integer(const CsvRow& row, std::size_t col) const {
  const std::string& s = row.fields.at(col);
  int i = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), i);
  if (ec == std::errc() && end == s.data() + s.size() && !s.empty()) return i;
  const double v = number(row, col);
  if (v != std::floor(v) || std::abs(v) > std::numeric_limits<int>::max()) {
    throw InputError(path_, row.line, column_name(col), fmt::format("must be an integer: '{}'", s));
  }
  return static_cast<int>(v);
}

std::string CsvFile::column_name(std::size_t col) const {
  return col < columns_.size() ? columns_[col] : fmt::format("column {}", col + 1);
}

}  // namespace flyloc::io
