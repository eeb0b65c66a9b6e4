// flyloc demo: the paper's scenario rendered to pixels, detected (HOG), tracked and localized by
// the paper's method and by mle, truth beside the estimates; then the same target seen from a
// constant-speed flight, which no method can localize.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <memory>

#include "common.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/eval/demo.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/camera_file.hpp"
#include "flyloc/io/detections.hpp"
#include "flyloc/io/frames.hpp"
#include "flyloc/io/result_json.hpp"
#include "flyloc/io/telemetry.hpp"
#include "flyloc/io/truth.hpp"
#include "flyloc/render/annotate.hpp"
#include "flyloc/report/html.hpp"
#include "flyloc/report/topdown.hpp"

namespace flyloc::cli {
namespace {

struct DemoArgs {
  std::string out = "flyloc-demo";
  std::uint64_t seed = 1;
  double pixel_sigma = 3.0;
  bool measurement_level = false;
  std::string report;  ///< HTML report file, or empty
};

std::string header() {
  return fmt::format("{:<8} {:<12} {:>5} {:>17} {:>17} {:>9} {:>9} {:>8}  {}\n", "method", "status", "frame",
                     "estimate x, y m", "truth x, y m", "depth err", "pos err", "CRLB", "message");
}

std::string row_text(const eval::DemoRow& r) {
  if (!r.versus) {
    return fmt::format("{:<8} {:<12} {:>5} {:>17} {:>17} {:>9} {:>9} {:>8}  {}\n", r.method, to_string(r.status),
                       r.frame, "-", "-", "-", "-", "-", r.message);
  }
  const auto& v = *r.versus;
  return fmt::format("{:<8} {:<12} {:>5} {:>8.2f} {:>8.2f} {:>8.2f} {:>8.2f} {:>8.1f}% {:>7.2f} m {:>6.2f} m  {}\n",
                     r.method, to_string(r.status), r.frame, v.estimate.x(), v.estimate.y(), v.truth.x(), v.truth.y(),
                     100 * v.depth_error, v.horizontal_error_m, v.crlb_horizontal_m.value_or(NAN), r.message);
}

std::string measurement_table(const sim::SimulationOutput& sim, const std::vector<Method>& methods,
                              double sigma_px, io::OutputTransaction* files = nullptr,
                              const std::string& report_path = {}) {
  const eval::MeasurementDemo d = eval::measurement_demo(sim, methods, sigma_px);
  std::string s = header();
  for (const auto& r : d.rows) s += row_text(r);
  if (!report_path.empty()) {  // mle (the last method), the others beside it
    std::vector<TargetResult> others;
    for (std::size_t i = 0; i + 1 < d.results.size(); ++i) others.push_back(d.results[i].targets.at(0));
    report::LocalizationReportInput ri{.result = d.results.back(), .telemetry = sim.telemetry};
    ri.camera = &sim.camera;
    ri.detections = sim.detections;
    ri.truth = sim.truth;
    ri.alternatives = others;
    ri.pixel_sigma = sigma_px;
    ri.title = "flyloc demo: the paper's scenario, measurement level";
    ri.subtitle = fmt::format("Simulated detections with {} px noise; mle, with the other methods beside it.", sigma_px);
    files->add(report_path, report::localization_report_html(ri));
  }
  return s;
}

// The rendered demo; its files go to `files` (committed by the caller), what they are to `wrote`.
void run_rendered(const DemoArgs& a, const sim::Scenario& base, io::OutputTransaction& files, std::string& wrote) {
  namespace fs = std::filesystem;
  eval::RenderedDemo d;
  {
    std::optional<Progress> progress;
    std::string stage;
    d = eval::rendered_demo(base, a.pixel_sigma, [&](const std::string& now, int done, int total) {
      if (now != stage) progress.emplace(now), stage = now;
      progress->update(done, total);
    });
  }
  const RunRecord& r = d.record;
  std::printf("  rendered %zu frames 1280x720; HOG (upscaled for 60-px people): %zu detections, recall %.0f %%, "
              "precision %.0f %% at IoU 0.5; %zu confirmed tracks, the longest localized\n\n",
              d.frames.size(), r.raw.size(), 100 * d.score.recall, 100 * d.score.precision,
              static_cast<std::size_t>(r.tracks.empty() ? 0 : r.tracks.back().id));
  std::fputs(header().c_str(), stdout);
  if (r.result.targets.empty()) {
    std::printf("no target was tracked\n");
    return;
  }
  for (const auto& row : d.rows) std::fputs(row_text(row).c_str(), stdout);

  const auto p = [&](const std::string& n) { return (fs::path(a.out) / n).string(); };
  if (!a.out.empty()) {
    files.create_directories(p("frames"));
    files.create_directories(p("annotated"));
  }
  // The rendered demo always writes its report: into --out unless --report says where.
  const std::string report_path =
      !a.report.empty() ? a.report : a.out.empty() ? std::string() : (fs::path(a.out) / "report.html").string();
  if (!report_path.empty()) {
    std::vector<report::Thumbnail> thumbs;
    for (const auto& f : d.frames) thumbs.push_back(report::make_thumbnail(f.frame, f.time_s, f.image));
    report::LocalizationReportInput ri{.result = r.result, .telemetry = r.telemetry};
    ri.camera = &d.sim.camera;
    ri.detections = r.tracks;
    ri.raw_detections = r.raw;
    ri.true_boxes = d.true_boxes;
    ri.truth = d.sim.truth;
    ri.alternatives = d.paper.targets;
    ri.thumbnails = thumbs;
    ri.title = "flyloc demo: the paper's scenario";
    ri.subtitle = fmt::format("{} frames {}x{} rendered, HOG + tracking, mle (the paper's method beside it); seed {}.",
                              d.frames.size(), d.sim.camera.width(), d.sim.camera.height(), a.seed);
    files.add(report_path, report::localization_report_html(ri));
    wrote += fmt::format("\nwrote the report {}\n", report_path);
  }

  if (a.out.empty()) return;
  for (const auto& f : d.frames) {
    const std::string name = fmt::format("frame_{:06d}.jpg", f.frame);
    files.add_written(p("frames/" + name), [&](const std::string& temp) { io::write_image(temp, f.image); });
    std::vector<Detection> truth_f, track_f;
    for (const auto& b : d.true_boxes) if (b.frame == f.frame) truth_f.push_back(b);
    for (const auto& b : r.tracks) if (b.frame == f.frame) track_f.push_back(b);
    ImageBGR img = render::draw_boxes(f.image, truth_f, {0, 200, 0, 1, true, false});
    img = render::draw_boxes(img, track_f, {0, 0, 255, 2, false, true});
    files.add_written(p("annotated/" + name), [&](const std::string& temp) { io::write_image(temp, img); });
  }
  files.add(p("camera.yaml"), io::camera_to_yaml(d.sim.camera));
  files.add(p("telemetry.csv"), io::telemetry_to_csv(d.sim.telemetry));
  files.add(p("truth.csv"), io::truth_to_csv(d.sim.truth));
  files.add(p("true_boxes.txt"), io::detections_to_csv(d.true_boxes));
  files.add(p("detections.txt"), io::detections_to_csv(r.tracks));
  files.add(p("result.json"), io::result_to_json(r.result));
  files.add(p("topdown.svg"), report::topdown_svg({r.telemetry, r.result, {d.observations}, d.sim.truth,
                                                   "flyloc demo: rendered flight, HOG + tracking + mle"}));
  wrote += fmt::format("\nwrote {}/: frames/ annotated/ (true boxes green dashed, track red) camera.yaml "
                       "telemetry.csv truth.csv true_boxes.txt detections.txt result.json topdown.svg\n", a.out);
}

void run(const DemoArgs& a, const CLI::App& c) {
  // Every check before minutes of work, and no file until all are ready.
  if (a.measurement_level && !a.out.empty() && given(c, "--out")) {
    throw InputError("--out", 0, "", "--measurement-level writes no folder (only the report, with --report)");
  }
  LocalizeOptions lo;
  lo.pixel_sigma = a.pixel_sigma;
  check_valid(lo.validate(), {{"pixel_sigma", "--pixel-sigma"}});
  const bool folder = !a.out.empty() && !a.measurement_level;
  if (folder) check_output_folder("--out", a.out);
  check_output_files({{"--report", a.report}}, {folder ? a.out : std::string()});
  sim::Scenario sc = sim::paper_scenario({});
  sc.seed = a.seed;
  sc.measurement.pixel_sigma = a.pixel_sigma;
  check_valid(sc.validate(), {{"measurement.pixel_sigma", "--pixel-sigma"}});
  io::OutputTransaction files;  // everything the demo writes, together or not at all
  std::string wrote;            // printed once it is written
  std::printf("flyloc demo: the paper's scenario (Yow & Kim 2020)\n");
  std::printf("  drone: 40 images at 200 ms, accelerating sideways from hover (tau 2 s), 15.5 m flown, camera "
              "banked with the airframe\n");
  std::printf("  target: pedestrian 10 m ahead at frame 21, walking 1.4 m/s at 45 deg, left and away\n");
  std::printf("  depth err = the paper's metric; CRLB = sqrt(trace) of the horizontal position bound for the "
              "frames used\n");
  if (a.measurement_level) {
    const auto sim = sim::simulate(sc);
    std::printf("  measurement level: %zu detections, box-centre noise %.1f px\n\n", sim.detections.size(),
                a.pixel_sigma);
    std::fputs(measurement_table(sim, {Method::kPaper, Method::kLinear, Method::kMle}, a.pixel_sigma, &files,
                                 a.report).c_str(),
               stdout);
    if (!a.report.empty()) wrote += fmt::format("\nwrote the report {}\n", a.report);
  } else {
    run_rendered(a, sc, files, wrote);
  }
  sim::Scenario flat = sc;
  flat.flight.pattern = sim::FlightPattern::kConstant;
  std::printf("\nThe same target seen from a flight at constant speed (%.2f m/s, measurement level): the "
              "depth ambiguity of the paper's Sec. 3.4\n\n", flat.flight.max_speed_mps);
  std::fputs(measurement_table(sim::simulate(flat), {Method::kPaper, Method::kMle}, a.pixel_sigma).c_str(), stdout);
  files.commit();
  std::fputs(wrote.c_str(), stdout);
}

}  // namespace

void add_demo(CLI::App& app) {
  auto a = std::make_shared<DemoArgs>();
  auto* c = app.add_subcommand("demo", "Render the paper's scenario, detect, track, localize; truth vs estimates");
  c->add_option("--out", a->out, "folder for frames, files, result and map ('' for none)")->capture_default_str();
  c->add_option("--seed", a->seed, "random seed")->capture_default_str();
  c->add_option("--pixel-sigma", a->pixel_sigma, "pixel noise the covariance assumes, px")->capture_default_str();
  c->add_option("--report", a->report, "HTML report file (map, targets, frames; docs/report.md); default: report.html in --out");
  c->add_flag("--measurement-level", a->measurement_level,
              "skip the pixels: simulated detections with --pixel-sigma noise");
  c->callback([a, c] { run(*a, *c); });
}

}  // namespace flyloc::cli
