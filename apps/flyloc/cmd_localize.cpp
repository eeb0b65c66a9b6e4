// flyloc localize: camera + telemetry (or baselines) + detections -> result JSON.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <map>
#include <memory>

#include "common.hpp"
#include "localize_stream.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/core/rotation.hpp"
#include "flyloc/io/camera_file.hpp"
#include "flyloc/io/detections.hpp"
#include "flyloc/io/result_json.hpp"
#include "flyloc/detection/make_detector.hpp"
#include "flyloc/io/frames.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/geo_output.hpp"
#include "flyloc/io/telemetry.hpp"
#include "flyloc/flightlog/read.hpp"
#include "flyloc/flightlog/live.hpp"
#include "flyloc/flightlog/telemetry.hpp"
#include "flyloc/pipeline/live.hpp"
#include "flyloc/pipeline/run.hpp"
#include "flyloc/report/html.hpp"

namespace flyloc::cli {
namespace {

struct LocalizeArgs {
  std::string camera, telemetry, baselines, direction = "left", detections, out;
  std::string origin;
  EstimateFlags est;  // --method, --frames, --at-frame, --pixel-sigma, --loss, ... (common.hpp)
  // Telemetry at its own rates (docs/formats.md, "Telemetry streams"): the two streams, and the
  // frame times (a frames file, or --fps with --first-frame-time-s).
  std::string gps, attitude, frame_times;
  std::optional<double> fps, first_frame_time_s;  // --fps also times --images (default 5)
  std::optional<std::string> sync;                // frame | time; default below
  std::optional<double> time_offset_s;            // camera clock minus telemetry clock (default 0)
  // A flight log as the pose source (docs/formats.md, "Flight logs"), with the camera's mounting.
  std::string ulog, tlog, dataflash, dji_srt, camera_mount, camera_attitude = "auto", tlog_clock = "receive";
  bool agl_from_log = false;  // the log's height above home as the camera's height above the ground
  // Live MAVLink telemetry as the pose source (docs/cli.md, "localize --mavlink").
  std::string mavlink;
  std::optional<double> mavlink_timeout_s;  // default kMavlinkTimeoutS
  // Pixels in: a video or images, a detector, the tracker.
  std::string video, images, detector = "hog", model, detections_out, target = "all";
  double min_height_px = 60.0;
  bool full_frame = false;
  bool quiet = false;
  bool stream = false;             // estimate lines per frame (localize_stream.hpp)
  std::string geojson, kml, csv;  // extra outputs (docs/formats.md)
  std::string report, truth;      // HTML report (docs/report.md), truth for its errors
  std::optional<double> wind_mps;  // wind along the flight line, corrects --baselines
};

constexpr double kImagesFps = io::kDefaultImagesFps;  // --fps default for --images
constexpr double kMavlinkTimeoutS = 5.0;  // --mavlink-timeout default

// Which flags give the camera poses: exactly one source, and flags that belong together.
// The flight-log flag given, or empty.
std::string log_flag(const LocalizeArgs& a) {
  for (const auto& [flag, file] : {std::pair<const char*, const std::string&>{"--ulog", a.ulog}, {"--tlog", a.tlog},
                                   {"--dataflash", a.dataflash}, {"--dji-srt", a.dji_srt}}) {
    if (!file.empty()) return flag;
  }
  return {};
}

int log_sources(const LocalizeArgs& a) {
  return !a.ulog.empty() + !a.tlog.empty() + !a.dataflash.empty() + !a.dji_srt.empty() + !a.mavlink.empty();
}

// A flight log or live MAVLink: vehicle telemetry made camera poses, interpolated at frame times.
std::string vehicle_flag(const LocalizeArgs& a) { return !a.mavlink.empty() ? "--mavlink" : log_flag(a); }

void check_pose_flags(const LocalizeArgs& a) {
  const int sources =
      !a.telemetry.empty() + !a.baselines.empty() + (!a.gps.empty() || !a.attitude.empty()) + log_sources(a);
  constexpr const char* kSources = "--telemetry, --baselines, --gps and --attitude, a flight log (--ulog, "
                                   "--tlog, --dataflash, --dji-srt) or --mavlink";
  if (sources == 0) throw InputError("--telemetry", 0, "", fmt::format("camera poses are needed: give {}", kSources));
  if (sources > 1) {
    const std::string flag = !vehicle_flag(a).empty() ? vehicle_flag(a) : !a.baselines.empty() ? "--baselines" : "--gps";
    throw InputError(flag, 0, "", fmt::format("give one source of camera poses: {}", kSources));
  }
  if (!vehicle_flag(a).empty() && a.sync == "frame") {
    throw InputError("--sync", 0, "", fmt::format("{} is interpolated at the frame times: drop --sync frame", vehicle_flag(a)));
  }
  if (a.gps.empty() != a.attitude.empty()) {
    throw InputError(a.gps.empty() ? "--attitude" : "--gps", 0, "",
                     "--gps (positions) and --attitude (orientations) go together");
  }
  if (a.direction != "left" && a.direction != "right") {
    throw InputError("--direction", 0, "", "must be left or right");
  }
  if (a.sync && *a.sync != "frame" && *a.sync != "time") {
    throw InputError("--sync", 0, "", fmt::format("unknown sync '{}' (frame, time)", *a.sync));
  }
  if (a.time_offset_s && !std::isfinite(*a.time_offset_s)) throw InputError("--time-offset-s", 0, "", "must be finite");
  if (a.wind_mps && !std::isfinite(*a.wind_mps)) throw InputError("--wind-mps", 0, "", "must be finite");
  if (a.fps && !(*a.fps > 0 && std::isfinite(*a.fps))) {
    throw InputError("--fps", 0, "", "must be a positive number of frames per second");
  }
  if (a.first_frame_time_s && !std::isfinite(*a.first_frame_time_s)) {
    throw InputError("--first-frame-time-s", 0, "", "must be finite");
  }
  const bool pixels = !a.video.empty() || !a.images.empty();
  if (!a.video.empty() && !a.frame_times.empty()) {
    throw InputError("--frame-times", 0, "", "gives the capture times of --images or --detections; a --video has its own");
  }
  if (!a.images.empty() && !a.frame_times.empty()) {
    if (a.fps) throw InputError("--fps", 0, "", "give either --frame-times or --fps, not both");
    if (vehicle_flag(a).empty() && a.sync != "time") {
      throw InputError("--frame-times", 0, "", "times the images for interpolated poses: add --sync time, or give a "
                                               "flight log");
    }
  }
  if (pixels && vehicle_flag(a).empty() && (!a.gps.empty() || (!a.frame_times.empty() && a.images.empty()) ||
                                        a.first_frame_time_s)) {
    throw InputError(!a.gps.empty() ? "--gps" : !a.frame_times.empty() ? "--frame-times" : "--first-frame-time-s",
                     0, "", "works with --detections; with --video or --images give --telemetry "
                            "(and --sync time to interpolate it)");
  }
}

// The detections path interpolates streams at frame times when given streams or frame times, or
// --sync time; it matches telemetry rows by frame number otherwise.
bool interpolates(const LocalizeArgs& a) {
  const bool by_time = !a.gps.empty() || !a.frame_times.empty() || !vehicle_flag(a).empty();
  if (by_time && a.sync == "frame") {
    throw InputError("--sync", 0, "", "--gps/--attitude and --frame-times interpolate by time: drop --sync frame");
  }
  const bool yes = by_time || a.sync == "time";
  if (!yes && (a.fps || a.first_frame_time_s || a.time_offset_s)) {
    throw InputError(a.fps ? "--fps" : a.first_frame_time_s ? "--first-frame-time-s" : "--time-offset-s", 0, "",
                     "frame times and the time offset are for interpolated telemetry: add --sync "
                     "time (or give --gps and --attitude)");
  }
  if (yes && !a.baselines.empty()) {
    throw InputError("--baselines", 0, "", "baselines are per frame; interpolating needs --telemetry, "
                                           "or --gps and --attitude");
  }
  return yes;
}

std::optional<Geodetic> origin_flag(const LocalizeArgs& a) {
  if (a.origin.empty()) return std::nullopt;
  return parse_origin(a.origin, "--origin");
}

// The file the camera poses came from, for messages.
std::string pose_source(const LocalizeArgs& a) {
  for (const std::string* f : {&a.telemetry, &a.gps, &a.ulog, &a.tlog, &a.dataflash, &a.dji_srt, &a.mavlink}) {
    if (!f->empty()) return *f;
  }
  return a.baselines;
}

// --camera-mount yaw,pitch,roll in degrees (docs/formats.md, "Camera poses from a flight log"):
// yaw clockwise from the nose, pitch up, roll about the optical axis.
vehicle::CameraMount parse_camera_mount(const std::string& text) {
  const std::vector<double> v = parse_numbers(text, 3, "--camera-mount", "yaw,pitch,roll in degrees");
  if (std::abs(v[1]) > 90) throw InputError("--camera-mount", 0, "", fmt::format("pitch {} is outside [-90, 90] degrees", v[1]));
  // CameraMount's yaw turns counter-clockwise (toward the left wing), the flag's clockwise.
  return {.yaw_rad = -deg2rad(v[0]), .pitch_rad = deg2rad(v[1]), .roll_rad = deg2rad(v[2])};
}

// The flight log's camera-pose streams, and what they rest on for the record.
TelemetryStreams log_streams(const LocalizeArgs& a, std::vector<std::string>& notes) {
  const std::string flag = log_flag(a);
  flightlog::LogReadOptions read;
  if (a.tlog_clock != "receive" && a.tlog_clock != "boot") {
    throw InputError("--tlog-clock", 0, "", fmt::format("unknown clock '{}' (receive, boot)", a.tlog_clock));
  }
  read.tlog.clock = a.tlog_clock == "boot" ? flightlog::TlogClock::kBoot : flightlog::TlogClock::kReceive;
  const flightlog::LogFormat format = flag == "--ulog"        ? flightlog::LogFormat::kUlog
                                      : flag == "--tlog"      ? flightlog::LogFormat::kTlog
                                      : flag == "--dataflash" ? flightlog::LogFormat::kDataflash
                                                              : flightlog::LogFormat::kDjiSrt;
  const FlightLog log = flightlog::read_flight_log(format, pose_source(a), read);
  flightlog::LogPoseOptions o;
  if (!a.camera_mount.empty()) o.mount = parse_camera_mount(a.camera_mount);
  if (a.camera_attitude == "auto") o.attitude = flightlog::CameraAttitudeSource::kAuto;
  else if (a.camera_attitude == "gimbal") o.attitude = flightlog::CameraAttitudeSource::kGimbal;
  else if (a.camera_attitude == "mount") o.attitude = flightlog::CameraAttitudeSource::kMount;
  else throw InputError("--camera-attitude", 0, "", fmt::format("unknown source '{}' (auto, gimbal, mount)", a.camera_attitude));
  o.origin = origin_flag(a);
  o.agl_from_relative_alt = a.agl_from_log;
  flightlog::LogPoseSummary summary;
  TelemetryStreams streams = flightlog::telemetry_from_log(log, o, &summary);
  if (summary.attitude_source != "mount" && !a.camera_mount.empty()) {
    throw InputError("--camera-mount", 0, "", fmt::format("the camera's attitude comes from the gimbal samples of {}; "
                                                          "add --camera-attitude mount to use the mount instead",
                                                          pose_source(a)));
  }
  notes.push_back("camera attitude: " + (summary.attitude_source == "mount"
                                             ? fmt::format("mount {}", a.camera_mount.empty() ? "0,0,0" : a.camera_mount) +
                                                   " (yaw,pitch,roll deg)"
                                             : summary.attitude_source));
  notes.insert(notes.end(), log.notes.begin(), log.notes.end());
  return streams;
}

// The files that give the camera poses, read; how they are matched to the frames is the
// pipeline's (pipeline/run.hpp).
PoseConfig pose_config(const LocalizeArgs& a, bool pixels) {
  PoseConfig p;
  if (!a.mavlink.empty()) {  // the streams arrive during the run (pipeline/live.hpp)
    p.streams = TelemetryStreams{};
    p.sync = FrameSync::kTime;
    p.time_offset_s = a.time_offset_s.value_or(0.0);
    p.source = a.mavlink;
    if (pixels) return p;
    if (!a.frame_times.empty() && a.fps) throw InputError("--fps", 0, "", "give either --frame-times or --fps, not both");
    if (a.first_frame_time_s && !a.fps) throw InputError("--first-frame-time-s", 0, "", "goes with --fps");
    if (a.frame_times.empty() && !a.fps) {
      throw InputError("--frame-times", 0, "", "--mavlink poses are matched by time: give each frame's time on the "
                                               "receive clock (UNIX s) with --frame-times FILE, or --fps F with "
                                               "--first-frame-time-s T");
    }
    if (!a.frame_times.empty()) p.frame_times = io::read_frame_times(a.frame_times);
    p.frame_times_source = a.frame_times.empty() ? "--fps" : a.frame_times;
    p.fps = a.fps;
    p.first_frame_time_s = a.first_frame_time_s;
    return p;
  }
  if (pixels && !log_flag(a).empty()) {  // the frames bring their own times
    p.streams = log_streams(a, p.notes);
    p.sync = FrameSync::kTime;
    p.time_offset_s = a.time_offset_s.value_or(0.0);
    p.source = pose_source(a);
    return p;
  }
  const io::TelemetryReadOptions read{.origin = origin_flag(a)};
  const bool by_time = !pixels && interpolates(a);
  if (by_time) {
    if (!a.frame_times.empty() && a.fps) throw InputError("--fps", 0, "", "give either --frame-times or --fps, not both");
    if (a.first_frame_time_s && !a.fps) throw InputError("--first-frame-time-s", 0, "", "goes with --fps");
    if (a.frame_times.empty() && !a.fps) {
      throw InputError("--frame-times", 0, "", "interpolating the telemetry needs each frame's time: "
                                               "give --frame-times FILE or --fps F");
    }
    // Streams may leave the position or the attitude of a row empty.
    p.streams = !log_flag(a).empty() ? log_streams(a, p.notes)
                : a.gps.empty()      ? io::read_telemetry_streams(a.telemetry, io::StreamContent::kBoth, read)
                                     : io::read_telemetry_streams(a.gps, a.attitude, read);
    p.sync = FrameSync::kTime;
    if (!a.frame_times.empty()) p.frame_times = io::read_frame_times(a.frame_times);
    p.frame_times_source = a.frame_times.empty() ? "--fps" : a.frame_times;
    p.fps = a.fps;
    p.first_frame_time_s = a.first_frame_time_s;
  } else if (!a.gps.empty()) {
    throw InputError("--gps", 0, "", "--gps and --attitude are interpolated at frame times: "
                                     "give --frame-times or --fps");
  } else if (!a.telemetry.empty()) {
    p.per_frame = io::read_telemetry(a.telemetry, read);
  } else {
    const bool left = a.direction == "left";
    p.per_frame = io::read_baselines(a.baselines, left ? FlightSide::kLeft : FlightSide::kRight);
    p.per_frame->origin = origin_flag(a);
    p.baselines = true;
    p.wind_mps = a.wind_mps;
    p.flight_direction = left ? Vec3(-1, 0, 0) : Vec3(1, 0, 0);
  }
  if (pixels) {
    const std::string sync = a.sync.value_or("frame");
    p.sync = sync == "time" ? FrameSync::kTime : FrameSync::kFrame;
    if (p.sync == FrameSync::kFrame && a.time_offset_s) {
      throw InputError("--time-offset-s", 0, "", "the time offset needs --sync time");
    }
  }
  p.time_offset_s = a.time_offset_s.value_or(0.0);
  p.source = pose_source(a);
  return p;
}

// A flag that cannot take effect in the combination given is an error, not silently ignored.
void check_applicable(const LocalizeArgs& a, const CLI::App& c) {
  const bool pixels = !a.video.empty() || !a.images.empty();
  if (!pixels) {
    for (const char* flag : {"--detector", "--model", "--min-height-px", "--full-frame", "--detections-out"}) {
      reject_if_given(c, flag, "configures detecting and tracking in --video or --images; --detections are "
                               "localized as they are");
    }
  } else {
    if (a.detector != "dnn") reject_if_given(c, "--model", "is the ONNX model of --detector dnn");
    if (a.detector != "hog" && a.detector != "haar") {
      reject_if_given(c, "--min-height-px", fmt::format("is the smallest person --detector hog or haar looks "
                                                        "for; --detector {} has no such setting", a.detector));
    }
    if (!a.video.empty()) reject_if_given(c, "--fps", "gives the frame times of --images; a --video has its own");
    if (!a.video.empty() && io::is_live_video(a.video)) {
      reject_if_given(c, "--report", "reads the --video again for its frames, and a live camera or stream cannot be "
                                     "read twice: write --detections-out and run flyloc report on a recording");
    }
  }
  if (vehicle_flag(a).empty()) {
    for (const char* flag : {"--camera-mount", "--camera-attitude", "--agl-from-log"}) {
      reject_if_given(c, flag, "makes the camera's attitude from a flight log (--ulog, --tlog, --dataflash, "
                               "--dji-srt) or --mavlink; --telemetry and --gps/--attitude give the camera's own "
                               "attitude");
    }
  }
  if (a.mavlink.empty()) {
    reject_if_given(c, "--mavlink-timeout", "bounds the wait for --mavlink telemetry");
  } else {
    if (!a.video.empty() && !io::is_live_video(a.video)) {
      throw InputError("--video", 0, "", "is a recorded file, on its own clock; --mavlink telemetry is live: give a "
                                         "camera device or stream URL, or record a tlog and give --tlog");
    }
    if (!a.video.empty()) reject_if_given(c, "--time-offset-s", "is measured by flyloc for a live --video with --mavlink");
    if (!a.images.empty() && a.frame_times.empty()) {
      throw InputError("--images", 0, "", "with --mavlink needs --frame-times: each image's time on the receive clock "
                                          "(UNIX s)");
    }
    if (a.mavlink_timeout_s && !(*a.mavlink_timeout_s > 0 && std::isfinite(*a.mavlink_timeout_s))) {
      throw InputError("--mavlink-timeout", 0, "", "must be a positive number of seconds");
    }
  }
  if (a.tlog.empty()) reject_if_given(c, "--tlog-clock", "chooses the clock of a --tlog");
  if (a.baselines.empty()) {
    reject_if_given(c, "--direction", "is the flight direction of --baselines; --telemetry and --gps give the "
                                      "camera's pose");
    reject_if_given(c, "--wind-mps", "corrects calibrated --baselines for the wind; measured positions "
                                     "(--telemetry, --gps) already include it");
  } else {
    reject_if_given(c, "--sync", "chooses how --telemetry is matched to the frames; --baselines are per frame");
  }
  if (a.report.empty()) reject_if_given(c, "--truth", "is read for --report");
}

// The geo formats need the WGS84 tie: fail before any work or any file.
void check_geo_flags(const LocalizeArgs& a, const Telemetry& telemetry) {
  if (telemetry.origin) return;  // io::geo_origin's tie
  for (const auto& [flag, file] : {std::pair<const char*, const std::string&>{"--geojson", a.geojson}, {"--kml", a.kml}}) {
    if (!file.empty()) {
      throw InputError(flag, 0, "", "needs a geodetic origin: give telemetry with lat_deg/lon_deg/alt_m or --origin");
    }
  }
}

// The same checks for pose streams, before any frame is read: their WGS84 tie and agl_m.
void check_stream_pose_flags(const LocalizeArgs& a, const CLI::App& c, const TelemetryStreams& streams) {
  Telemetry tie;
  tie.origin = streams.origin;
  check_geo_flags(a, tie);
  check_ground_flags(a.est, c, std::any_of(streams.positions.begin(), streams.positions.end(),
                                           [](const PositionSample& s) { return s.agl_m.has_value(); }),
                     pose_source(a));
}

// A live --video's frames on the receive clock of --mavlink (UNIX s): its capture clock (steady, 0 at
// the first frame) plus the UNIX time the first frame was returned at, so the first frame's decoding
// (milliseconds) is the error.
class ReceiveClockFrames : public FrameSource {
 public:
  explicit ReceiveClockFrames(std::unique_ptr<FrameSource> frames) : frames_(std::move(frames)) {}
  std::optional<Frame> next() override {
    std::optional<Frame> f = frames_->next();
    if (!f) return f;
    if (!offset_s_) {
      const auto now = std::chrono::system_clock::now().time_since_epoch();
      offset_s_ = std::chrono::duration<double>(now).count() - f->time_s;
    }
    f->time_s += *offset_s_;
    return f;
  }
  [[nodiscard]] std::optional<int> count() const override { return frames_->count(); }
  [[nodiscard]] int dropped() const override { return frames_->dropped(); }

 private:
  std::unique_ptr<FrameSource> frames_;
  std::optional<double> offset_s_;
};

// The --mavlink pose source, with the flight-log flags that make camera poses.
std::unique_ptr<flightlog::MavlinkPoseSource> open_mavlink(const LocalizeArgs& a) {
  flightlog::MavlinkPoseOptions o;
  o.endpoint = a.mavlink;
  if (!a.camera_mount.empty()) o.poses.mount = parse_camera_mount(a.camera_mount);
  if (a.camera_attitude == "auto" || a.camera_attitude == "mount") o.poses.attitude = flightlog::CameraAttitudeSource::kMount;
  else if (a.camera_attitude == "gimbal") o.poses.attitude = flightlog::CameraAttitudeSource::kGimbal;
  else throw InputError("--camera-attitude", 0, "", fmt::format("unknown source '{}' (auto, gimbal, mount)", a.camera_attitude));
  o.poses.origin = origin_flag(a);
  o.poses.agl_from_relative_alt = a.agl_from_log;
  return std::make_unique<flightlog::MavlinkPoseSource>(o);
}

// How a live run ended, on stderr (the result is on stdout or in --out).
void report_live(const LocalizeArgs& a, const flightlog::MavlinkPoseSource& live, const LiveSummary& s) {
  if (a.quiet) return;
  std::fprintf(stderr, "flyloc: %s: %d positions, %d camera attitudes (%s) from system %d; %d frames%s\n",
               a.mavlink.c_str(), s.positions, s.attitudes, live.attitude_source().c_str(), live.stats().sysid,
               s.frames_pushed,
               s.telemetry_stopped ? fmt::format(", then no telemetry for {:g} s: {} frames not localized",
                                                 a.mavlink_timeout_s.value_or(kMavlinkTimeoutS), s.frames_left)
                                         .c_str()
                                   : "");
}

void run(const LocalizeArgs& a, const CLI::App& c) {
  check_applicable(a, c);
  if (a.stream) check_stream_flags(c, a.target == "auto");
  const bool json_to_stdout = a.out.empty() || a.out == "-";
  check_output_files({{"--out", json_to_stdout ? "" : a.out}, {"--detections-out", a.detections_out},
                      {"--geojson", a.geojson}, {"--kml", a.kml}, {"--csv", a.csv}, {"--report", a.report}});
  RunConfig rc;
  rc.localize = localize_options(a.est, c);
  if (a.target == "auto") {
    rc.longest_track_only = true;
  } else if (a.target != "all") {
    const auto ids = parse_int_list(a.target, "--target");
    if (ids.size() != 1) throw InputError("--target", 0, "", "give one id, auto or all");
    rc.localize.target = ids[0];
  }
  check_valid(rc.localize.validate(), {{"target", "--target"}});
  check_pose_flags(a);

  const CameraModel camera = io::read_camera_file(a.camera);
  rc.camera = &camera;
  rc.camera_source = a.camera;
  const bool pixels = !a.video.empty() || !a.images.empty();
  rc.poses = pose_config(a, pixels);
  if (!a.truth.empty()) rc.extra_sources.push_back({"truth", a.truth});
  std::unique_ptr<detection::Detector> detector;
  std::unique_ptr<FrameSource> frames;
  if (pixels) {
    if (!a.mavlink.empty()) {
      // checked on the record: the poses arrive during the run
    } else if (rc.poses.streams) {  // before minutes of frames
      check_stream_pose_flags(a, c, *rc.poses.streams);
    } else {
      check_geo_flags(a, *rc.poses.per_frame);
      check_ground_flags(a.est, c, *rc.poses.per_frame, pose_source(a));
    }
    if (!a.video.empty() && !a.images.empty()) {
      throw InputError("--images", 0, "", "give either --video or --images, not both");
    }
    if (!a.detections.empty() && a.detector != "mot") {
      throw InputError("--detections", 0, "", "with --video or --images the detections come from "
                                              "the detector; use --detector mot to replay a file");
    }
    detection::DetectorOptions d;
    d.kind = a.detector;
    d.hog.min_height_px = a.min_height_px;
    d.haar.min_height_px = a.min_height_px;
    d.dnn.model_path = a.model;
    if (a.detector == "mot") {
      if (a.detections.empty()) throw InputError("--detections", 0, "", "--detector mot replays --detections");
      d.mot = io::read_detections(a.detections);
    }
    check_valid(d.validate(), {{"kind", "--detector"}, {"hog.min_height_px", "--min-height-px"},
                               {"haar.min_height_px", "--min-height-px"}, {"dnn.model_path", "--model"}},
                "--detector");
    detector = detection::make_detector(d);
    if (!a.video.empty()) {
      frames = io::open_video(a.video);
      if (!a.mavlink.empty()) frames = std::make_unique<ReceiveClockFrames>(std::move(frames));
    } else if (!a.frame_times.empty()) {
      frames = io::open_images(a.images, io::read_frame_times(a.frame_times), a.frame_times);
    } else {
      frames = io::open_images(a.images, a.fps.value_or(kImagesFps));
    }
    PixelConfig px;
    px.frames = frames.get();
    px.detector = detector.get();
    px.detector_name = a.detector;
    px.restrict_to_predictions = !a.full_frame;
    px.source = a.video.empty() ? a.images : a.video;
    rc.pixels = px;
  } else {
    if (a.detections.empty()) {
      throw InputError("--detections", 0, "", "give --detections, or --video / --images");
    }
    rc.detections = io::read_detections(a.detections);
    rc.detections_source = a.detections;
  }
  check_valid(rc.validate(), {{"poses.fps", "--fps"}, {"poses.first_frame_time_s", "--first-frame-time-s"},
                              {"poses.frame_times", "--frame-times"}, {"poses.time_offset_s", "--time-offset-s"},
                              {"poses.sync", "--sync"}, {"poses.wind_mps", "--wind-mps"},
                              {"poses.baselines", "--baselines"}, {"localize.target", "--target"},
                              {"longest_track_only", "--target"}},
              "localize");
  // A live video's frames that waited past its queue (the detector slower than the camera).
  const auto report_dropped = [&] {
    if (frames && frames->dropped() > 0 && !a.quiet) {
      std::fprintf(stderr, "flyloc: %s: %d frames dropped: detection was slower than the camera\n", a.video.c_str(),
                   frames->dropped());
    }
  };
  std::unique_ptr<flightlog::MavlinkPoseSource> live;
  LiveRunOptions live_options;
  if (!a.mavlink.empty()) {
    live = open_mavlink(a);
    live_options.telemetry_timeout_s = a.mavlink_timeout_s.value_or(kMavlinkTimeoutS);
    live_options.session.stream = a.stream;
    if (a.stream) {
      write_stream(rc, *live, live_options, json_to_stdout ? "" : a.out, a.detections_out, a.quiet);
      return report_dropped();
    }
  }
  if (a.stream && pixels) {
    write_stream(rc, json_to_stdout ? "" : a.out, a.detections_out, a.quiet);
    return report_dropped();
  }
  if (a.stream) {
    const Telemetry poses = detection_poses(rc);
    check_geo_flags(a, poses);
    check_ground_flags(a.est, c, poses, pose_source(a));
    return write_stream({camera, poses, *rc.detections, a.detections}, rc.localize, json_to_stdout ? "" : a.out,
                        a.quiet);
  }
  RunRecord record;
  if (live) {
    LiveSummary summary;
    record = run_live(rc, *live, live_options, {}, &summary);
    report_live(a, *live, summary);
  } else {
    Progress progress("localize");
    record = flyloc::run(rc, [&](int done, int total) { progress.update(done, total); });
  }
  report_dropped();
  if (!pixels || live) {
    check_geo_flags(a, record.telemetry);
    check_ground_flags(a.est, c, record.telemetry, pose_source(a));
  }
  // Every output file appears only if all of them could be written (docs/cli.md, "Outputs").
  io::OutputTransaction files;
  const LocalizeResult& result = record.result;
  const Telemetry& telemetry = record.telemetry;
  if (pixels) {
    if (!a.detections_out.empty()) files.add(a.detections_out, io::detections_to_csv(record.tracks));
    if (result.targets.empty() && !a.quiet) {
      std::fprintf(stderr, "flyloc: no target was tracked in %d frames (%zu detections)\n", record.frames,
                   record.raw.size());
    }
  }
  if (!json_to_stdout) files.add(a.out, io::result_to_json(result));
  if (!a.geojson.empty()) files.add(a.geojson, io::result_to_geojson(result, telemetry));
  if (!a.kml.empty()) files.add(a.kml, io::result_to_kml(result, telemetry));
  if (!a.csv.empty()) files.add(a.csv, io::result_to_csv(result));
  if (!a.report.empty()) {
    report::LocalizationReportInput ri{.result = result, .telemetry = telemetry};
    ri.camera = &camera;
    ri.detections = record.tracks;
    ri.raw_detections = record.raw;
    ri.subtitle = fmt::format("flyloc localize, method {}", a.est.method);
    for (const auto& [what, file] : {std::pair<std::string, std::string>{"camera", a.camera},
                                     {"telemetry", a.telemetry}, {"baselines", a.baselines},
                                     {"gps", a.gps}, {"attitude", a.attitude}, {"ulog", a.ulog},
                                     {"tlog", a.tlog}, {"dataflash", a.dataflash}, {"dji-srt", a.dji_srt},
                                     {"detections", a.detections}, {"video", a.video},
                                     {"images", a.images}, {"truth", a.truth}}) {
      if (!file.empty()) ri.inputs.emplace_back(what, file);
    }
    Progress progress("report");
    files.add(a.report, report::localization_report_html(
                            ri, {.video = a.video, .images = a.images, .fps = a.fps.value_or(kImagesFps),
                                 .truth = a.truth},
                            [&](int d, int n) { progress.update(d, n); }));
  }
  files.commit();
  if (json_to_stdout) {
    std::fputs(io::result_to_json(result).c_str(), stdout);
  } else if (!a.quiet) {
    std::fputs(result_table(result).c_str(), stdout);
  }
}

}  // namespace

void add_localize(CLI::App& app) {
  auto a = std::make_shared<LocalizeArgs>();
  auto* c = app.add_subcommand("localize", "Localize the targets of a detections file (docs/cli.md)");
  c->add_option("--camera", a->camera, "camera file (OpenCV YAML or paper model)")->required();
  c->add_option("--telemetry", a->telemetry,
                "telemetry CSV: camera pose per frame; with --sync time or frame times, streams "
                "(rows may leave the position or the attitude empty)");
  c->add_option("--baselines", a->baselines, "paper-style baselines CSV instead of telemetry");
  c->add_option("--direction", a->direction, "flight direction with --baselines: left|right")
      ->capture_default_str();
  c->add_option("--gps", a->gps, "position stream CSV (time_s + x/y/z or lat/lon/alt), with --attitude");
  c->add_option("--attitude", a->attitude,
                "attitude stream CSV (time_s + quaternion or yaw/pitch/roll), with --gps");
  c->add_option("--ulog", a->ulog, "PX4 ULog (.ulg) as the pose source (docs/formats.md, \"Flight logs\")");
  c->add_option("--tlog", a->tlog, "MAVLink telemetry log (.tlog) as the pose source");
  c->add_option("--dataflash", a->dataflash, "ArduPilot DataFlash log (.bin) as the pose source");
  c->add_option("--dji-srt", a->dji_srt, "DJI video subtitles (.SRT, next to the video) as the pose source");
  c->add_option("--camera-mount", a->camera_mount,
                "camera on the airframe with a flight log: yaw,pitch,roll deg (yaw right, pitch up; default 0,0,0)");
  c->add_option("--camera-attitude", a->camera_attitude,
                "with a flight log: auto (its gimbal if any, else the mount), gimbal or mount")->capture_default_str();
  c->add_flag("--agl-from-log", a->agl_from_log,
              "with a flight log: its height above home as the camera's height above the ground (flat ground)");
  c->add_option("--mavlink", a->mavlink,
                "live MAVLink telemetry as the pose source: udp://[host]:port (listen) or udpout://host:port; "
                "poses on the receive clock (UNIX s), frames timed on it (docs/cli.md)");
  c->add_option("--mavlink-timeout", a->mavlink_timeout_s,
                "with --mavlink: stop after this many seconds without telemetry (default 5)");
  c->add_option("--tlog-clock", a->tlog_clock,
                "--tlog sample times: receive (the ground station's UNIX stamps) or boot (time_boot_ms)")
      ->capture_default_str();
  c->add_option("--frame-times", a->frame_times, "frames CSV (frame,time_s): frame times on the camera clock");
  c->add_option("--first-frame-time-s", a->first_frame_time_s,
                "with --fps: the camera time of frame 1 (default 0)");
  c->add_option("--detections", a->detections, "MOTChallenge detections CSV");
  c->add_option("--video", a->video, "video file: detect, track and localize every confirmed track");
  c->add_option("--images", a->images, "images glob instead of a video, e.g. 'run/frames/*.png'");
  c->add_option("--fps", a->fps,
                "frame rate: frame times of --images (default 5), or of the detections' frames "
                "(time = first-frame-time + (frame - 1) / fps)");
  c->add_option("--detector", a->detector, "hog|haar|dnn|mot")->capture_default_str();
  c->add_option("--model", a->model, "ONNX model for --detector dnn");
  c->add_option("--min-height-px", a->min_height_px, "smallest person to detect, px")->capture_default_str();
  c->add_option("--detections-out", a->detections_out, "write the tracked detections (MOT)");
  c->add_option("--sync", a->sync,
                "match frames to telemetry by frame or time (default frame; time with --gps or "
                "--frame-times)");
  c->add_option("--time-offset-s", a->time_offset_s,
                "camera clock minus telemetry clock, s: telemetry time = frame time - offset");
  c->add_flag("--full-frame", a->full_frame, "search every frame whole (no predicted regions)");
  c->add_option("--out", a->out, "result JSON file (default: JSON to stdout)");
  add_estimate_flags(*c, a->est);
  c->add_option("--target", a->target, "all, auto (the longest track) or one id")->capture_default_str();
  c->add_option("--origin", a->origin, "geodetic origin lat,lon,alt of the local ENU frame");
  c->add_option("--geojson", a->geojson,
                "also write the result as GeoJSON (needs a geodetic origin)");
  c->add_option("--kml", a->kml, "also write the result as KML (needs a geodetic origin)");
  c->add_option("--csv", a->csv, "also write the result as CSV, one row per target");
  c->add_option("--report", a->report,
                "also write a self-contained HTML report: map, targets, frames (docs/report.md)");
  c->add_option("--truth", a->truth, "truth CSV: the report shows the errors against it");
  c->add_option("--wind-mps", a->wind_mps,
                "wind along the flight line, m/s (positive: tail wind): corrects --baselines by "
                "the paper's multiplier, b + w t");
  c->add_flag("--quiet", a->quiet, "no table on stdout when --out is given");
  c->add_flag("--stream", a->stream,
              "one JSON line per frame per target (flyloc.estimate/1), each target re-solved on its "
              "recent frames as they arrive (--detections, --video or --images)");
  c->callback([a, c] {
    with_field_flags({{"target", "--target"}, {"at_frame", "--at-frame"}, {"images", "--images"}, {"fps", "--fps"},
                      {"endpoint", "--mavlink"}},
                     [&] { run(*a, *c); });
  });
}

}  // namespace flyloc::cli
