#include "flyloc/report/topdown.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <numbers>
#include <set>

#include "flyloc/report/plot.hpp"
#include "flyloc/report/svg.hpp"

namespace flyloc::report {
namespace {

constexpr const char* kRayColor = "#56b4e9";
constexpr const char* kTruthColor = "#009e73";
const double kChi2_95_2dof = std::sqrt(5.991);  // 95 % ellipse of a 2-D Gaussian

struct View {
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0, scale = 1;  // world bounds (m), px per m
  double left = 60, top = 44;
  [[nodiscard]] double X(double x) const { return left + (x - xmin) * scale; }
  [[nodiscard]] double Y(double y) const { return top + (ymax - y) * scale; }
};

double nice_length(double metres) {
  const double p = std::pow(10.0, std::floor(std::log10(metres)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * p >= metres) return m * p;
  }
  return 10 * p;
}

bool used(const Estimate& e, int frame) {
  return std::find(e.frames_used.begin(), e.frames_used.end(), frame) != e.frames_used.end();
}

// The 95 % ellipse of the horizontal position: centre, semi-axes (m) and the major axis' angle
// (radians from east, counter-clockwise).
struct Ellipse {
  Vec2 c;
  double a = 0, b = 0, angle = 0;
};
Ellipse ellipse95(const TargetState& st) {
  const Eigen::SelfAdjointEigenSolver<Mat2> eig(st.covariance.topLeftCorner<2, 2>());
  const Vec2 ev = eig.eigenvalues().cwiseMax(0.0);
  const Vec2 major = eig.eigenvectors().col(1);
  return {st.position.head<2>(), kChi2_95_2dof * std::sqrt(ev(1)), kChi2_95_2dof * std::sqrt(ev(0)),
          std::atan2(major.y(), major.x())};
}

std::string color_of(std::size_t k) { return series_look(static_cast<int>(k) + 1).color; }

}  // namespace

int truth_id_for(int target_id, std::span<const TruthRow> truth) {
  std::set<int> ids;
  for (const auto& t : truth) ids.insert(t.id);
  if (ids.count(target_id)) return target_id;
  return ids.size() == 1 ? *ids.begin() : -1;
}

const TruthRow* truth_at(std::span<const TruthRow> truth, int id, int frame) {
  for (const auto& t : truth) {
    if (t.id == id && t.frame == frame) return &t;
  }
  return nullptr;
}

std::string topdown_svg(const TopDownInput& in) {
  const auto& samples = in.telemetry.samples;
  // Bounds: cameras, estimates (with their ellipses), tracks, truth and rays.
  std::vector<Vec2> pts;
  for (const auto& s : samples) pts.push_back(s.T_world_cam.t.head<2>());
  const auto add_estimate = [&](const Estimate& e) {
    if (!e.ok()) return;
    const Ellipse el = ellipse95(e.state);
    pts.push_back(el.c + Vec2(el.a, el.a));
    pts.push_back(el.c - Vec2(el.a, el.a));
    if (!samples.empty()) {
      pts.push_back(e.state.position_at(samples.front().time_s).head<2>());
      pts.push_back(e.state.position_at(samples.back().time_s).head<2>());
    }
  };
  for (const auto& t : in.result.targets) add_estimate(t.estimate);
  for (const auto& t : in.alternatives) add_estimate(t.estimate);
  for (const auto& t : in.truth) pts.push_back(t.p_world.head<2>());

  // Rays end a little beyond the estimated position at their own time (20 m without estimate).
  struct Ray {
    Vec2 a, b;
    int frame;
    bool used;
    std::size_t target;
  };
  std::vector<Ray> rays;
  for (std::size_t k = 0; k < in.result.targets.size() && k < in.observations.size(); ++k) {
    const auto& e = in.result.targets[k].estimate;
    for (const auto& o : in.observations[k]) {
      const bool u = used(e, o.frame);
      if (!u && !in.hidden_rays) continue;
      Vec3 b = o.b_world();
      b.z() = 0;
      if (b.norm() < 1e-9) continue;
      const double len =
          e.ok() ? 1.1 * (e.state.position_at(o.time_s) - o.camera_position()).head<2>().norm() : 20.0;
      const Vec2 a = o.camera_position().head<2>();
      rays.push_back({a, a + len * b.head<2>().normalized(), o.frame, u, k});
      if (u) pts.push_back(rays.back().b);
    }
  }
  if (pts.empty()) pts.push_back(Vec2::Zero());

  View v;
  v.xmin = v.xmax = pts[0].x();
  v.ymin = v.ymax = pts[0].y();
  for (const auto& p : pts) {
    v.xmin = std::min(v.xmin, p.x());
    v.xmax = std::max(v.xmax, p.x());
    v.ymin = std::min(v.ymin, p.y());
    v.ymax = std::max(v.ymax, p.y());
  }
  const double pad = 0.06 * std::max({v.xmax - v.xmin, v.ymax - v.ymin, 1.0});
  v.xmin -= pad;
  v.xmax += pad;
  v.ymin -= pad;
  v.ymax += pad;
  const double W = in.width_px, map_w = W - v.left - 34, max_h = 0.85 * W;
  v.scale = std::min(map_w / (v.xmax - v.xmin), max_h / (v.ymax - v.ymin));
  // Fill the width: widen the x range symmetrically when the height limited the scale.
  const double extra = (map_w / v.scale - (v.xmax - v.xmin)) / 2;
  v.xmin -= extra;
  v.xmax += extra;
  const double map_h = (v.ymax - v.ymin) * v.scale;
  const bool has_alt = std::any_of(in.alternatives.begin(), in.alternatives.end(),
                                   [](const TargetResult& t) { return t.estimate.ok(); });
  const bool has_truth = !in.truth.empty();
  const int legend_rows = 3 + (has_truth || has_alt ? 1 : 0);
  const double legend_top = v.top + map_h + 44;
  const double H = legend_top + 18.0 * legend_rows + 10;

  Svg svg(W, H, "topdown");
  svg.rect(0, 0, W, H, {.fill = "white"});
  svg.text(v.left, 24, in.title, "start", 15, "font-weight='bold'");

  // Metre grid with labelled ticks.
  svg.open_group("class='grid'");
  for (double x : nice_ticks(v.xmin, v.xmax, false, 8)) {
    svg.line(v.X(x), v.top, v.X(x), v.top + map_h, {.stroke = "#ececec"});
    svg.text(v.X(x), v.top + map_h + 15, num(x, 0), "middle", 11, "fill='#555'");
  }
  for (double y : nice_ticks(v.ymin, v.ymax, false, 8)) {
    svg.line(v.left, v.Y(y), v.left + map_w, v.Y(y), {.stroke = "#ececec"});
    svg.text(v.left - 5, v.Y(y) + 4, num(y, 0), "end", 11, "fill='#555'");
  }
  svg.rect(v.left, v.top, map_w, map_h, {.stroke = "#999", .fill = "none"});
  svg.text(v.left + map_w / 2, v.top + map_h + 31, "x east, m", "middle", 11, "fill='#555'");
  svg.text(16, v.top + map_h / 2, "y north, m", "middle", 11,
           fmt::format("fill='#555' transform='rotate(-90 16 {})'", num(v.top + map_h / 2)));
  svg.close_group();

  for (const auto& r : rays) {
    svg.line(v.X(r.a.x()), v.Y(r.a.y()), v.X(r.b.x()), v.Y(r.b.y()),
             {.stroke = kRayColor,
              .stroke_width = 0.9,
              .dash = "4 3",
              .cls = r.used ? "ray" : "ray-other",
              .extra = fmt::format("data-frame='{}'{}", r.frame, r.used ? "" : " visibility='hidden'")});
  }
  // Camera path and a mark per frame (with the frame number as a tooltip).
  std::string path;
  for (const auto& c : samples) {
    path += fmt::format("{}{},{}", path.empty() ? "M" : " L", num(v.X(c.T_world_cam.t.x())), num(v.Y(c.T_world_cam.t.y())));
  }
  if (!path.empty()) {
    svg.path(path, {.stroke = "black", .fill = "none", .stroke_width = 1.5, .cls = "camera-path"});
  }
  for (const auto& c : samples) {
    const double x = v.X(c.T_world_cam.t.x()), y = v.Y(c.T_world_cam.t.y());
    svg.raw(fmt::format("<rect x='{}' y='{}' width='5' height='5' fill='black' class='camera' data-frame='{}'>"
                        "<title>frame {}</title></rect>\n",
                        num(x - 2.5), num(y - 2.5), c.frame, c.frame));
  }
  if (!samples.empty()) {
    const auto& c = samples.front().T_world_cam.t;
    svg.text(v.X(c.x()) + 6, v.Y(c.y()) + 16, fmt::format("frame {}", samples.front().frame), "start", 11);
  }
  // Truth tracks, and the truth at each estimate's reference frame.
  std::map<int, std::string> truth_paths;
  for (const auto& t : in.truth) {
    auto& p = truth_paths[t.id];
    p += fmt::format("{}{},{}", p.empty() ? "M" : " L", num(v.X(t.p_world.x())), num(v.Y(t.p_world.y())));
  }
  for (const auto& [id, p] : truth_paths) {
    // Wide and light, so that an estimated track on top of it leaves it visible.
    svg.path(p, {.stroke = kTruthColor, .fill = "none", .stroke_width = 5, .cls = "truth",
                 .extra = fmt::format("stroke-opacity='0.45' data-id='{}'", id)});
  }
  // Estimates: track over the flight, 95 % ellipse, position, label.
  const auto draw_estimate = [&](const TargetResult& t, const std::string& color, bool alternative) {
    const auto& e = t.estimate;
    if (!e.ok()) return;
    const auto& st = e.state;
    if (const TruthRow* tr = truth_at(in.truth, truth_id_for(t.id, in.truth), st.frame); tr && !alternative) {
      svg.marker(Marker::kCircle, v.X(tr->p_world.x()), v.Y(tr->p_world.y()), 5,
                 {.stroke = kTruthColor, .fill = "white", .stroke_width = 2, .cls = "truth-at"});
    }
    if (!samples.empty() && !alternative) {
      const Vec3 a = st.position_at(samples.front().time_s), b = st.position_at(samples.back().time_s);
      svg.line(v.X(a.x()), v.Y(a.y()), v.X(b.x()), v.Y(b.y()),
               {.stroke = color, .stroke_width = 2, .cls = "estimate-track"});
      svg.circle(v.X(a.x()), v.Y(a.y()), 2.5, {.fill = color});
    }
    const Ellipse el = ellipse95(st);
    const double cx = v.X(el.c.x()), cy = v.Y(el.c.y());
    svg.raw(fmt::format("<ellipse cx='{}' cy='{}' rx='{}' ry='{}' transform='rotate({} {} {})'{}/>\n", num(cx),
                        num(cy), num(el.a * v.scale, 2), num(el.b * v.scale, 2),
                        num(-el.angle * 180 / std::numbers::pi, 2), num(cx), num(cy),
                        attributes({.stroke = color,
                                    .fill = alternative ? "none" : color,
                                    .stroke_width = 1.2,
                                    .dash = alternative ? "5 3" : "",
                                    .cls = alternative ? "ellipse95-alt" : "ellipse95",
                                    .opacity = alternative ? 1.0 : 0.12})));
    svg.marker(Marker::kDiamond, cx, cy, 5,
               {.stroke = color, .fill = alternative ? "white" : color, .stroke_width = 1.5,
                .cls = alternative ? "estimate-alt" : "estimate", .extra = fmt::format("data-id='{}'", t.id)});
    // Alternatives labelled to the left, so that two nearby estimates' labels do not collide.
    svg.text(alternative ? cx - 10 : cx + 10, cy - 8, fmt::format("target {} ({}, frame {})", t.id, e.method, st.frame),
             alternative ? "end" : "start", 12, fmt::format("fill='{}'", color));
  };
  for (std::size_t k = 0; k < in.result.targets.size(); ++k) draw_estimate(in.result.targets[k], color_of(k), false);
  for (const auto& alt : in.alternatives) {
    std::size_t k = 0;
    while (k < in.result.targets.size() && in.result.targets[k].id != alt.id) ++k;
    draw_estimate(alt, color_of(k), true);
  }

  // North arrow (top right, inside the map) and scale bar (above the map, right).
  const double nx = v.left + map_w - 22, ny = v.top + 30;
  svg.circle(nx, ny, 17, {.stroke = "#999", .fill = "white", .opacity = 0.9});
  svg.path(fmt::format("M{},{} L{},{} L{},{} L{},{} Z", num(nx), num(ny - 13), num(nx + 6), num(ny + 7), num(nx),
                       num(ny + 3), num(nx - 6), num(ny + 7)),
           {.fill = "black", .cls = "north"});
  svg.text(nx, ny - 19, "N", "middle", 12, "font-weight='bold'");
  const double bar = nice_length((v.xmax - v.xmin) / 6);
  const double bx = v.left + map_w - bar * v.scale, by = v.top - 8;  // above the map, right
  svg.open_group("class='scale-bar'");
  svg.rect(bx, by - 4, bar * v.scale / 2, 5, {.stroke = "black", .fill = "black"});
  svg.rect(bx + bar * v.scale / 2, by - 4, bar * v.scale / 2, 5, {.stroke = "black", .fill = "white"});
  svg.text(bx - 4, by + 1, "0", "end", 11);
  svg.text(bx + bar * v.scale + 3, by + 1, fmt::format("{:g} m", bar), "start", 11);
  svg.close_group();

  // Legend under the map, in two columns: shapes as well as colours.
  svg.open_group("class='legend'");
  const double c1 = v.left + 8, c2 = v.left + 300;
  double y = legend_top;
  const std::string tc = color_of(0);
  svg.rect(c1 - 3, y - 3, 6, 6, {.fill = "black"});
  svg.line(c1 - 10, y, c1 + 10, y, {.stroke = "black", .stroke_width = 1.5});
  svg.text(c1 + 18, y + 4, "camera path, a mark per frame");
  svg.marker(Marker::kDiamond, c2, y, 5, {.stroke = tc, .fill = tc});
  svg.text(c2 + 18, y + 4, "estimate at its reference frame");
  y += 18;
  svg.line(c1 - 10, y, c1 + 10, y, {.stroke = kRayColor, .stroke_width = 0.9, .dash = "4 3"});
  svg.text(c1 + 18, y + 4, "bearing rays of the frames used");
  svg.raw(fmt::format("<ellipse cx='{}' cy='{}' rx='10' ry='6'{}/>\n", num(c2), num(y),
                      attributes({.stroke = tc, .fill = tc, .stroke_width = 1.2, .opacity = 0.12})));
  svg.text(c2 + 18, y + 4, "95 % uncertainty ellipse (horizontal)");
  y += 18;
  svg.line(c2 - 10, y, c2 + 10, y, {.stroke = tc, .stroke_width = 2});
  svg.circle(c2 - 10, y, 2.5, {.fill = tc});
  svg.text(c2 + 18, y + 4, "estimated track over the flight (dot: first frame)");
  y += 18;
  if (has_truth) {
    svg.line(c2 - 10, y, c2 + 10, y, {.stroke = kTruthColor, .stroke_width = 5, .extra = "stroke-opacity='0.45'"});
    svg.marker(Marker::kCircle, c2, y, 5, {.stroke = kTruthColor, .fill = "white", .stroke_width = 2});
    svg.text(c2 + 18, y + 4, "truth: track, and position at the reference frame");
  }
  if (has_alt) {
    const double ax = has_truth ? c1 : c2;
    svg.marker(Marker::kDiamond, ax, y, 5, {.stroke = tc, .fill = "white", .stroke_width = 1.5});
    svg.text(ax + 18, y + 4, "other method (hollow, dashed ellipse)");
  }
  svg.close_group();
  return svg.finish();
}

}  // namespace flyloc::report
