// The localization report: header, top-down map, a section per target (state, status, errors
// against the truth, residuals per frame), the frame timeline and the thumbnail strip.
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <numbers>
#include <set>

#include "flyloc/core/error.hpp"
#include "flyloc/estimation/crlb.hpp"
#include "flyloc/estimation/metrics.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/frames.hpp"
#include "flyloc/io/truth.hpp"
#include "flyloc/report/html.hpp"
#include "flyloc/report/plot.hpp"
#include "flyloc/report/svg.hpp"
#include "flyloc/report/topdown.hpp"
#include "page.hpp"

namespace flyloc::report {
namespace {

using page::Cell;

std::string target_color(std::size_t k) { return series_look(static_cast<int>(k) + 1).color; }

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

// "1–40" for a run, "1, 2, 39, 40" otherwise (runs of 3+ compressed).
std::string frame_list(std::vector<int> f) {
  std::sort(f.begin(), f.end());
  std::string s;
  for (std::size_t i = 0; i < f.size();) {
    std::size_t j = i;
    while (j + 1 < f.size() && f[j + 1] == f[j] + 1) ++j;
    if (!s.empty()) s += ", ";
    s += j >= i + 2 ? fmt::format("{}–{}", f[i], f[j]) : fmt::format("{}", f[i]);
    if (j == i + 1) s += fmt::format(", {}", f[j]);
    i = j + 1;
  }
  return s.empty() ? "none" : s;
}

std::string status_cell(Status st) {
  return fmt::format("<span class='{}'>{}</span>", st == Status::kOk ? "status-ok" : "status-bad", to_string(st));
}

// What the report knows about one target: its observations and the truth that describes it.
struct TargetView {
  const TargetResult* target = nullptr;
  std::vector<Observation> obs;
  int truth_id = -1;
  const TruthRow* truth_ref = nullptr;  // truth at the reference frame
  std::span<const TruthRow> truth_all;
};

// Errors of one estimate against the truth (NaN when unknown).
struct Errors {
  double depth = NAN, position = NAN, velocity = NAN, crlb = NAN;
};
Errors errors_of(const Estimate& e, const TargetView& v, const Vec3& c1) {
  Errors r;
  if (!e.ok()) return r;
  // Each estimate against the truth at its own reference frame (methods may differ in it).
  const TruthRow* t = truth_at(v.truth_all, v.truth_id, e.state.frame);
  if (!t) return r;
  r.depth = paper_depth_error(e.state.position, t->p_world, c1);
  r.position = horizontal_error(e.state.position, t->p_world);
  r.velocity = (e.state.velocity - t->v_world).head<2>().norm();
  std::vector<Observation> used;
  for (const auto& o : v.obs) {
    if (contains(e.frames_used, o.frame)) used.push_back(o);
  }
  TargetState ts;
  ts.frame = t->frame;
  ts.time_s = t->time_s;
  ts.position = t->p_world;
  ts.velocity = t->v_world;
  if (used.size() >= 2) {
    if (const auto b = crlb(ts, used)) r.crlb = std::sqrt((*b)(0, 0) + (*b)(1, 1));
  }
  return r;
}

// 1-sigma of the range: the position covariance along the line of sight.
double range_sigma(const Estimate& e, const Telemetry& tel) {
  const CameraSample* c = tel.find(e.state.frame);
  if (!e.ok() || !c) return NAN;
  return flyloc::range_sigma(e.state, c->T_world_cam.t);
}

std::string key_values(const TargetView& v, const Errors& err, const LocalizationReportInput& in) {
  const auto& t = *v.target;
  const auto& e = t.estimate;
  std::vector<std::vector<Cell>> rows;
  const auto kv = [&](std::string k, std::string html) { rows.push_back({page::text(k), page::raw(std::move(html))}); };
  kv("status", status_cell(e.status));
  kv("message", xml_escape(e.message));
  kv("method", xml_escape(e.method));
  kv("reference frame", fmt::format("{} (t = {} s)", e.state.frame, page::fixed(e.state.time_s, 2)));
  kv("frames used", fmt::format("{} of {} detected: {}", e.frames_used.size(), v.obs.size(), frame_list(e.frames_used)));
  kv("detections", fmt::format("{}", t.detections));
  if (e.ok()) {
    const auto& st = e.state;
    const auto sd = [&](int i) { return std::sqrt(std::max(0.0, st.covariance(i, i))); };
    kv("position x, y, z", fmt::format("{}, {}, {} m (1σ {}, {}, {})", page::fixed(st.position.x(), 2),
                                       page::fixed(st.position.y(), 2), page::fixed(st.position.z(), 2),
                                       page::fixed(sd(0), 2), page::fixed(sd(1), 2), page::fixed(sd(2), 2)));
    const double speed = st.velocity.head<2>().norm();
    double heading = std::atan2(st.velocity.x(), st.velocity.y()) * 180 / std::numbers::pi;
    if (heading < 0) heading += 360;
    kv("velocity vx, vy, vz", fmt::format("{}, {}, {} m/s (1σ {}, {}, {})", page::fixed(st.velocity.x(), 2),
                                          page::fixed(st.velocity.y(), 2), page::fixed(st.velocity.z(), 2),
                                          page::fixed(sd(3), 2), page::fixed(sd(4), 2), page::fixed(sd(5), 2)));
    kv("speed, heading", fmt::format("{} m/s, {}° (clockwise from north)", page::fixed(speed, 2), page::fixed(heading, 0)));
    kv("range", fmt::format("{} m ± {} m (1σ)", page::fixed(e.range_m, 2), page::fixed(range_sigma(e, in.telemetry), 2)));
    if (t.geodetic) {
      kv("lat, lon, alt", fmt::format("{}°, {}°, {} m", page::fixed(t.geodetic->lat_deg, 7),
                                      page::fixed(t.geodetic->lon_deg, 7), page::fixed(t.geodetic->alt_m, 2)));
    }
  }
  if (e.iterations > 0) kv("iterations, cost", fmt::format("{}, {}", e.iterations, page::fixed(e.cost, 2)));
  if (v.truth_ref) {
    const auto& tr = *v.truth_ref;
    kv("truth (id " + std::to_string(v.truth_id) + ")",
       fmt::format("{}, {}, {} m; {}, {} m/s", page::fixed(tr.p_world.x(), 2), page::fixed(tr.p_world.y(), 2),
                   page::fixed(tr.p_world.z(), 2), page::fixed(tr.v_world.x(), 2), page::fixed(tr.v_world.y(), 2)));
    kv("depth error (the paper's metric)", page::percent(err.depth));
    kv("position error (horizontal)", page::fixed(err.position, 2) + " m");
    kv("velocity error (horizontal)", page::fixed(err.velocity, 2) + " m/s");
    kv("CRLB of the frames used", page::fixed(err.crlb, 2) + " m (√trace, horizontal)");
  }
  return page::table("kv target-table", {}, rows);
}

// Reprojection residuals (predicted minus measured box centre, px) per frame.
std::string residual_plot(const TargetView& v, const LocalizationReportInput& in) {
  const auto& e = v.target->estimate;
  if (!e.ok() || !in.camera || v.obs.empty()) return {};
  Series u_used{.name = "u, used", .line = false}, v_used{.name = "v, used", .line = false};
  Series u_other{.name = "u, not used", .filled = false, .line = false},
      v_other{.name = "v, not used", .filled = false, .line = false};
  const auto a = series_look(0), b = series_look(1);
  u_used.color = u_other.color = a.color;
  u_used.marker = u_other.marker = Marker::kCircle;
  v_used.color = v_other.color = b.color;
  v_used.marker = v_other.marker = Marker::kSquare;
  u_used.marker_radius = v_used.marker_radius = u_other.marker_radius = v_other.marker_radius = 3;
  for (const auto& o : v.obs) {
    const auto px = in.camera->project(o.T_world_cam.inverse() * e.state.position_at(o.time_s));
    if (!px) continue;
    const Vec2 r = *px - o.pixel;
    const bool used = contains(e.frames_used, o.frame);
    auto& su = used ? u_used : u_other;
    auto& sv = used ? v_used : v_other;
    su.x.push_back(o.frame);
    su.y.push_back(r.x());
    sv.x.push_back(o.frame);
    sv.y.push_back(r.y());
  }
  const double f0 = v.obs.front().frame, f1 = v.obs.back().frame;
  const double band = 2 * in.pixel_sigma_px();
  Series hi{.name = fmt::format("±2σ = ±{} px", page::fixed(band, 1)), .x = {f0, f1}, .y = {band, band},
            .marker = Marker::kNone, .dash = "3 3", .color = "#777"};
  Series lo{.x = {f0, f1}, .y = {-band, -band}, .marker = Marker::kNone, .dash = "3 3", .color = "#777"};
  std::vector<Series> s;
  for (auto* p : {&u_used, &v_used, &u_other, &v_other}) {
    if (!p->x.empty()) s.push_back(*p);
  }
  s.push_back(hi);
  s.push_back(lo);
  PlotOptions o;
  o.title = "Residuals per frame: predicted minus detected box centre";
  o.x.label = "frame";
  o.y.label = "residual, px";
  o.width = 600;
  o.height = 280;
  o.cls = "plot residuals";
  return plot_svg(o, s);
}

std::string methods_table(const TargetView& v, std::span<const TargetResult> alternatives, const Vec3& c1,
                          const Telemetry& tel) {
  std::vector<const TargetResult*> all{v.target};
  for (const auto& a : alternatives) {
    if (a.id == v.target->id) all.push_back(&a);
  }
  if (all.size() < 2) return {};
  std::vector<std::vector<Cell>> rows;
  for (const auto* t : all) {
    const auto& e = t->estimate;
    const Errors err = errors_of(e, v, c1);
    rows.push_back({page::text(e.method), page::raw(status_cell(e.status)),
                    page::text(std::to_string(e.frames_used.size())),
                    page::text(e.ok() ? fmt::format("{}, {}", page::fixed(e.state.position.x(), 2),
                                                    page::fixed(e.state.position.y(), 2))
                                      : "–"),
                    page::text(e.ok() ? fmt::format("{} ± {}", page::fixed(e.range_m, 2),
                                                    page::fixed(range_sigma(e, tel), 2))
                                      : "–"),
                    page::text(page::percent(err.depth)), page::text(page::fixed(err.position, 2)),
                    page::text(page::fixed(err.crlb, 2)), page::text(e.message, "l")});
  }
  return page::table("methods", {"method", "status", "frames", "x, y m", "range m ± 1σ", "depth err", "pos err m",
                                 "CRLB m", "message"},
                     rows, "The methods side by side (errors against the truth at each one's reference frame)");
}

// One row per target over the frames: used (filled), detected but not used (hollow), missed
// between the first and last detection (cross).
std::string timeline_svg(const std::vector<TargetView>& views, const Telemetry& tel) {
  const auto& s = tel.samples;
  if (s.empty() || views.empty()) return {};
  const double left = 96, cw = std::clamp(1000.0 / static_cast<double>(s.size()), 5.0, 18.0);
  const double W = left + cw * static_cast<double>(s.size()) + 20, rh = 22;
  const double H = 30 + rh * static_cast<double>(views.size()) + 22;
  Svg svg(W, H, "timeline");
  svg.rect(0, 0, W, H, {.fill = "white"});
  const int every = s.size() > 60 ? 10 : 5;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double x = left + cw * (static_cast<double>(i) + 0.5);
    if (s[i].frame % every == 0 || i == 0) svg.text(x, 16, std::to_string(s[i].frame), "middle", 10, "fill='#555'");
  }
  for (std::size_t k = 0; k < views.size(); ++k) {
    const auto& v = views[k];
    const auto& e = v.target->estimate;
    const double y = 30 + rh * (static_cast<double>(k) + 0.5);
    const std::string col = target_color(k);
    svg.text(8, y + 4, fmt::format("target {}", v.target->id), "start", 12);
    std::set<int> seen;
    for (const auto& o : v.obs) seen.insert(o.frame);
    const int first = seen.empty() ? 0 : *seen.begin(), last = seen.empty() ? -1 : *seen.rbegin();
    for (std::size_t i = 0; i < s.size(); ++i) {
      const int f = s[i].frame;
      const double x = left + cw * (static_cast<double>(i) + 0.5), r = std::min(cw * 0.36, 5.0);
      if (contains(e.frames_used, f) && seen.count(f)) {
        svg.rect(x - r, y - r, 2 * r, 2 * r, {.stroke = col, .fill = col});
      } else if (seen.count(f)) {
        svg.rect(x - r, y - r, 2 * r, 2 * r, {.stroke = col, .fill = "white", .stroke_width = 1.2});
      } else if (f > first && f < last) {
        svg.marker(Marker::kCross, x, y, r * 0.8, {.stroke = "#777", .stroke_width = 1.3});
      }
    }
  }
  // Hover targets: one transparent column per frame.
  for (std::size_t i = 0; i < s.size(); ++i) {
    svg.raw(fmt::format("<rect x='{}' y='22' width='{}' height='{}' fill='transparent' class='cell' "
                        "data-frame='{}'><title>frame {}</title></rect>\n",
                        num(left + cw * static_cast<double>(i)), num(cw), num(rh * static_cast<double>(views.size()) + 8),
                        s[i].frame, s[i].frame));
  }
  const double ly = H - 8;
  svg.rect(left, ly - 9, 9, 9, {.stroke = "#333", .fill = "#333"});
  svg.text(left + 14, ly, "used by the estimate");
  svg.rect(left + 160, ly - 9, 9, 9, {.stroke = "#333", .fill = "white"});
  svg.text(left + 174, ly, "detected, not used");
  svg.marker(Marker::kCross, left + 324, ly - 4.5, 4, {.stroke = "#777", .stroke_width = 1.3});
  svg.text(left + 334, ly, "missed (dropout)");
  return svg.finish();
}

std::string box_svg(const Box& b, double scale, const Style& s) {
  const double x = (b.left + 0.5) * scale, y = (b.top + 0.5) * scale;
  return fmt::format("<rect x='{}' y='{}' width='{}' height='{}'{}/>", num(x), num(y), num(b.width * scale),
                     num(b.height * scale), attributes(s));
}

std::string label_svg(double x, double y, const std::string& text, const std::string& color) {
  return fmt::format("<text x='{}' y='{}' font-size='12' font-weight='bold' fill='{}' stroke='white' "
                     "stroke-width='3' paint-order='stroke'>{}</text>",
                     num(x), num(y), color, xml_escape(text));
}

std::string frame_strip(const LocalizationReportInput& in, const std::vector<TargetView>& views) {
  std::map<int, std::size_t> target_index;
  for (std::size_t k = 0; k < views.size(); ++k) target_index[views[k].target->id] = k;
  std::string s = "<div class='strip'>\n";
  for (const auto& t : in.thumbnails) {
    bool used = false, missed = false;
    std::string badges;
    for (const auto& v : views) {
      const bool seen = std::any_of(v.obs.begin(), v.obs.end(), [&](const Observation& o) { return o.frame == t.frame; });
      if (contains(v.target->estimate.frames_used, t.frame) && seen) used = true;
      const bool inside = !v.obs.empty() && t.frame > v.obs.front().frame && t.frame < v.obs.back().frame;
      if (!seen && inside) {
        missed = true;
        badges += fmt::format("<span class='badge missed'>target {} missed</span>", v.target->id);
      }
    }
    std::string boxes;
    for (const auto& d : in.true_boxes) {
      if (d.frame == t.frame) {
        boxes += box_svg(d.box, t.scale, {.stroke = "#009e73", .fill = "none", .stroke_width = 1, .dash = "2 2",
                                          .cls = "true-box"});
      }
    }
    int rejected = 0;
    for (const auto& d : in.raw_detections) {
      if (d.frame != t.frame) continue;
      const bool tracked = std::any_of(in.detections.begin(), in.detections.end(), [&](const Detection& k) {
        return k.frame == d.frame && iou(k.box, d.box) >= 0.7;
      });
      if (tracked) continue;
      ++rejected;
      boxes += box_svg(d.box, t.scale, {.stroke = "#cc79a7", .fill = "none", .stroke_width = 1.2, .dash = "4 2",
                                        .cls = "rejected"});
    }
    if (rejected) badges += fmt::format("<span class='badge rejected'>{} rejected</span>", rejected);
    for (const auto& d : in.detections) {
      if (d.frame != t.frame) continue;
      const auto it = target_index.find(d.id);
      const bool target = it != target_index.end();
      const std::string col = target ? target_color(it->second) : "#f0f0f0";
      boxes += box_svg(d.box, t.scale, {.stroke = col, .fill = "none", .stroke_width = target ? 2.0 : 1.0,
                                        .cls = target ? "detection target" : "detection other-track"});
      boxes += label_svg((d.box.left + 0.5) * t.scale, std::max(11.0, (d.box.top + 0.5) * t.scale - 3),
                         d.id > 0 ? std::to_string(d.id) : "?", target ? col : "#555");
    }
    if (used) badges = "<span class='badge'>used</span>" + badges;
    s += fmt::format(
        "<figure class='frame{}{}' data-frame='{}'><svg class='thumb' xmlns='http://www.w3.org/2000/svg' "
        "viewBox='0 0 {} {}' width='{}' height='{}'><image width='{}' height='{}' "
        "href='data:image/jpeg;base64,{}'/>{}</svg><figcaption>frame {} · {} s{}</figcaption></figure>\n",
        used ? " used" : "", missed ? " missed" : "", t.frame, t.width, t.height, t.width, t.height, t.width, t.height,
        base64(t.jpeg), boxes, t.frame, page::fixed(t.time_s, 2), badges);
  }
  return s + "</div>\n";
}


// One line of what the result assumed (its assumptions), so a reader knows what the ellipses mean.
std::string assumptions_html(const RunAssumptions& a, std::optional<double> override_sigma) {
  std::string s = fmt::format("method {}, pixel noise {} px", a.method, page::fixed(a.pixel_sigma_px, 2));
  if (override_sigma && *override_sigma != a.pixel_sigma_px) {
    s += fmt::format(" (residuals drawn at {} px)", page::fixed(*override_sigma, 2));
  }
  if (a.loss != "none") s += fmt::format(", loss {} at {} σ", a.loss, page::fixed(a.loss_scale, 1));
  if (a.ground == "constant" && a.agl_m) s += fmt::format(", ground {} m below the camera", page::fixed(*a.agl_m, 2));
  if (a.ground == "telemetry") s += ", ground from the telemetry's agl_m";
  if (a.size_prior_m) {
    s += fmt::format(", size prior {} ± {} m", page::fixed(a.size_prior_m->x(), 2), page::fixed(a.size_prior_m->y(), 2));
  }
  s += a.pose_sync == "time" ? fmt::format(", poses interpolated at frame times (offset {} s)", page::fixed(a.time_offset_s, 3))
                             : ", poses matched by frame";
  if (a.wind_mps) s += fmt::format(", baselines corrected for {} m/s wind", page::fixed(*a.wind_mps, 2));
  if (!a.detector.empty()) s += fmt::format(", detector {}", a.detector);
  return fmt::format("<p class='inputs'>assumed: {}</p>\n", xml_escape(s));
}
}  // namespace

std::string LocalizationReportInput::validate() const {
  if (pixel_sigma && !(*pixel_sigma > 0 && std::isfinite(*pixel_sigma))) return "pixel_sigma must be a positive number";
  return {};
}

double LocalizationReportInput::pixel_sigma_px() const {
  if (pixel_sigma) return *pixel_sigma;
  return result.assumptions ? result.assumptions->pixel_sigma_px : kDefaultPixelSigmaPx;
}

std::string ReportSources::validate() const {
  if (!(fps > 0) || !std::isfinite(fps)) return "fps must be a positive number";
  if (auto bad = thumbnails.validate(); !bad.empty()) return "thumbnails." + bad;
  return {};
}

std::string localization_report_html(const LocalizationReportInput& in) {
  if (const auto bad = in.validate(); !bad.empty()) throw InputError(bad);
  // Observations per target: rays on the map, residuals, CRLB, the timeline.
  std::vector<TargetView> views;
  for (const auto& t : in.result.targets) {
    TargetView v;
    v.target = &t;
    if (in.camera) {
      v.obs = observations_for({*in.camera, in.telemetry, in.detections, "detections"}, t.id, in.pixel_sigma_px());
    }
    v.truth_id = truth_id_for(t.id, in.truth);
    v.truth_all = in.truth;
    v.truth_ref = truth_at(in.truth, v.truth_id, t.estimate.state.frame);
    views.push_back(std::move(v));
  }
  const Vec3 c1 = in.telemetry.samples.empty() ? Vec3::Zero() : in.telemetry.samples.front().T_world_cam.t;

  std::string body = fmt::format("<header><h1>{}</h1>\n", xml_escape(in.title));
  if (!in.subtitle.empty()) body += fmt::format("<p>{}</p>\n", xml_escape(in.subtitle));
  int ok = 0;
  for (const auto& t : in.result.targets) ok += t.estimate.ok() ? 1 : 0;
  body += fmt::format("<p class='summary'>{} target(s), {} with a position; {} frames of telemetry; {} detections{}.</p>\n",
                      in.result.targets.size(), ok, in.telemetry.samples.size(), in.detections.size(),
                      in.truth.empty() ? "" : "; truth known");
  if (!in.inputs.empty()) {
    body += "<p class='inputs'>";
    for (std::size_t i = 0; i < in.inputs.size(); ++i) {
      body += fmt::format("{}{}: <code>{}</code>", i ? " · " : "", xml_escape(in.inputs[i].first),
                          xml_escape(in.inputs[i].second));
    }
    body += "</p>\n";
  }
  if (const auto& a = in.result.assumptions) body += assumptions_html(*a, in.pixel_sigma);
  body += "<nav><a href='#map'>map</a><a href='#targets'>targets</a><a href='#frames'>frames</a></nav></header>\n";

  std::vector<std::vector<Observation>> obs;
  for (const auto& v : views) obs.push_back(v.obs);
  TopDownInput td{in.telemetry, in.result, obs, in.truth, "Top-down map (ENU, metres)"};
  td.alternatives = in.alternatives;
  td.hidden_rays = true;
  body += "<section id='map'><h2>Map</h2>\n" + topdown_svg(td) +
          "<p class='note'>Hover a frame below (or a camera mark) to see its camera and ray highlighted. Rays: "
          "the bearing of the target from the camera at each frame the estimate used, drawn to a little "
          "beyond the estimated position at that frame's time.</p></section>\n";

  body += "<section id='targets'><h2>Targets</h2>\n";
  if (views.empty()) body += "<p>No targets in the result.</p>\n";
  for (const auto& v : views) {
    const Errors err = errors_of(v.target->estimate, v, c1);
    body += fmt::format("<h3 id='target-{0}'>Target {0}: {1} ({2})</h3>\n<div class='target'>\n<div>{3}</div>\n",
                        v.target->id, status_cell(v.target->estimate.status), xml_escape(v.target->estimate.method),
                        key_values(v, err, in));
    body += "<div>" + residual_plot(v, in) + "</div>\n</div>\n";
    body += methods_table(v, in.alternatives, c1, in.telemetry);
  }
  if (!in.truth.empty()) {
    body += "<p class='note'>Depth error: the paper's metric, the relative error of the horizontal distance "
            "from the camera at the first frame. Position error: horizontal, at the reference frame. CRLB: "
            "√trace of the horizontal position bound for the frames used, at the truth.</p>\n";
  }
  body += "</section>\n";

  body += "<section id='frames'><h2>Frames</h2>\n" + timeline_svg(views, in.telemetry);
  if (!in.thumbnails.empty()) {
    body += "<p class='note'>Boxes: localized targets solid in their colour with the track id; other tracks "
            "thin light grey; detections in no track dashed pink (rejected); the renderer's true boxes dotted "
            "green. Frames the estimate used have an orange border, frames where a target was missed a dashed "
            "grey one.</p>\n";
    body += frame_strip(in, views);
  } else {
    body += "<p class='note'>No frames were given (images or a video), so no thumbnails.</p>\n";
  }
  body += "</section>\n";
  return page::document(in.title, body);
}

std::string localization_report_html(const LocalizationReportInput& input, const ReportSources& src,
                                     const std::function<void(int, int)>& progress) {
  if (const auto bad = input.validate(); !bad.empty()) throw InputError(bad);
  if (const auto bad = src.validate(); !bad.empty()) throw InputError(bad);
  LocalizationReportInput in = input;
  std::vector<TruthRow> truth;
  if (!src.truth.empty()) {
    truth = io::read_truth(src.truth);
    in.truth = truth;
  }
  std::vector<Thumbnail> thumbs;
  if (!src.video.empty() || !src.images.empty()) {
    std::vector<int> keep;
    for (const auto& t : in.result.targets) keep.insert(keep.end(), t.estimate.frames_used.begin(), t.estimate.frames_used.end());
    auto source = src.video.empty() ? io::open_images(src.images, src.fps) : io::open_video(src.video);
    thumbs = thumbnails_from(*source, src.thumbnails, keep, progress);
    in.thumbnails = thumbs;
  }
  return localization_report_html(in);
}

void write_localization_report(const std::string& path, const LocalizationReportInput& input,
                               const ReportSources& src, const std::function<void(int, int)>& progress) {
  io::write_file_atomic(path, localization_report_html(input, src, progress));
}

}  // namespace flyloc::report
