// flyloc.simulate (the scenario as `flyloc simulate` builds it from its flags, then sim::simulate)
// and flyloc.crlb (the library's Cramer-Rao bounds on a target's observations).
#include <pybind11/stl.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "common.hpp"
#include "convert.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/estimation/crlb.hpp"
#include "flyloc/estimation/estimators.hpp"
#include "flyloc/io/scenario_json.hpp"
#include "flyloc/pipeline/localize.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::python {
namespace {

// cli::scenario_from (apps/flyloc/common.cpp): a preset or a scenario, the paper geometry's
// parameters, then the overrides; validated.
sim::Scenario scenario_of(Kwargs& k) {
  const std::string fn = k.function();
  const auto preset = k.req<std::string>("preset");
  const auto path = k.opt<std::string>("scenario_path");
  const auto text = k.opt<std::string>("scenario_json");
  const auto direction_deg = k.opt<double>("direction_deg"), depth_m = k.opt<double>("depth_m"),
             speed_mps = k.opt<double>("speed_mps");
  const bool toward = k.opt<bool>("toward").value_or(false), brief = k.opt<bool>("brief").value_or(false);
  const bool paper_params = direction_deg || depth_m || speed_mps || toward || brief;
  sim::Scenario sc;
  if (path || text) {
    if (paper_params) throw InputError(fn, 0, "scenario", "the paper-geometry keywords apply to the paper presets only");
    sc = path ? io::read_scenario_file(*path) : io::parse_scenario_json(*text, "<scenario>");
  } else {
    const auto base = sim::preset(preset);
    if (!base) {
      throw InputError(fn, 0, "preset", fmt::format("unknown preset '{}' (one of: {})", preset, fmt::join(sim::preset_names(), ", ")));
    }
    sc = *base;
    if (paper_params) {
      if (preset.rfind("paper", 0) != 0) {
        throw InputError(fn, 0, "preset", "direction_deg, depth_m, speed_mps, toward and brief apply to the paper presets only");
      }
      sim::PaperPreset p;
      if (preset.size() > 6) p.direction_deg = std::stod(preset.substr(6));  // "paper-30"
      if (direction_deg) p.direction_deg = *direction_deg;
      if (depth_m) p.depth_m = *depth_m;
      if (speed_mps) p.speed_mps = *speed_mps;
      p.toward = toward;
      p.brief_profile = brief;
      check_valid(p.validate(), {{"direction_deg", "direction_deg"}, {"depth_m", "depth_m"}, {"speed_mps", "speed_mps"}}, fn);
      sc = sim::paper_scenario(p);
    }
  }
  if (const auto seed = k.opt<std::uint64_t>("seed")) sc.seed = *seed;
  const auto pixel_sigma = k.opt<double>("pixel_sigma"), dropout = k.opt<double>("dropout");
  if (pixel_sigma) sc.measurement.pixel_sigma = *pixel_sigma;
  if (dropout) sc.measurement.dropout_probability = *dropout;
  if (const auto origin = geodetic_arg(k.get("origin"), fn, "origin")) sc.origin = origin;
  // A bad value of a keyword names the keyword; one from the preset or file, its field.
  const std::string bad = sc.validate();
  if (bad.rfind("measurement.pixel_sigma ", 0) == 0 && pixel_sigma) check_valid(bad, {{"measurement.pixel_sigma", "pixel_sigma"}}, fn);
  if (bad.rfind("measurement.dropout_probability ", 0) == 0 && dropout) {
    check_valid(bad, {{"measurement.dropout_probability", "dropout"}}, fn);
  }
  check_valid(bad, {}, path ? *path : text ? "<scenario>" : fn);
  return sc;
}

py::dict simulate(const py::kwargs& kwargs) {
  Kwargs k("simulate", kwargs);
  const sim::Scenario sc = scenario_of(k);
  k.finish();
  sim::SimulationOutput out;
  {
    py::gil_scoped_release nogil;
    out = sim::simulate(sc);
  }
  py::dict d;
  d["camera"] = camera_dict(out.camera);
  d["telemetry"] = telemetry_dict(out.telemetry);
  d["true_telemetry"] = telemetry_dict(out.true_telemetry);
  d["detections"] = detections_array(out.detections);
  d["truth"] = truth_array(out.truth);
  py::array_t<std::int64_t> false_boxes({static_cast<py::ssize_t>(out.false_detections.size()), py::ssize_t{2}});
  auto w = false_boxes.mutable_unchecked<2>();
  for (std::size_t i = 0; i < out.false_detections.size(); ++i) {
    w(static_cast<py::ssize_t>(i), 0) = out.false_detections[i].first;
    w(static_cast<py::ssize_t>(i), 1) = out.false_detections[i].second;
  }
  d["false_detections"] = false_boxes;
  d["scenario_json"] = io::scenario_to_json(sc);
  return d;
}

bool upright(Method m) { return takes_cues(m); }  // static, bearing-angle, ground, auto

py::object crlb(const py::kwargs& kwargs) {
  Kwargs k("crlb", kwargs);
  const std::string fn = k.function();
  const auto name = k.req<std::string>("method");
  const auto method = parse_method(name);
  if (!method) {
    throw InputError(fn, 0, "method", fmt::format("unknown method '{}' (one of: {})", name, fmt::join(method_names(), ", ")));
  }
  const double pixel_sigma = k.req<double>("pixel_sigma");
  if (!(pixel_sigma > 0 && std::isfinite(pixel_sigma))) throw InputError(fn, 0, "pixel_sigma", "must be positive");
  const auto min_rcond = k.req<double>("min_rcond");
  const py::object camera_obj = k.get("camera"), detections_obj = k.get("detections");
  const CameraModel camera = camera_arg(camera_obj, "camera");
  const Telemetry telemetry = telemetry_arg(k.get("telemetry"), "telemetry", std::nullopt);
  const std::vector<Detection> detections = detections_arg(detections_obj, "detections");
  const std::string det_source = source_name(detections_obj, "detections");
  auto target = k.opt<int>("target");
  if (!target) {
    std::map<int, int> ids;
    for (const Detection& d : detections) ++ids[d.id];
    if (ids.size() != 1) throw InputError(fn, 0, "target", fmt::format("the detections hold {} ids: give target", ids.size()));
    target = ids.begin()->first;
  }
  const auto agl_m = k.opt<double>("agl_m");
  EstimateOptions options;
  if (k.given("size_prior_m")) {
    const auto v = k.req<std::vector<double>>("size_prior_m");
    if (v.size() != 2 || !(v[0] > 0 && v[1] > 0 && std::isfinite(v[0]) && std::isfinite(v[1]))) {
      throw InputError(fn, 0, "size_prior_m", "must be (mean, sigma): two positive numbers of metres");
    }
    options.size_prior_m = Vec2(v[0], v[1]);
  }
  const auto height_m = k.opt<double>("height_m");
  if (!upright(*method)) {
    for (const char* key : {"height_m", "agl_m", "size_prior_m"}) {
      if (k.given(key)) throw InputError(fn, 0, key, fmt::format("is a cue of the upright-object methods; method {} uses the bearings alone", name));
    }
  } else if (!(height_m && *height_m > 0 && std::isfinite(*height_m))) {
    throw InputError(fn, 0, "height_m", fmt::format("method {} bounds the upright-object model: give the object's height, m", name));
  }
  std::vector<Observation> obs = observations_for({camera, telemetry, detections, det_source}, *target, pixel_sigma, agl_m);
  if (const auto frames = k.opt<std::vector<int>>("frames")) {
    std::erase_if(obs, [&](const Observation& o) { return std::find(frames->begin(), frames->end(), o.frame) == frames->end(); });
  }
  if (obs.empty()) throw InputError(fn, 0, "target", fmt::format("target {} has no observations", *target));
  TargetState truth;
  truth.frame = obs.back().frame;
  truth.time_s = obs.back().time_s;
  if (const auto t = k.opt<double>("time_s")) {
    if (upright(*method) && *t != truth.time_s) {
      throw InputError(fn, 0, "time_s", "the upright-object bound is at the last observation's time");
    }
    truth.time_s = *t;
  }
  const auto vec3 = [&](const char* key) {
    const auto v = k.req<std::vector<double>>(key);
    if (v.size() != 3) throw InputError(fn, 0, key, "must have 3 values");
    return Vec3(v[0], v[1], v[2]);
  };
  truth.position = vec3("position");
  truth.velocity = vec3("velocity");
  k.finish();
  std::optional<Mat6> bound;
  {
    py::gil_scoped_release nogil;
    bound = upright(*method) ? upright_crlb(*method, truth, *height_m, obs, options) : flyloc::crlb(truth, obs, min_rcond);
  }
  if (!bound) return py::none();
  return matrix_array(*bound);
}

}  // namespace

void bind_sim(py::module_& m) {
  m.def("simulate", &simulate, "simulate(**keywords) -> dict: flyloc.simulate's engine; call flyloc.simulate.");
  m.def("crlb", &crlb, "crlb(**keywords) -> ndarray | None: flyloc.crlb's engine; call flyloc.crlb.");
  m.def("preset_names", &sim::preset_names, "The simulator's named scenarios (docs/simulator.md).");
}

}  // namespace flyloc::python
