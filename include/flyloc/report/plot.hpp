#pragma once
/// Line and scatter plots as SVG for the report: axes with ticks (linear or log), a legend beside
/// the plot area, markers that differ per series (readable without colour), optional whiskers.
/// Deterministic: fixed number formatting, no ids or timestamps.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "flyloc/report/svg.hpp"

namespace flyloc::report {

struct Series {
  std::string name{};  ///< legend text; empty: not in the legend
  std::vector<double> x{}, y{};  ///< NaN y: no point there, and the line breaks
  std::vector<double> y_low{}, y_high{};  ///< whiskers per point (same size as y), or empty
  Marker marker = Marker::kCircle;
  bool filled = true;  ///< hollow markers for e.g. published figures
  bool line = true;    ///< connect the points
  std::string dash{};  ///< stroke-dasharray of the line ("" solid)
  std::string color = "#0072b2";
  double marker_radius = 4;
  double x_offset_px = 0;  ///< shift sideways so that series at equal x do not hide each other
};

struct Axis {
  std::string label;
  bool log = false;
  std::optional<double> min, max;  ///< default: the data's range, padded
  std::vector<double> ticks;       ///< default: 1-2-5 steps (linear) or decades (log)
  std::string suffix;              ///< appended to tick labels, e.g. "°"
};

struct PlotOptions {
  std::string title;
  Axis x, y;
  double width = 620, height = 320;  ///< whole SVG, legend included, px
  std::string cls = "plot";  ///< class of the root <svg>
};

/// A colour-blind-safe colour (Okabe-Ito) and a marker for series k, cycling.
struct SeriesLook {
  std::string color;
  Marker marker;
};
[[nodiscard]] SeriesLook series_look(int k);

/// The plot as an SVG document.
[[nodiscard]] std::string plot_svg(const PlotOptions& options, std::span<const Series> series);

/// Tick positions for [lo, hi]: 1-2-5 steps (about `target` ticks), or, for log, decades
/// (with 2 and 5 between them when the range spans at most three decades).
[[nodiscard]] std::vector<double> nice_ticks(double lo, double hi, bool log, int target = 5);

}  // namespace flyloc::report
