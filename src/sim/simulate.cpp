// Targets, measurements and telemetry: docs/simulator.md sec. 3-5.
#include <algorithm>
#include <cmath>

#include "flyloc/core/check.hpp"
#include "flyloc/core/rotation.hpp"
#include "flyloc/sim/scenario.hpp"
#include "random.hpp"
#include "target_path.hpp"

namespace flyloc::sim {
namespace {

std::vector<TargetOptions> sorted_by_id(std::vector<TargetOptions> targets) {
  std::sort(targets.begin(), targets.end(),
            [](const TargetOptions& a, const TargetOptions& b) { return a.id < b.id; });
  return targets;
}

std::vector<detail::TargetPath> make_paths(const Scenario& sc,
                                           const std::vector<TargetOptions>& targets) {
  const double t_end = frame_time(sc.flight, sc.flight.first_frame + sc.flight.num_frames - 1);
  std::vector<detail::TargetPath> paths;
  paths.reserve(targets.size());
  for (const auto& t : targets) paths.emplace_back(t, sc.seed, 0.0, t_end);
  return paths;
}

void check_valid(const Scenario& sc) {
  const std::string problem = sc.validate();
  FLYLOC_CHECK(problem.empty(), problem.c_str());
}

// Box entirely inside the image, whose edges are at -0.5 and size - 0.5 (pixel centres at 0..).
bool inside(const CameraModel& cam, const Box& b) {
  return b.left >= -0.5 && b.top >= -0.5 && b.left + b.width <= cam.width() - 0.5 &&
         b.top + b.height <= cam.height() - 0.5;
}

// Reported poses: per frame three position draws, then three attitude draws (always drawn, so the
// streams do not depend on which noise is switched on).
std::vector<CameraSample> reported(std::vector<CameraSample> samples, const Scenario& sc) {
  detail::Rng rng(sc.seed, detail::Stream::kTelemetry, 0);
  const double sp = sc.measurement.position_noise_m;
  const double sa = deg2rad(sc.measurement.attitude_noise_deg);
  for (auto& s : samples) {
    const Vec3 dp(rng.normal(), rng.normal(), rng.normal());
    const Vec3 w = sa * Vec3(rng.normal(), rng.normal(), rng.normal());
    s.T_world_cam.t += sp * dp;
    if (w.norm() > 0) s.T_world_cam.R *= Eigen::AngleAxisd(w.norm(), w.normalized()).matrix();
  }
  return samples;
}

}  // namespace

std::vector<TruthRow> simulate_truth(const Scenario& sc) {
  check_valid(sc);
  const auto targets = sorted_by_id(sc.targets);
  const auto paths = make_paths(sc, targets);
  std::vector<TruthRow> rows;
  rows.reserve(static_cast<std::size_t>(sc.flight.num_frames) * targets.size());
  for (int i = 0; i < sc.flight.num_frames; ++i) {
    const int frame = sc.flight.first_frame + i;
    const double t = frame_time(sc.flight, frame);
    for (std::size_t k = 0; k < targets.size(); ++k) {
      const auto st = paths[k].at(t);
      rows.push_back({frame, targets[k].id, t, st.p, st.v});
    }
  }
  return rows;
}

SimulationOutput simulate(const Scenario& sc) {
  check_valid(sc);
  SimulationOutput out;
  out.camera = sc.camera;
  out.true_telemetry.samples = simulate_flight(sc.flight);
  out.true_telemetry.origin = sc.origin;
  out.telemetry.samples = reported(out.true_telemetry.samples, sc);
  out.telemetry.origin = sc.origin;
  out.truth = simulate_truth(sc);

  const auto targets = sorted_by_id(sc.targets);
  std::vector<detail::Rng> rngs, false_rngs;  // the second: false detections, their own stream
  for (const auto& t : targets) {
    rngs.emplace_back(sc.seed, detail::Stream::kMeasurement, t.id);
    false_rngs.emplace_back(sc.seed, detail::Stream::kFalseDetection, t.id);
  }
  const CameraModel& cam = sc.camera;
  const MeasurementOptions& m = sc.measurement;
  // Truth rows are frame-major in id order, like the loops below.
  auto truth = out.truth.begin();
  for (const auto& pose : out.true_telemetry.samples) {
    const Pose3 T_cam_world = pose.T_world_cam.inverse();
    for (std::size_t k = 0; k < targets.size(); ++k, ++truth) {
      // Five draws per target and frame, visible or not: width, height, u, v, dropout.
      auto& rng = rngs[k];
      const double kw = 1 + m.box_size_sigma * rng.normal();
      const double kh = 1 + m.box_size_sigma * rng.normal();
      const Vec2 noise(rng.normal(), rng.normal());
      const bool dropped = rng.uniform() < m.dropout_probability;
      const double bottom_noise = m.edge_noise ? rng.normal() : 0.0;  // a sixth draw, only then
      // Three more per target and frame, visible or not, from the false-detection stream: whether
      // the box is replaced, then its left and top (uniform over the placements inside the image).
      auto& false_rng = false_rngs[k];
      const bool replaced = false_rng.uniform() < m.false_detection_probability;
      const double u_left = false_rng.uniform();
      const double u_top = false_rng.uniform();

      const Vec3 p_cam = T_cam_world * truth->p_world;
      if (!(p_cam.z() > 0)) continue;
      // The box's height is the image distance of the upright object's top and bottom (centre
      // -+ H/2 world up) through the full attitude: a pitched camera foreshortens it. Its centre
      // stays the centre's image, the point the bearings are of.
      const Vec3 half_up(0, 0, targets[k].height_m / 2);
      const Vec3 top_cam = T_cam_world * (truth->p_world + half_up);
      const Vec3 bottom_cam = T_cam_world * (truth->p_world - half_up);
      if (!(top_cam.z() > 0) || !(bottom_cam.z() > 0)) continue;
      const auto px = cam.project(p_cam);
      const auto pt = cam.project(top_cam), pb = cam.project(bottom_cam);
      if (!px || !pt || !pb || kw <= 0 || kh <= 0) continue;  // a size draw at or below zero: no box
      const double w = cam.fx() * targets[k].width_m / p_cam.z() * kw;
      const double h = (pb->y() - pt->y()) * kh;
      if (!(h > 0)) continue;  // seen from above or below its ends: no upright box
      const Vec2 c = *px + m.pixel_sigma * noise;
      Box box{c.x() - w / 2, c.y() - h / 2, w, h};
      if (m.edge_noise) {
        box.height += m.pixel_sigma * (bottom_noise - noise.y());  // the top keeps noise.y
        if (!(box.height > 0)) continue;  // the edges crossed: no box to report
      }
      if (m.field_of_view && !inside(cam, box)) continue;
      if (dropped) continue;
      if (replaced) {
        // Edges at -0.5 and size - 0.5. A box larger than the image (possible only without
        // field_of_view) gets the placements that cover it instead: the same formula.
        box.left = -0.5 + u_left * (cam.width() - w);
        box.top = -0.5 + u_top * (cam.height() - h);
        out.false_detections.emplace_back(pose.frame, targets[k].id);
      }
      out.detections.push_back({pose.frame, targets[k].id, box, 1.0, 0});
    }
  }
  return out;
}

}  // namespace flyloc::sim
