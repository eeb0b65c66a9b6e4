// The renderer (docs/renderer.md).
#include "flyloc/render/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "flyloc/core/check.hpp"
#include "flyloc/core/rotation.hpp"
#include "ground.hpp"
#include "wall.hpp"

namespace flyloc::render {
namespace {

using detail::mix64;

// Colours, BGR.
constexpr float kZenith[3] = {190, 132, 82};
constexpr float kHorizonSky[3] = {236, 222, 208};
constexpr float kHaze[3] = {132, 150, 140};  // distant ground: darker than the sky at the horizon
constexpr double kFogDistanceM = 300.0;
constexpr double kMinDepthM = 0.3;           // nearer than this to the camera: not drawn
constexpr std::size_t kNoiseTableSize = std::size_t{1} << 22;
constexpr double kBlurDepthCapM = 20.0;      // scene point for the blur: ground hit, at most this far

class Random {  // our own uniform (53 bits), like the simulator's
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  double uniform() { return static_cast<double>(mix64(state_++) >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }

 private:
  std::uint64_t state_;
};

struct Circle3 {
  Vec3 centre;
  double radius;
  cv::Scalar colour;
};

struct Clutter {
  Vec3 base;          // on the ground
  double height = 0;  // trunk or pole height
  double radius = 0;  // trunk or pole radius
  cv::Scalar colour;
  std::vector<Circle3> crown;  // empty: a pole
};

// Normalised image coordinates (x/z, y/z) of every pixel, for cameras with distortion.
struct BearingMap {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<double> distortion;
  std::vector<float> xy;  // 2 per pixel
};

cv::Scalar bgr(double b, double g, double r) { return {b, g, r}; }

}  // namespace

struct Renderer::Impl {
  RenderOptions options;
  SpriteSet sprites;
  detail::GroundTexture ground;
  detail::WallTexture wall;
  std::vector<std::int8_t> noise;  // kNoiseTableSize draws of round(N(0, noise_sigma^2))
  mutable std::mutex mutex;
  mutable std::vector<std::shared_ptr<const BearingMap>> bearing_maps;

  explicit Impl(const RenderOptions& o)
      : options(o),
        sprites(load_sprites(SpriteOptions{.vtest_path = o.vtest_path, .cache_dir = o.sprite_cache_dir})),
        ground(o.seed),
        wall(o.wall, o.wall.pattern_seed) {
    if (o.noise_sigma > 0) {
      Random rng(mix64(o.seed ^ 0x6e6f6973655441ULL));
      noise.resize(kNoiseTableSize);
      for (auto& x : noise) {  // Box-Muller
        const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
        const double g = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2) * o.noise_sigma;
        x = static_cast<std::int8_t>(std::clamp(std::lround(g), -127L, 127L));
      }
    }
  }

  std::shared_ptr<const BearingMap> bearing_map(const CameraModel& cam) const {
    std::lock_guard lock(mutex);
    for (const auto& m : bearing_maps) {
      if (m->width == cam.width() && m->height == cam.height() && m->fx == cam.fx() && m->fy == cam.fy() &&
          m->cx == cam.cx() && m->cy == cam.cy() && m->distortion == cam.distortion()) {
        return m;
      }
    }
    auto m = std::make_shared<BearingMap>();
    m->width = cam.width();
    m->height = cam.height();
    m->fx = cam.fx();
    m->fy = cam.fy();
    m->cx = cam.cx();
    m->cy = cam.cy();
    m->distortion = cam.distortion();
    std::vector<cv::Point2f> px;
    px.reserve(static_cast<std::size_t>(m->width) * m->height);
    for (int v = 0; v < m->height; ++v) {
      for (int u = 0; u < m->width; ++u) px.emplace_back(static_cast<float>(u), static_cast<float>(v));
    }
    std::vector<cv::Point2f> und;
    const cv::Matx33d K(cam.fx(), 0, cam.cx(), 0, cam.fy(), cam.cy(), 0, 0, 1);
    cv::undistortPoints(px, und, K, cam.distortion());
    m->xy.resize(und.size() * 2);
    for (std::size_t i = 0; i < und.size(); ++i) {
      m->xy[2 * i] = und[i].x;
      m->xy[2 * i + 1] = und[i].y;
    }
    bearing_maps.push_back(m);
    if (bearing_maps.size() > 4) bearing_maps.erase(bearing_maps.begin());
    return m;
  }

  void draw_background(const CameraModel& cam, const Pose3& T_world_cam,
                       const std::optional<detail::WallGeometry>& wall_geom, cv::Mat& img) const;
  std::vector<Clutter> make_clutter(const sim::SimulationOutput& sim) const;
};

namespace {

// Camera frame -> pixel with the camera model; empty when behind the near limit.
std::optional<cv::Point2d> to_px(const CameraModel& cam, const Pose3& T_cam_world, const Vec3& p_world,
                                 double* depth = nullptr) {
  const Vec3 pc = T_cam_world * p_world;
  if (pc.z() < kMinDepthM) return std::nullopt;
  const auto px = cam.project(pc);
  if (!px) return std::nullopt;
  if (depth) *depth = pc.z();
  return cv::Point2d(px->x(), px->y());
}

void fill_quad(cv::Mat& img, cv::Mat& owner, const cv::Point2d (&q)[4], const cv::Scalar& colour, int id) {
  constexpr int kShift = 4;
  cv::Point pts[4];
  for (int i = 0; i < 4; ++i) pts[i] = cv::Point(cvRound(q[i].x * 16), cvRound(q[i].y * 16));
  cv::fillConvexPoly(img, pts, 4, colour, cv::LINE_AA, kShift);
  cv::fillConvexPoly(owner, pts, 4, cv::Scalar(id), cv::LINE_8, kShift);
}

void fill_disc(cv::Mat& img, cv::Mat& owner, cv::Point2d c, double r, const cv::Scalar& colour, int id) {
  constexpr int kShift = 4;
  const cv::Point cc(cvRound(c.x * 16), cvRound(c.y * 16));
  const int rr = std::max(1, cvRound(r * 16));
  cv::circle(img, cc, rr, colour, cv::FILLED, cv::LINE_AA, kShift);
  cv::circle(owner, cc, rr, cv::Scalar(id), cv::FILLED, cv::LINE_8, kShift);
}

// A vertical cylinder from a to b (world) of radius r, as a shaded quad.
void draw_cylinder(const CameraModel& cam, const Pose3& T_cam_world, const Vec3& a, const Vec3& b, double r,
                   const cv::Scalar& colour, cv::Mat& img, cv::Mat& owner, int id) {
  double za = 0, zb = 0;
  const auto pa = to_px(cam, T_cam_world, a, &za), pb = to_px(cam, T_cam_world, b, &zb);
  if (!pa || !pb) return;
  cv::Point2d axis = *pb - *pa;
  const double len = cv::norm(axis);
  if (len < 1e-6) return;
  const cv::Point2d n(-axis.y / len, axis.x / len);
  const double wa = cam.fx() * r / za, wb = cam.fx() * r / zb;
  const cv::Point2d q[4] = {*pa - n * wa, *pa + n * wa, *pb + n * wb, *pb - n * wb};
  fill_quad(img, owner, q, colour, id);
  // Shaded half: a darker strip on one side reads as a round trunk.
  const cv::Point2d s[4] = {*pa + n * (0.2 * wa), *pa + n * wa, *pb + n * wb, *pb + n * (0.2 * wb)};
  fill_quad(img, owner, s, colour * 0.7, id);
}

struct Placed {  // one pedestrian, warped into the image
  int id = 0;
  double depth = 0;
  cv::Rect full;      // destination rect of the whole warped sprite (may leave the image)
  cv::Mat alpha;      // full.size(), CV_8U
  cv::Mat bgr;        // full.size(), CV_8UC3
};

}  // namespace

void Renderer::Impl::draw_background(const CameraModel& cam, const Pose3& T_world_cam,
                                     const std::optional<detail::WallGeometry>& wall_geom, cv::Mat& img) const {
  const int W = cam.width(), H = cam.height();
  std::shared_ptr<const BearingMap> map;
  if (cam.has_distortion()) map = bearing_map(cam);
  const Mat3 R = T_world_cam.R;
  const Vec3 c = T_world_cam.t;
  const double fx = cam.fx(), fy = cam.fy(), cx = cam.cx(), cy = cam.cy();
  const bool above = c.z() > 0;

  // The look of one ray d (world, not normalised), computed in full.
  enum Kind : int { kSky, kGround, kWall };
  struct Shade {
    int kind;
    double a, b;  // ground: mip level and fog; sky: gradient position; wall: footprint and fog
  };
  auto shade_of = [&](const Vec3& d) -> Shade {
    const double dn = d.norm();
    if (wall_geom) {
      if (const auto hit = detail::intersect_wall(*wall_geom, c, d)) {
        const double range = hit->t * dn;
        // Footprint on the wall: range/f across, stretched by 1/cos(incidence) along the
        // slant; their geometric mean, as for the ground.
        const double footprint = range / fx / std::sqrt(std::max(hit->cos_incidence, 1e-3));
        return {kWall, footprint, 1.0 - std::exp(-range / kFogDistanceM)};
      }
    }
    if (above && d.z() < -1e-12) {
      const double t = -c.z() / d.z();
      const double range = t * dn;
      // Pixel footprint on the ground: range/f across, stretched by 1/sin(grazing) along; the
      // geometric mean of the two picks the mip level.
      const double footprint = range / fx * std::sqrt(dn / -d.z());
      return {kGround, ground.lod(footprint), 1.0 - std::exp(-range / kFogDistanceM)};
    }
    return {kSky, std::pow(std::max(0.0, d.z() / dn), 0.6), 0};
  };
  auto paint = [&](const Vec3& d, const Shade& s, std::uint8_t* px) {
    float col[3];
    if (s.kind == kWall) {
      const double nd = wall_geom->normal.dot(d);
      const Vec3 p = c + (wall_geom->in_front(c) / nd) * d;
      wall.sample(wall_geom->along.dot(p - wall_geom->c0), p.z(), s.a, col);
      const auto fog = static_cast<float>(s.b);
      for (int k = 0; k < 3; ++k) col[k] += (kHaze[k] - col[k]) * fog;
    } else if (s.kind == kGround) {
      const double t = -c.z() / d.z();
      ground.sample_lod(c.x() + t * d.x(), c.y() + t * d.y(), s.a, col);
      const auto fog = static_cast<float>(s.b);
      for (int k = 0; k < 3; ++k) col[k] += (kHaze[k] - col[k]) * fog;
    } else {
      const auto e = static_cast<float>(s.a);
      for (int k = 0; k < 3; ++k) col[k] = kHorizonSky[k] + (kZenith[k] - kHorizonSky[k]) * e;
    }
    for (int k = 0; k < 3; ++k) px[k] = cv::saturate_cast<std::uint8_t>(col[k]);
  };

  cv::parallel_for_(cv::Range(0, H), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      std::uint8_t* out = img.ptr<std::uint8_t>(v);
      if (map) {  // distortion: per-pixel rays from the undistortion map
        for (int u = 0; u < W; ++u) {
          const float* xy = &map->xy[(static_cast<std::size_t>(v) * W + u) * 2];
          const Vec3 d = R.col(0) * xy[0] + R.col(1) * xy[1] + R.col(2);
          paint(d, shade_of(d), out + 3 * u);
        }
        continue;
      }
      // Pinhole: the ray is linear along the row, d(u) = d0 + u du. Mip level, fog and the sky
      // gradient vary slowly: computed exactly every kBlock pixels and interpolated in between,
      // unless the horizon crosses the block.
      constexpr int kBlock = 16;
      const Vec3 du = R.col(0) / fx;
      const Vec3 d0 = R.col(0) * (-cx / fx) + R.col(1) * ((v - cy) / fy) + R.col(2);
      for (int u0 = 0; u0 < W; u0 += kBlock) {
        const int u1 = std::min(u0 + kBlock, W - 1);
        const Shade s0 = shade_of(d0 + u0 * du), s1 = shade_of(d0 + u1 * du);
        const int end = std::min(u0 + kBlock, W);
        if (s0.kind != s1.kind) {
          for (int u = u0; u < end; ++u) {
            const Vec3 d = d0 + u * du;
            paint(d, shade_of(d), out + 3 * u);
          }
          continue;
        }
        const double span = std::max(1, u1 - u0);
        for (int u = u0; u < end; ++u) {
          const double w = (u - u0) / span;
          const Shade s{s0.kind, s0.a + (s1.a - s0.a) * w, s0.b + (s1.b - s0.b) * w};
          paint(d0 + u * du, s, out + 3 * u);
        }
      }
    }
  });
}

std::vector<Clutter> Renderer::Impl::make_clutter(const sim::SimulationOutput& sim) const {
  std::vector<Clutter> items;
  const auto& samples = sim.true_telemetry.samples;
  if (!options.clutter || options.clutter_count == 0 || samples.empty()) return items;
  const Pose3& first = samples.front().T_world_cam;
  const Vec3 c0 = first.t, c1 = samples.back().T_world_cam.t;
  Vec3 fwd = first.R.col(2);
  fwd.z() = 0;
  if (fwd.norm() < 1e-6) fwd = Vec3(0, 1, 0);
  fwd.normalize();
  const Vec3 side(fwd.y(), -fwd.x(), 0);  // camera right at zero roll
  const double s1 = (c1 - c0).dot(side);
  const double a_lo = std::min(0.0, s1) - 20, a_hi = std::max(0.0, s1) + 20;
  const auto wall_geom = detail::wall_geometry(options.wall, sim.true_telemetry);
  Random rng(mix64(options.seed ^ 0x636c7574746572ULL));
  for (int i = 0; i < options.clutter_count; ++i) {
    Clutter item;
    bool ok = false;
    for (int attempt = 0; attempt < 30 && !ok; ++attempt) {
      const double a = rng.uniform(a_lo, a_hi), depth = rng.uniform(5.0, 40.0);
      item.base = Vec3(c0.x(), c0.y(), 0) + side * a + fwd * depth;
      ok = true;
      for (const TruthRow& r : sim.truth) {  // keep clear of every target's path
        if (std::hypot(r.p_world.x() - item.base.x(), r.p_world.y() - item.base.y()) < 1.5) {
          ok = false;
          break;
        }
      }
    }
    const bool tree = rng.uniform() < 0.6;
    const double shade = rng.uniform(0.8, 1.2);
    if (tree) {
      item.radius = rng.uniform(0.08, 0.22);
      item.height = rng.uniform(1.6, 3.5);
      item.colour = bgr(40, 62, 82) * shade;
      const double cr = rng.uniform(0.9, 2.0);
      const Vec3 top = item.base + Vec3(0, 0, item.height + 0.5 * cr);
      const int n = 6;
      for (int k = 0; k < n; ++k) {
        const Vec3 off(rng.uniform(-0.6, 0.6) * cr, rng.uniform(-0.6, 0.6) * cr, rng.uniform(-0.5, 0.5) * cr);
        const double g = rng.uniform(0.7, 1.25);
        item.crown.push_back({top + off, cr * rng.uniform(0.45, 0.75), bgr(38 * g, 98 * g, 58 * g)});
      }
    } else {
      item.radius = rng.uniform(0.04, 0.12);
      item.height = rng.uniform(2.5, 7.0);
      item.colour = rng.uniform() < 0.5 ? bgr(130, 130, 128) * shade : bgr(52, 78, 100) * shade;
    }
    // Behind the wall (or cut by its plane): hidden. The draws above are the same with and
    // without a wall, so the clutter in front of it does not change.
    if (wall_geom && wall_geom->in_front(item.base) <= item.radius + (item.crown.empty() ? 0.0 : 2.0)) ok = false;
    if (ok) items.push_back(std::move(item));
  }
  return items;
}

std::string RenderOptions::validate() const {
  if (clutter_count < 0 || clutter_count > 10000) return "clutter_count must be in 0..10000";
  if (!(noise_sigma >= 0) || !std::isfinite(noise_sigma)) return "noise_sigma must be finite and >= 0";
  if (!(exposure_fraction >= 0 && exposure_fraction <= 1)) return "exposure_fraction must be in [0, 1]";
  if (vtest_path.empty()) return "vtest_path must not be empty";
  if (const std::string e = wall.validate(); !e.empty()) return "wall." + e;
  return "";
}

std::string WallOptions::validate() const {
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  if (!enabled) return "";
  if (!positive(distance_m)) return "distance_m must be finite and > 0";
  if (!positive(tile_width_m) || !(tile_width_m <= 100)) return "tile_width_m must be in (0, 100] m";
  if (!positive(tile_height_m) || !(tile_height_m <= 100)) return "tile_height_m must be in (0, 100] m";
  if (!(std::isfinite(joint_m) && joint_m >= 0 && joint_m < std::min(tile_width_m, tile_height_m) / 2))
    return "joint_m must be >= 0 and below half the tile size";
  if (!positive(height_m)) return "height_m must be finite and > 0";
  if (!(joint_jitter >= 0 && joint_jitter <= 0.25)) return "joint_jitter must be in [0, 0.25]";
  if (!(shade_variation >= 0 && shade_variation <= 0.9)) return "shade_variation must be in [0, 0.9]";
  return "";
}

Renderer::Renderer(const RenderOptions& options) {
  if (const std::string e = options.validate(); !e.empty()) throw std::invalid_argument("RenderOptions." + e);
  impl_ = std::make_unique<Impl>(options);
}
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;
const SpriteSet& Renderer::sprites() const { return impl_->sprites; }
const RenderOptions& Renderer::options() const { return impl_->options; }

RenderedFrame Renderer::render(const sim::Scenario& scenario, const sim::SimulationOutput& sim,
                               int frame) const {
  const CameraSample* sample = sim.true_telemetry.find(frame);
  FLYLOC_CHECK(sample != nullptr, "Renderer::render: frame not in the simulation");
  const CameraModel& cam = sim.camera;
  const Pose3& T_world_cam = sample->T_world_cam;
  const Pose3 T_cam_world = T_world_cam.inverse();
  const RenderOptions& opt = impl_->options;

  RenderedFrame out;
  out.frame = frame;
  out.time_s = sample->time_s;
  out.image = ImageBGR(cam.width(), cam.height());
  cv::Mat img(cam.height(), cam.width(), CV_8UC3, out.image.data.data());
  cv::Mat owner(img.size(), CV_16U, cv::Scalar(0));
  const auto wall_geom = detail::wall_geometry(opt.wall, sim.true_telemetry);
  impl_->draw_background(cam, T_world_cam, wall_geom, img);

  // ---- scene objects, far to near ----
  struct Item {
    double depth;
    int kind;   // 0 clutter, 1 pedestrian
    int index;
  };
  std::vector<Item> order;
  const std::vector<Clutter> clutter = impl_->make_clutter(sim);
  for (std::size_t i = 0; i < clutter.size(); ++i) {
    const double z = (T_cam_world * clutter[i].base).z();
    if (z > kMinDepthM) order.push_back({z, 0, static_cast<int>(i)});
  }

  std::vector<Placed> placed;
  const auto& cycles = impl_->sprites.cycles;
  for (const TruthRow& row : sim.truth) {
    if (row.frame != frame) continue;
    double h = 1.7;
    for (const auto& t : scenario.targets) {
      if (t.id == row.id) h = t.height_m;
    }
    const Vec3 foot(row.p_world.x(), row.p_world.y(), 0), centre = foot + Vec3(0, 0, h / 2),
        head = foot + Vec3(0, 0, h);
    if (wall_geom && wall_geom->in_front(centre) <= 0) continue;  // behind the wall: hidden
    double depth = 0;
    const auto pc = to_px(cam, T_cam_world, centre, &depth);
    const auto pf = to_px(cam, T_cam_world, foot), ph = to_px(cam, T_cam_world, head);
    if (!pc || !pf || !ph) continue;
    const double H_px = cam.fy() * h / depth;
    if (H_px < 4) continue;
    cv::Point2d up = *ph - *pf;
    up = cv::norm(up) > 1e-9 ? up / cv::norm(up) : cv::Point2d(0, -1);
    const double theta = std::atan2(up.x, -up.y);

    // Sprite: cycle by id, frame by distance walked so far.
    const std::uint64_t key = mix64(opt.seed ^ mix64(static_cast<std::uint64_t>(row.id)));
    const WalkCycle& wc = cycles[static_cast<std::size_t>((row.id - 1 + static_cast<long long>(key % 97)) %
                                                          static_cast<long long>(cycles.size()))];
    double walked = 0;
    const TruthRow* prev = nullptr;
    for (const TruthRow& r : sim.truth) {
      if (r.id != row.id || r.frame > frame) continue;
      if (prev) walked += std::hypot(r.p_world.x() - prev->p_world.x(), r.p_world.y() - prev->p_world.y());
      prev = &r;
    }
    const double phase = walked / (wc.stride_per_frame * h) + static_cast<double>(key >> 40 & 0xff) / 16.0;
    const int n = static_cast<int>(wc.frames.size());
    std::size_t pick = static_cast<std::size_t>(((static_cast<long long>(std::floor(phase)) % n) + n) % n);
    if (std::hypot(row.v_world.x(), row.v_world.y()) < 0.05) {
      // A person standing still does not hold a mid-stride pose: take the cycle's narrowest frame.
      auto aspect = [](const Sprite& q) {
        return (q.width - 2.0 * q.margin) / std::max(1.0, q.height - 2.0 * q.margin);
      };
      for (std::size_t i = 0; i < wc.frames.size(); ++i) {
        if (aspect(wc.frames[i]) < aspect(wc.frames[pick])) pick = i;
      }
    }
    const Sprite& sp = wc.frames[pick];
    const double vx = T_cam_world.rotate(row.v_world).x();
    const bool moving_right = vx > 0;
    const bool flip = std::abs(vx) > 0.05 && moving_right != wc.faces_right;

    cv::Mat s_bgr(sp.height, sp.width, CV_8UC3, const_cast<std::uint8_t*>(sp.bgr.data()));
    cv::Mat s_a(sp.height, sp.width, CV_8U, const_cast<std::uint8_t*>(sp.alpha.data()));
    double hs = sp.height - 2.0 * sp.margin;
    double scale = H_px / hs;
    cv::Mat src_bgr = s_bgr, src_a = s_a;
    if (scale < 0.6) {  // pre-shrink with area averaging so small sprites do not alias
      const double s2 = std::min(1.0, scale * 1.5);
      const cv::Size sz(std::max(3, cvRound(sp.width * s2)), std::max(3, cvRound(sp.height * s2)));
      cv::resize(s_bgr, src_bgr, sz, 0, 0, cv::INTER_AREA);
      cv::resize(s_a, src_a, sz, 0, 0, cv::INTER_AREA);
      hs *= static_cast<double>(sz.height) / sp.height;
      scale = H_px / hs;
    }
    // Affine sprite -> image: centre of the sprite rect to the centre point's pixel.
    const double cxs = (src_bgr.cols - 1) / 2.0, cys = (src_bgr.rows - 1) / 2.0;
    const double ct = std::cos(theta) * scale, st = std::sin(theta) * scale, fl = flip ? -1.0 : 1.0;
    cv::Matx23d M(ct * fl, -st, 0, st * fl, ct, 0);
    M(0, 2) = pc->x - (M(0, 0) * cxs + M(0, 1) * cys);
    M(1, 2) = pc->y - (M(1, 0) * cxs + M(1, 1) * cys);
    // Warp into a rect that holds the whole transformed sprite (it may leave the image).
    auto warp = [&](const cv::Matx23d& A, Placed& p) {
      double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
      for (const auto& q : {cv::Point2d(-0.5, -0.5), cv::Point2d(src_bgr.cols - 0.5, -0.5),
                            cv::Point2d(-0.5, src_bgr.rows - 0.5), cv::Point2d(src_bgr.cols - 0.5, src_bgr.rows - 0.5)}) {
        const double x = A(0, 0) * q.x + A(0, 1) * q.y + A(0, 2), y = A(1, 0) * q.x + A(1, 1) * q.y + A(1, 2);
        xmin = std::min(xmin, x);
        xmax = std::max(xmax, x);
        ymin = std::min(ymin, y);
        ymax = std::max(ymax, y);
      }
      p.full = cv::Rect(cvFloor(xmin), cvFloor(ymin), cvCeil(xmax) - cvFloor(xmin) + 1, cvCeil(ymax) - cvFloor(ymin) + 1);
      cv::Matx23d Al = A;
      Al(0, 2) -= p.full.x;
      Al(1, 2) -= p.full.y;
      cv::warpAffine(src_a, p.alpha, Al, p.full.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
    };
    auto hard_box = [](const Placed& p) {
      cv::Mat hard;
      cv::compare(p.alpha, 128, hard, cv::CMP_GE);
      const cv::Rect br = cv::boundingRect(hard);
      return cv::Rect(p.full.x + br.x, p.full.y + br.y, br.width, br.height);
    };
    Placed p;
    p.id = row.id;
    p.depth = depth;
    warp(M, p);
    if (p.full.width > 8 * img.cols || p.full.height > 8 * img.rows) continue;
    // Shift so that the tight box's centre lands exactly on the centre point's pixel (a rolled
    // sprite's box is not centred on the rotation centre: the body is not symmetric).
    const cv::Rect hb = hard_box(p);
    if (hb.empty()) continue;
    const cv::Point2d delta(hb.x + (hb.width - 1) / 2.0 - pc->x, hb.y + (hb.height - 1) / 2.0 - pc->y);
    if (cv::norm(delta) > 0.25) {
      M(0, 2) -= delta.x;
      M(1, 2) -= delta.y;
      warp(M, p);
    }
    if ((p.full & cv::Rect(0, 0, img.cols, img.rows)).empty()) continue;
    cv::Matx23d Ml = M;
    Ml(0, 2) -= p.full.x;
    Ml(1, 2) -= p.full.y;
    cv::warpAffine(src_bgr, p.bgr, Ml, p.full.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
    order.push_back({depth, 1, static_cast<int>(placed.size())});
    placed.push_back(std::move(p));
  }
  std::stable_sort(order.begin(), order.end(), [](const Item& a, const Item& b) { return a.depth > b.depth; });

  const cv::Rect image_rect(0, 0, img.cols, img.rows);
  std::vector<int> owner_id(placed.size());
  int next_owner = 1;
  for (const Item& it : order) {
    const int oid = next_owner++;
    if (it.kind == 0) {
      const Clutter& cl = clutter[static_cast<std::size_t>(it.index)];
      draw_cylinder(cam, T_cam_world, cl.base, cl.base + Vec3(0, 0, cl.height), cl.radius, cl.colour, img, owner,
                    oid);
      for (const Circle3& c3 : cl.crown) {
        double z = 0;
        if (auto pc = to_px(cam, T_cam_world, c3.centre, &z)) {
          fill_disc(img, owner, *pc, cam.fx() * c3.radius / z, c3.colour, oid);
        }
      }
      continue;
    }
    Placed& p = placed[static_cast<std::size_t>(it.index)];
    owner_id[static_cast<std::size_t>(it.index)] = oid;
    const cv::Rect vis = p.full & image_rect;
    const cv::Rect local(vis.x - p.full.x, vis.y - p.full.y, vis.width, vis.height);
    for (int y = 0; y < vis.height; ++y) {
      std::uint8_t* dst = img.ptr<std::uint8_t>(vis.y + y) + 3 * vis.x;
      std::uint16_t* own = owner.ptr<std::uint16_t>(vis.y + y) + vis.x;
      const std::uint8_t* a = p.alpha.ptr<std::uint8_t>(local.y + y) + local.x;
      const std::uint8_t* s = p.bgr.ptr<std::uint8_t>(local.y + y) + 3 * local.x;
      for (int x = 0; x < vis.width; ++x) {
        const int al = a[x];
        if (al == 0) continue;
        for (int k = 0; k < 3; ++k) dst[3 * x + k] = static_cast<std::uint8_t>((dst[3 * x + k] * (255 - al) + s[3 * x + k] * al + 127) / 255);
        if (al >= 128) own[x] = static_cast<std::uint16_t>(oid);
      }
    }
  }

  // ---- true boxes, occlusion ----
  for (std::size_t i = 0; i < placed.size(); ++i) {
    const Placed& p = placed[i];
    cv::Mat hard;
    cv::compare(p.alpha, 128, hard, cv::CMP_GE);
    const cv::Rect br = cv::boundingRect(hard);
    if (br.empty()) continue;
    const cv::Rect box_px(p.full.x + br.x, p.full.y + br.y, br.width, br.height);
    const cv::Rect vis = p.full & image_rect;
    const cv::Rect local(vis.x - p.full.x, vis.y - p.full.y, vis.width, vis.height);
    int in_image = 0, seen = 0;
    for (int y = 0; y < vis.height; ++y) {
      const std::uint8_t* hrow = hard.ptr<std::uint8_t>(local.y + y) + local.x;
      const std::uint16_t* own = owner.ptr<std::uint16_t>(vis.y + y) + vis.x;
      for (int x = 0; x < vis.width; ++x) {
        if (!hrow[x]) continue;
        ++in_image;
        if (own[x] == owner_id[i]) ++seen;
      }
    }
    if (in_image == 0) continue;
    TargetRender t;
    t.id = p.id;
    t.box = Box{box_px.x - 0.5, box_px.y - 0.5, static_cast<double>(box_px.width), static_cast<double>(box_px.height)};
    t.fully_inside = (box_px & image_rect) == box_px;
    t.depth_m = p.depth;
    t.occlusion = 1.0 - static_cast<double>(seen) / in_image;
    out.targets.push_back(t);
  }
  std::sort(out.targets.begin(), out.targets.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  for (const TargetRender& t : out.targets) out.true_boxes.push_back(Detection{frame, t.id, t.box, 1.0, 0});

  // ---- motion blur along the image motion of the scene point at the image centre ----
  if (opt.exposure_fraction > 0) {
    const CameraSample* other = sim.true_telemetry.find(frame - 1);
    if (!other) other = sim.true_telemetry.find(frame + 1);
    const auto b = cam.bearing(Vec2(cam.cx(), cam.cy()));
    if (other && b) {
      const Vec3 d = T_world_cam.rotate(*b);
      double range = kBlurDepthCapM;
      if (d.z() < -1e-9 && T_world_cam.t.z() > 0) range = std::min(range, -T_world_cam.t.z() / d.z());
      if (wall_geom) {
        if (const auto hit = detail::intersect_wall(*wall_geom, T_world_cam.t, d)) range = std::min(range, hit->t);
      }
      const Vec3 X = T_world_cam.t + range * d;
      const auto p_other = cam.project(other->T_world_cam.inverse() * X);
      if (p_other) {
        const cv::Point2d m(cam.cx() - p_other->x(), cam.cy() - p_other->y());
        const double L = cv::norm(m) * opt.exposure_fraction;
        if (L >= 1.0) {
          const int k = 2 * cvCeil(L / 2) + 1;
          cv::Mat kern8(k, k, CV_8U, cv::Scalar(0));
          const cv::Point2d dir = m / cv::norm(m) * (L / 2);
          const cv::Point2d ctr((k - 1) / 2.0, (k - 1) / 2.0);
          const cv::Point2d a = ctr - dir, e = ctr + dir;
          cv::line(kern8, cv::Point(cvRound(a.x * 16), cvRound(a.y * 16)), cv::Point(cvRound(e.x * 16), cvRound(e.y * 16)),
                   cv::Scalar(255), 1, cv::LINE_AA, 4);
          const cv::Rect nz = cv::boundingRect(kern8);
          if (!nz.empty()) {
            cv::Mat kern;
            kern8(nz).convertTo(kern, CV_32F);
            kern /= cv::sum(kern)[0];
            // Anchor: the kernel's centre in the cropped window.
            const cv::Point anchor(static_cast<int>(ctr.x) - nz.x, static_cast<int>(ctr.y) - nz.y);
            cv::filter2D(img, img, -1, kern, anchor, 0, cv::BORDER_REFLECT);
          }
        }
      }
    }
  }

  // ---- sensor noise: rows of a seeded table of N(0, sigma^2) draws, at per-frame offsets ----
  if (!impl_->noise.empty()) {
    Random rng(mix64(opt.seed ^ mix64(0x6e6f697365ULL ^ static_cast<std::uint64_t>(frame))));
    const std::size_t row_len = static_cast<std::size_t>(img.cols) * 3;
    const std::size_t n = impl_->noise.size();
    for (int y = 0; y < img.rows; ++y) {
      const auto off = static_cast<std::size_t>(rng.uniform() * static_cast<double>(n - row_len));
      const std::int8_t* nz = impl_->noise.data() + off;
      std::uint8_t* px = img.ptr<std::uint8_t>(y);
      for (std::size_t i = 0; i < row_len; ++i) px[i] = static_cast<std::uint8_t>(std::clamp(px[i] + nz[i], 0, 255));
    }
  }
  return out;
}

}  // namespace flyloc::render
