#include "flyloc/report/plot.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

namespace flyloc::report {
namespace {

constexpr double kFont = 12;
constexpr double kCharWidth = 0.6 * kFont;  // DejaVu Sans average, for laying out labels

double nice_step(double raw) {
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0}) {
    if (m * p >= raw * 0.999) return m * p;
  }
  return 10 * p;
}

// Decimals needed to show v exactly enough for a tick at `step`.
int digits_for(double step) {
  if (!(step > 0)) return 0;
  int d = 0;
  while (d < 6 && std::abs(step * std::pow(10.0, d) - std::round(step * std::pow(10.0, d))) > 1e-6) ++d;
  return d;
}

std::string tick_label(double v, double step, bool log, const std::string& suffix) {
  const int d = log ? (v >= 1 ? 0 : digits_for(v)) : digits_for(step);
  return num(v, d) + suffix;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void add(double v, bool log) {
    if (!std::isfinite(v) || (log && v <= 0)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

// Data range padded (5 %, or a factor on log axes), overridden by the axis' min/max.
std::pair<double, double> axis_range(const Axis& a, Range r) {
  if (!(r.lo <= r.hi)) r = a.log ? Range{1, 10} : Range{0, 1};
  if (a.log) {
    if (r.hi / r.lo < 1.5) {
      r.lo /= 1.5;
      r.hi *= 1.5;
    }
    r.lo /= 1.15;
    r.hi *= 1.15;
  } else {
    if (r.hi - r.lo < 1e-12) {
      const double d = std::max(1.0, std::abs(r.lo) * 0.1);
      r.lo -= d;
      r.hi += d;
    }
    const double pad = 0.06 * (r.hi - r.lo);
    r.lo -= pad;
    r.hi += pad;
  }
  return {a.min.value_or(r.lo), a.max.value_or(r.hi)};
}

}  // namespace

SeriesLook series_look(int k) {
  static const char* colors[] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00", "#56b4e9", "#000000"};
  static const Marker markers[] = {Marker::kCircle, Marker::kSquare, Marker::kTriangle, Marker::kDiamond,
                                   Marker::kDown,   Marker::kStar,   Marker::kPlus};
  return {colors[k % 7], markers[k % 7]};
}

std::vector<double> nice_ticks(double lo, double hi, bool log, int target) {
  std::vector<double> t;
  if (!(hi > lo)) return t;
  if (log) {
    if (!(lo > 0)) return t;
    const int a = static_cast<int>(std::floor(std::log10(lo))), b = static_cast<int>(std::ceil(std::log10(hi)));
    const bool fine = b - a <= 3;
    for (int e = a; e <= b; ++e) {
      for (double m : fine ? std::vector<double>{1, 2, 5} : std::vector<double>{1}) {
        const double v = m * std::pow(10.0, e);
        if (v >= lo * 0.999 && v <= hi * 1.001) t.push_back(v);
      }
    }
    return t;
  }
  const double step = nice_step((hi - lo) / std::max(1, target));
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) {
    t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  }
  return t;
}

std::string plot_svg(const PlotOptions& o, std::span<const Series> series) {
  Range rx, ry;
  for (const auto& s : series) {
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      rx.add(s.x[i], o.x.log);
      ry.add(s.y[i], o.y.log);
      if (i < s.y_low.size()) ry.add(s.y_low[i], o.y.log);
      if (i < s.y_high.size()) ry.add(s.y_high[i], o.y.log);
    }
  }
  for (double t : o.x.ticks) rx.add(t, o.x.log);
  const auto [x0, x1] = axis_range(o.x, rx);
  const auto [y0, y1] = axis_range(o.y, ry);
  const auto xt = o.x.ticks.empty() ? nice_ticks(x0, x1, o.x.log) : o.x.ticks;
  const auto yt = o.y.ticks.empty() ? nice_ticks(y0, y1, o.y.log) : o.y.ticks;
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;

  // Layout: title on top, y tick labels on the left, legend in a column on the right.
  std::size_t label_chars = 0, legend_chars = 0;
  for (double v : yt) label_chars = std::max(label_chars, tick_label(v, ystep, o.y.log, o.y.suffix).size());
  int legend_rows = 0;
  for (const auto& s : series) {
    if (s.name.empty()) continue;
    legend_chars = std::max(legend_chars, s.name.size());
    ++legend_rows;
  }
  const double left = 28 + kCharWidth * static_cast<double>(label_chars);
  const double legend_w = legend_rows ? 40 + kCharWidth * static_cast<double>(legend_chars) : 0;
  const double top = o.title.empty() ? 12 : 32, bottom = 46;
  const double right = o.width - 14 - legend_w;
  const double pw = right - left, ph = o.height - top - bottom;
  const auto X = [&](double x) {
    return o.x.log ? left + pw * std::log(x / x0) / std::log(x1 / x0) : left + pw * (x - x0) / (x1 - x0);
  };
  const auto Y = [&](double y) {
    return o.y.log ? top + ph * (1 - std::log(y / y0) / std::log(y1 / y0)) : top + ph * (1 - (y - y0) / (y1 - y0));
  };

  Svg svg(o.width, o.height, o.cls);
  svg.rect(0, 0, o.width, o.height, {.fill = "white"});
  if (!o.title.empty()) svg.text(left, 20, o.title, "start", 14, "font-weight='bold'");
  // Grid and ticks.
  svg.open_group("class='axes'");
  for (double v : yt) {
    if (v < std::min(y0, y1) - 1e-12 || v > std::max(y0, y1) + 1e-12) continue;
    svg.line(left, Y(v), right, Y(v), {.stroke = "#e4e4e4"});
    svg.text(left - 6, Y(v) + 4, tick_label(v, ystep, o.y.log, o.y.suffix), "end");
  }
  for (double v : xt) {
    if (v < std::min(x0, x1) - 1e-12 || v > std::max(x0, x1) + 1e-12) continue;
    svg.line(X(v), top, X(v), top + ph, {.stroke = "#e4e4e4"});
    svg.line(X(v), top + ph, X(v), top + ph + 4, {.stroke = "#333"});
    svg.text(X(v), top + ph + 17, tick_label(v, xstep, o.x.log, o.x.suffix), "middle");
  }
  svg.rect(left, top, pw, ph, {.stroke = "#333", .fill = "none"});
  svg.text(left + pw / 2, o.height - 8, o.x.label, "middle");
  svg.text(14, top + ph / 2, o.y.label, "middle", 0,
           fmt::format("transform='rotate(-90 14 {})'", num(top + ph / 2)));
  svg.close_group();

  // Series: whiskers, line, markers.
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    const double dx = s.x_offset_px;
    svg.open_group(fmt::format("class='series' data-name='{}'", xml_escape(s.name)));
    const auto ok = [&](std::size_t i) {
      return i < s.x.size() && std::isfinite(s.x[i]) && std::isfinite(s.y[i]) && (!o.y.log || s.y[i] > 0) &&
             (!o.x.log || s.x[i] > 0);
    };
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      if (!ok(i) || i >= s.y_low.size() || i >= s.y_high.size()) continue;
      const double lo = s.y_low[i], hi = s.y_high[i];
      if (!std::isfinite(lo) || !std::isfinite(hi) || (o.y.log && lo <= 0)) continue;
      const double x = X(s.x[i]) + dx;
      svg.path(fmt::format("M{},{} L{},{} M{},{} L{},{} M{},{} L{},{}", num(x), num(Y(lo)), num(x), num(Y(hi)),
                           num(x - 3), num(Y(lo)), num(x + 3), num(Y(lo)), num(x - 3), num(Y(hi)), num(x + 3),
                           num(Y(hi))),
               {.stroke = s.color, .fill = "none", .stroke_width = 1, .cls = "whisker"});
    }
    if (s.line) {
      std::string d;
      bool pen = false;
      for (std::size_t i = 0; i < s.y.size(); ++i) {
        if (!ok(i)) {
          pen = false;
          continue;
        }
        d += fmt::format("{}{},{}", pen ? " L" : (d.empty() ? "M" : " M"), num(X(s.x[i]) + dx), num(Y(s.y[i])));
        pen = true;
      }
      if (!d.empty()) svg.path(d, {.stroke = s.color, .fill = "none", .stroke_width = 1.6, .dash = s.dash});
    }
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      if (!ok(i)) continue;
      svg.marker(s.marker, X(s.x[i]) + dx, Y(s.y[i]), s.marker_radius,
                 {.stroke = s.color, .fill = s.filled ? s.color : "white", .stroke_width = 1.5, .cls = "point"});
    }
    svg.close_group();
  }

  // Legend: a sample of each series' line and marker.
  if (legend_rows) {
    svg.open_group("class='legend'");
    double ly = top + 10;
    const double lx = right + 14;
    for (const auto& s : series) {
      if (s.name.empty()) continue;
      if (s.line) svg.line(lx, ly, lx + 22, ly, {.stroke = s.color, .stroke_width = 1.6, .dash = s.dash});
      svg.marker(s.marker, lx + 11, ly, s.marker_radius,
                 {.stroke = s.color, .fill = s.filled ? s.color : "white", .stroke_width = 1.5});
      svg.text(lx + 28, ly + 4, s.name);
      ly += 18;
    }
    svg.close_group();
  }
  return svg.finish();
}

}  // namespace flyloc::report
