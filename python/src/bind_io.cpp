// The readers of the fixed formats (docs/formats.md), returning numpy arrays and dicts.
#include <pybind11/numpy.h>

#include "bindings.hpp"
#include "flyloc/core/error.hpp"
#include "convert.hpp"
#include "flyloc/io/camera_file.hpp"
#include "flyloc/io/detections.hpp"
#include "flyloc/io/frames.hpp"
#include "flyloc/io/geo_output.hpp"
#include "flyloc/io/result_json.hpp"
#include "flyloc/io/telemetry.hpp"
#include "flyloc/io/truth.hpp"

namespace flyloc::python {

void bind_io(py::module_& m) {
  m.def("read_camera", [](const std::string& path) { return camera_dict(io::read_camera_file(path)); }, py::arg("path"),
        "A camera file as a dict {width, height, fx, fy, cx, cy, distortion}.");
  m.def(
      "read_telemetry",
      [](const std::string& path, const py::object& origin) {
        return telemetry_dict(io::read_telemetry(path, {.origin = geodetic_arg(origin, "read_telemetry", "origin")}));
      },
      py::arg("path"), py::arg("origin") = py::none(),
      "A telemetry file as a dict {frame, time_s, position, R_world_cam, ypr_deg[, agl_m], origin}.");
  m.def("read_detections", [](const std::string& path) { return detections_array(io::read_detections(path)); },
        py::arg("path"), "A MOT detections file as an (N, 7) array: frame, id, left, top, width, height, conf.");
  m.def("read_truth", [](const std::string& path) { return truth_array(io::read_truth(path)); }, py::arg("path"),
        "A truth file as an (N, 9) array: frame, id, time_s, x, y, z, vx, vy, vz.");
  m.def("read_frame_times", [](const std::string& path) { return frame_times_array(io::read_frame_times(path)); },
        py::arg("path"), "A frames file as an (N, 2) array: frame, time_s.");
  m.def("read_result", [](const std::string& path) { return io::result_to_json(io::read_result_file(path)); },
        py::arg("path"), "A result file read and checked by the library, written back as result JSON text.");
  m.def(
      "read_image",
      [](const std::string& path) {
        // Through the frame reader (OpenCV's decoder), so that Python needs no image library.
        std::optional<Frame> f = io::open_images(path)->next();
        if (!f) throw InputError(path, 0, "", "no image");
        py::array_t<std::uint8_t> out({py::ssize_t{f->image.height}, py::ssize_t{f->image.width}, py::ssize_t{3}});
        std::copy(f->image.data.begin(), f->image.data.end(), out.mutable_data());
        return out;
      },
      py::arg("path"), "An image file as an (H, W, 3) uint8 array of BGR pixels.");
  m.def(
      "result_output",
      [](const std::string& kind, const std::string& text, const py::object& telemetry) {
        // The result as localize --geojson / --kml / --csv write it; the telemetry (the poses the
        // run used) gives the drone's path and, without the result's own, the geodetic origin.
        const LocalizeResult result = io::parse_result(text, "<result>");
        const Telemetry poses = telemetry.is_none() ? Telemetry{} : telemetry_arg(telemetry, "telemetry", std::nullopt);
        if (kind == "csv") return io::result_to_csv(result);
        if (kind == "geojson") return io::result_to_geojson(result, poses);
        if (kind == "kml") return io::result_to_kml(result, poses);
        throw InputError("result_output", 0, "kind", "must be geojson, kml or csv");
      },
      py::arg("kind"), py::arg("text"), py::arg("telemetry") = py::none(),
      "The result JSON text as GeoJSON, KML or CSV text (kind geojson, kml, csv); see flyloc.Result.to_geojson.");
}

}  // namespace flyloc::python
