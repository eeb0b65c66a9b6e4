// flyloc report: a result JSON and the files it came from -> one self-contained HTML report.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <fmt/format.h>
#include <memory>

#include "common.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/camera_file.hpp"
#include "flyloc/io/detections.hpp"
#include "flyloc/io/result_json.hpp"
#include "flyloc/io/telemetry.hpp"
#include "flyloc/report/html.hpp"

namespace flyloc::cli {
namespace {

struct ReportArgs {
  std::string result, out, telemetry, baselines, direction = "left", camera, detections, raw_detections, true_boxes;
  std::string images, video, origin, title = "flyloc localization report";
  report::ReportSources sources;
  std::optional<double> pixel_sigma;  // default: the result's assumptions
};

// A flag that cannot take effect in the combination given is an error, not silently ignored.
void check_applicable(const ReportArgs& a, const CLI::App& c) {
  if (!a.telemetry.empty() && !a.baselines.empty()) {
    throw InputError("--baselines", 0, "", "give --telemetry or --baselines, not both");
  }
  if (!a.images.empty() && !a.video.empty()) throw InputError("--video", 0, "", "give --frames or --video, not both");
  if (a.baselines.empty()) reject_if_given(c, "--direction", "is the flight direction of --baselines");
  if (a.telemetry.empty()) reject_if_given(c, "--origin", "is the geodetic origin of lat/lon --telemetry");
  if (a.images.empty()) reject_if_given(c, "--fps", "gives the frame times of --frames images");
  if (a.images.empty() && a.video.empty()) {
    for (const char* flag : {"--thumb-width", "--raw-detections", "--true-boxes"}) {
      reject_if_given(c, flag, "is drawn in the frame thumbnails: give --frames or --video");
    }
  }
  if (a.detections.empty()) {
    reject_if_given(c, "--camera", "computes the rays and residuals of --detections");
    reject_if_given(c, "--pixel-sigma", "scales the residuals of --detections");
  }
}

void run(ReportArgs& a, const CLI::App& c) {
  // Check every flag and the output first, then read everything: bad input exits 2 before
  // anything is written.
  check_applicable(a, c);
  check_output_files({{"--out", a.out}});
  a.sources.images = a.images;
  a.sources.video = a.video;
  check_valid(a.sources.validate(), {{"fps", "--fps"}, {"thumbnails.width_px", "--thumb-width"}});
  const LocalizeResult result = io::read_result_file(a.result);
  Telemetry telemetry;
  if (!a.telemetry.empty()) {
    io::TelemetryReadOptions to;
    if (!a.origin.empty()) to.origin = parse_origin(a.origin, "--origin");
    telemetry = io::read_telemetry(a.telemetry, to);
  } else if (!a.baselines.empty()) {
    if (a.direction != "left" && a.direction != "right") {
      throw InputError("--direction", 0, "", fmt::format("'{}' is not left or right", a.direction));
    }
    telemetry = io::read_baselines(a.baselines, a.direction == "left" ? sim::Side::kLeft : sim::Side::kRight);
  }
  std::optional<CameraModel> camera;
  if (!a.camera.empty()) camera = io::read_camera_file(a.camera);
  std::vector<Detection> detections, raw, true_boxes;
  if (!a.detections.empty()) {
    if (!camera) throw InputError("--detections", 0, "", "needs --camera (bearings are computed from the boxes)");
    if (telemetry.samples.empty()) throw InputError("--detections", 0, "", "needs --telemetry or --baselines");
    detections = io::read_detections(a.detections);
  }
  if (!a.raw_detections.empty()) raw = io::read_detections(a.raw_detections);
  if (!a.true_boxes.empty()) true_boxes = io::read_detections(a.true_boxes);

  std::vector<std::pair<std::string, std::string>> inputs{{"result", a.result}};
  for (const auto& [what, file] : {std::pair{"telemetry", a.telemetry}, {"baselines", a.baselines},
                                   {"camera", a.camera}, {"detections", a.detections},
                                   {"truth", a.sources.truth}, {"frames", a.images}, {"video", a.video}}) {
    if (!file.empty()) inputs.emplace_back(what, std::filesystem::path(file).filename().string());
  }
  report::LocalizationReportInput in{.result = result, .telemetry = telemetry};
  in.camera = camera ? &*camera : nullptr;
  in.detections = detections;
  in.raw_detections = raw;
  in.true_boxes = true_boxes;
  in.pixel_sigma = a.pixel_sigma;
  in.title = a.title;
  in.inputs = inputs;
  check_valid(in.validate(), {{"pixel_sigma", "--pixel-sigma"}});
  Progress progress("report: frames");
  io::OutputTransaction files;
  files.add(a.out, report::localization_report_html(in, a.sources, [&](int d, int n) { progress.update(d, n); }));
  files.commit();
}

}  // namespace

void add_report(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  auto* c = app.add_subcommand("report", "A result and its inputs as one self-contained HTML report (docs/report.md)");
  c->add_option("--result", a->result, "result JSON (flyloc.localization/1)")->required();
  c->add_option("--out", a->out, "the HTML file to write")->required();
  c->add_option("--telemetry", a->telemetry, "telemetry.csv: the camera path and the rays");
  c->add_option("--baselines", a->baselines, "baselines.csv instead of telemetry (with --direction)");
  c->add_option("--direction", a->direction, "flight direction for --baselines: left|right")->capture_default_str();
  c->add_option("--origin", a->origin, "geodetic origin lat,lon,alt for lat/lon telemetry");
  c->add_option("--camera", a->camera, "camera file: rays and residuals need it");
  c->add_option("--detections", a->detections, "MOT detections the result was computed from (ids = target ids)");
  c->add_option("--raw-detections", a->raw_detections, "every detector output: those in no track show as rejected");
  c->add_option("--true-boxes", a->true_boxes, "true boxes (render's true_boxes.txt), drawn dotted");
  c->add_option("--truth", a->sources.truth, "truth.csv: errors against the truth");
  c->add_option("--frames,--images", a->images, "image glob for the thumbnails, e.g. 'run/frames/*.jpg'");
  c->add_option("--video", a->video, "video file for the thumbnails");
  c->add_option("--fps", a->sources.fps, "frame rate of --frames images")->capture_default_str();
  c->add_option("--pixel-sigma", a->pixel_sigma,
                "detection noise to draw the residuals with, px (default: the one the result assumed)");
  c->add_option("--thumb-width", a->sources.thumbnails.width_px, "thumbnail width, px")->capture_default_str();
  c->add_option("--title", a->title, "page title")->capture_default_str();
  c->callback([a, c] { with_field_flags({{"images", "--frames"}, {"fps", "--fps"}}, [&] { run(*a, *c); }); });
}

}  // namespace flyloc::cli
