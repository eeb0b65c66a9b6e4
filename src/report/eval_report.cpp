// The evaluation report: plots of error against direction and against depth with the CRLB and
// the paper's published figures, then the tables of `flyloc eval paper`. Generic over the rows
// and methods the result holds (names come from the data, not from a fixed list).
#include <cmath>
#include <fmt/format.h>
#include <map>

#include "flyloc/eval/paper_eval.hpp"
#include "flyloc/report/html.hpp"
#include "flyloc/report/plot.hpp"
#include "flyloc/report/svg.hpp"
#include "page.hpp"

namespace flyloc::report {
namespace {

using page::Cell;

// Method names in the order they first appear.
template <class Rows, class Get>
std::vector<std::string> names_in(const Rows& rows, Get get) {
  std::vector<std::string> names;
  for (const auto& r : rows) {
    for (const auto& n : get(r)) {
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
    }
  }
  return names;
}

std::vector<std::string> direction_methods(const eval::PaperEvalResult& r) {
  return names_in(r.directions, [](const eval::DirectionRow& d) {
    std::vector<std::string> n;
    for (const auto& m : d.methods) n.push_back(m.method);
    return n;
  });
}

const eval::ErrorStats* stats_of(const eval::DirectionRow& d, const std::string& method) {
  for (const auto& m : d.methods) {
    if (m.method == method) return &m;
  }
  return nullptr;
}

// Median (markers, line) with whiskers to the 90th percentile, per method; the CRLB; the
// paper's published medians (hollow stars). `depth`: the paper's depth metric in %, else the
// horizontal position error in m.
std::string direction_plot(const eval::PaperEvalResult& r, bool depth) {
  const auto methods = direction_methods(r);
  std::vector<Series> series;
  std::vector<double> dirs;
  for (const auto& d : r.directions) dirs.push_back(d.direction_deg);
  const double k = depth ? 100.0 : 1.0;
  for (std::size_t i = 0; i < methods.size(); ++i) {
    const auto look = series_look(static_cast<int>(i));
    Series s{.name = methods[i] + ", median (whisker: p90)", .marker = look.marker, .color = look.color};
    s.x_offset_px = 8 * (static_cast<double>(i) - (static_cast<double>(methods.size()) - 1) / 2);
    for (const auto& d : r.directions) {
      const auto* m = stats_of(d, methods[i]);
      s.x.push_back(d.direction_deg);
      const double med = m ? (depth ? m->depth_err_median : m->pos_err_median) : NAN;
      const double p90 = m ? (depth ? m->depth_err_p90 : m->pos_err_p90) : NAN;
      s.y.push_back(k * med);
      s.y_low.push_back(k * med);
      s.y_high.push_back(k * p90);
    }
    series.push_back(std::move(s));
  }
  if (!depth) {
    Series all{.name = "CRLB, all frames", .marker = Marker::kNone, .dash = "6 4", .color = "#000000"};
    Series four{.name = "CRLB, the paper's 4 frames", .marker = Marker::kNone, .dash = "2 3", .color = "#000000"};
    for (const auto& d : r.directions) {
      all.x.push_back(d.direction_deg);
      all.y.push_back(d.crlb_all_m);
      four.x.push_back(d.direction_deg);
      four.y.push_back(d.crlb_paper_m);
    }
    series.push_back(all);
    series.push_back(four);
  }
  Series pub{.name = "paper's published (median of 3)", .marker = Marker::kStar, .filled = false, .line = false,
             .color = "#000000", .marker_radius = 6};
  for (const auto& d : r.directions) {
    if (!d.published) continue;
    pub.x.push_back(d.direction_deg);
    pub.y.push_back(k * (depth ? d.published->depth_err_median : d.published->pos_err_median));
  }
  if (!pub.x.empty()) series.push_back(pub);
  PlotOptions o;
  o.title = depth ? "Depth error (the paper's metric) vs direction of motion"
                  : "Position error vs direction of motion, with the CRLB";
  o.x.label = "direction of the target's motion from the flight line";
  o.x.suffix = "°";
  o.x.ticks = dirs;
  o.y.label = depth ? "depth error, %" : "horizontal position error, m";
  o.y.log = true;
  o.width = 1000;
  o.height = 380;
  o.cls = depth ? "plot eval-depth" : "plot eval-position";
  return plot_svg(o, series);
}

std::string stationary_plot(const eval::PaperEvalResult& r) {
  const auto methods = names_in(r.stationary, [](const eval::StationaryRow& row) {
    std::vector<std::string> n;
    for (const auto& c : row.cells) n.push_back(c.method);
    return n;
  });
  std::vector<Series> series;
  std::vector<double> depths;
  for (const auto& row : r.stationary) depths.push_back(row.depth_m);
  for (std::size_t i = 0; i < methods.size(); ++i) {
    const auto look = series_look(static_cast<int>(i));
    Series s{.name = methods[i], .marker = look.marker, .color = look.color};
    Series p{.name = methods[i] + ", published", .marker = look.marker, .filled = false, .line = true,
             .dash = "2 3", .color = look.color, .marker_radius = 5};
    s.x_offset_px = p.x_offset_px = 6 * (static_cast<double>(i) - (static_cast<double>(methods.size()) - 1) / 2);
    for (const auto& row : r.stationary) {
      for (const auto& c : row.cells) {
        if (c.method != methods[i]) continue;
        s.x.push_back(row.depth_m);
        s.y.push_back(c.returned ? 100 * c.error_median : NAN);
        if (c.published_error) {
          p.x.push_back(row.depth_m);
          p.y.push_back(100 * *c.published_error);
        }
      }
    }
    series.push_back(std::move(s));
    if (!p.x.empty()) series.push_back(std::move(p));
  }
  PlotOptions o;
  o.title = "Stationary target: depth error vs depth (Tables 7-8)";
  o.x.label = "true depth Z, m";
  o.x.ticks = depths;
  o.y.label = "median |Z' - Z| / Z, %";
  o.y.log = true;
  o.width = 1000;
  o.height = 380;
  o.cls = "plot eval-stationary";
  return plot_svg(o, series);
}

std::string moving_table(const eval::PaperEvalResult& r) {
  std::vector<std::vector<Cell>> rows;
  for (const auto& d : r.directions) {
    for (const auto& m : d.methods) {
      const double bound = m.method == "paper" ? d.crlb_paper_m : d.crlb_all_m;
      std::string pub = "–";
      if (d.published && m.method == "paper") {
        pub = fmt::format("{} / {} m", page::percent(d.published->depth_err_median),
                          page::fixed(d.published->pos_err_median, 2));
      }
      rows.push_back({page::text(fmt::format("{}°", page::fixed(d.direction_deg, 0))), page::text(m.method, "l"),
                      page::text(page::percent(m.trials ? double(m.returned) / m.trials : NAN)),
                      page::text(page::percent(m.returned ? double(m.flagged) / m.returned : 0.0)),
                      page::text(page::percent(m.depth_err_median)), page::text(page::percent(m.depth_err_p90)),
                      page::text(page::fixed(m.pos_err_median, 2)), page::text(page::fixed(m.pos_err_p90, 2)),
                      page::text(page::fixed(bound, 2)), page::text(pub)});
    }
  }
  return page::table("eval-moving",
                     {"direction", "method", "ok", "wide", "depth err median", "depth err p90", "pos err median m",
                      "pos err p90 m", "CRLB m", "paper's published: depth / pos"},
                     rows, "Moving target: the method comparison");
}

std::string roll_table(const eval::PaperEvalResult& r) {
  std::vector<std::vector<Cell>> rows;
  for (const auto& d : r.directions) {
    if (d.methods.empty()) continue;
    const auto* used = stats_of(d, "mle");
    if (!used) used = &d.methods.back();
    const auto& ign = d.mle_roll_ignored;
    rows.push_back({page::text(fmt::format("{}°", page::fixed(d.direction_deg, 0))),
                    page::text(page::fixed(used->pos_err_median, 2)), page::text(page::fixed(used->pos_err_p90, 2)),
                    page::text(page::fixed(ign.pos_err_median, 2)), page::text(page::fixed(ign.pos_err_p90, 2))});
  }
  return page::table("eval-roll",
                     {"direction", "pos err median m, roll used", "p90", "pos err median m, roll ignored", "p90"}, rows,
                     "Camera roll: mle with the telemetry's roll, and with the roll set to zero");
}

// Paper sec. 7.2: mle under wind with still-air baselines, corrected ones, and GPS.
std::string wind_table(const eval::PaperEvalResult& r) {
  std::vector<std::vector<Cell>> rows;
  for (const auto& d : r.directions) {
    if (d.wind.empty()) continue;
    std::vector<Cell> row{page::text(fmt::format("{}°", page::fixed(d.direction_deg, 0)))};
    for (const auto& w : d.wind) {
      row.push_back(page::text(page::fixed(w.pos_err_median, 2)));
      row.push_back(page::text(page::fixed(w.pos_err_p90, 2)));
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty()) return {};
  return page::table("eval-wind",
                     {"direction", "pos err median m, baselines uncorrected", "p90",
                      "pos err median m, corrected (wind_mps)", "p90", "pos err median m, GPS", "p90"},
                     rows,
                     fmt::format("Wind: {} m/s tail wind along the flight line, gusts {} m/s (1σ): mle with "
                                 "still-air baselines, corrected by the paper's multiplier, and with GPS",
                                 page::fixed(r.options.wind_mps, 1), page::fixed(r.options.gust_sigma_mps, 2)));
}

std::string stationary_table(const eval::PaperEvalResult& r) {
  std::vector<std::vector<Cell>> rows;
  for (const auto& row : r.stationary) {
    for (const auto& c : row.cells) {
      rows.push_back({page::text(page::fixed(row.depth_m, 2)), page::text(c.method, "l"),
                      page::text(c.returned ? page::fixed(c.depth_median_m, 2) : "–"),
                      page::text(c.returned ? page::percent(c.error_median) : "–"),
                      page::text(c.published_depth_m ? page::fixed(*c.published_depth_m, 2) : "–"),
                      page::text(c.published_error ? page::percent(*c.published_error) : "–")});
    }
  }
  return page::table("eval-stationary",
                     {"depth Z m", "method", "measured Z' m (median)", "error (median)", "paper's Z' m", "paper's error"},
                     rows, "Stationary target (Tables 7-8)");
}

}  // namespace

std::string eval_report_html(const eval::PaperEvalResult& r, const std::string& title) {
  const auto& o = r.options;
  std::string body = fmt::format("<header><h1>{}</h1>\n", xml_escape(title));
  body += fmt::format(
      "<p class='summary'>{} trials per case, {} px detection noise, target {} m ahead at frame 21 moving {} m/s, "
      "{} flight profile, seed {}.</p>\n",
      o.trials, page::fixed(o.pixel_sigma, 1), page::fixed(o.depth_m, 1), page::fixed(o.speed_mps, 2),
      o.brief_profile ? "brief (AR.Drone 11.11 m/s)" : "the paper's", o.seed);
  body += "<nav><a href='#moving'>moving target</a><a href='#stationary'>stationary target</a></nav></header>\n";
  body += "<section id='moving'><h2>Moving target</h2>\n";
  body += "<p class='note'>Per direction of motion: the median over the trials that returned a number, whiskers "
          "to the 90th percentile; markers are shifted sideways a little so that they do not hide each other. "
          "CRLB: √trace of the horizontal position bound at the noise-free geometry. Stars: the paper's "
          "published medians of three trials (Tables 2, 4, 5; 30° and 90° are lost in the text). Log "
          "scale.</p>\n";
  body += direction_plot(r, false) + direction_plot(r, true);
  body += moving_table(r);
  body += "<p class='note'>ok: trials with a number; wide: of those, 1σ range uncertainty above the range "
          "(flyloc reports these as unobservable by default).</p>\n";
  body += roll_table(r) + wind_table(r) + "</section>\n";
  body += "<section id='stationary'><h2>Stationary target</h2>\n" + stationary_plot(r) + stationary_table(r) +
          "</section>\n";
  return page::document(title, body);
}

}  // namespace flyloc::report
