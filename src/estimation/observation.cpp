#include "flyloc/estimation/observation.hpp"

#include <cmath>

#include "model.hpp"

namespace flyloc {

std::string observation_problem(const Observation& o) {
  if (detail::plainly_valid(o)) return {};
  if (!std::isfinite(o.time_s)) return "the time is not finite";
  if (!o.T_world_cam.t.allFinite()) return "the camera position is not finite";
  if (!o.T_world_cam.R.allFinite()) return "the camera rotation is not finite";
  if (!(((o.T_world_cam.R.transpose() * o.T_world_cam.R) - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-6)) {
    return "the camera rotation is not a rotation matrix";
  }
  if (!o.b_cam.allFinite() || !(std::abs(o.b_cam.norm() - 1) < 1e-9)) return "the bearing is not a unit vector";
  if (!o.cov_b_cam.allFinite()) return "the bearing covariance is not finite";
  if (!o.pixel.allFinite()) return "the pixel is not finite";
  if (o.box_rays && !(o.box_rays->center.allFinite() && std::isfinite(o.box_rays->top_y) &&
                      std::isfinite(o.box_rays->bottom_y) && o.box_rays->sigma > 0 &&
                      std::isfinite(o.box_rays->sigma) && o.box_rays->bottom_y > o.box_rays->top_y)) {
    return "the box edges are not finite, or the bottom is not below the top";
  }
  if (o.agl_m && !(std::isfinite(*o.agl_m) && *o.agl_m >= 0)) return "the height above ground is not a finite number >= 0";
  return {};
}

std::optional<Observation> make_observation(const CameraModel& camera, const Pose3& T_world_cam,
                                            int frame, double time_s, const Vec2& pixel,
                                            double sigma_px) {
  Mat32 J_b_px;
  const auto b = camera.bearing(pixel, &J_b_px);
  if (!b) return std::nullopt;
  Observation o;
  o.frame = frame;
  o.time_s = time_s;
  o.T_world_cam = T_world_cam;
  o.b_cam = *b;
  o.cov_b_cam = sigma_px * sigma_px * J_b_px * J_b_px.transpose();
  o.pixel = pixel;
  return o;
}

std::optional<Observation> make_observation(const CameraModel& camera, const Pose3& T_world_cam,
                                            int frame, double time_s, const Box& box,
                                            double sigma_px) {
  auto o = make_observation(camera, T_world_cam, frame, time_s, box.center(), sigma_px);
  if (!o) return o;
  o->box = box;
  // The upright-object cue reads the top and bottom edges at the centre column (docs/math.md §11).
  const auto normalized = [&](const Vec2& px) -> std::optional<Vec2> {
    const auto b = camera.bearing(px);
    if (!b || !((*b).z() > 1e-6)) return std::nullopt;
    return Vec2(b->x() / b->z(), b->y() / b->z());
  };
  const double u = box.center().x();
  const auto c = normalized(box.center());
  const auto top = normalized({u, box.top});
  const auto bottom = normalized({u, box.top + box.height});
  if (c && top && bottom && (*bottom).y() > (*top).y()) {
    o->box_rays = BoxRays{*c, top->y(), bottom->y(), sigma_px / std::sqrt(camera.fx() * camera.fy())};
  }
  return o;
}

}  // namespace flyloc
