#pragma once
/// A minimal SVG writer for the report: elements appended as text with fixed number formatting
/// (one decimal for coordinates), so the same input always gives the same bytes.
#include <string>
#include <string_view>

#include "flyloc/core/text.hpp"  // xml_escape

namespace flyloc::report {

/// Version of flyloc written into generated files (`<meta name='generator'>`, SVG comments);
/// golden tests replace it before comparing.
[[nodiscard]] std::string_view version();

/// A coordinate with `digits` decimals, never "-0.0" (so tiny negatives do not flip the bytes).
[[nodiscard]] std::string num(double value, int digits = 1);

/// Marker shapes: series differ by shape and fill as well as colour, so a plot reads in grey.
enum class Marker { kNone, kCircle, kSquare, kDiamond, kTriangle, kDown, kCross, kPlus, kStar };

/// Stroke/fill of one element. Empty strings are omitted.
struct Style {
  std::string stroke{}, fill{};
  double stroke_width = 0;  ///< 0: not written (SVG default 1)
  std::string dash{};       ///< stroke-dasharray, e.g. "4 3"
  std::string cls{};        ///< class attribute (tests and the report's CSS/JS find elements by it)
  std::string extra{};      ///< further attributes, written as given (e.g. "data-frame='3'")
  double opacity = 1;       ///< fill-opacity when below 1
};

class Svg {
 public:
  /// Opens `<svg>` of the given size in px. `cls` names the root for CSS and tests.
  Svg(double width, double height, std::string_view cls = {});

  void line(double x1, double y1, double x2, double y2, const Style& style);
  void rect(double x, double y, double w, double h, const Style& style);
  void circle(double cx, double cy, double r, const Style& style);
  /// Path data is written as given (build it with num()).
  void path(std::string_view d, const Style& style);
  /// anchor: start, middle or end. The text is escaped.
  void text(double x, double y, std::string_view text, std::string_view anchor = "start", double size = 0,
            std::string_view extra = {});
  /// A marker of radius r (half the side for squares) centred at (x, y).
  void marker(Marker shape, double x, double y, double r, const Style& style);
  /// Groups: open_group("class='legend'") ... close_group().
  void open_group(std::string_view attributes);
  void close_group();
  /// Anything else (an <image>, a <title>), written as given.
  void raw(std::string_view text);

  [[nodiscard]] double width() const { return width_; }
  [[nodiscard]] double height() const { return height_; }
  /// The document, closed. The writer can still be used afterwards (finish() again).
  [[nodiscard]] std::string finish() const;

 private:
  std::string body_;
  double width_, height_;
};

/// The style attributes of `s` as text (" stroke='..' fill='..'"), for raw elements.
[[nodiscard]] std::string attributes(const Style& s);

}  // namespace flyloc::report
