#include "flyloc/report/topdown.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>

namespace flyloc::report {
namespace {

struct View {
  double xmin, xmax, ymin, ymax, scale;  // world bounds (m) and px per m
  double width = 900, height = 0, margin = 50;
  [[nodiscard]] double X(double x) const { return margin + (x - xmin) * scale; }
  [[nodiscard]] double Y(double y) const { return margin + (ymax - y) * scale; }
};

// Marker shapes differ per series, so the map reads without colour.
std::string marker(const std::string& shape, double x, double y, double r, const std::string& style) {
  if (shape == "square") {
    return fmt::format("<rect x='{:.1f}' y='{:.1f}' width='{:.1f}' height='{:.1f}' {}/>\n", x - r,
                       y - r, 2 * r, 2 * r, style);
  }
  if (shape == "diamond") {
    return fmt::format("<polygon points='{:.1f},{:.1f} {:.1f},{:.1f} {:.1f},{:.1f} {:.1f},{:.1f}' {}/>\n",
                       x, y - r, x + r, y, x, y + r, x - r, y, style);
  }
  if (shape == "cross") {
    return fmt::format("<path d='M{:.1f},{:.1f}L{:.1f},{:.1f}M{:.1f},{:.1f}L{:.1f},{:.1f}' {}/>\n",
                       x - r, y - r, x + r, y + r, x - r, y + r, x + r, y - r, style);
  }
  return fmt::format("<circle cx='{:.1f}' cy='{:.1f}' r='{:.1f}' {}/>\n", x, y, r, style);
}

double nice_length(double metres) {
  const double p = std::pow(10.0, std::floor(std::log10(metres)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * p >= metres) return m * p;
  }
  return 10 * p;
}

}  // namespace

std::string topdown_svg(const TopDownInput& in) {
  // Bounds: cameras, estimates (with their ellipses' extent) and truth.
  std::vector<Vec2> pts;
  for (const auto& s : in.telemetry.samples) pts.push_back(s.T_world_cam.t.head<2>());
  for (const auto& t : in.result.targets) {
    if (!t.estimate.ok()) continue;
    const auto& st = t.estimate.state;
    const double r = 2.45 * std::sqrt(std::max(st.covariance(0, 0), st.covariance(1, 1)));
    pts.push_back(st.position.head<2>() + Vec2(r, r));
    pts.push_back(st.position.head<2>() - Vec2(r, r));
    if (!in.telemetry.samples.empty()) {
      pts.push_back(st.position_at(in.telemetry.samples.front().time_s).head<2>());
    }
  }
  for (const auto& t : in.truth) pts.push_back(t.p_world.head<2>());
  // Rays end a little beyond the estimated position at their own time (20 m without estimate).
  struct Ray {
    Vec2 a, b;
  };
  std::vector<Ray> rays;
  for (std::size_t k = 0; k < in.result.targets.size() && k < in.observations.size(); ++k) {
    const auto& e = in.result.targets[k].estimate;
    for (const auto& o : in.observations[k]) {
      if (std::find(e.frames_used.begin(), e.frames_used.end(), o.frame) == e.frames_used.end()) continue;
      Vec3 b = o.b_world();
      b.z() = 0;
      if (b.norm() < 1e-9) continue;
      const double len =
          e.ok() ? 1.1 * (e.state.position_at(o.time_s) - o.camera_position()).head<2>().norm() : 20.0;
      const Vec2 a = o.camera_position().head<2>();
      rays.push_back({a, a + len * b.head<2>().normalized()});
      pts.push_back(rays.back().b);
    }
  }
  if (pts.empty()) pts.push_back(Vec2::Zero());
  View v{};
  v.xmin = v.xmax = pts[0].x();
  v.ymin = v.ymax = pts[0].y();
  for (const auto& p : pts) {
    v.xmin = std::min(v.xmin, p.x());
    v.xmax = std::max(v.xmax, p.x());
    v.ymin = std::min(v.ymin, p.y());
    v.ymax = std::max(v.ymax, p.y());
  }
  const double pad = 0.05 * std::max({v.xmax - v.xmin, v.ymax - v.ymin, 1.0});
  v.xmin -= pad;
  v.xmax += pad;
  v.ymin -= pad;
  v.ymax += pad;
  v.scale = (v.width - 2 * v.margin) / (v.xmax - v.xmin);
  v.height = (v.ymax - v.ymin) * v.scale + 2 * v.margin + 40;

  std::string s = fmt::format(
      "<svg xmlns='http://www.w3.org/2000/svg' width='{:.0f}' height='{:.0f}' viewBox='0 0 {:.0f} {:.0f}' "
      "font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n"
      "<text x='{:.0f}' y='20' font-size='15'>{}</text>\n",
      v.width, v.height, v.width, v.height, v.margin, in.title);

  for (const auto& r : rays) {
    s += fmt::format("<line x1='{:.1f}' y1='{:.1f}' x2='{:.1f}' y2='{:.1f}' stroke='#7a9cc6' "
                     "stroke-width='0.8' stroke-dasharray='4 3' class='ray'/>\n",
                     v.X(r.a.x()), v.Y(r.a.y()), v.X(r.b.x()), v.Y(r.b.y()));
  }
  // Camera path.
  std::string path;
  for (const auto& c : in.telemetry.samples) {
    path += fmt::format("{}{:.1f},{:.1f}", path.empty() ? "M" : " L", v.X(c.T_world_cam.t.x()),
                        v.Y(c.T_world_cam.t.y()));
  }
  if (!path.empty()) s += fmt::format("<path d='{}' fill='none' stroke='black' stroke-width='1.5' class='camera-path'/>\n", path);
  for (const auto& c : in.telemetry.samples) {
    s += marker("square", v.X(c.T_world_cam.t.x()), v.Y(c.T_world_cam.t.y()), 2.5, "fill='black' class='camera'");
  }
  // Truth tracks.
  std::map<int, std::string> truth_paths;
  for (const auto& t : in.truth) {
    auto& p = truth_paths[t.id];
    p += fmt::format("{}{:.1f},{:.1f}", p.empty() ? "M" : " L", v.X(t.p_world.x()), v.Y(t.p_world.y()));
  }
  for (const auto& [id, p] : truth_paths) {
    s += fmt::format("<path d='{}' fill='none' stroke='#2a8a2a' stroke-width='2' class='truth'/>\n", p);
  }
  // Estimates: track over the flight, position, 95 % ellipse.
  for (const auto& t : in.result.targets) {
    const auto& e = t.estimate;
    if (!e.ok()) continue;
    const auto& st = e.state;
    if (!in.telemetry.samples.empty()) {
      const Vec3 a = st.position_at(in.telemetry.samples.front().time_s);
      const Vec3 b = st.position_at(in.telemetry.samples.back().time_s);
      s += fmt::format("<line x1='{:.1f}' y1='{:.1f}' x2='{:.1f}' y2='{:.1f}' stroke='#c0392b' stroke-width='2' class='estimate-track'/>\n",
                       v.X(a.x()), v.Y(a.y()), v.X(b.x()), v.Y(b.y()));
    }
    const Eigen::SelfAdjointEigenSolver<Mat2> eig(st.covariance.topLeftCorner<2, 2>());
    const double k95 = std::sqrt(5.991);  // chi-square, 2 dof, 95 %
    const Vec2 ev = eig.eigenvalues().cwiseMax(0.0);
    const Vec2 major = eig.eigenvectors().col(1);
    const double angle = -std::atan2(major.y(), major.x()) * 180.0 / 3.14159265358979323846;
    s += fmt::format("<ellipse cx='{:.1f}' cy='{:.1f}' rx='{:.2f}' ry='{:.2f}' transform='rotate({:.2f} {:.1f} {:.1f})' "
                     "fill='#c0392b' fill-opacity='0.12' stroke='#c0392b' class='ellipse95'/>\n",
                     v.X(st.position.x()), v.Y(st.position.y()), k95 * std::sqrt(ev(1)) * v.scale,
                     k95 * std::sqrt(ev(0)) * v.scale, angle, v.X(st.position.x()), v.Y(st.position.y()));
    s += marker("diamond", v.X(st.position.x()), v.Y(st.position.y()), 6, "fill='#c0392b' class='estimate'");
    s += fmt::format("<text x='{:.1f}' y='{:.1f}'>target {} ({}, frame {})</text>\n", v.X(st.position.x()) + 9,
                     v.Y(st.position.y()) - 6, t.id, e.method, st.frame);
  }
  // Scale bar and north arrow.
  const double bar = nice_length((v.xmax - v.xmin) / 5);
  const double by = v.height - 25;
  s += fmt::format("<line x1='{:.1f}' y1='{:.1f}' x2='{:.1f}' y2='{:.1f}' stroke='black' stroke-width='3' class='scale-bar'/>\n"
                   "<text x='{:.1f}' y='{:.1f}'>{:g} m</text>\n",
                   v.margin, by, v.margin + bar * v.scale, by, v.margin + bar * v.scale + 6, by + 4, bar);
  const double nx = v.width - v.margin, ny = v.margin + 10;
  s += fmt::format("<path d='M{:.1f},{:.1f} L{:.1f},{:.1f} L{:.1f},{:.1f} Z' fill='black' class='north'/>"
                   "<text x='{:.1f}' y='{:.1f}' text-anchor='middle'>N</text>\n",
                   nx, ny - 12, nx - 6, ny + 6, nx + 6, ny + 6, nx, ny + 20);
  // Legend: marker shapes, not only colours.
  const double lx = v.width - 230, ly = v.height - 80;
  s += "<g class='legend'>\n";
  s += marker("square", lx, ly, 3, "fill='black'") + fmt::format("<text x='{:.0f}' y='{:.0f}'>camera per frame</text>\n", lx + 10, ly + 4);
  s += fmt::format("<line x1='{:.0f}' y1='{:.0f}' x2='{:.0f}' y2='{:.0f}' stroke='#7a9cc6' stroke-dasharray='4 3'/>"
                   "<text x='{:.0f}' y='{:.0f}'>bearing rays used</text>\n", lx - 6, ly + 16, lx + 6, ly + 16, lx + 10, ly + 20);
  s += marker("diamond", lx, ly + 32, 5, "fill='#c0392b'") +
       fmt::format("<text x='{:.0f}' y='{:.0f}'>estimate, 95 % ellipse, track</text>\n", lx + 10, ly + 36);
  s += fmt::format("<line x1='{:.0f}' y1='{:.0f}' x2='{:.0f}' y2='{:.0f}' stroke='#2a8a2a' stroke-width='2'/>"
                   "<text x='{:.0f}' y='{:.0f}'>truth</text>\n</g>\n", lx - 6, ly + 48, lx + 6, ly + 48, lx + 10, ly + 52);
  s += "</svg>\n";
  return s;
}

}  // namespace flyloc::report
