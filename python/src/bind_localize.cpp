// flyloc.localize: the keywords of flyloc/__init__.py's localize() -> a RunConfig, filled as
// apps/flyloc/cmd_localize.cpp fills it from its flags, run by the library's run(), the result
// written by io::result_to_json (the bytes `flyloc localize --out` writes).
#include <pybind11/stl.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <string_view>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "common.hpp"
#include "localize_keywords.hpp"
#include "convert.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/core/rotation.hpp"
#include "flyloc/detection/make_detector.hpp"
#include "flyloc/estimation/estimators.hpp"
#include "flyloc/flightlog/read.hpp"
#include "flyloc/flightlog/telemetry.hpp"
#include "flyloc/io/frames.hpp"
#include "flyloc/io/result_json.hpp"
#include "flyloc/io/telemetry.hpp"
#include "flyloc/pipeline/run.hpp"

namespace flyloc::python {
namespace {

// The CLI's --size-prior-m MEAN,SIGMA: two positive finite numbers.
Vec2 size_prior(Kwargs& k) {
  const auto v = k.opt<std::vector<double>>("size_prior_m");
  if (!v || v->size() != 2 || !std::all_of(v->begin(), v->end(), [](double x) { return std::isfinite(x) && x > 0; })) {
    throw InputError(k.function(), 0, "size_prior_m", "must be (mean, sigma): two positive numbers of metres, e.g. (1.7, 0.1)");
  }
  return {(*v)[0], (*v)[1]};
}

}  // namespace

LocalizeOptions localize_options(Kwargs& k) {
  const std::string& fn = k.function();
  LocalizeOptions opt;
  const auto name = k.req<std::string>("method");
  const auto method = parse_method(name);
  if (!method) {
    throw InputError(fn, 0, "method", fmt::format("unknown method '{}' (one of: {})", name, fmt::join(method_names(), ", ")));
  }
  opt.method = *method;
  // An option that cannot take effect with the method is an error, as the CLI's flags are.
  const auto reject = [&](const char* key, const std::string& why) {
    if (k.given(key)) throw InputError(fn, 0, key, why);
  };
  if (!takes_loss(opt.method)) reject("loss", "is the robust loss of the likelihood methods (mle, static, bearing-angle, ground, auto)");
  const std::string loss = k.opt<std::string>("loss").value_or("none");
  if (loss == "none") reject("loss_scale", "scales loss huber or cauchy");
  if (!takes_cues(opt.method)) {
    const std::string why = fmt::format("is a cue of method static, bearing-angle, ground and auto; method {} uses the "
                                        "bearings alone", name);
    for (const char* key : {"agl_m", "size_prior_m", "ground_slope_deg"}) reject(key, why);
  }
  if (opt.method != Method::kAuto) {
    reject("speed_sigma_mps", "is the undetected motion of auto's static answers; give method='auto'");
    reject("velocity_change_sigma_mps", "is the undetected velocity change of auto's moving answers; give method='auto'");
    reject("manoeuvre_windows", "is auto's manoeuvre test; give method='auto'");
  }
  if (const auto frames = k.opt<std::vector<int>>("frames")) opt.estimate.frames = *frames;
  opt.at_frame = k.opt<int>("at_frame");
  opt.target = k.opt<int>("target");
  opt.pixel_sigma = k.req<double>("pixel_sigma");
  opt.estimate.max_range_sigma_ratio = k.req<double>("max_range_sigma_ratio");
  if (const auto s = k.opt<double>("loss_scale")) opt.estimate.loss_scale = *s;
  const auto l = parse_loss(loss);
  if (!l) throw InputError(fn, 0, "loss", fmt::format("unknown loss '{}' (none, huber, cauchy)", loss));
  opt.estimate.loss = *l;
  opt.agl_m = k.opt<double>("agl_m");
  if (k.given("size_prior_m")) opt.estimate.size_prior_m = size_prior(k);
  if (const auto slope = k.opt<double>("ground_slope_deg")) {
    if (!(*slope >= 0 && *slope < 45)) {
      throw InputError(fn, 0, "ground_slope_deg", fmt::format("{} deg: the slope's 1-sigma must be at least 0 and below 45 deg", *slope));
    }
    opt.estimate.ground_slope_sigma_rad = deg2rad(*slope);
  }
  if (const auto s = k.opt<double>("speed_sigma_mps")) opt.estimate.speed_sigma_mps = *s;
  if (const auto s = k.opt<double>("velocity_change_sigma_mps")) opt.estimate.velocity_change_sigma_mps = *s;
  opt.estimate.manoeuvre_windows = k.opt<bool>("manoeuvre_windows").value_or(true);
  check_valid(opt.validate(),
              {{"pixel_sigma", "pixel_sigma"}, {"loss_scale", "loss_scale"}, {"max_range_sigma_ratio", "max_range_sigma_ratio"},
               {"frames", "frames"}, {"agl_m", "agl_m"}, {"size_prior_m", "size_prior_m"},
               {"ground_slope_sigma_rad", "ground_slope_deg"}, {"speed_sigma_mps", "speed_sigma_mps"},
               {"velocity_change_sigma_mps", "velocity_change_sigma_mps"}, {"target", "target"}},
              fn);
  return opt;
}

[[noreturn]] void as_keyword_error(const InputError& e, const std::string& fn) {
  if (!e.source().empty() || e.line() != 0 || e.field().empty()) throw e;
  const std::string prefix = "'" + e.field() + "': ";
  const std::string what = e.what();
  throw InputError(fn, 0, e.field(), what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what);
}

detection::DetectorOptions detector_options(Kwargs& k, bool mot) {
  const std::string& fn = k.function();
  const std::string kind = k.opt<std::string>("detector").value_or("hog");
  if (kind != "dnn" && k.given("model")) throw InputError(fn, 0, "model", "is the ONNX model of detector='dnn'");
  if (kind != "hog" && kind != "haar" && k.given("min_height_px")) {
    throw InputError(fn, 0, "min_height_px",
                     fmt::format("is the smallest person detector 'hog' or 'haar' looks for; detector '{}' has no "
                                 "such setting", kind));
  }
  detection::DetectorOptions d;
  d.kind = kind;
  d.hog.min_height_px = d.haar.min_height_px = k.opt<double>("min_height_px").value_or(60.0);
  d.dnn.model_path = k.opt<std::string>("model").value_or("");
  if (kind == "mot") {
    if (!mot) throw InputError(fn, 0, "detector", "'mot' replays a detections file; push the detections instead");
    const py::object detections = k.get("detections");
    if (detections.is_none()) throw InputError(fn, 0, "detections", "detector='mot' replays detections: give them");
    d.mot = detections_arg(detections, "detections");
  }
  check_valid(d.validate(), {{"kind", "detector"}, {"hog.min_height_px", "min_height_px"},
                             {"haar.min_height_px", "min_height_px"}, {"dnn.model_path", "model"}},
              fn);
  return d;
}

namespace {

// The flight-log keywords of localize(), in the CLI's order of --ulog, --tlog, --dataflash, --dji-srt.
constexpr std::pair<const char*, flightlog::LogFormat> kLogKeywords[] = {
    {"ulog", flightlog::LogFormat::kUlog},
    {"tlog", flightlog::LogFormat::kTlog},
    {"dataflash", flightlog::LogFormat::kDataflash},
    {"dji_srt", flightlog::LogFormat::kDjiSrt}};

// The flight log given as the pose source (its keyword), or nullptr.
const char* log_keyword(Kwargs& k) {
  for (const auto& [key, format] : kLogKeywords) {
    if (k.given(key)) return key;
  }
  return nullptr;
}

// A flight log's camera-pose streams and the notes the result keeps, as cmd_localize's
// log_streams makes them from --camera-mount, --camera-attitude, --agl-from-log, --tlog-clock.
TelemetryStreams log_streams(Kwargs& k, const char* key, const std::optional<Geodetic>& origin,
                             std::vector<std::string>& notes) {
  const std::string& fn = k.function();
  flightlog::LogFormat format = flightlog::LogFormat::kUlog;
  for (const auto& [name, f] : kLogKeywords) {
    if (std::string_view(name) == key) format = f;
  }
  const py::object file = k.get(key);
  if (!is_path(file)) throw InputError(fn, 0, key, "must be a flight log's path");
  const std::string path = file.cast<std::string>();
  flightlog::LogReadOptions read;
  const std::string clock = k.opt<std::string>("tlog_clock").value_or("receive");
  if (clock != "receive" && clock != "boot") {
    throw InputError(fn, 0, "tlog_clock", fmt::format("unknown clock '{}' (receive, boot)", clock));
  }
  read.tlog.clock = clock == "boot" ? flightlog::TlogClock::kBoot : flightlog::TlogClock::kReceive;
  flightlog::LogPoseOptions o;
  const auto mount = k.opt<std::vector<double>>("camera_mount");
  std::string mount_text = "0,0,0";
  if (mount) {
    if (mount->size() != 3 || !std::all_of(mount->begin(), mount->end(), [](double x) { return std::isfinite(x); })) {
      throw InputError(fn, 0, "camera_mount", "must be (yaw, pitch, roll) in degrees: three numbers");
    }
    if (std::abs((*mount)[1]) > 90) {
      throw InputError(fn, 0, "camera_mount", fmt::format("pitch {} is outside [-90, 90] degrees", (*mount)[1]));
    }
    // CameraMount's yaw turns counter-clockwise, the keyword's (as the flag's) clockwise.
    o.mount = {.yaw_rad = -deg2rad((*mount)[0]), .pitch_rad = deg2rad((*mount)[1]), .roll_rad = deg2rad((*mount)[2])};
    mount_text = fmt::format("{:g},{:g},{:g}", (*mount)[0], (*mount)[1], (*mount)[2]);
  }
  const std::string attitude = k.opt<std::string>("camera_attitude").value_or("auto");
  if (attitude == "auto") o.attitude = flightlog::CameraAttitudeSource::kAuto;
  else if (attitude == "gimbal") o.attitude = flightlog::CameraAttitudeSource::kGimbal;
  else if (attitude == "mount") o.attitude = flightlog::CameraAttitudeSource::kMount;
  else throw InputError(fn, 0, "camera_attitude", fmt::format("unknown source '{}' (auto, gimbal, mount)", attitude));
  o.origin = origin;
  o.agl_from_relative_alt = k.opt<bool>("agl_from_log").value_or(false);
  FlightLog log;
  flightlog::LogPoseSummary summary;
  TelemetryStreams streams;
  {
    py::gil_scoped_release nogil;
    log = flightlog::read_flight_log(format, path, read);
    streams = flightlog::telemetry_from_log(log, o, &summary);
  }
  if (summary.attitude_source != "mount" && mount) {
    throw InputError(fn, 0, "camera_mount", fmt::format("the camera's attitude comes from the gimbal samples of {}; "
                                                        "add camera_attitude='mount' to use the mount instead",
                                                        path));
  }
  notes.push_back("camera attitude: " +
                  (summary.attitude_source == "mount" ? "mount " + mount_text + " (yaw,pitch,roll deg)" : summary.attitude_source));
  notes.insert(notes.end(), log.notes.begin(), log.notes.end());
  return streams;
}

// The camera poses, as cmd_localize's pose_config reads them from its flags. With pixels the
// frames bring their times (the images' frame_times or fps, a video's clock): the poses are matched
// by frame number, or interpolated with sync='time' or from a flight log.
PoseConfig pose_config(Kwargs& k, bool pixels) {
  const std::string& fn = k.function();
  const py::object telemetry = k.get("telemetry"), baselines = k.get("baselines"), gps = k.get("gps"),
                   attitude = k.get("attitude"), frame_times = k.get("frame_times");
  const auto sync = k.opt<std::string>("sync");
  const auto fps = k.opt<double>("fps");
  const auto first_frame_time_s = k.opt<double>("first_frame_time_s");
  const auto time_offset_s = k.opt<double>("time_offset_s");
  const auto direction = k.opt<std::string>("direction");
  const auto wind_mps = k.opt<double>("wind_mps");
  const std::optional<Geodetic> origin = geodetic_arg(k.get("origin"), fn, "origin");

  const char* log = log_keyword(k);
  int logs = 0;
  for (const auto& [key, format] : kLogKeywords) logs += k.given(key);
  constexpr const char* kSources = "telemetry, baselines, gps and attitude, or a flight log (ulog, tlog, dataflash, dji_srt)";
  const int sources = !telemetry.is_none() + !baselines.is_none() + (!gps.is_none() || !attitude.is_none()) + logs;
  if (sources == 0) throw InputError(fn, 0, "telemetry", fmt::format("camera poses are needed: give {}", kSources));
  if (sources > 1) {
    throw InputError(fn, 0, log ? log : !baselines.is_none() ? "baselines" : "gps",
                     fmt::format("give one source of camera poses: {}", kSources));
  }
  if (!log) {
    for (const char* key : {"camera_mount", "camera_attitude", "agl_from_log"}) {
      if (k.given(key)) {
        throw InputError(fn, 0, key, "makes the camera's attitude from a flight log (ulog, tlog, dataflash, dji_srt); "
                                     "telemetry and gps/attitude give the camera's own attitude");
      }
    }
  }
  if (!k.given("tlog") && k.given("tlog_clock")) throw InputError(fn, 0, "tlog_clock", "chooses the clock of a tlog");
  if (log && sync == "frame") {
    throw InputError(fn, 0, "sync", fmt::format("{} is interpolated at the frame times: drop sync='frame'", log));
  }
  if (gps.is_none() != attitude.is_none()) {
    throw InputError(fn, 0, gps.is_none() ? "attitude" : "gps", "gps (positions) and attitude (orientations) go together");
  }
  if (sync && *sync != "frame" && *sync != "time") {
    throw InputError(fn, 0, "sync", fmt::format("unknown sync '{}' (frame, time)", *sync));
  }
  if (pixels && (!gps.is_none() || first_frame_time_s)) {
    throw InputError(fn, 0, !gps.is_none() ? "gps" : "first_frame_time_s",
                     "works with detections; with video or images give telemetry (and sync='time' to interpolate "
                     "it) or a flight log");
  }
  if (pixels && log) {  // interpolated at the frames' own times
    PoseConfig p;
    p.streams = log_streams(k, log, origin, p.notes);
    p.sync = FrameSync::kTime;
    p.time_offset_s = time_offset_s.value_or(0.0);
    p.source = k.get(log).cast<std::string>();
    return p;
  }
  if (baselines.is_none()) {
    if (direction) throw InputError(fn, 0, "direction", "is the flight direction of baselines; telemetry and gps give the camera's pose");
    if (wind_mps) throw InputError(fn, 0, "wind_mps", "corrects calibrated baselines for the wind; measured positions already include it");
  } else if (sync) {
    throw InputError(fn, 0, "sync", "chooses how telemetry is matched to the frames; baselines are per frame");
  }
  const bool by_time = !pixels && (!gps.is_none() || !frame_times.is_none() || sync == "time" || log);
  if (!pixels && (!gps.is_none() || !frame_times.is_none()) && sync == "frame") {
    throw InputError(fn, 0, "sync", "gps/attitude and frame_times interpolate by time: drop sync='frame'");
  }
  if (!by_time && !pixels && (fps || first_frame_time_s || time_offset_s)) {
    throw InputError(fn, 0, fps ? "fps" : first_frame_time_s ? "first_frame_time_s" : "time_offset_s",
                     "frame times and the time offset are for interpolated telemetry: add sync='time' (or give gps "
                     "and attitude)");
  }
  if (by_time && !baselines.is_none()) {
    throw InputError(fn, 0, "baselines", "baselines are per frame; interpolating needs telemetry, or gps and attitude");
  }

  PoseConfig p;
  if (by_time) {
    if (!frame_times.is_none() && fps) throw InputError(fn, 0, "fps", "give either frame_times or fps, not both");
    if (frame_times.is_none() && !fps) {
      throw InputError(fn, 0, "frame_times", "interpolating the telemetry needs each frame's time: give frame_times or fps");
    }
    if (log) {
      p.streams = log_streams(k, log, origin, p.notes);
    } else if (!gps.is_none()) {
      p.streams = streams_arg(gps, attitude, origin);
    } else if (is_path(telemetry)) {
      // As the CLI: a file may leave the position or the attitude of a row empty (streams in one file).
      p.streams = io::read_telemetry_streams(telemetry.cast<std::string>(), io::StreamContent::kBoth, {.origin = origin});
    } else {
      p.per_frame = telemetry_arg(telemetry, "telemetry", origin);  // run() interpolates it
    }
    p.sync = FrameSync::kTime;
    if (!frame_times.is_none()) p.frame_times = frame_times_arg(frame_times, "frame_times");
    p.frame_times_source = frame_times.is_none() ? "fps" : source_name(frame_times, "frame_times");
    p.fps = fps;
    p.first_frame_time_s = first_frame_time_s;
  } else if (!telemetry.is_none()) {
    p.per_frame = telemetry_arg(telemetry, "telemetry", origin);
  } else {
    if (!is_path(baselines)) throw InputError(fn, 0, "baselines", "must be a baselines file's path");
    const std::string dir = direction.value_or("left");
    if (dir != "left" && dir != "right") throw InputError(fn, 0, "direction", "must be 'left' or 'right'");
    const bool left = dir == "left";
    p.per_frame = io::read_baselines(baselines.cast<std::string>(), left ? FlightSide::kLeft : FlightSide::kRight);
    p.per_frame->origin = origin;
    p.baselines = true;
    p.wind_mps = wind_mps;
    p.flight_direction = left ? Vec3(-1, 0, 0) : Vec3(1, 0, 0);
  }
  if (pixels) {
    p.sync = sync == "time" ? FrameSync::kTime : FrameSync::kFrame;
    if (p.sync == FrameSync::kFrame && time_offset_s) {
      throw InputError(fn, 0, "time_offset_s", "the time offset needs sync='time'");
    }
  }
  p.time_offset_s = time_offset_s.value_or(0.0);
  p.source = log                   ? k.get(log).cast<std::string>()
             : !telemetry.is_none() ? source_name(telemetry, "telemetry")
             : !gps.is_none()       ? source_name(gps, "gps")
                                    : source_name(baselines, "baselines");
  return p;
}

// The CLI's check_ground_flags: the camera's height above the ground is given one way, and the
// slope's sigma only with a ground cue.
void check_ground(Kwargs& k, const PoseConfig& p) {
  bool column = false;
  if (p.per_frame) {
    for (const CameraSample& s : p.per_frame->samples) column = column || s.agl_m.has_value();
  } else {
    for (const PositionSample& s : p.streams->positions) column = column || s.agl_m.has_value();
  }
  if (k.opt<bool>("agl_from_log").value_or(false) && k.given("agl_m")) {
    throw InputError(k.function(), 0, "agl_m",
                     "the camera's height above the ground comes from the log (agl_from_log); give it one way, not both");
  }
  if (column && k.given("agl_m")) {
    throw InputError(k.function(), 0, "agl_m",
                     fmt::format("the telemetry {} has agl_m; give the camera's height above the ground one way, not both",
                                 p.source));
  }
  if (!column && !k.given("agl_m") && k.given("ground_slope_deg")) {
    throw InputError(k.function(), 0, "ground_slope_deg",
                     "is the ground's slope uncertainty of the ground cue, which needs agl_m or an agl_m column in "
                     "the telemetry");
  }
}

// What the pixel path reads and runs: the frames and the detector, owned here for run()'s
// PixelConfig, which holds them by pointer.
struct PixelInputs {
  std::unique_ptr<FrameSource> frames;
  std::unique_ptr<detection::Detector> detector;
};

// Pixels in (images or video, a detector, the tracker), checked as cmd_localize checks its flags.
PixelConfig pixel_config(Kwargs& k, PixelInputs& in) {
  const std::string& fn = k.function();
  const py::object images = k.get("images"), video = k.get("video"), detections = k.get("detections"),
                   frame_times = k.get("frame_times");
  if (!images.is_none() && !video.is_none()) throw InputError(fn, 0, "images", "give either video or images, not both");
  const detection::DetectorOptions d = detector_options(k, true);
  const std::string& kind = d.kind;
  if (!detections.is_none() && kind != "mot") {
    throw InputError(fn, 0, "detections", "with video or images the detections come from the detector; use "
                                          "detector='mot' to replay them");
  }
  const bool log = log_keyword(k) != nullptr;
  const auto fps = k.opt<double>("fps");
  if (!video.is_none()) {
    if (!is_path(video)) throw InputError(fn, 0, "video", "must be a video file's path, a camera device or a stream URL");
    if (fps || !frame_times.is_none()) {
      throw InputError(fn, 0, fps ? "fps" : "frame_times", "gives the frame times of images; a video has its own");
    }
  } else {
    if (!is_path(images)) throw InputError(fn, 0, "images", "must be a glob pattern of image files");
    if (!frame_times.is_none() && fps) throw InputError(fn, 0, "fps", "give either frame_times or fps, not both");
    if (!frame_times.is_none() && !log && k.opt<std::string>("sync") != "time") {
      throw InputError(fn, 0, "frame_times", "times the images for interpolated poses: add sync='time', or give a "
                                             "flight log");
    }
  }
  PixelConfig px;
  {
    py::gil_scoped_release nogil;  // a detector may load a model, a video open a stream
    in.detector = detection::make_detector(d);
  }
  const std::vector<FrameTime> times =
      frame_times.is_none() ? std::vector<FrameTime>{} : frame_times_arg(frame_times, "frame_times");
  try {
    if (!video.is_none()) {
      px.source = video.cast<std::string>();
      in.frames = io::open_video(px.source);
    } else {
      px.source = images.cast<std::string>();
      in.frames = frame_times.is_none() ? io::open_images(px.source, fps.value_or(io::kDefaultImagesFps))
                                        : io::open_images(px.source, times, source_name(frame_times, "frame_times"));
    }
  } catch (const InputError& e) {
    as_keyword_error(e, fn);
  }
  px.frames = in.frames.get();
  px.detector = in.detector.get();
  px.detector_name = kind;
  px.restrict_to_predictions = !k.opt<bool>("full_frame").value_or(false);
  return px;
}

py::tuple localize(const py::kwargs& kwargs) {
  Kwargs k("localize", kwargs);
  RunConfig rc;
  rc.localize = localize_options(k);
  const py::object camera_arg_ = k.get("camera");
  const CameraModel camera = camera_arg(camera_arg_, "camera");
  rc.camera = &camera;
  rc.camera_source = source_name(camera_arg_, "camera");
  const bool pixels = k.given("images") || k.given("video");
  rc.poses = pose_config(k, pixels);
  check_ground(k, rc.poses);
  PixelInputs inputs;
  if (pixels) {
    rc.pixels = pixel_config(k, inputs);
  } else {
    for (const char* key : {"detector", "model", "min_height_px", "full_frame"}) {
      if (k.given(key)) {
        throw InputError("localize", 0, key, "configures detecting and tracking in video or images; detections are "
                                             "localized as they are");
      }
    }
    const py::object detections = k.get("detections");
    if (detections.is_none()) throw InputError("localize", 0, "detections", "give detections, or video or images");
    rc.detections = detections_arg(detections, "detections");
    rc.detections_source = source_name(detections, "detections");
  }
  k.finish();
  check_valid(rc.validate(),
              {{"poses.fps", "fps"}, {"poses.first_frame_time_s", "first_frame_time_s"}, {"poses.frame_times", "frame_times"},
               {"poses.time_offset_s", "time_offset_s"}, {"poses.sync", "sync"}, {"poses.wind_mps", "wind_mps"},
               {"poses.baselines", "baselines"}, {"localize.target", "target"}, {"localize.frames", "frames"},
               {"localize.pixel_sigma", "pixel_sigma"}},
              "localize");
  RunRecord record;
  try {
    py::gil_scoped_release nogil;
    record = flyloc::run(rc);
  } catch (const InputError& e) {
    as_keyword_error(e, "localize");
  }
  // The tracks localized, and with pixels every box the detector gave (id -1).
  return py::make_tuple(io::result_to_json(record.result), telemetry_dict(record.telemetry),
                        detections_array(record.tracks),
                        pixels ? py::object(detections_array(record.raw)) : py::object(py::none()));
}

}  // namespace

void bind_localize(py::module_& m) {
  m.def("localize", &localize,
        "localize(**keywords) -> (result JSON text, poses used): flyloc.localize's engine; call flyloc.localize.");
  m.def("method_names", &method_names, "The estimators, in the order of the library's Method enum.");
}

}  // namespace flyloc::python
