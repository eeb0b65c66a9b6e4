// The paper's closed forms (Yow & Kim 2020, corrected: docs/math.md §3-4): the 4-image cubic,
// two-view stereo of a stationary object and the 3-image parallel case. They live in the
// horizontal plane of the paper's frame; the height is fitted afterwards from the elevations.
#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/compile.h>
#include <fmt/format.h>

#include "flyloc/core/check.hpp"

#include "solvers.hpp"

namespace flyloc::detail {
namespace {

// The paper's frame: origin under the first camera, y the horizontal side the camera looks to,
// x = y x up along the flight line; the drone flies towards -x, camera n at (-s_n, 0).
struct PaperFrame {
  Vec3 origin, x, y;
  // Baseline, tan(theta) of the horizontal bearing, time; per frame (at most 4: kept off the heap).
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1> s, u, t;
  double max_offset = 0;        // largest distance of a camera from the flight line, m
};

std::optional<PaperFrame> paper_frame(const Problem& p, std::string* why) {
  PaperFrame f;
  const Observation& first = p.obs.front();
  const Observation& last = p.obs.back();
  f.origin = first.camera_position();
  Vec3 forward = first.T_world_cam.R.col(2);
  forward.z() = 0;
  Vec3 line = last.camera_position() - first.camera_position();
  line.z() = 0;
  if (line.norm() > 1e-9) {
    Vec3 y = Vec3::UnitZ().cross(line.normalized());
    if (forward.norm() > 1e-9 && y.dot(forward) < 0) y = -y;
    f.y = y;
  } else if (forward.norm() > 1e-9) {
    f.y = forward.normalized();
  } else {
    *why = "the camera looks straight down and does not move: no flight line";
    return std::nullopt;
  }
  f.x = f.y.cross(Vec3::UnitZ());
  FLYLOC_CHECK(p.obs.size() <= 4, "the closed forms use at most 4 frames");
  const auto n = static_cast<Eigen::Index>(p.obs.size());
  f.s.resize(n);
  f.u.resize(n);
  f.t.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Observation& o = p.obs[static_cast<std::size_t>(i)];
    const Vec3 dc = o.camera_position() - f.origin;
    f.s[i] = -dc.dot(f.x);
    f.max_offset = std::max(f.max_offset, std::abs(dc.dot(f.y)));
    const Vec3 b = o.b_world();
    const double by = b.dot(f.y);
    if (!(by > 1e-12)) {
      *why = fmt::format("at frame {} the target is not on the camera's side of the flight line",
                         o.frame);
      return std::nullopt;
    }
    f.u[i] = b.dot(f.x) / by;
    f.t[i] = o.time_s;
  }
  return f;
}

// Second divided difference over points a, b, c.
double dd2(double ta, double tb, double tc, double fa, double fb, double fc) {
  return fa / ((ta - tb) * (ta - tc)) + fb / ((tb - ta) * (tb - tc)) + fc / ((tc - ta) * (tc - tb));
}

// Horizontal solution in the paper's frame: position (x, y) at time t0 and velocity.
struct Planar {
  double x = 0, y = 0, vx = 0, vy = 0, t0 = 0;
};

// Height: each frame's elevation gives z_n = c_z + (horizontal distance) * tan(elevation);
// fit z(t) = z0 + vz (t - t_ref) by least squares (vz = 0 when `fit_velocity` is false).
void fit_height(const Problem& p, const PaperFrame& f, const Planar& pl, bool fit_velocity,
                Vec6* s) {
  // Closed-form least squares of z_n against (1, t_n - t_ref), or the mean when vz = 0.
  const double n = static_cast<double>(p.obs.size());
  double st = 0, sz = 0, stt = 0, stz = 0;
  for (const auto& o : p.obs) {
    const double dt = o.time_s - pl.t0;
    const Vec3 ph = f.origin + (pl.x + pl.vx * dt) * f.x + (pl.y + pl.vy * dt) * f.y;
    Vec3 dh = ph - o.camera_position();
    dh.z() = 0;
    const Vec3 b = o.b_world();
    const double z = o.camera_position().z() + dh.norm() * b.z() / b.head<2>().norm();
    const double t = o.time_s - p.ref.time_s;
    st += t;
    sz += z;
    stt += t * t;
    stz += t * z;
  }
  double z0 = sz / n, vz = 0;
  if (fit_velocity) {
    vz = (n * stz - st * sz) / (n * stt - st * st);
    z0 = (sz - vz * st) / n;
  }
  const double dt_ref = p.ref.time_s - pl.t0;
  Vec3 pos = f.origin + (pl.x + pl.vx * dt_ref) * f.x + (pl.y + pl.vy * dt_ref) * f.y;
  pos.z() = z0;
  const Vec3 vel = pl.vx * f.x + pl.vy * f.y + vz * Vec3::UnitZ();
  s->head<3>() = pos;
  s->tail<3>() = vel;
}

std::string offset_note(const PaperFrame& f) {
  if (f.max_offset < 0.05) return {};
  return fmt::format("; the camera path leaves the straight flight line by up to {:.2f} m, "
                     "which this method ignores", f.max_offset);
}

Solution fail(Status st, std::string msg) {
  Solution s;
  s.status = st;
  s.message = std::move(msg);
  return s;
}

}  // namespace

Solution solve_paper(const Problem& p) {
  std::string why;
  const auto f = paper_frame(p, &why);
  if (!f) return fail(Status::kFailed, why);
  const auto& s = f->s;
  const auto& u = f->u;
  const auto& t = f->t;

  Planar pl;
  pl.t0 = t[3];
  std::string path;
  // Slopes m = cot(theta) = R/p (docs/math.md §3.2 item 1); infinite when p = 0.
  const bool centred = std::any_of(u.begin(), u.end(), [](double v) { return std::abs(v) < 1e-9; });
  bool solved = false;
  if (!centred) {
    const double I = 1 / u[0], J = 1 / u[1], K = 1 / u[2], L = 1 / u[3];
    const double i = s[0], j = s[1], k = s[2], l = s[3];
    const double rho = (t[2] - t[1]) / (t[1] - t[0]);  // D_B / D_A (corrected, math.md §3.2)
    const double sig = (t[2] - t[1]) / (t[3] - t[2]);  // D_B / D_C
    const double T1 = rho * (I * i - J * j) - (J * j - K * k);
    const double T2 = I * (J * j - K * k) - J * K * (k - j) - rho * K * (I * i - J * j) +
                      rho * I * J * (j - i);
    const double T3 = I * J * K * ((k - j) - rho * (j - i));
    const double T4 = (K - J) - rho * (J - I);
    const double T5 = rho * K * (J - I) - I * (K - J);
    const double t1 = (J * j - K * k) - sig * (K * k - L * l);
    const double t2 = sig * J * (K * k - L * l) - sig * K * L * (l - k) - L * (J * j - K * k) +
                      J * K * (k - j);
    const double t3 = J * K * L * (sig * (l - k) - (k - j));
    const double t4 = sig * (L - K) - (K - J);
    const double t5 = L * (K - J) - sig * J * (L - K);
    const std::array<double, 4> c{T3 * t5 - t3 * T5,                              // p0
                                  T2 * t5 - t2 * T5 + T3 * t4 - t3 * T4,          // p1
                                  T1 * t5 - t1 * T5 + T2 * t4 - t2 * T4,          // p2
                                  T1 * t4 - t1 * T4};                             // p3
    const double cmax = std::max({std::abs(c[0]), std::abs(c[1]), std::abs(c[2]), std::abs(c[3])});
    // P(a) = (a - J)(a - K)(p3 a + p0/(JK)): the roots J and K are always spurious (math.md §3.4);
    // the genuine root is that of the linear factor. Near 90 deg p3 -> 0 and a -> infinity.
    if (cmax > 0 && std::abs(c[3]) > 1e-7 * cmax) {
      const double a = -c[2] / c[3] - J - K;
      const double b = (T1 * a * a + T2 * a + T3) / (T4 * a + T5);
      const double x1 = (b - I * i) / (I - a);
      const double x4 = (b - L * l) / (L - a);
      if (std::isfinite(a) && std::isfinite(b) && std::isfinite(x1) && std::isfinite(x4)) {
        pl.x = x4;
        pl.y = a * x4 + b;
        pl.vx = (x4 - x1) / (t[3] - t[0]);
        pl.vy = a * pl.vx;
        solved = true;
        path = "genuine root of the corrected cubic, slope a = ";
        append_number(&path, a, std::chars_format::general, 6);
      }
    } else if (!(cmax > 0)) {
      return fail(Status::kUnobservable,
                  "the cubic's coefficients vanish: the drone flew at constant velocity or the "
                  "object is stationary (docs/math.md §8.1)");
    }
  }
  if (!solved) {
    // Equivalent closed form in u = tan(theta) (docs/math.md §3.5): no slope needed.
    std::array<double, 4> ut{};
    for (int n = 0; n < 4; ++n) ut[n] = u[n] * (t[n] - t[3]);
    const double u123 = dd2(t[0], t[1], t[2], u[0], u[1], u[2]);
    const double u234 = dd2(t[1], t[2], t[3], u[1], u[2], u[3]);
    const double w123 = dd2(t[0], t[1], t[2], ut[0], ut[1], ut[2]);
    const double w234 = dd2(t[1], t[2], t[3], ut[1], ut[2], ut[3]);
    const double s123 = dd2(t[0], t[1], t[2], s[0], s[1], s[2]);
    const double s234 = dd2(t[1], t[2], t[3], s[1], s[2], s[3]);
    const double det = u123 * w234 - u234 * w123;
    const double scale = std::max(std::abs(u123 * w234), std::abs(u234 * w123));
    if (!(std::abs(det) > 1e-12 * scale)) {
      return fail(Status::kUnobservable,
                  "the 4-image system is singular: the drone flew at constant velocity over these "
                  "frames (docs/math.md §8.1)");
    }
    pl.y = (s123 * w234 - s234 * w123) / det;
    pl.vy = std::abs(w123) > std::abs(w234) ? (s123 - pl.y * u123) / w123
                                            : (s234 - pl.y * u234) / w234;
    pl.x = u[3] * pl.y - s[3];
    const double x1 = u[0] * (pl.y + pl.vy * (t[0] - t[3])) - s[0];
    pl.vx = (pl.x - x1) / (t[3] - t[0]);
    path = centred ? "object at the image centre (slope form undefined): equivalent closed form"
                   : "motion perpendicular to the flight line (slope form degenerate): equivalent "
                     "closed form";
  }
  // The paper's validity test: the object must be in front of the camera.
  if (!(pl.y > 0)) {
    return fail(Status::kFailed,
                fmt::format("the solution lies behind the camera (y4 = {:.3g} m)", pl.y));
  }
  Solution sol;
  fit_height(p, *f, pl, true, &sol.s);
  sol.model = MotionModel::full();
  sol.status = Status::kOk;
  sol.message = std::move(path);
  sol.message += offset_note(*f);
  sol.require_in_front_everywhere = false;
  return sol;
}

Solution solve_stereo(const Problem& p) {
  std::string why;
  const auto f = paper_frame(p, &why);
  if (!f) return fail(Status::kFailed, why);
  const double disparity = f->u[1] - f->u[0];
  const double baseline = f->s[1] - f->s[0];
  if (std::abs(baseline) < 1e-9) {
    return fail(Status::kUnobservable, "the two frames have no baseline");
  }
  if (!(std::abs(disparity) > 1e-12)) {
    return fail(Status::kUnobservable, "the two bearings are parallel (no disparity)");
  }
  // y = (s_b - s_a) / (u_b - u_a): baseline over disparity (docs/math.md §4).
  Planar pl;
  pl.t0 = f->t[1];
  pl.y = baseline / disparity;
  pl.x = f->u[1] * pl.y - f->s[1];
  if (!(pl.y > 0)) {
    return fail(Status::kFailed,
                fmt::format("the rays meet behind the camera (depth {:.3g} m)", pl.y));
  }
  Solution sol;
  fit_height(p, *f, pl, false, &sol.s);
  sol.model = MotionModel::stationary();
  sol.status = Status::kOk;
  sol.message = fmt::format("two-view stereo, baseline {:.3f} m", std::abs(baseline)) +
                offset_note(*f);
  return sol;
}

Solution solve_parallel(const Problem& p) {
  std::string why;
  const auto f = paper_frame(p, &why);
  if (!f) return fail(Status::kFailed, why);
  const auto& s = f->s;
  const auto& u = f->u;
  const auto& t = f->t;
  const double du = dd2(t[0], t[1], t[2], u[0], u[1], u[2]);
  const double ds = dd2(t[0], t[1], t[2], s[0], s[1], s[2]);
  if (std::abs(ds) < 1e-9 * (std::abs(s[2] - s[0]) + 1e-9) / ((t[2] - t[0]) * (t[2] - t[0]))) {
    return fail(Status::kUnobservable,
                "the drone flew at constant velocity over these frames: depth is ambiguous");
  }
  if (!(std::abs(du) > 0)) return fail(Status::kUnobservable, "the three bearings do not change");
  // y = D2[s] / D2[u]; x3 = u3 y - s3; Vx from the last two frames (docs/math.md §4).
  Planar pl;
  pl.t0 = t[2];
  pl.y = ds / du;
  pl.x = u[2] * pl.y - s[2];
  pl.vx = (pl.y * (u[2] - u[1]) - (s[2] - s[1])) / (t[2] - t[1]);
  if (!(pl.y > 0)) {
    return fail(Status::kFailed, fmt::format("the solution lies behind the camera (y = {:.3g} m)", pl.y));
  }
  Solution sol;
  fit_height(p, *f, pl, false, &sol.s);
  sol.model = MotionModel::along(f->x);
  sol.status = Status::kOk;
  sol.message = "object moving parallel to the flight line" + offset_note(*f);
  sol.require_in_front_everywhere = false;
  return sol;
}

}  // namespace flyloc::detail
