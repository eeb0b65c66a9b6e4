#include "flyloc/pipeline/localize.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>

#include "flyloc/core/error.hpp"
#include "flyloc/geodesy/local_frame.hpp"

namespace flyloc {

std::string LocalizeOptions::validate() const {
  if (!(pixel_sigma > 0) || !std::isfinite(pixel_sigma)) return "pixel_sigma must be positive and finite";
  if (target && *target == 0) return "target must be a target id (>= 1, or -1)";
  if (agl_m && !(*agl_m >= 0 && std::isfinite(*agl_m))) {
    return "agl_m must be a finite height above the ground, >= 0 m";
  }
  return estimate.validate();
}

namespace {

// A box must lie in the camera's image, up to kBoxMarginFraction of its size past a border (boxes
// clipped at the edge). Anything else is a detection of another camera or a corrupt row. The
// same conditions as box_fits_image, one by one for the message.
void check_box(const LocalizeInput& in, const Detection& d) {
  const Box& b = d.box;
  const double w = in.camera.width(), h = in.camera.height();
  const double mx = 0.5 + kBoxMarginFraction * w, my = 0.5 + kBoxMarginFraction * h;
  const auto fail = [&](const char* field, const std::string& why) {
    throw InputError(in.detections_source, d.source_line, d.source_line > 0 ? field : "",
                     fmt::format("the box (left {}, top {}, width {}, height {}) {} the camera's {}x{} "
                                 "image (frame {})",
                                 b.left, b.top, b.width, b.height, why, in.camera.width(),
                                 in.camera.height(), d.frame));
  };
  if (!(b.width > 0) || !std::isfinite(b.width)) fail("bb_width", "has no width in");
  if (!(b.height > 0) || !std::isfinite(b.height)) fail("bb_height", "has no height in");
  if (!(b.left >= -mx) || !(b.left <= w - 0.5)) fail("bb_left", "starts outside");
  if (!(b.top >= -my) || !(b.top <= h - 0.5)) fail("bb_top", "starts outside");
  if (!(b.left + b.width <= w + mx - 1.0)) fail("bb_width", "extends past the right border of");
  if (!(b.top + b.height <= h + my - 1.0)) fail("bb_height", "extends past the bottom border of");
}

}  // namespace

bool box_fits_image(const CameraModel& camera, const Box& b) {
  const double w = camera.width(), h = camera.height();
  const double mx = 0.5 + kBoxMarginFraction * w, my = 0.5 + kBoxMarginFraction * h;
  return b.width > 0 && std::isfinite(b.width) && b.height > 0 && std::isfinite(b.height) && b.left >= -mx &&
         b.left <= w - 0.5 && b.top >= -my && b.top <= h - 0.5 && b.left + b.width <= w + mx - 1.0 &&
         b.top + b.height <= h + my - 1.0;
}

std::vector<Observation> observations_for(const LocalizeInput& in, int id, double pixel_sigma,
                                          std::optional<double> agl_m) {
  // One detection per frame: for id -1 (unassociated) keep the most confident.
  std::map<int, const Detection*> best;
  for (const auto& d : in.detections) {
    if (d.id != id) continue;
    auto [it, fresh] = best.emplace(d.frame, &d);
    if (!fresh) {
      if (id != -1) {
        throw InputError(in.detections_source, d.source_line, "id",
                         fmt::format("target {} is detected twice in frame {}", id, d.frame));
      }
      if (d.confidence > it->second->confidence) it->second = &d;
    }
  }
  std::vector<Observation> obs;
  for (const auto& [frame, d] : best) {
    const CameraSample* s = in.telemetry.find(frame);
    if (!s) {
      throw InputError(in.detections_source, d->source_line, "frame",
                       fmt::format("frame {} has no telemetry row", frame));
    }
    check_box(in, *d);
    auto o = make_observation(in.camera, s->T_world_cam, frame, s->time_s, d->box, pixel_sigma);
    if (!o) {
      throw InputError(in.detections_source, d->source_line, "bb_left",
                       fmt::format("the box centre ({:.1f}, {:.1f}) lies outside the valid region of the "
                                   "camera's distortion model (its ray does not map back to it within "
                                   "{} px)",
                                   d->box.center().x(), d->box.center().y(), kUndistortRoundTripPx));
    }
    o->confidence = d->confidence;
    o->agl_m = s->agl_m ? s->agl_m : agl_m;
    obs.push_back(std::move(*o));
  }
  return obs;
}

ReferenceFrame reference_at(const CameraSample& s) { return {s.frame, s.time_s, s.T_world_cam.t}; }

LocalizeResult localize(const LocalizeInput& in, const LocalizeOptions& options) {
  if (const auto bad = options.validate(); !bad.empty()) throw InputError(bad);
  LocalizeResult result;
  result.origin = in.telemetry.origin;

  std::vector<int> ids;
  for (const auto& d : in.detections) ids.push_back(d.id);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  if (options.target) {
    if (!std::binary_search(ids.begin(), ids.end(), *options.target)) {
      throw InputError("", 0, "target", fmt::format("no detections of target {}", *options.target));
    }
    ids = {*options.target};
  }

  EstimateOptions est = options.estimate;
  if (options.at_frame) {
    const CameraSample* s = in.telemetry.find(*options.at_frame);
    if (!s) {
      throw InputError("", 0, "at_frame",
                       fmt::format("frame {} has no telemetry row", *options.at_frame));
    }
    est.reference = reference_at(*s);
  }
  std::optional<LocalFrame> geo;
  if (in.telemetry.origin) geo.emplace(*in.telemetry.origin);

  for (int id : ids) {
    TargetResult t;
    t.id = id;
    const auto obs = observations_for(in, id, options.pixel_sigma, options.agl_m);
    t.detections = static_cast<int>(obs.size());
    t.estimate = flyloc::estimate(options.method, obs, est);
    if (t.estimate.ok() && geo) t.geodetic = geo->to_geodetic(t.estimate.state.position);
    result.targets.push_back(std::move(t));
  }
  return result;
}

}  // namespace flyloc
