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
#include "flyloc/detection/make_detector.hpp"
#include "flyloc/io/frames.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/geo_output.hpp"
#include "flyloc/io/telemetry.hpp"
#include "flyloc/pipeline/track_localize.hpp"

namespace flyloc::cli {
namespace {

struct LocalizeArgs {
  std::string camera, telemetry, baselines, direction = "left", detections, out;
  std::string method = "mle", frames, origin, loss = "none";
  // Pixels in: a video or images, a detector, the tracker.
  std::string video, images, detector = "hog", model, detections_out, sync = "frame", target = "all";
  double fps = 5.0, time_offset_s = 0, min_height_px = 60.0;
  bool full_frame = false;
  std::optional<int> at_frame;
  double pixel_sigma = 3.0, loss_scale = 2.0, max_range_sigma_ratio = 1.0;
  bool quiet = false;
  std::string geojson, kml, csv;  // extra outputs (docs/formats.md)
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
  bool longest = false;
  if (a.target == "auto") {
    longest = true;
  } else if (a.target != "all") {
    const auto ids = parse_int_list(a.target, "--target");
    if (ids.size() != 1) throw InputError("--target", 0, "", "give one id, auto or all");
    opt.target = ids[0];
  }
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
  // The geo formats need the WGS84 tie: fail before any work or any file.
  if (!a.geojson.empty()) (void)io::geo_origin({}, telemetry, "--geojson");
  if (!a.kml.empty()) (void)io::geo_origin({}, telemetry, "--kml");
  LocalizeResult result;
  if (!a.video.empty() || !a.images.empty()) {
    if (!a.video.empty() && !a.images.empty()) {
      throw InputError("--images", 0, "", "give either --video or --images, not both");
    }
    if (!a.detections.empty() && a.detector != "mot") {
      throw InputError("--detections", 0, "", "with --video or --images the detections come from "
                                              "the detector; use --detector mot to replay a file");
    }
    TrackLocalizeOptions to;
    to.localize = opt;
    to.longest_track_only = longest;
    to.restrict_to_predictions = !a.full_frame;
    if (a.sync == "frame") to.sync = FrameSync::kFrame;
    else if (a.sync == "time") to.sync = FrameSync::kTime;
    else throw InputError("--sync", 0, "", fmt::format("unknown sync '{}' (frame, time)", a.sync));
    to.time_offset_s = a.time_offset_s;
    detection::DetectorOptions d;
    d.kind = a.detector;
    d.hog.min_height_px = a.min_height_px;
    d.haar.min_height_px = a.min_height_px;
    d.dnn.model_path = a.model;
    if (a.detector == "mot") {
      if (a.detections.empty()) throw InputError("--detections", 0, "", "--detector mot replays --detections");
      d.mot = io::read_detections(a.detections);
    }
    if (const auto bad = d.validate(); !bad.empty()) throw InputError("--detector", 0, "", bad);
    auto detector = detection::make_detector(d);
    auto frames = a.video.empty() ? io::open_images(a.images, a.fps) : io::open_video(a.video);
    Progress progress("localize");
    const auto r = track_and_localize(*frames, *detector, camera, telemetry, to,
                                      [&](int done, int total) { progress.update(done, total); });
    if (!a.detections_out.empty()) io::write_detections(a.detections_out, r.tracks);
    result = r.result;
    if (result.targets.empty() && !a.quiet) {
      std::fprintf(stderr, "flyloc: no target was tracked in %d frames (%zu detections)\n", r.frames,
                   r.raw.size());
    }
  } else {
    if (a.detections.empty()) {
      throw InputError("--detections", 0, "", "give --detections, or --video / --images");
    }
    const auto detections = io::read_detections(a.detections);
    result = localize({camera, telemetry, detections, a.detections}, opt);
  }
  // The extra outputs appear only if every one of them could be written (and the JSON was).
  io::OutputTransaction extra;
  if (!a.geojson.empty()) extra.add(a.geojson, io::result_to_geojson(result, telemetry));
  if (!a.kml.empty()) extra.add(a.kml, io::result_to_kml(result, telemetry));
  if (!a.csv.empty()) extra.add(a.csv, io::result_to_csv(result));
  if (a.out.empty() || a.out == "-") {
    std::fputs(io::result_to_json(result).c_str(), stdout);
  } else {
    io::write_result_file(a.out, result);
    if (!a.quiet) std::fputs(result_table(result).c_str(), stdout);
  }
  extra.commit();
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
  c->add_option("--detections", a->detections, "MOTChallenge detections CSV");
  c->add_option("--video", a->video, "video file: detect, track and localize every confirmed track");
  c->add_option("--images", a->images, "images glob instead of a video, e.g. 'run/frames/*.png'");
  c->add_option("--fps", a->fps, "frame rate of --images (frame times)")->capture_default_str();
  c->add_option("--detector", a->detector, "hog|haar|dnn|mot")->capture_default_str();
  c->add_option("--model", a->model, "ONNX model for --detector dnn");
  c->add_option("--min-height-px", a->min_height_px, "smallest person to detect, px")->capture_default_str();
  c->add_option("--detections-out", a->detections_out, "write the tracked detections (MOT)");
  c->add_option("--sync", a->sync, "match frames to telemetry by frame or time")->capture_default_str();
  c->add_option("--time-offset-s", a->time_offset_s, "camera clock minus telemetry clock, s");
  c->add_flag("--full-frame", a->full_frame, "search every frame whole (no predicted regions)");
  c->add_option("--out", a->out, "result JSON file (default: JSON to stdout)");
  c->add_option("--method", a->method, "paper|stereo|parallel|linear|mle")->capture_default_str();
  c->add_option("--frames", a->frames, "frames to use, e.g. 1,2,39,40 (default: the method's choice)");
  c->add_option("--at-frame", a->at_frame, "report the state at this frame (default: last frame used)");
  c->add_option("--target", a->target, "all, auto (the longest track) or one id")->capture_default_str();
  c->add_option("--pixel-sigma", a->pixel_sigma, "pixel noise the covariance assumes, px")
      ->capture_default_str();
  c->add_option("--origin", a->origin, "geodetic origin lat,lon,alt of the local ENU frame");
  c->add_option("--loss", a->loss, "robust loss for mle: none|huber|cauchy")->capture_default_str();
  c->add_option("--loss-scale", a->loss_scale, "robust loss scale, sigmas")->capture_default_str();
  c->add_option("--max-range-sigma", a->max_range_sigma_ratio,
                "report unobservable when the 1-sigma range error exceeds this fraction of the range")
      ->capture_default_str();
  c->add_option("--geojson", a->geojson,
                "also write the result as GeoJSON (needs a geodetic origin)");
  c->add_option("--kml", a->kml, "also write the result as KML (needs a geodetic origin)");
  c->add_option("--csv", a->csv, "also write the result as CSV, one row per target");
  c->add_flag("--quiet", a->quiet, "no table on stdout when --out is given");
  c->callback([a] { run(*a); });
}

}  // namespace flyloc::cli
