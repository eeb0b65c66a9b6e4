// flyloc localize: camera + telemetry (or baselines) + detections -> result JSON.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fmt/format.h>
#include <memory>

#include "common.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/io/camera_file.hpp"
#include "flyloc/io/detections.hpp"
#include "flyloc/io/result_json.hpp"
#include "flyloc/io/telemetry.hpp"

namespace flyloc::cli {
namespace {

struct LocalizeArgs {
  std::string camera, telemetry, baselines, direction = "left", detections, out;
  std::string method = "mle", frames, origin, loss = "none";
  std::optional<int> at_frame, target;
  double pixel_sigma = 3.0, loss_scale = 2.0, max_range_sigma_ratio = 1.0;
  bool quiet = false;
};

void run(const LocalizeArgs& a) {
  LocalizeOptions opt;
  const auto method = parse_method(a.method);
  if (!method) {
    throw InputError("--method", 0, "",
                     fmt::format("unknown method '{}' (one of: {})", a.method,
                                 fmt::join(method_names(), ", ")));
  }
  opt.method = *method;
  if (!a.frames.empty()) opt.estimate.frames = parse_int_list(a.frames, "--frames");
  opt.at_frame = a.at_frame;
  opt.target = a.target;
  opt.pixel_sigma = a.pixel_sigma;
  opt.estimate.loss_scale = a.loss_scale;
  opt.estimate.max_range_sigma_ratio = a.max_range_sigma_ratio;
  if (a.loss == "none") opt.estimate.loss = RobustLoss::kNone;
  else if (a.loss == "huber") opt.estimate.loss = RobustLoss::kHuber;
  else if (a.loss == "cauchy") opt.estimate.loss = RobustLoss::kCauchy;
  else throw InputError("--loss", 0, "", fmt::format("unknown loss '{}' (none, huber, cauchy)", a.loss));
  if (const auto bad = opt.validate(); !bad.empty()) throw InputError(bad);

  const CameraModel camera = io::read_camera_file(a.camera);
  Telemetry telemetry;
  if (!a.telemetry.empty() && !a.baselines.empty()) {
    throw InputError("--baselines", 0, "", "give either --telemetry or --baselines, not both");
  }
  if (a.direction != "left" && a.direction != "right") {
    throw InputError("--direction", 0, "", "must be left or right");
  }
  if (!a.telemetry.empty()) {
    io::TelemetryReadOptions t;
    if (!a.origin.empty()) t.origin = parse_origin(a.origin, "--origin");
    telemetry = io::read_telemetry(a.telemetry, t);
  } else if (!a.baselines.empty()) {
    telemetry = io::read_baselines(a.baselines, a.direction == "left" ? sim::Side::kLeft : sim::Side::kRight);
    if (!a.origin.empty()) telemetry.origin = parse_origin(a.origin, "--origin");
  } else {
    throw InputError("--telemetry", 0, "", "camera poses are needed: give --telemetry or --baselines");
  }
  const auto detections = io::read_detections(a.detections);
  const LocalizeResult result = localize({camera, telemetry, detections, a.detections}, opt);
  if (a.out.empty() || a.out == "-") {
    std::fputs(io::result_to_json(result).c_str(), stdout);
  } else {
    io::write_result_file(a.out, result);
    if (!a.quiet) std::fputs(result_table(result).c_str(), stdout);
  }
}

}  // namespace

void add_localize(CLI::App& app) {
  auto a = std::make_shared<LocalizeArgs>();
  auto* c = app.add_subcommand("localize", "Localize the targets of a detections file (docs/cli.md)");
  c->add_option("--camera", a->camera, "camera file (OpenCV YAML or paper model)")->required();
  c->add_option("--telemetry", a->telemetry, "telemetry CSV: camera pose per frame");
  c->add_option("--baselines", a->baselines, "paper-style baselines CSV instead of telemetry");
  c->add_option("--direction", a->direction, "flight direction with --baselines: left|right")
      ->capture_default_str();
  c->add_option("--detections", a->detections, "MOTChallenge detections CSV")->required();
  c->add_option("--out", a->out, "result JSON file (default: JSON to stdout)");
  c->add_option("--method", a->method, "paper|stereo|parallel|linear|mle")->capture_default_str();
  c->add_option("--frames", a->frames, "frames to use, e.g. 1,2,39,40 (default: the method's choice)");
  c->add_option("--at-frame", a->at_frame, "report the state at this frame (default: last frame used)");
  c->add_option("--target", a->target, "only this target id");
  c->add_option("--pixel-sigma", a->pixel_sigma, "pixel noise the covariance assumes, px")
      ->capture_default_str();
  c->add_option("--origin", a->origin, "geodetic origin lat,lon,alt of the local ENU frame");
  c->add_option("--loss", a->loss, "robust loss for mle: none|huber|cauchy")->capture_default_str();
  c->add_option("--loss-scale", a->loss_scale, "robust loss scale, sigmas")->capture_default_str();
  c->add_option("--max-range-sigma", a->max_range_sigma_ratio,
                "report unobservable when the 1-sigma range error exceeds this fraction of the range")
      ->capture_default_str();
  c->add_flag("--quiet", a->quiet, "no table on stdout when --out is given");
  c->callback([a] { run(*a); });
}

}  // namespace flyloc::cli
