// The report of `flyloc eval cases`: relative range error against true range (per pool, filled
// where the 95 % ellipsoid covers the truth), the answers and the coverage per group as bars,
// then the group table, every case, and the cases that could not be read.
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>

#include "flyloc/eval/case_eval.hpp"
#include "flyloc/report/html.hpp"
#include "flyloc/report/plot.hpp"
#include "flyloc/report/svg.hpp"
#include "page.hpp"

namespace flyloc::report {
namespace {

using page::Cell;

constexpr double kFloorPercent = 0.01;  // errors below this are drawn on it (log axis)

std::string pool_of(const eval::CaseRow& r) { return r.labels.pool.value_or("(no pool)"); }

// One series per pool and coverage: filled markers cover the truth at 95 % (3D), hollow ones miss.
std::string range_error_plot(const eval::CaseEvalResult& r) {
  std::vector<std::string> pools;
  for (const auto& row : r.rows) {
    if (row.ok() && std::find(pools.begin(), pools.end(), pool_of(row)) == pools.end()) pools.push_back(pool_of(row));
  }
  std::sort(pools.begin(), pools.end());
  std::vector<Series> series;
  for (std::size_t k = 0; k < pools.size(); ++k) {
    const auto look = series_look(static_cast<int>(k));
    for (const bool covered : {true, false}) {
      Series s{.name = pools[k] + (covered ? ", 95 % covers" : ", 95 % misses"), .marker = look.marker,
               .filled = covered, .line = false, .color = look.color, .marker_radius = 3.5};
      for (const auto& row : r.rows) {
        if (!row.ok() || pool_of(row) != pools[k] || row.covered95_3d != covered) continue;
        s.x.push_back(row.true_range_m);
        s.y.push_back(std::max(kFloorPercent, 100 * row.range_error_rel));
      }
      if (!s.x.empty()) series.push_back(std::move(s));
    }
  }
  PlotOptions o;
  o.title = "Relative range error of the answers vs true range";
  o.x.label = "true range at the reference frame, m";
  o.y.label = "|range - true range| / true range, %";
  o.y.log = true;
  o.width = 1000;
  o.height = 420;
  o.cls = "plot cases-range-error";
  return plot_svg(o, series);
}

struct BarSeries {
  std::string name, color;
  std::vector<double> values;  ///< per row, in [0, 1]; NaN: no bar
};

// Horizontal bars, one row per group: side by side per series, or `stacked` into one bar (the
// shares of a whole); a dashed line at `reference` (none when NaN). Values are shares, 0..100 %.
std::string bar_chart(const std::string& title, const std::string& cls, const std::vector<std::string>& rows,
                      const std::vector<BarSeries>& series, double reference, const std::string& reference_label,
                      bool stacked = false) {
  // The labels' column as wide as the longest (DejaVu Sans at 12 px: under 7 px a character); the
  // plot keeps its width.
  std::size_t longest = 0;
  for (const auto& r : rows) longest = std::max(longest, r.size());
  const double bar_h = stacked ? 14 : 11, gap = 8, top = 40, right = 200;
  const double left = std::max(270.0, 20 + 7.0 * static_cast<double>(longest)), width = left + 730;
  const double row_h = bar_h * static_cast<double>(stacked ? 1 : series.size()) + gap;
  const double height = top + row_h * static_cast<double>(rows.size()) + 34;
  const double pw = width - left - right;
  Svg svg(width, height, cls);
  svg.rect(0, 0, width, height, {.fill = "white"});
  svg.text(12, 20, title, "start", 14, "font-weight='bold'");
  const double bottom = top + row_h * static_cast<double>(rows.size());
  for (int t = 0; t <= 100; t += 20) {
    const double x = left + pw * t / 100.0;
    svg.line(x, top - 4, x, bottom, {.stroke = "#e4e4e4"});
    svg.text(x, bottom + 16, fmt::format("{} %", t), "middle");
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double y0 = top + row_h * static_cast<double>(i);
    svg.text(left - 8, y0 + row_h / 2, rows[i], "end");
    if (stacked) {
      double x = left;
      for (const auto& sr : series) {
        const double v = sr.values[i];
        if (!(v > 0)) continue;
        const double w = pw * std::clamp(v, 0.0, 1.0);
        svg.rect(x, y0, w, bar_h - 1,
                 {.fill = sr.color, .cls = "bar", .extra = fmt::format("data-group='{}'", xml_escape(rows[i]))});
        if (w > 42) svg.text(x + w / 2, y0 + bar_h - 3, page::percent(v), "middle", 10);
        x += w;
      }
      continue;
    }
    for (std::size_t k = 0; k < series.size(); ++k) {
      const double v = series[k].values[i];
      const double y = y0 + bar_h * static_cast<double>(k);
      if (!std::isfinite(v)) {
        svg.text(left + 4, y + bar_h - 2, "no answers", "start", 10);
        continue;
      }
      svg.rect(left, y, pw * std::clamp(v, 0.0, 1.0), bar_h - 1,
               {.fill = series[k].color, .cls = "bar", .extra = fmt::format("data-group='{}'", xml_escape(rows[i]))});
      svg.text(left + pw * std::clamp(v, 0.0, 1.0) + 4, y + bar_h - 2, page::percent(v), "start", 10);
    }
  }
  svg.rect(left, top - 4, pw, bottom - top + 4, {.stroke = "#333", .fill = "none"});
  if (std::isfinite(reference)) {
    const double x = left + pw * reference;
    svg.line(x, top - 8, x, bottom, {.stroke = "#000", .stroke_width = 1.2, .dash = "5 3"});
    svg.text(x, top - 10, reference_label, "middle", 10);
  }
  double ly = top + 6;
  for (const auto& s : series) {
    svg.rect(width - right + 16, ly - 8, 14, 10, {.fill = s.color});
    svg.text(width - right + 36, ly + 1, s.name);
    ly += 18;
  }
  return svg.finish();
}

std::string coverage_chart(const eval::CaseEvalResult& r) {
  std::vector<std::string> rows;
  BarSeries c3{"ellipsoid (3D)", "#0072b2", {}}, ch{"ellipse (horizontal)", "#e69f00", {}};
  for (const auto& g : r.groups) {
    rows.push_back(fmt::format("{} ({} answers)", g.name, g.ok));
    c3.values.push_back(g.coverage_3d);
    ch.values.push_back(g.coverage_h);
  }
  return bar_chart("Share of the answers whose 95 % region covers the truth, per group", "bars cases-coverage", rows,
                   {c3, ch}, 0.95, "95 %");
}

std::string answered_chart(const eval::CaseEvalResult& r) {
  std::vector<std::string> rows;
  BarSeries ok{"ok", "#009e73", {}}, unobs{"unobservable", "#56b4e9", {}}, insuf{"insufficient", "#cc79a7", {}},
      failed{"failed", "#d55e00", {}};
  for (const auto& g : r.groups) {
    rows.push_back(fmt::format("{} ({} cases)", g.name, g.cases));
    const double n = g.cases > 0 ? static_cast<double>(g.cases) : NAN;
    ok.values.push_back(g.ok / n);
    unobs.values.push_back(g.unobservable / n);
    insuf.values.push_back(g.insufficient / n);
    failed.values.push_back(g.failed / n);
  }
  return bar_chart("Status of the cases, per group", "bars cases-status", rows, {ok, unobs, insuf, failed}, NAN, "",
                   true);
}

std::string nees_text(double m, double lo, double hi) {
  if (std::isnan(m)) return "–";
  const std::string mean = std::isinf(m) ? "inf" : std::abs(m) >= 1e4 ? fmt::format("{:.2g}", m) : page::fixed(m, 2);
  return fmt::format("{} [{}, {}]", mean, page::fixed(lo, 2), page::fixed(hi, 2));
}

std::string group_table(const eval::CaseEvalResult& r) {
  std::vector<std::vector<Cell>> rows;
  for (const auto& g : r.groups) {
    rows.push_back({page::text(g.name), page::text(std::to_string(g.cases)),
                    page::text(fmt::format("{} ({})", g.ok, page::percent(g.answered))),
                    page::text(std::to_string(g.unobservable)), page::text(std::to_string(g.insufficient)),
                    page::text(std::to_string(g.failed)), page::text(page::percent(g.range_error_rel_median)),
                    page::text(page::percent(g.range_error_rel_p90)), page::text(page::fixed(g.position_error_median_m, 2)),
                    page::text(page::percent(g.coverage_3d)), page::text(page::percent(g.coverage_h)),
                    page::text(nees_text(g.nees_3d_mean, g.nees_3d_low, g.nees_3d_high)),
                    page::text(nees_text(g.nees_h_mean, g.nees_h_low, g.nees_h_high))});
  }
  return page::table("cases-groups",
                     {"group", "cases", "ok", "unobservable", "insufficient", "failed", "range err median",
                      "range err p90", "pos err median m", "95 % covers 3D", "95 % covers horiz.",
                      "mean NEES 3D [95 % interval]", "mean NEES horiz. [95 % interval]"},
                     rows, "By group: the errors and coverage are those of the answers (ok)");
}

std::string yes_no(const std::optional<bool>& b) { return b ? (*b ? "yes" : "no") : "–"; }

std::string case_table(const eval::CaseEvalResult& r) {
  std::vector<std::vector<Cell>> rows;
  for (const auto& c : r.rows) {
    const auto nees = [](double v) { return std::isinf(v) ? std::string("inf") : page::fixed(v, 2); };
    rows.push_back({page::text(c.case_name), page::text(std::to_string(c.target_id)),
                    page::text(c.labels.pool.value_or("–"), "l"), page::text(yes_no(c.labels.is_static)),
                    page::text(c.labels.window_frames ? std::to_string(*c.labels.window_frames) : "–"),
                    page::text(std::string(to_string(c.status)), c.ok() ? "l status-ok" : "l status-bad"),
                    page::text(c.model, "l"), page::text(std::to_string(c.frame)), page::text(page::fixed(c.true_range_m, 2)),
                    page::text(page::fixed(c.range_m, 2)), page::text(page::percent(c.range_error_rel)),
                    page::text(page::fixed(c.position_error_m, 2)), page::text(nees(c.nees_3d)), page::text(nees(c.nees_h)),
                    page::text(c.ok() ? (c.covered95_3d ? "yes" : "no") : "–"), page::text(c.message, "l")});
  }
  return page::table("cases-rows",
                     {"case", "id", "pool", "static", "frames", "status", "model", "ref. frame", "true range m",
                      "range m", "range err", "pos err m", "NEES 3D", "NEES horiz.", "95 % covers 3D", "message"},
                     rows, "Every case (one row per target)");
}

std::string error_table(const eval::CaseEvalResult& r) {
  std::vector<std::vector<Cell>> rows;
  for (const auto& e : r.input_errors) {
    rows.push_back({page::text(e.case_name), page::text(e.source, "l"), page::text(e.field, "l"),
                    page::text(e.message, "l")});
  }
  return page::table("cases-errors", {"case", "file", "key", "message"}, rows,
                     "Cases that could not be evaluated (bad input)");
}

}  // namespace

std::string case_eval_report_html(const eval::CaseEvalResult& r, const std::string& title) {
  const LocalizeOptions& l = r.options.localize;
  std::string body = fmt::format("<header><h1>{}</h1>\n", xml_escape(title));
  body += fmt::format("<p class='summary'>{} cases in {} ({} targets), method {}, pixel noise {} px{}; {} input "
                      "error{}.</p>\n",
                      r.case_names.size(), xml_escape(r.dir), r.rows.size(), to_string(l.method),
                      page::fixed(l.pixel_sigma, 2),
                      l.agl_m ? fmt::format(", camera {} m above the ground", page::fixed(*l.agl_m, 2)) : "",
                      r.input_errors.size(), r.input_errors.size() == 1 ? "" : "s");
  if (r.options.synthetic_control) {
    body += fmt::format("<p class='summary'>Synthetic control (seed {}): each case's camera and telemetry poses with "
                        "telemetry and boxes drawn from the estimator's model, scored against the model trajectory, "
                        "not the truth.</p>\n",
                        r.options.synthetic_control->seed);
  }
  body += "<nav><a href='#groups'>groups</a><a href='#cases'>cases</a>";
  if (!r.input_errors.empty()) body += "<a href='#errors'>input errors</a>";
  body += "</nav></header>\n";
  body += "<section id='groups'><h2>Groups</h2>\n";
  body += "<p class='note'>Range error: |range − true range| / true range at the estimate's reference frame, the "
          "true range from the telemetry's camera position (errors below 0.01 % are drawn at 0.01 %). 95 % covers: "
          "the truth lies inside the estimate's 95 % ellipsoid (χ²₃ ≤ 7.81) or horizontal ellipse (χ²₂ ≤ 5.99). "
          "A consistent estimator covers 95 %; its mean NEES lies in the interval given with 95 % probability.</p>\n";
  body += range_error_plot(r) + answered_chart(r) + coverage_chart(r) + group_table(r) + "</section>\n";
  body += "<section id='cases'><h2>Cases</h2>\n" + case_table(r) + "</section>\n";
  if (!r.input_errors.empty()) {
    body += "<section id='errors'><h2>Input errors</h2>\n" + error_table(r) + "</section>\n";
  }
  return page::document(title, body);
}

}  // namespace flyloc::report
