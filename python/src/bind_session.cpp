// flyloc.Session: the library's RunSession (pipeline/session.hpp) from Python, for a live camera:
// poses, frames (numpy images) or detections pushed as they arrive, each push answering with the
// estimate lines (flyloc.estimate/1) of the frames it posed, finish() giving localize()'s result.
// The RunSession's programmer checks (a push it has no use for, a push after finish) are guarded
// here, so that no Python call can reach them.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "common.hpp"
#include "convert.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/core/frame.hpp"
#include "flyloc/io/estimate_lines.hpp"
#include "flyloc/io/result_json.hpp"
#include "flyloc/pipeline/session.hpp"
#include "localize_keywords.hpp"

namespace flyloc::python {
namespace {

constexpr const char* kFn = "Session";

class PySession {
 public:
  explicit PySession(const py::kwargs& kwargs) {
    Kwargs k(kFn, kwargs);
    config_.localize = localize_options(k);
    const py::object camera = k.get("camera");
    camera_ = camera_arg(camera, "camera");
    config_.camera = &camera_;
    config_.camera_source = source_name(camera, "camera");
    const std::optional<Geodetic> origin = geodetic_arg(k.get("origin"), kFn, "origin");
    const std::optional<std::string> sync_given = k.opt<std::string>("sync");
    const std::string sync = sync_given.value_or("frame");
    if (sync != "frame" && sync != "time") throw InputError(kFn, 0, "sync", fmt::format("unknown sync '{}' (frame, time)", sync));
    PoseConfig& p = config_.poses;
    const py::object telemetry = k.get("telemetry"), gps = k.get("gps"), attitude = k.get("attitude");
    if (gps.is_none() != attitude.is_none()) {
      throw InputError(kFn, 0, gps.is_none() ? "attitude" : "gps", "gps (positions) and attitude (orientations) go together");
    }
    streams_ = k.opt<bool>("streams").value_or(!gps.is_none());
    if (!streams_ && !gps.is_none()) {
      throw InputError(kFn, 0, "streams", "gps and attitude are streams: drop streams=False");
    }
    const auto offset = k.opt<double>("time_offset_s");
    if (streams_) {
      // Positions and attitudes at their own rates (an autopilot sends them apart), each
      // interpolated at the frame times: given up front, pushed, or both.
      if (!telemetry.is_none()) {
        throw InputError(kFn, 0, "telemetry", "gives one pose per frame; with streams the poses come as gps and attitude");
      }
      if (sync_given && *sync_given == "frame") {
        throw InputError(kFn, 0, "sync", "streams are interpolated at the frame times: drop sync='frame'");
      }
      TelemetryStreams st;
      if (!gps.is_none()) st = streams_arg(gps, attitude, origin);
      st.origin = origin;
      if (gps.is_none()) st.position_source = "<pushed positions>";
      if (attitude.is_none()) st.attitude_source = "<pushed attitudes>";
      p.streams = std::move(st);
      p.source = p.streams->position_source;
      p.sync = FrameSync::kTime;
      origin_ = origin;
    } else {
      p.per_frame = telemetry.is_none() ? Telemetry{} : telemetry_arg(telemetry, "telemetry", origin);
      if (telemetry.is_none()) p.per_frame->origin = origin;
      p.source = telemetry.is_none() ? "<pushed poses>" : source_name(telemetry, "telemetry");
      p.sync = sync == "time" ? FrameSync::kTime : FrameSync::kFrame;
      if (offset && p.sync == FrameSync::kFrame) throw InputError(kFn, 0, "time_offset_s", "the time offset needs sync='time'");
      origin_ = p.per_frame->origin;
    }
    p.time_offset_s = offset.value_or(0.0);
    pixels_ = k.opt<bool>("pixels").value_or(true);
    if (pixels_) {
      const detection::DetectorOptions d = detector_options(k, false);
      {
        py::gil_scoped_release nogil;  // a DNN loads its model
        detector_ = detection::make_detector(d);
      }
      PixelConfig px;
      px.detector = detector_.get();
      px.detector_name = d.kind;
      px.restrict_to_predictions = !k.opt<bool>("full_frame").value_or(false);
      px.source = "<pushed frames>";
      config_.pixels = px;
    } else {
      for (const char* key : {"detector", "model", "min_height_px", "full_frame"}) {
        if (k.given(key)) {
          throw InputError(kFn, 0, key, "configures detecting and tracking pushed frames; with pixels=False the "
                                        "pushed detections are localized as they are");
        }
      }
      config_.detections = std::vector<Detection>{};
      config_.detections_source = "<pushed detections>";
    }
    SessionOptions so;
    so.max_window_frames = k.opt<int>("window_frames").value_or(kStreamWindowFrames);
    so.solve_every = k.opt<int>("solve_every").value_or(1);
    k.finish();
    check_valid(config_.validate_session(), {{"localize.target", "target"}, {"localize.pixel_sigma", "pixel_sigma"}}, kFn);
    check_valid(so.validate(), {{"max_window_frames", "window_frames"}, {"solve_every", "solve_every"}}, kFn);
    session_ = std::make_unique<RunSession>(config_, so);
  }

  py::list push_pose(int frame, double time_s, const py::object& position, const py::object& ypr_deg,
                     const py::object& R_world_cam, const py::object& quaternion, const py::object& agl_m) {
    open("push_pose");
    const CameraSample pose = one_row("pose", frame, time_s, position, ypr_deg, R_world_cam, quaternion, agl_m);
    return answers([&] { return session_->push_pose(pose); });
  }

  // A sample of the position stream (streams=True); checked as push_pose checks its position.
  py::list push_position(double time_s, const py::object& position, const py::object& agl_m) {
    open("push_position");
    if (!streams_) throw InputError(kFn, 0, "streams", "push_position needs a session on streams (streams=True)");
    const CameraSample one = one_row("position", 1, time_s, position, py::make_tuple(0.0, 0.0, 0.0), py::none(),
                                     py::none(), agl_m);
    PositionSample s;
    s.time_s = one.time_s;
    s.p_world = one.T_world_cam.t;
    s.agl_m = one.agl_m;
    return answers([&] { return session_->push_position(s); });
  }

  // A sample of the attitude stream: one of ypr_deg, R_world_cam, quaternion.
  py::list push_attitude(double time_s, const py::object& ypr_deg, const py::object& R_world_cam,
                         const py::object& quaternion) {
    open("push_attitude");
    if (!streams_) throw InputError(kFn, 0, "streams", "push_attitude needs a session on streams (streams=True)");
    const CameraSample one = one_row("attitude", 1, time_s, py::make_tuple(0.0, 0.0, 0.0), ypr_deg, R_world_cam,
                                     quaternion, py::none());
    AttitudeSample a;
    a.time_s = one.time_s;
    if (quaternion.is_none()) {
      a.q_world_cam = Quat(one.T_world_cam.R).normalized();
    } else {
      // The quaternion itself, normalized as the stream files' readers do (one_row checked it):
      // through R and back it would differ from theirs in the last bits.
      const auto q = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(quaternion);
      const auto u = q.unchecked<1>();
      a.q_world_cam = Quat(u(0), u(1), u(2), u(3)).normalized();
    }
    return answers([&] { return session_->push_attitude(a); });
  }

  py::list push_frame(const py::array& image, int frame, double time_s) {
    open("push_frame");
    if (!pixels_) throw InputError(kFn, 0, "pixels", "push_frame needs a session on pixels (pixels=True)");
    const auto img = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(image);
    if (!img || img.ndim() != 3 || img.shape(2) != 3) {
      throw InputError("push_frame", 0, "image", "must be an (H, W, 3) array of 8-bit BGR pixels");
    }
    Frame f;
    f.index = frames_++;
    f.frame = frame;
    f.time_s = time_s;
    f.image = ImageBGR(static_cast<int>(img.shape(1)), static_cast<int>(img.shape(0)));
    std::copy(img.data(), img.data() + img.size(), f.image.data.begin());
    return answers([&] { return session_->push_frame(f); });
  }

  py::list push_detections(int frame, double time_s, const py::object& boxes) {
    open("push_detections");
    if (pixels_) throw InputError(kFn, 0, "pixels", "push_detections needs a session on detections (pixels=False)");
    std::vector<Detection> dets = boxes.is_none() ? std::vector<Detection>{} : detections_arg(boxes, "detections");
    for (std::size_t i = 0; i < dets.size(); ++i) {
      if (dets[i].frame != frame) {
        throw InputError("<detections>", static_cast<int>(i) + 1, "frame",
                         fmt::format("frame {} in a push of frame {}", dets[i].frame, frame));
      }
    }
    FrameTime ft;
    ft.frame = frame;
    ft.time_s = time_s;
    return answers([&] { return session_->push_detections(ft, dets); });
  }

  py::list close_poses() {
    open("close_poses");
    closed_ = true;
    return answers([&] { return session_->close_poses(); });
  }

  py::tuple finish() {
    open("finish");
    finished_ = true;
    RunRecord record;
    {
      py::gil_scoped_release nogil;
      record = session_->finish();
    }
    return py::make_tuple(io::result_to_json(record.result), telemetry_dict(record.telemetry),
                          detections_array(record.tracks),
                          pixels_ ? py::object(detections_array(record.raw)) : py::object(py::none()));
  }

  [[nodiscard]] int frames_posed() const { return session_->frames_posed(); }
  [[nodiscard]] int frames_waiting() const { return session_->frames_waiting(); }

 private:
  // One row of a telemetry dict, checked as telemetry_arg checks a whole one (a stream sample's
  // frame number is unused).
  CameraSample one_row(const char* source, int frame, double time_s, const py::object& position,
                       const py::object& ypr_deg, const py::object& R_world_cam, const py::object& quaternion,
                       const py::object& agl_m) const {
    py::dict row;
    row["frame"] = std::vector<int>{frame};
    row["time_s"] = std::vector<double>{time_s};
    row["position"] = py::make_tuple(position);
    if (!ypr_deg.is_none()) row["ypr_deg"] = py::make_tuple(ypr_deg);
    if (!R_world_cam.is_none()) row["R_world_cam"] = py::make_tuple(R_world_cam);
    if (!quaternion.is_none()) row["quaternion"] = py::make_tuple(quaternion);
    if (!agl_m.is_none()) row["agl_m"] = py::make_tuple(agl_m);
    return telemetry_arg(row, source, origin_).samples.front();
  }

  void open(const char* what) const {
    if (finished_) throw InputError(kFn, 0, what, "the session is finished: it takes nothing after finish()");
    const std::string_view w(what);
    if (closed_ && (w == "push_pose" || w == "push_position" || w == "push_attitude")) {
      throw InputError(kFn, 0, what, "the poses are closed (close_poses): no pose can come after");
    }
    if (closed_ && std::string_view(what) == "close_poses") {
      throw InputError(kFn, 0, what, "the poses are already closed");
    }
  }
  // The estimate lines of a push, made with the GIL released.
  template <class Push>
  py::list answers(Push&& push) {
    std::vector<std::string> lines;
    {
      py::gil_scoped_release nogil;
      for (const StreamEstimate& e : push()) lines.push_back(io::estimate_line_json(e));
    }
    py::list out;
    for (const std::string& l : lines) out.append(py::str(l));
    return out;
  }

  CameraModel camera_;
  RunConfig config_;
  std::optional<Geodetic> origin_;
  std::unique_ptr<detection::Detector> detector_;
  std::unique_ptr<RunSession> session_;
  bool pixels_ = true, streams_ = false, closed_ = false, finished_ = false;
  int frames_ = 0;
};

}  // namespace

void bind_session(py::module_& m) {
  py::class_<PySession>(m, "Session", "flyloc.Session's engine; use flyloc.Session.")
      .def(py::init<const py::kwargs&>())
      .def("push_pose", &PySession::push_pose, py::arg("frame"), py::arg("time_s"), py::arg("position"),
           py::arg("ypr_deg") = py::none(), py::arg("R_world_cam") = py::none(), py::arg("quaternion") = py::none(),
           py::arg("agl_m") = py::none())
      .def("push_position", &PySession::push_position, py::arg("time_s"), py::arg("position"),
           py::arg("agl_m") = py::none())
      .def("push_attitude", &PySession::push_attitude, py::arg("time_s"), py::arg("ypr_deg") = py::none(),
           py::arg("R_world_cam") = py::none(), py::arg("quaternion") = py::none())
      .def("push_frame", &PySession::push_frame, py::arg("image"), py::arg("frame"), py::arg("time_s"))
      .def("push_detections", &PySession::push_detections, py::arg("frame"), py::arg("time_s"),
           py::arg("detections") = py::none())
      .def("close_poses", &PySession::close_poses)
      .def("finish", &PySession::finish)
      .def_property_readonly("frames_posed", &PySession::frames_posed)
      .def_property_readonly("frames_waiting", &PySession::frames_waiting);
}

}  // namespace flyloc::python
