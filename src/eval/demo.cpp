#include "flyloc/eval/demo.hpp"

#include <algorithm>
#include <cmath>

#include "flyloc/detection/make_detector.hpp"
#include "flyloc/estimation/crlb.hpp"
#include "flyloc/estimation/metrics.hpp"
#include "flyloc/render/annotate.hpp"
#include "flyloc/render/renderer.hpp"

namespace flyloc::eval {
namespace {

const TruthRow* truth_at(std::span<const TruthRow> truth, int id, int frame) {
  for (const auto& t : truth) {
    if (t.id == id && t.frame == frame) return &t;
  }
  return nullptr;
}

}  // namespace

DemoRow demo_row(const Estimate& e, std::span<const TruthRow> truth, int truth_id, const Vec3& first_camera,
                 std::span<const Observation> observations) {
  DemoRow row{.method = e.method, .status = e.status, .frame = e.state.frame, .message = e.message};
  const TruthRow* t = truth_at(truth, truth_id, e.state.frame);
  if (!e.ok() || !t) return row;
  std::vector<Observation> used;
  for (const auto& o : observations) {
    if (std::find(e.frames_used.begin(), e.frames_used.end(), o.frame) != e.frames_used.end()) used.push_back(o);
  }
  TargetState ts;
  ts.time_s = t->time_s;
  ts.position = t->p_world;
  ts.velocity = t->v_world;
  DemoRow::Versus v;
  v.estimate = e.state.position;
  v.truth = t->p_world;
  v.depth_error = paper_depth_error(e.state.position, t->p_world, first_camera);
  v.horizontal_error_m = horizontal_error(e.state.position, t->p_world);
  if (const auto bound = crlb(ts, used)) v.crlb_horizontal_m = std::sqrt((*bound)(0, 0) + (*bound)(1, 1));
  row.versus = v;
  return row;
}

DetectionScore score_detections(std::span<const Detection> dets, std::span<const Detection> truth, double min_iou) {
  int matched = 0;
  std::vector<bool> used(dets.size(), false);
  for (const auto& t : truth) {
    for (std::size_t i = 0; i < dets.size(); ++i) {
      if (!used[i] && dets[i].frame == t.frame && iou(dets[i].box, t.box) >= min_iou) {
        used[i] = true;
        ++matched;
        break;
      }
    }
  }
  const auto ratio = [&](std::size_t n) { return n == 0 ? 0.0 : matched / static_cast<double>(n); };
  return {ratio(truth.size()), ratio(dets.size())};
}

MeasurementDemo measurement_demo(const sim::SimulationOutput& sim, std::span<const Method> methods,
                                 double pixel_sigma) {
  MeasurementDemo out;
  const LocalizeInput in{sim.camera, sim.telemetry, sim.detections, "simulated"};
  const auto obs = observations_for(in, 1, pixel_sigma);
  const Vec3 c1 = sim.telemetry.samples.front().T_world_cam.t;
  for (Method m : methods) {
    LocalizeOptions opt;
    opt.method = m;
    opt.pixel_sigma = pixel_sigma;
    out.results.push_back(localize(in, opt));
    out.rows.push_back(demo_row(out.results.back().targets.at(0).estimate, sim.truth, 1, c1, obs));
  }
  return out;
}

RenderedDemo rendered_demo(const sim::Scenario& base, double pixel_sigma,
                           const std::function<void(const std::string&, int, int)>& progress) {
  RenderedDemo d;
  d.scenario = render::ground_targets(base);
  render::RenderOptions ro;
  ro.seed = d.scenario.seed;
  const render::Renderer renderer(ro);
  d.sim = sim::simulate(d.scenario);
  const int total = static_cast<int>(d.sim.true_telemetry.samples.size());
  for (const auto& s : d.sim.true_telemetry.samples) {
    auto f = renderer.render(d.scenario, d.sim, s.frame);
    d.true_boxes.insert(d.true_boxes.end(), f.true_boxes.begin(), f.true_boxes.end());
    d.frames.push_back({static_cast<int>(d.frames.size()), f.frame, f.time_s, std::move(f.image)});
    if (progress) progress("render", static_cast<int>(d.frames.size()), total);
  }
  detection::DetectorOptions dopt;
  dopt.kind = "hog";
  dopt.hog.min_height_px = 60;
  auto detector = detection::make_detector(dopt);
  MemoryFrameSource source(d.frames);
  RunConfig c;
  c.camera = &d.sim.camera;
  c.camera_source = "simulated";
  c.poses.per_frame = d.sim.telemetry;
  c.poses.source = "simulated";
  PixelConfig px;
  px.frames = &source;
  px.detector = detector.get();
  px.detector_name = "hog";
  px.source = "rendered";
  c.pixels = px;
  c.localize.pixel_sigma = pixel_sigma;
  c.longest_track_only = true;
  d.record = run(c, [&](int done, int n) {
    if (progress) progress("detect, track", done, n);
  });
  d.score = score_detections(d.record.raw, d.true_boxes);
  if (d.record.result.targets.empty()) return d;
  const int id = d.record.result.targets.front().id;
  const LocalizeInput in{d.sim.camera, d.record.telemetry, d.record.tracks, "tracks"};
  d.observations = observations_for(in, id, pixel_sigma);
  LocalizeOptions paper = c.localize;
  paper.method = Method::kPaper;
  paper.target = id;
  d.paper = localize(in, paper);
  const Vec3 c1 = d.sim.telemetry.samples.front().T_world_cam.t;
  d.rows.push_back(demo_row(d.paper.targets.front().estimate, d.sim.truth, 1, c1, d.observations));
  d.rows.push_back(demo_row(d.record.result.targets.front().estimate, d.sim.truth, 1, c1, d.observations));
  return d;
}

}  // namespace flyloc::eval
