#include "flyloc/report/svg.hpp"

#include <cmath>
#include <fmt/format.h>
#include <numbers>

#ifndef FLYLOC_VERSION
#define FLYLOC_VERSION "unknown"
#endif

namespace flyloc::report {

std::string_view version() { return FLYLOC_VERSION; }

std::string num(double value, int digits) {
  if (!std::isfinite(value)) return "0";
  std::string s = fmt::format("{:.{}f}", value, digits);
  // "-0.0", "-0.00", ...: all zero digits after the sign.
  if (s[0] == '-' && s.find_first_not_of("0.", 1) == std::string::npos) s.erase(0, 1);
  return s;
}

std::string attributes(const Style& s) {
  std::string a;
  if (!s.stroke.empty()) a += fmt::format(" stroke='{}'", s.stroke);
  if (s.stroke_width > 0) a += fmt::format(" stroke-width='{}'", num(s.stroke_width, 2));
  if (!s.dash.empty()) a += fmt::format(" stroke-dasharray='{}'", s.dash);
  if (!s.fill.empty()) a += fmt::format(" fill='{}'", s.fill);
  if (s.opacity < 1) a += fmt::format(" fill-opacity='{}'", num(s.opacity, 2));
  if (!s.cls.empty()) a += fmt::format(" class='{}'", s.cls);
  if (!s.extra.empty()) a += " " + s.extra;
  return a;
}

Svg::Svg(double width, double height, std::string_view cls) : width_(width), height_(height) {
  body_ = fmt::format(
      "<svg xmlns='http://www.w3.org/2000/svg' width='{0}' height='{1}' viewBox='0 0 {0} {1}' "
      "font-family='DejaVu Sans, Arial, sans-serif' font-size='12'{2}>\n<!-- flyloc {3} -->\n",
      num(width, 0), num(height, 0), cls.empty() ? std::string() : fmt::format(" class='{}'", cls), version());
}

void Svg::line(double x1, double y1, double x2, double y2, const Style& s) {
  body_ += fmt::format("<line x1='{}' y1='{}' x2='{}' y2='{}'{}/>\n", num(x1), num(y1), num(x2), num(y2),
                       attributes(s));
}

void Svg::rect(double x, double y, double w, double h, const Style& s) {
  body_ += fmt::format("<rect x='{}' y='{}' width='{}' height='{}'{}/>\n", num(x), num(y), num(w), num(h),
                       attributes(s));
}

void Svg::circle(double cx, double cy, double r, const Style& s) {
  body_ += fmt::format("<circle cx='{}' cy='{}' r='{}'{}/>\n", num(cx), num(cy), num(r), attributes(s));
}

void Svg::path(std::string_view d, const Style& s) { body_ += fmt::format("<path d='{}'{}/>\n", d, attributes(s)); }

void Svg::text(double x, double y, std::string_view t, std::string_view anchor, double size,
               std::string_view extra) {
  std::string a;
  if (anchor != "start") a += fmt::format(" text-anchor='{}'", anchor);
  if (size > 0) a += fmt::format(" font-size='{}'", num(size));
  if (!extra.empty()) a += fmt::format(" {}", extra);
  body_ += fmt::format("<text x='{}' y='{}'{}>{}</text>\n", num(x), num(y), a, xml_escape(t));
}

void Svg::marker(Marker shape, double x, double y, double r, const Style& s) {
  const auto pts = [&](std::initializer_list<std::pair<double, double>> p) {
    std::string d;
    for (const auto& [dx, dy] : p) d += fmt::format("{}{},{}", d.empty() ? "M" : " L", num(x + dx * r), num(y + dy * r));
    return d + " Z";
  };
  switch (shape) {
    case Marker::kNone: return;
    case Marker::kCircle: circle(x, y, r, s); return;
    case Marker::kSquare: rect(x - r, y - r, 2 * r, 2 * r, s); return;
    case Marker::kDiamond: path(pts({{0, -1.25}, {1.25, 0}, {0, 1.25}, {-1.25, 0}}), s); return;
    case Marker::kTriangle: path(pts({{0, -1.3}, {1.15, 0.7}, {-1.15, 0.7}}), s); return;
    case Marker::kDown: path(pts({{0, 1.3}, {1.15, -0.7}, {-1.15, -0.7}}), s); return;
    case Marker::kStar: {
      std::string d;
      for (int k = 0; k < 10; ++k) {
        const double a = -std::numbers::pi / 2 + k * std::numbers::pi / 5, rr = (k % 2 ? 0.5 : 1.35) * r;
        d += fmt::format("{}{},{}", k ? " L" : "M", num(x + rr * std::cos(a)), num(y + rr * std::sin(a)));
      }
      path(d + " Z", s);
      return;
    }
    case Marker::kCross:
    case Marker::kPlus: {
      Style l = s;
      if (l.stroke.empty()) l.stroke = s.fill;
      if (l.stroke_width <= 0) l.stroke_width = 2;
      l.fill = "none";
      const double k = shape == Marker::kCross ? r : 1.25 * r;
      path(shape == Marker::kCross
               ? fmt::format("M{},{} L{},{} M{},{} L{},{}", num(x - k), num(y - k), num(x + k), num(y + k), num(x - k),
                             num(y + k), num(x + k), num(y - k))
               : fmt::format("M{},{} L{},{} M{},{} L{},{}", num(x - k), num(y), num(x + k), num(y), num(x), num(y - k),
                             num(x), num(y + k)),
           l);
      return;
    }
  }
}

void Svg::open_group(std::string_view attributes) { body_ += fmt::format("<g {}>\n", attributes); }
void Svg::close_group() { body_ += "</g>\n"; }
void Svg::raw(std::string_view text) { body_ += text; }

std::string Svg::finish() const { return body_ + "</svg>\n"; }

}  // namespace flyloc::report
