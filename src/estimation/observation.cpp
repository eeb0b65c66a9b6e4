#include "flyloc/estimation/observation.hpp"

#include <cmath>

namespace flyloc {

std::string observation_problem(const Observation& o) {
  if (!std::isfinite(o.time_s)) return "the time is not finite";
  if (!o.T_world_cam.t.allFinite()) return "the camera position is not finite";
  if (!o.T_world_cam.R.allFinite()) return "the camera rotation is not finite";
  if (!(((o.T_world_cam.R.transpose() * o.T_world_cam.R) - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-6)) {
    return "the camera rotation is not a rotation matrix";
  }
  if (!o.b_cam.allFinite() || !(std::abs(o.b_cam.norm() - 1) < 1e-9)) return "the bearing is not a unit vector";
  if (!o.cov_b_cam.allFinite()) return "the bearing covariance is not finite";
  if (!o.pixel.allFinite()) return "the pixel is not finite";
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
  if (o) o->box = box;
  return o;
}

}  // namespace flyloc
