#include "flyloc/estimation/observation.hpp"

namespace flyloc {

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
