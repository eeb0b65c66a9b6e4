// flyloc.Result.to_html: the localization report (report/html.hpp) of a result, as
// `flyloc localize --report` writes it, with the frames of a video or images and a truth file.
#include <pybind11/stl.h>

#include <fmt/format.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "common.hpp"
#include "convert.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/io/result_json.hpp"
#include "flyloc/report/html.hpp"

namespace flyloc::python {
namespace {

std::string report_html(const py::kwargs& kwargs) {
  Kwargs k("to_html", kwargs);
  const LocalizeResult result = io::parse_result(k.req<std::string>("text"), "<result>");
  const py::object telemetry = k.get("telemetry"), camera = k.get("camera"), tracks = k.get("tracks"),
                   raw = k.get("raw_detections");
  const Telemetry poses = telemetry.is_none() ? Telemetry{} : telemetry_arg(telemetry, "telemetry", std::nullopt);
  std::optional<CameraModel> cam;
  if (!camera.is_none()) cam = camera_arg(camera, "camera");
  const std::vector<Detection> track_boxes = tracks.is_none() ? std::vector<Detection>{} : detections_arg(tracks, "tracks");
  const std::vector<Detection> raw_boxes = raw.is_none() ? std::vector<Detection>{} : detections_arg(raw, "raw_detections");
  report::LocalizationReportInput in{.result = result, .telemetry = poses};
  in.camera = cam ? &*cam : nullptr;
  in.detections = track_boxes;
  in.raw_detections = raw_boxes;
  in.subtitle = k.opt<std::string>("subtitle").value_or("");
  if (const auto title = k.opt<std::string>("title")) in.title = *title;
  report::ReportSources sources;
  sources.video = k.opt<std::string>("video").value_or("");
  sources.images = k.opt<std::string>("images").value_or("");
  sources.fps = k.opt<double>("fps").value_or(sources.fps);
  sources.truth = k.opt<std::string>("truth").value_or("");
  for (const auto& [what, file] : {std::pair<const char*, const std::string&>{"video", sources.video},
                                   {"images", sources.images}, {"truth", sources.truth}}) {
    if (!file.empty()) in.inputs.emplace_back(what, file);
  }
  if ((!sources.video.empty() || !sources.images.empty()) && !cam) {
    throw InputError("to_html", 0, "camera", "draws the frames' boxes through the camera: give it with video or images");
  }
  if (!sources.video.empty() && !sources.images.empty()) {
    throw InputError("to_html", 0, "images", "give either video or images, not both");
  }
  k.finish();
  check_valid(sources.validate(), {{"fps", "fps"}, {"video", "video"}, {"images", "images"}, {"truth", "truth"}}, "to_html");
  py::gil_scoped_release nogil;  // reading and encoding the frames
  return report::localization_report_html(in, sources);
}

}  // namespace

void bind_report(py::module_& m) {
  m.def("report_html", &report_html,
        "report_html(**keywords) -> the localization report's HTML text: flyloc.Result.to_html's engine.");
}

}  // namespace flyloc::python
