#include "flyloc/eval/synthetic_control.hpp"

#include <algorithm>
#include <cmath>

#include "flyloc/core/error.hpp"
#include "flyloc/core/hash.hpp"
#include "flyloc/core/random.hpp"
#include "flyloc/core/rotation.hpp"

namespace flyloc::eval {
namespace {

const Vec3 kUp(0, 0, 1);

// Three standard normals, in order.
Vec3 normal3(SeededRandom& r) {
  const double x = r.normal(), y = r.normal(), z = r.normal();
  return {x, y, z};
}

// The agl of a frame for the ground cue, as localize() takes it: the sample's own, else the option.
std::optional<double> agl_of(const CameraSample& s, std::optional<double> agl_m) {
  return s.agl_m ? s.agl_m : agl_m;
}

// The upper median (the element at n/2 after sorting), as the estimator's aim sigma takes it.
double upper_median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

std::uint64_t control_stream_seed(std::uint64_t seed, const std::string& case_name) {
  return mix64(seed ^ mix64(fnv1a(case_name)));
}

ControlTrajectory control_trajectory(const io::CaseTruth& truth, const Telemetry& telemetry,
                                     std::span<const int> frames, std::optional<double> agl_m,
                                     const std::string& truth_source) {
  if (!truth.dimensions_hwl_m) {
    throw InputError(truth_source, 0, "dimensions_hwl_m",
                     "is missing: the synthetic control needs the object's height and width");
  }
  std::vector<double> t;
  std::vector<Vec3> p;
  for (const auto& f : truth.frames) {
    if (const CameraSample* s = telemetry.find(f.frame)) {
      t.push_back(s->time_s);
      p.push_back(f.position);
    }
  }
  if (t.empty()) throw InputError(truth_source, 0, "frames", "has no frame with a telemetry row");
  const double n = static_cast<double>(t.size());
  double tm = 0;
  Vec3 pm = Vec3::Zero();
  for (std::size_t k = 0; k < t.size(); ++k) {
    tm += t[k];
    pm += p[k];
  }
  tm /= n;
  pm /= n;
  ControlTrajectory tr;
  tr.time_s = tm;
  tr.position = pm;
  tr.height_m = truth.dimensions_hwl_m->x();
  if (truth.is_static != true) {
    double stt = 0;
    Vec3 stp = Vec3::Zero();
    for (std::size_t k = 0; k < t.size(); ++k) {
      stt += (t[k] - tm) * (t[k] - tm);
      stp += (t[k] - tm) * (p[k] - pm);
    }
    if (stt > 0) tr.velocity = stp / stt;
    tr.velocity.z() = 0;  // on the ground: the estimator's moving model with boxes (docs/math.md §11.1)
  }
  // The ground cue's plane (docs/math.md §11.6), over the given frames; the object stands on it.
  double z = 0;
  int used = 0;
  bool ground = !frames.empty();
  for (const int f : frames) {
    const CameraSample* s = telemetry.find(f);
    if (!s) continue;
    const std::optional<double> a = agl_of(*s, agl_m);
    if (!a) {
      ground = false;
      break;
    }
    z += s->T_world_cam.t.z() - *a;
    ++used;
  }
  if (ground && used > 0) {
    tr.position.z() = z / used + 0.5 * tr.height_m;
    tr.on_ground = true;
  }
  return tr;
}

ControlCase make_control_case(const std::string& case_name, const CameraModel& camera, const Telemetry& telemetry,
                              std::span<const Detection> detections, int target_id, const io::CaseTruth& truth,
                              const LocalizeOptions& options, std::uint64_t seed, const std::string& truth_source) {
  std::vector<Detection> dets;
  for (const auto& d : detections) {
    if (d.id == target_id && telemetry.find(d.frame)) dets.push_back(d);
  }
  std::stable_sort(dets.begin(), dets.end(), [](const Detection& a, const Detection& b) { return a.frame < b.frame; });
  std::vector<int> frames;
  for (const auto& d : dets) frames.push_back(d.frame);

  ControlCase out;
  out.trajectory = control_trajectory(truth, telemetry, frames, options.agl_m, truth_source);
  const EstimateOptions& eo = options.estimate;
  const double half_h = 0.5 * out.trajectory.height_m;

  // The draws, always in this order and number: eps, the aim offset, 3 per telemetry sample,
  // 3 per detection, 2 for the ground's slope.
  SeededRandom rng(control_stream_seed(seed, case_name));
  out.scale_error = eo.baseline_sigma * rng.normal();
  Vec3 aim_unit = normal3(rng);
  aim_unit.z() = 0;  // the visible side is beside the centre, not above or below it (§11.9)
  std::vector<Vec3> camera_noise;
  for (std::size_t i = 0; i < telemetry.samples.size(); ++i) camera_noise.push_back(eo.camera_sigma_m * normal3(rng));
  std::vector<Vec3> pixel_noise;  // centre column, top row, bottom row
  for (std::size_t i = 0; i < dets.size(); ++i) pixel_noise.push_back(options.pixel_sigma * normal3(rng));
  // The ground's slope from the estimator's prior (tan, east and north, docs/math.md §11.6): the
  // plane through the ground under the cameras tilts about their centroid and the object moves on
  // it (v_z = slope . v_xy).
  const double ts = std::tan(eo.ground_slope_sigma_rad);
  const double sx = rng.normal(), sy = rng.normal();
  if (out.trajectory.on_ground && ts > 0) {
    out.slope = {ts * sx, ts * sy};
    Vec2 centroid = Vec2::Zero();
    int n = 0;
    for (const int f : frames) {
      if (const CameraSample* s = telemetry.find(f)) {
        centroid += s->T_world_cam.t.head<2>();
        ++n;
      }
    }
    centroid /= std::max(1, n);
    ControlTrajectory& t = out.trajectory;
    t.position.z() += out.slope.dot(t.position.head<2>() - centroid);
    t.velocity.z() = out.slope.dot(t.velocity.head<2>());
  }
  const ControlTrajectory& tr = out.trajectory;

  // The aim point's sigma as docs/math.md §11.9 defines it, at the true trajectory with exact
  // boxes: aim_sigma_fraction * median_i(Z_i (y_b - y_t) w_i / h_i), w/h the case's box's ratio.
  const auto in_camera = [&](const CameraSample& s, const Vec3& q) { return s.T_world_cam.inverse() * q; };
  std::vector<double> widths;
  for (const auto& d : dets) {
    const CameraSample& s = *telemetry.find(d.frame);
    const Vec3 c = in_camera(s, tr.at(s.time_s));
    const Vec3 top = in_camera(s, tr.at(s.time_s) + half_h * kUp), bot = in_camera(s, tr.at(s.time_s) - half_h * kUp);
    if (!(c.z() > 0 && top.z() > 0 && bot.z() > 0 && d.box.height > 0)) continue;
    widths.push_back(c.z() * (bot.y() / bot.z() - top.y() / top.z()) * d.box.width / d.box.height);
  }
  out.aim_sigma_m = widths.empty() ? 0.0 : eo.aim_sigma_fraction * upper_median(widths);
  out.aim_offset = out.aim_sigma_m * aim_unit;

  // The boxes: the aim point and the segment's ends through the true camera, noise on the centre
  // column and the top and bottom rows; the width keeps the case's box's width/height ratio.
  for (std::size_t i = 0; i < dets.size(); ++i) {
    const Detection& d = dets[i];
    const CameraSample& s = *telemetry.find(d.frame);
    const Vec3 q = tr.at(s.time_s) + out.aim_offset;
    const auto pc = camera.project(in_camera(s, q));
    const auto pt = camera.project(in_camera(s, q + half_h * kUp));
    const auto pb = camera.project(in_camera(s, q - half_h * kUp));
    if (!pc || !pt || !pb || !camera.in_image(*pc)) {
      ++out.skipped_frames;
      continue;
    }
    const double u = pc->x() + pixel_noise[i].x();
    const double top = pt->y() + pixel_noise[i].y(), bottom = pb->y() + pixel_noise[i].z();
    const double height = bottom - top;
    const double width = d.box.height > 0 ? height * d.box.width / d.box.height : 0.0;
    Detection syn = d;
    syn.source_line = 0;
    syn.box = {u - 0.5 * width, top, width, height};
    if (!camera.in_image(*pt) || !camera.in_image(*pb) || !box_fits_image(camera, syn.box)) {
      ++out.skipped_frames;
      continue;
    }
    out.detections.push_back(syn);
  }

  // The estimate's reference frame: the scale error is about its camera (docs/math.md §11.5).
  if (eo.reference) {
    out.reference_frame = eo.reference->frame;
  } else if (options.at_frame) {
    out.reference_frame = *options.at_frame;
  } else {
    out.reference_frame = telemetry.samples.empty() ? 0 : telemetry.samples.back().frame;
    for (const auto& d : out.detections) {
      if (eo.frames.empty() || std::find(eo.frames.begin(), eo.frames.end(), d.frame) != eo.frames.end()) {
        out.reference_frame = d.frame;  // the last one used
      }
    }
  }

  // The reported positions: n_i = c_i + delta_i (camera_sigma_m per axis), then the arms from
  // the reference camera shrunk by 1 + eps, so that the estimator's model
  // c_true = c_ref + (1 + eps)(c_i - c_ref) + noise holds exactly.
  out.telemetry = telemetry;
  std::vector<Vec3> noisy;
  std::optional<Vec3> ref;
  for (std::size_t i = 0; i < telemetry.samples.size(); ++i) {
    noisy.push_back(telemetry.samples[i].T_world_cam.t + camera_noise[i]);
    if (telemetry.samples[i].frame == out.reference_frame) ref = noisy.back();
  }
  if (!ref && !noisy.empty()) ref = noisy.back();
  for (std::size_t i = 0; i < noisy.size(); ++i) {
    out.telemetry.samples[i].T_world_cam.t = *ref + (noisy[i] - *ref) / (1.0 + out.scale_error);
  }
  return out;
}

}  // namespace flyloc::eval
