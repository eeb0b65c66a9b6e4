#pragma once
// The page around the report's sections: <head> with the CSS and the error recorder, the hover
// script, and small HTML helpers. Private to the report module.
#include <string>
#include <string_view>
#include <vector>

namespace flyloc::report::page {

/// A whole document: `body` inside <body>, the page's CSS and scripts around it.
[[nodiscard]] std::string document(std::string_view title, std::string_view body);

/// Table helpers; cell text is escaped unless passed through raw().
struct Cell {
  std::string html;
  std::string cls;
};
[[nodiscard]] Cell text(std::string_view t, std::string_view cls = {});
[[nodiscard]] Cell raw(std::string html, std::string_view cls = {});
[[nodiscard]] std::string table(std::string_view cls, const std::vector<std::string>& header,
                                const std::vector<std::vector<Cell>>& rows, std::string_view caption = {});
/// Finite values with `digits` decimals, "–" otherwise.
[[nodiscard]] std::string fixed(double v, int digits);
/// A fraction as a percentage with one decimal, "–" when not finite.
[[nodiscard]] std::string percent(double fraction);

}  // namespace flyloc::report::page
