// The mission report (include/flyloc/report/mission_report.hpp, docs/mission.md "Report").
#include "flyloc/report/mission_report.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "flyloc/core/rotation.hpp"
#include "flyloc/report/html.hpp"
#include "flyloc/report/plot.hpp"
#include "flyloc/report/svg.hpp"
#include "page.hpp"

namespace flyloc::report {
namespace {

constexpr double kChi2_2_95 = 5.991;  // 95 % quantile of chi-square with 2 degrees of freedom

const Estimate* estimate_of(const mission::CycleRecord& c) {
  if (c.record.result.targets.empty()) return nullptr;
  const Estimate& e = c.record.result.targets.front().estimate;
  return e.ok() ? &e : nullptr;
}

// The flight top-down: north up, equal scales.
std::string topdown(const mission::MissionRecord& r) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  const auto grow = [&](const Vec3& p) {
    x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x()), y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
  };
  for (const auto& row : r.log) grow(row.p_world);
  for (const auto& t : r.truth) grow(t.p_world);
  for (const auto& c : r.cycles) {
    if (const Estimate* e = estimate_of(c)) grow(e->state.position);
  }
  if (!std::isfinite(x0)) return "<p class='note'>Nothing was flown.</p>\n";
  const double W = 640, H = 520, pad = 30;
  const double span = std::max({x1 - x0, y1 - y0, 1.0});
  const double s = std::min((W - 2 * pad) / (x1 - x0 + 1e-9 + span * 0.05), (H - 2 * pad) / (y1 - y0 + 1e-9 + span * 0.05));
  const double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  const auto X = [&](double x) { return W / 2 + (x - cx) * s; };
  const auto Y = [&](double y) { return H / 2 - (y - cy) * s; };
  Svg svg(W, H, "topdown");
  svg.rect(0, 0, W, H, {.stroke = "#ccc", .fill = "#fafafa"});
  // Scale bar: a round number of metres near a fifth of the width.
  const double want = (W / 5) / s, p10 = std::pow(10, std::floor(std::log10(want)));
  const double bar = want / p10 >= 5 ? 5 * p10 : want / p10 >= 2 ? 2 * p10 : p10;
  svg.line(pad, H - 12, pad + bar * s, H - 12, {.stroke = "#333", .stroke_width = 2});
  svg.text(pad + bar * s + 6, H - 8, fmt::format("{} m", num(bar, 0)), "start", 11);
  svg.text(W - 12, 20, "N ↑", "end", 12);
  // Flight path, coloured by phase: bursts thick.
  std::string d, db;
  for (std::size_t i = 0; i < r.log.size(); ++i) {
    const auto& row = r.log[i];
    d += fmt::format("{}{} {} ", i == 0 ? "M" : "L", num(X(row.p_world.x())), num(Y(row.p_world.y())));
  }
  svg.path(d, {.stroke = "#0072b2", .fill = "none", .stroke_width = 1.2, .cls = "flight"});
  for (const auto& c : r.cycles) {
    db.clear();
    bool first = true;
    for (const auto& row : r.log) {
      if (row.phase != mission::Phase::kBurst || row.cycle != c.index) continue;
      db += fmt::format("{}{} {} ", first ? "M" : "L", num(X(row.p_world.x())), num(Y(row.p_world.y())));
      first = false;
    }
    if (!db.empty()) svg.path(db, {.stroke = "#0072b2", .fill = "none", .stroke_width = 3.5, .cls = "burst"});
  }
  svg.marker(Marker::kSquare, X(0), Y(0), 5, {.stroke = "#000", .fill = "#fff", .cls = "home"});
  // Truth path.
  d.clear();
  for (std::size_t i = 0; i < r.truth.size(); ++i) {
    d += fmt::format("{}{} {} ", i == 0 ? "M" : "L", num(X(r.truth[i].p_world.x())), num(Y(r.truth[i].p_world.y())));
  }
  if (!d.empty()) svg.path(d, {.stroke = "#009e73", .fill = "none", .stroke_width = 2, .dash = "5 3", .cls = "truth"});
  // Each cycle's estimate, its 95 % horizontal ellipse, and the truth at its reference frame.
  for (const auto& c : r.cycles) {
    const Estimate* e = estimate_of(c);
    if (!e) continue;
    const SeriesLook look = series_look(static_cast<int>(c.index));
    const Vec3 p = e->state.position;
    const Eigen::Matrix2d P = e->state.covariance.topLeftCorner<2, 2>();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(P);
    if (es.info() == Eigen::Success && es.eigenvalues().minCoeff() >= 0) {
      const double a = std::sqrt(kChi2_2_95 * es.eigenvalues()(1)) * s, b = std::sqrt(kChi2_2_95 * es.eigenvalues()(0)) * s;
      const Eigen::Vector2d u = es.eigenvectors().col(1);
      const double ang = -std::atan2(u.y(), u.x()) * 180 / kPi;  // SVG y is down
      svg.raw(fmt::format("<ellipse class='ellipse' cx='{}' cy='{}' rx='{}' ry='{}' transform='rotate({} {} {})'{}/>",
                          num(X(p.x())), num(Y(p.y())), num(std::max(a, 0.5)), num(std::max(b, 0.5)), num(ang, 2),
                          num(X(p.x())), num(Y(p.y())),
                          attributes({.stroke = look.color, .fill = look.color, .stroke_width = 1.5, .opacity = 0.15})));
    }
    svg.marker(look.marker, X(p.x()), Y(p.y()), 5, {.stroke = look.color, .fill = look.color, .cls = "estimate"});
    svg.text(X(p.x()) + 8, Y(p.y()) - 6, fmt::format("cycle {}", c.index), "start", 11);
    if (c.truth) {
      svg.marker(Marker::kCross, X(c.truth->p_world.x()), Y(c.truth->p_world.y()), 5,
                 {.stroke = "#009e73", .stroke_width = 2, .cls = "truth-at"});
      svg.line(X(p.x()), Y(p.y()), X(c.truth->p_world.x()), Y(c.truth->p_world.y()),
               {.stroke = look.color, .stroke_width = 1, .dash = "2 2"});
    }
  }
  return "<figure>" + svg.finish() +
         "<figcaption>Top-down, north up. Blue: the flight (thick: the bursts), white square: home; green dashed: "
         "the target's truth, crosses: the truth at each cycle's reference frame; markers and shaded ellipses: each "
         "cycle's estimate and its 95 % horizontal ellipse.</figcaption></figure>\n";
}

std::string covariance_plot(const mission::MissionRecord& r) {
  Series sd{.name = "√trace position covariance"}, err{.name = "error against the truth"};
  const SeriesLook a = series_look(0), b = series_look(1);
  sd.color = a.color, sd.marker = a.marker, err.color = b.color, err.marker = b.marker, err.dash = "4 3";
  for (const auto& c : r.cycles) {
    const Estimate* e = estimate_of(c);
    sd.x.push_back(c.index), err.x.push_back(c.index);
    sd.y.push_back(e ? std::sqrt(e->state.covariance.topLeftCorner<3, 3>().trace()) : NAN);
    err.y.push_back(e && c.truth ? (e->state.position - c.truth->p_world).norm() : NAN);
  }
  PlotOptions o;
  o.title = "Position uncertainty and error per cycle";
  o.x.label = "cycle";
  o.x.min = 0.5;
  o.x.max = static_cast<double>(r.cycles.size()) + 0.5;
  for (std::size_t k = 1; k <= r.cycles.size(); ++k) o.x.ticks.push_back(static_cast<double>(k));
  o.y.label = "m";
  o.y.log = true;
  const std::vector<Series> series{sd, err};
  return "<figure>" + plot_svg(o, series) + "</figure>\n";
}

std::string cycle_table(const mission::MissionRecord& r) {
  std::vector<std::vector<page::Cell>> rows;
  for (const auto& c : r.cycles) {
    const Estimate* e = estimate_of(c);
    std::string cand;
    for (const auto& s : c.candidates) {
      cand += fmt::format("{}{} {}", cand.empty() ? "" : ", ", s.manoeuvre.name(),
                          std::isfinite(s.position_trace_m2) ? num(std::sqrt(s.position_trace_m2), 2) + " m" : "∞");
    }
    rows.push_back({page::text(std::to_string(c.index)), page::text(c.manoeuvre.name()),
                    page::text(fmt::format("{}–{}", c.first_frame, c.last_frame)),
                    page::text(c.record.result.targets.empty() ? "no target"
                                                               : std::string(to_string(c.record.result.targets.front().estimate.status))),
                    page::text(e ? fmt::format("{}, {}, {}", num(e->state.position.x(), 2), num(e->state.position.y(), 2),
                                               num(e->state.position.z(), 2))
                                 : "–"),
                    page::text(c.truth ? fmt::format("{}, {}, {}", num(c.truth->p_world.x(), 2),
                                                     num(c.truth->p_world.y(), 2), num(c.truth->p_world.z(), 2))
                                       : "–"),
                    page::text(e ? page::fixed(std::sqrt(e->state.covariance.topLeftCorner<3, 3>().trace()), 2) : "–"),
                    page::text(e && c.truth ? page::fixed((e->state.position - c.truth->p_world).norm(), 2) : "–"),
                    page::text(cand.empty() ? "fixed pattern" : cand)});
  }
  return page::table("cycles",
                     {"cycle", "manoeuvre", "frames", "status", "estimate x, y, z m", "truth x, y, z m",
                      "√tr P m", "error m", "advisor: predicted √tr CRLB"},
                     rows, "Each cycle localizes every burst so far (constant-velocity target).");
}

std::string events_table(const mission::MissionRecord& r) {
  std::vector<std::vector<page::Cell>> rows;
  for (const auto& e : r.events) rows.push_back({page::text(page::fixed(e.time_s, 2)), page::text(e.kind), page::text(e.message)});
  return page::table("events", {"time s", "event", "message"}, rows);
}

std::string frames_strip(const mission::MissionRecord& r) {
  std::string out;
  for (const auto& c : r.cycles) {
    for (const auto& f : c.sample_frames) {
      const Thumbnail t = make_thumbnail(f.frame, f.time_s, f.image);
      out += fmt::format("<figure class='frame'><img alt='frame {}' width='{}' height='{}' "
                         "src='data:image/jpeg;base64,{}'/><figcaption>cycle {}, frame {}, {} s</figcaption></figure>\n",
                         f.frame, t.width, t.height, base64(t.jpeg), c.index, f.frame, num(f.time_s, 1));
    }
  }
  if (out.empty()) return "<p class='note'>Measurement level: no frames were rendered.</p>\n";
  return "<div class='strip'>" + out + "</div>\n";
}

}  // namespace

std::string mission_report_html(const mission::MissionRecord& r, const std::string& title, const std::string& subtitle) {
  std::string body = fmt::format("<header><h1>{}</h1>\n", xml_escape(title));
  if (!subtitle.empty()) body += fmt::format("<p class='summary'>{}</p>\n", xml_escape(subtitle));
  body += fmt::format("<p class='summary'>Outcome: {} — {}.</p></header>\n", mission::to_string(r.outcome),
                      xml_escape(r.message));
  body += "<section id='flight'><h2>Flight</h2>\n" + topdown(r) + "</section>\n";
  body += "<section id='cycles'><h2>Cycles</h2>\n" + covariance_plot(r) + cycle_table(r) + "</section>\n";
  body += "<section id='frames'><h2>Frames</h2>\n" + frames_strip(r) + "</section>\n";
  body += "<section id='events'><h2>Events</h2>\n" + events_table(r) + "</section>\n";
  return page::document(title, body);
}

}  // namespace flyloc::report
