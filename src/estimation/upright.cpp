// The upright-object likelihood (docs/math.md §11, docs/method.md "Cues and models"): bearings,
// the box's top and bottom with the object's height H unknown, the ground and a size prior as
// parts of one maximum-likelihood problem, under the static, constant-velocity and
// constant-velocity-on-the-ground models. `auto` fits the static and a moving model and keeps the
// static one unless a likelihood-ratio test rejects it; every answer passes a chi-square fit test,
// and a fit its residuals reject has its covariance inflated by the estimated noise scale.
#include <algorithm>
#include <array>
#include <boost/math/special_functions/gamma.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fmt/format.h>
#include <numbers>
#include <optional>
#include <span>

#include "flyloc/core/check.hpp"
#include "flyloc/estimation/metrics.hpp"
#include "solvers.hpp"

namespace flyloc::detail {
namespace {

constexpr int kMaxParams = 10;  // position 3, velocity 3 (or 2 and a turn rate), height 1, ground slope 2, scale 1
using MatP = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxParams, kMaxParams>;
using VecP = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxParams, 1>;
using RowP = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kMaxParams>;
using Mat6P = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxParams>;

const Vec3 kUp = Vec3::UnitZ();

enum class Motion { kStatic, kConstantVelocity, kGroundVelocity, kGroundTurn };

std::string_view motion_name(Motion m) {
  switch (m) {
    case Motion::kStatic: return "static";
    case Motion::kConstantVelocity: return "constant_velocity";
    case Motion::kGroundVelocity: return "ground_constant_velocity";
    case Motion::kGroundTurn: return "ground_constant_turn";
  }
  return "constant_velocity";
}

struct Cues {
  bool size = false;    // box top and bottom, H a state
  bool ground = false;  // the base on the ground (needs size: the bottom edge)
  bool prior = false;   // H ~ N(mean, sigma)
};

// The parameter vector: position (3) at t_ref, velocity (0, 2 horizontal, or 3) at t_ref, the
// turn rate (1, turning on the ground), H (when size), the ground's slope (2, with the ground
// cue), the telemetry's scale (1).
struct Layout {
  Motion motion = Motion::kStatic;
  Cues cues;
  [[nodiscard]] int nv() const {
    return motion == Motion::kStatic ? 0 : motion == Motion::kConstantVelocity ? 3 : 2;
  }
  [[nodiscard]] bool turning() const { return motion == Motion::kGroundTurn; }
  [[nodiscard]] int nm() const { return nv() + (turning() ? 1 : 0); }  // the motion's states
  bool scale = false;  // the telemetry's scale error eps, a nuisance state with its prior
  bool slope = false;  // the ground's slope (tan, east and north), nuisance states with their prior
  [[nodiscard]] int n() const { return 3 + nm() + (cues.size ? 1 : 0) + (slope ? 2 : 0) + (scale ? 1 : 0); }
  [[nodiscard]] int iW() const { return 3 + nv(); }
  [[nodiscard]] int iH() const { return 3 + nm(); }
  [[nodiscard]] int iS() const { return 3 + nm() + (cues.size ? 1 : 0); }
  [[nodiscard]] int iE() const { return n() - 1; }
  // On the ground with its slope a state, the object moves on the tilted plane: v_z = s . v_xy.
  [[nodiscard]] bool tilted() const {
    return (motion == Motion::kGroundVelocity || motion == Motion::kGroundTurn) && slope;
  }
  [[nodiscard]] Vec2 slope_of(const VecP& th) const {
    return slope ? Vec2(th(iS()), th(iS() + 1)) : Vec2::Zero();
  }
  [[nodiscard]] Vec3 velocity(const VecP& th) const {
    Vec3 v = Vec3::Zero();
    for (int k = 0; k < nv(); ++k) v(k) = th(3 + k);
    if (tilted()) v.z() = slope_of(th).dot(v.head<2>());
    return v;
  }
  // d(position, velocity)/d theta (6 x n), at the slope s and velocity v (they matter only when
  // tilted).
  [[nodiscard]] Mat6P G(const Vec2& s = Vec2::Zero(), const Vec3& v = Vec3::Zero()) const {
    Mat6P g = Mat6P::Zero(6, n());
    g.topLeftCorner<3, 3>().setIdentity();
    for (int k = 0; k < nv(); ++k) g(3 + k, 3 + k) = 1;
    if (tilted()) {
      for (int k = 0; k < 2; ++k) {
        g(5, 3 + k) = s(k);
        g(5, iS() + k) = v(k);
      }
    }
    return g;
  }
};

// What one frame measures, in undistorted normalized image coordinates.
struct Measured {
  Vec2 center;
  double top = 0, bottom = 0, sigma = 0;
  bool edges = false;
};

std::optional<Measured> measured(const Observation& o) {
  Measured m;
  if (o.box_rays) {
    m.center = o.box_rays->center;
    m.top = o.box_rays->top_y;
    m.bottom = o.box_rays->bottom_y;
    m.sigma = o.box_rays->sigma;
    m.edges = true;
    return m;
  }
  const Vec3& b = o.b_cam;
  if (!(b.z() > 1e-3)) return std::nullopt;  // the normalized image plane needs a forward bearing
  m.center = {b.x() / b.z(), b.y() / b.z()};
  // Angular sigma to the image plane: the radial scale 1 / b_z^2 (the larger of the two).
  m.sigma = std::sqrt(std::max(1e-24, 0.5 * o.cov_b_cam.trace())) / (b.z() * b.z());
  return m;
}

// kTelemetry: the prior on the telemetry's scale, a nuisance (not reported as a cue).
// The range profile's search: the nearest range it tries (a fraction of the optimum's), the
// farthest (a multiple), and the most steps outward.
constexpr double kProfileFloor = 0.05;
constexpr double kProfileCeiling = 100.0;
constexpr int kProfileSteps = 8;
const double kProfileRoot = std::sqrt(7.814727903251178);  // chi-square(3) 95 %
constexpr double kProfileFirstStep = 1.2;  // the first profile point, in kProfileRoot sigma_q

// A frame whose robust weight falls below this is rejected: listed in rejected_frames and left
// out of the fit test.
constexpr double kRejectedWeight = 0.1;

enum Cue { kBearings = 0, kSize = 1, kGround = 2, kPrior = 3, kTelemetry = 4, kCueCount = 5 };
constexpr std::array<const char*, kCueCount> kCueNames{"bearings", "size", "ground", "size_prior", "telemetry"};

struct Terms {
  MatP H;  // J^T W J
  VecP g;  // J^T W r
  double cost = 0;  // 0.5 sum rho
  double chi2 = 0;  // sum r^2 (unweighted)
  int rows = 0;
  std::vector<MatP> info;  // per cue J^T W J (when asked for; on the heap, so that Terms move cheaply)
  std::vector<double> sq;            // per frame squared residual norm
  // > 0: H and g are not formed yet; the row stack's evaluation of that id has them (complete_terms).
  std::uint64_t pending = 0;
};

// The frames' whitened rows times sqrt(weight), stacked (at most 3 per frame): the latest
// evaluation's on this thread.
struct RowStack {
  Eigen::MatrixXd J;
  Eigen::VectorXd r;
  Eigen::Matrix<double, Eigen::Dynamic, 3> A;
  Eigen::Index rows = 0;
  std::uint64_t id = 0;  // of the evaluation it holds
  Eigen::ArrayXd inv_sd;  // 1 / sigma of row r of frame i at 3 i + r, when the evaluation took them
};

RowStack& row_stack() {
  thread_local RowStack s;
  return s;
}

// A frame's geometry that no state changes, taken once per context: the solves evaluate every
// frame tens of times.
struct FrameGeometry {
  Mat3 Rt;     // R^T, world to camera
  Vec3 arm;    // camera position - the reference camera's
  double tau;  // time from the reference, s
};

// A frame's row in normalized image units before whitening: (residual, dr/dq, dr/dH) and the cue
// it informs. dr/dtheta follows from dr/dq.
struct RawRow {
  double r;
  Eigen::RowVector3d dq;
  double dH;
  Cue cue;
};

// A turn at the rate w from the reference time: the displacement over tau is D v_xy with
// D = [[S, -C], [C, S]], S = sin(w tau) / w, C = (1 - cos(w tau)) / w (tau I at w = 0); dS, dC
// their derivatives in w. Series where w tau is small (their error there is below 1e-16).
struct TurnMap {
  double S, C, dS, dC;
};
TurnMap turn_map(double w, double tau) {
  const double x = w * tau;
  double sinc = 0, g = 0, dsinc = 0, dg = 0;
  if (std::abs(x) < 1e-2) {
    const double x2 = x * x;
    sinc = 1 - x2 / 6 * (1 - x2 / 20);
    g = x / 2 * (1 - x2 / 12 * (1 - x2 / 30));
    dsinc = -x / 3 * (1 - x2 / 10);
    dg = 0.5 - x2 / 8 * (1 - x2 / 18);
  } else {
    const double sn = std::sin(x), cs = std::cos(x);
    sinc = sn / x;
    g = (1 - cs) / x;
    dsinc = (x * cs - sn) / (x * x);
    dg = (x * sn - (1 - cs)) / (x * x);
  }
  return {tau * sinc, tau * g, tau * tau * dsinc, tau * tau * dg};
}

// A turning frame's displacement since the reference time (D v_xy, and its share of z on the
// tilted plane) and its derivative in w.
struct Turned {
  TurnMap tm{};
  Vec3 d = Vec3::Zero();
  Vec2 d_dw = Vec2::Zero();
};

// The frames' raw rows at one state (at most 3 per frame). They depend on the state alone, not on
// the row sigmas or weights: an evaluation at the state of the one before (the sigmas taken again,
// reweighted, settled) takes them from here and projects nothing.
struct RawRows {
  std::vector<std::array<RawRow, 3>> rows;
  std::vector<int> count;
  std::vector<Turned> turned;  // per frame, turning layouts only
  VecP th;
  bool valid = false;
};

struct Context {
  const Problem* p = nullptr;
  Layout layout;
  std::span<const Measured> meas;  // the caller's, which outlive the context
  std::vector<FrameGeometry> frames;
  double ground_z = 0;      // the ground's height, m
  double ground_sigma = 1;  // of the ground's height under the cameras, m (the agl's own)
  double slope_sigma = 0;   // tan of the ground slope's 1-sigma
  Vec2 camera_centroid = Vec2::Zero();
  double prior_mean = 0, prior_sigma = 1;
  std::vector<double> weights;  // robust, per frame
  double camera_var = 0;        // camera position noise per axis, m^2
  std::vector<std::array<double, 3>> row_inv_sd;  // each row's 1 / sigma, frozen per solve
  double pin_range = 0;  // > 0: the solve keeps the range from the reference camera there (the profile)
  double pin_base_cost = 0;  // the profiled optimum's cost: a pinned solve's rise is measured from it
  double speed_prior = 0;  // > 0: each velocity state ~ N(0, speed_prior^2) (a static answer's profile)
  mutable RawRows raw;     // the latest evaluation's (a cache: evaluate sees the context as const)
};

// The same state, bit for bit.
bool same_state(const VecP& a, const VecP& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

// Row-major: the rows are copied whole into the frame's rows (and read back at their width).
using Mat23R = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>;

// Projection of a point in a camera's frame (qc = R^T (q - c)): normalized (x, y) and d(x, y)/d q,
// whose rows are (R^T's row - x or y times R^T's last row) / z. Rt: R^T.
inline bool project(const Mat3& Rt, const Vec3& qc, Vec2* xy, Mat23R* J) {
  // In front: z > 0 and not grazing (z > 1e-9 |qc|, compared squared).
  if (!(qc.z() > 0) || !(qc.z() * qc.z() > 1e-18 * qc.squaredNorm())) return false;
  const double iz = 1 / qc.z();
  const double x = qc.x() * iz, y = qc.y() * iz;
  *xy = {x, y};
  J->row(0) = iz * (Rt.row(0) - x * Rt.row(2));
  J->row(1) = iz * (Rt.row(1) - y * Rt.row(2));
  return true;
}
// One coordinate of project (R: 0 for x, 1 for y) and its row of d(x, y)/d q, where the other is
// not needed (a box's centre gives x, its top and bottom y): the same test and arithmetic.
template <int R>
inline bool project_one(const Mat3& Rt, const Vec3& qc, double* v, Eigen::RowVector3d* J) {
  if (!(qc.z() > 0) || !(qc.z() * qc.z() > 1e-18 * qc.squaredNorm())) return false;
  const double iz = 1 / qc.z();
  *v = qc(R) * iz;
  *J = iz * (Rt.row(R) - *v * Rt.row(2));
  return true;
}


// The pseudo-rows (the ground and its slope, the size prior, the telemetry's scale, the speed
// prior), each handed to row(r, dr/dtheta, cue), always in this order.
template <class RowFn>
void pseudo_rows(const Context& c, const VecP& th, RowFn&& row) {
  const Layout& L = c.layout;
  const int n = L.n();
  const EstimateOptions& opt = *c.p->options;
  const Vec3 pos = th.head<3>();
  const double Hh = L.cues.size ? 0.5 * th(L.iH()) : 0.0;
  const double eps = L.scale ? th(L.iE()) : 0.0;
  if (L.cues.ground) {
    // The base on the ground: a plane through the ground under the cameras, tilted by the slope.
    RowP J = RowP::Zero(n);
    J(2) = 1;
    J(L.iH()) = -0.5;
    double res = pos.z() - Hh - c.ground_z;
    if (L.slope) {
      const Vec2 d = pos.head<2>() - c.camera_centroid;
      const Vec2 sl(th(L.iS()), th(L.iS() + 1));
      res -= sl.dot(d);
      J(0) = -sl.x();
      J(1) = -sl.y();
      J(L.iS()) = -d.x();
      J(L.iS() + 1) = -d.y();
    }
    row(res / c.ground_sigma, RowP(J / c.ground_sigma), kGround);
    for (int k = 0; L.slope && k < 2; ++k) {
      RowP Jk = RowP::Zero(n);
      Jk(L.iS() + k) = 1 / c.slope_sigma;
      row(th(L.iS() + k) / c.slope_sigma, Jk, kGround);
    }
  }
  if (L.cues.prior) {
    RowP J = RowP::Zero(n);
    J(L.iH()) = 1 / c.prior_sigma;
    row((th(L.iH()) - c.prior_mean) / c.prior_sigma, J, kPrior);
  }
  if (L.scale) {
    RowP J = RowP::Zero(n);
    J(L.iE()) = 1 / opt.baseline_sigma;
    row(eps / opt.baseline_sigma, J, kTelemetry);
  }
  for (int k = 0; c.speed_prior > 0 && k < L.nv(); ++k) {
    // A nuisance prior like the telemetry's scale's, not a cue.
    RowP J = RowP::Zero(n);
    J(3 + k) = 1 / c.speed_prior;
    row(th(3 + k) / c.speed_prior, J, kTelemetry);
  }
}

// The dot products of the m-vector x with K m-vectors y[k], each summed in the order of Eigen's
// dot at two doubles a packet (four partial sums over rows 4i..4i+3, paired, then the tail), so
// that each is bit for bit the dot Eigen gives: K of them at a time, for one dot's additions wait
// on each other and K dots' do not.
template <int K>
void dots(const double* x, const double* const* y, Eigen::Index m, double* out) {
  if (m < 4) {
    for (int k = 0; k < K; ++k) {
      double d = m > 0 ? x[0] * y[k][0] : 0.0;
      if (m > 1) d += x[1] * y[k][1];
      if (m > 2) d += x[2] * y[k][2];
      out[k] = d;
    }
    return;
  }
  using Pair = Eigen::Array2d;
  const auto at = [](const double* v) { return Eigen::Map<const Pair>(v); };
  std::array<Pair, K> lo, hi;  // rows 4i, 4i + 1 and 4i + 2, 4i + 3
  for (int k = 0; k < K; ++k) {
    lo[k] = at(x) * at(y[k]);
    hi[k] = at(x + 2) * at(y[k] + 2);
  }
  const Eigen::Index end4 = m / 4 * 4;
  for (Eigen::Index i = 4; i < end4; i += 4) {
    const Pair xl = at(x + i), xh = at(x + i + 2);
    for (int k = 0; k < K; ++k) {
      lo[k] += xl * at(y[k] + i);
      hi[k] += xh * at(y[k] + i + 2);
    }
  }
  for (int k = 0; k < K; ++k) {
    Pair p = lo[k] + hi[k];
    if (m - end4 >= 2) p += at(x + end4) * at(y[k] + end4);
    double d = p(0) + p(1);
    if (m % 2 != 0) d += x[m - 1] * y[k][m - 1];
    out[k] = d;
  }
}

// H and g of an evaluation made with normal false (no-op for one that has them): from the row
// stack, which must still hold its rows, and the pseudo-rows.
void complete_terms(const Context& c, const VecP& th, Terms* t) {
  if (t->pending == 0) return;
  const RowStack& st = row_stack();
  FLYLOC_CHECK(t->pending == st.id, "the row stack holds another evaluation's rows");
  const int n = c.layout.n();
  // One product for all frames' rows: J^T W J and J^T W r, as column dot products, the lower
  // triangle mirrored: at n <= 10 columns this beats a general matrix product, whose packing
  // costs more than the arithmetic.
  const Eigen::Index m = st.rows;
  std::array<const double*, kMaxParams + 1> col{};
  for (int a = 0; a < n; ++a) col[a] = st.J.col(a).data();
  col[n] = st.r.data();
  for (int a = 0; a < n; ++a) {
    // Column a with the columns b <= a and with r (at b = n).
    std::array<int, kMaxParams + 1> with{};
    int count = 0;
    for (int b = 0; b <= a; ++b) with[count++] = b;
    with[count++] = n;
    for (int from = 0; from < count; from += 4) {
      std::array<const double*, 4> y{};
      std::array<double, 4> d{};
      const int k = std::min(4, count - from);
      for (int j = 0; j < k; ++j) y[j] = col[with[from + j]];
      switch (k) {
        case 4: dots<4>(col[a], y.data(), m, d.data()); break;
        case 3: dots<3>(col[a], y.data(), m, d.data()); break;
        case 2: dots<2>(col[a], y.data(), m, d.data()); break;
        default: dots<1>(col[a], y.data(), m, d.data()); break;
      }
      for (int j = 0; j < k; ++j) {
        const int b = with[from + j];
        if (b == n) {
          t->g(a) = d[j];
        } else {
          t->H(a, b) = t->H(b, a) = d[j];
        }
      }
    }
  }
  pseudo_rows(c, th, [&](double r, const RowP& Jp, Cue) {
    t->H.noalias() += Jp.transpose() * Jp;
    t->g.noalias() += Jp.transpose() * r;
  });
  t->pending = 0;
}

// freeze: take each row's variance at this th and keep it (inverted) in c.row_inv_sd (the
// variances depend on the state through dr/dq; holding them fixed during a solve keeps the cost
// and its gradient consistent, and the solve is repeated with them taken at the optimum).
// accel: the information's cross term of theta and a constant target acceleration a (q gains
// tau^2 / 2 a), n x 3, for undetected_acceleration.
// normal false: the cost, chi-square and rows only, H and g left to complete_terms (a trial step
// that may be rejected needs no more).
bool evaluate(const Context& c, const VecP& th, Terms* t, bool with_info,
              std::vector<std::array<double, 3>>* freeze = nullptr, Eigen::MatrixXd* accel = nullptr,
              bool normal = true) {
  const Layout& L = c.layout;
  const int n = L.n();
  const Problem& p = *c.p;
  const EstimateOptions& opt = *p.options;
  t->H.setZero(n, n);
  t->g.setZero(n);
  t->cost = t->chi2 = 0;
  t->rows = 0;
  t->sq.assign(p.obs.size(), 0.0);
  if (with_info) {
    t->info.assign(kCueCount, MatP::Zero(n, n));
  } else {
    t->info.clear();
  }
  const Vec3 pos = th.head<3>();
  const Vec3 vel = L.velocity(th);
  const Vec2 slope = L.slope_of(th);
  const double Hh = L.cues.size ? 0.5 * th(L.iH()) : 0.0;
  // Camera i at c_ref + (1 + eps)(c_i - c_ref): the same as the target shifted by -eps arm.
  const double eps = L.scale ? th(L.iE()) : 0.0;
  RowStack& st = row_stack();
  Eigen::MatrixXd& Jw = st.J;
  Eigen::VectorXd& rw = st.r;
  Eigen::Matrix<double, Eigen::Dynamic, 3>& Aw = st.A;
  ++st.id;
  st.rows = 0;
  t->pending = 0;
  const auto max_rows = static_cast<Eigen::Index>(3 * p.obs.size());
  if (Jw.rows() < max_rows) {
    Jw.resize(max_rows, kMaxParams);
    rw.resize(max_rows);
  }
  if (accel && Aw.rows() < max_rows) Aw.resize(max_rows, 3);
  const bool plain = opt.loss == RobustLoss::kNone;
  const std::size_t frames = p.obs.size();
  // The layout's shape, in locals: the writes below could alias it, and the loops are hot.
  const bool turning = L.turning(), tilted = L.tilted(), size = L.cues.size, scale = L.scale;
  const int nv = L.nv(), iW = L.iW(), iS = L.iS(), iH = L.iH(), iE = L.iE();
  const auto turned = [&](double tau) {
    Turned u;
    u.tm = turn_map(th(iW), tau);
    const double vx = vel.x(), vy = vel.y();
    u.d.head<2>() = Vec2(u.tm.S * vx - u.tm.C * vy, u.tm.C * vx + u.tm.S * vy);
    u.d.z() = slope.dot(u.d.head<2>());  // slope zero without the tilted plane
    u.d_dw = Vec2(u.tm.dS * vx - u.tm.dC * vy, u.tm.dC * vx + u.tm.dS * vy);
    return u;
  };
  RawRows& raw = c.raw;
  if (!raw.valid || !same_state(raw.th, th)) {
    raw.valid = false;
    raw.rows.resize(frames);
    raw.count.resize(frames);
    raw.turned.resize(turning ? frames : 0);
    for (std::size_t i = 0; i < frames; ++i) {
      const Measured& m = c.meas[i];
      const FrameGeometry& fg = c.frames[i];
      if (turning) raw.turned[i] = turned(fg.tau);
      const Vec3 q = (turning ? Vec3(pos + raw.turned[i].d) : Vec3(pos + fg.tau * vel)) - eps * fg.arm;
      const Mat3& Rt = fg.Rt;
      const Vec3 qc = Rt * (q - p.obs[i].camera_position());
      // Whitened below, once their camera-noise share is known.
      std::array<RawRow, 3>& rr = raw.rows[i];
      int k = 0;
      if (size && m.edges) {
        double x = 0, yt = 0, yb = 0;
        Eigen::RowVector3d Jx, Jt, Jb;
        const Vec3 up_c = Hh * Rt.col(2);  // R^T (H/2 up)
        if (!project_one<0>(Rt, qc, &x, &Jx) || !project_one<1>(Rt, qc + up_c, &yt, &Jt) ||
            !project_one<1>(Rt, qc - up_c, &yb, &Jb)) {
          return false;
        }
        rr[k++] = {x - m.center.x(), Jx, 0.0, kBearings};
        const double rt = yt - m.top, rb = yb - m.bottom;
        // The top is 1/2 H above the centre, the bottom 1/2 H below.
        const double ht = 0.5 * Jt(2), hb = -0.5 * Jb(2);
        // The orthonormal mix of top and bottom: their mean is a bearing, their difference the size.
        const double h = std::sqrt(0.5);
        rr[k++] = {h * (rt + rb), h * (Jt + Jb), h * (ht + hb), kBearings};
        rr[k++] = {h * (rb - rt), h * (Jb - Jt), h * (hb - ht), kSize};
      } else {
        Vec2 xy;
        Mat23R Jc;
        if (!project(Rt, qc, &xy, &Jc)) return false;
        rr[k++] = {xy.x() - m.center.x(), Jc.row(0), 0.0, kBearings};
        rr[k++] = {xy.y() - m.center.y(), Jc.row(1), 0.0, kBearings};
      }
      raw.count[i] = k;
    }
    raw.th = th;
    raw.valid = true;
  }
  // Each row's variance: the pixel noise and the camera position's own noise through dr/dq, all
  // rows' at once, so that their square roots and divisions are packed (kept inverted, 1 / sigma,
  // so that a solve's evaluations divide nothing).
  const bool take = freeze || c.row_inv_sd.size() != frames;
  if (take) {
    st.inv_sd.resize(static_cast<Eigen::Index>(3 * frames));
    for (std::size_t i = 0; i < frames; ++i) {
      const double s2 = c.meas[i].sigma * c.meas[i].sigma;
      for (int r = 0; r < 3; ++r) {
        st.inv_sd(static_cast<Eigen::Index>(3 * i) + r) =
            r < raw.count[i] ? s2 + c.camera_var * raw.rows[i][r].dq.squaredNorm() : 1.0;
      }
    }
    st.inv_sd = st.inv_sd.sqrt().inverse();
  }
  if (freeze && freeze->size() != frames) freeze->resize(frames);
  // The stack's columns, written through their pointers (an Eigen row of a column-major block
  // costs several times the stores).
  std::array<double*, kMaxParams> col{};
  for (int a = 0; a < n; ++a) col[a] = Jw.col(a).data();
  Eigen::Index stacked = 0;
  for (std::size_t i = 0; i < frames; ++i) {
    const double tau = c.frames[i].tau;
    const Vec3& arm = c.frames[i].arm;
    const std::array<RawRow, 3>& unwhitened = raw.rows[i];
    const int k = raw.count[i];
    static const Turned kStraight;
    const Turned& turn = turning ? raw.turned[i] : kStraight;
    const TurnMap& tm = turn.tm;
    const Vec3& d = turn.d;
    const Vec2& d_dw = turn.d_dw;
    std::array<RawRow, 3> rows;
    for (int r = 0; r < k; ++r) {
      const RawRow& u = unwhitened[r];  // read field by field: a copy of the whole would stall
      const double inv = take ? st.inv_sd(static_cast<Eigen::Index>(3 * i) + r) : c.row_inv_sd[i][r];
      if (freeze) (*freeze)[i][r] = inv;
      rows[r] = {u.r * inv, u.dq * inv, u.dH * inv, u.cue};
    }
    double s2 = 0;
    for (int r = 0; r < k; ++r) s2 += rows[r].r * rows[r].r;
    t->sq[i] = s2;
    const double w = c.weights.empty() ? 1.0 : c.weights[i];
    // A frame the robust loss rejects is out of the fit test's chi-square and its dof: the test
    // is of the frames the answer rests on (the consensus), not of the outliers.
    if (!(w < kRejectedWeight)) {
      t->chi2 += s2;
      t->rows += k;
    }
    // (The plain loss's rho is s2, and sqrt(1) is 1, without the calls.)
    t->cost += 0.5 * (plain ? s2 : robust_cost(opt.loss, opt.loss_scale, s2));
    const double sw = w == 1.0 ? 1.0 : std::sqrt(w);
    for (int r = 0; r < k; ++r) {
      // d row / d theta (q: position + tau velocity + alpha H up - eps arm), times sqrt(weight),
      // written into the stack directly.
      const Eigen::RowVector3d j = sw * rows[r].dq;
      const Eigen::Index at = stacked;
      for (int a = 3; a < n; ++a) col[a][at] = 0;
      for (int a = 0; a < 3; ++a) col[a][at] = j(a);
      if (turning) [[unlikely]] {
        // dq/dv_xy = D and dq/dw = dD/dw v_xy, with their share of q_z on the tilted plane.
        const double jx = j(0) + slope.x() * j(2), jy = j(1) + slope.y() * j(2);
        col[3][at] = jx * tm.S + jy * tm.C;
        col[4][at] = -jx * tm.C + jy * tm.S;
        col[iW][at] = jx * d_dw.x() + jy * d_dw.y();
        for (int v = 0; tilted && v < 2; ++v) col[iS + v][at] = d(v) * j(2);
      } else {
        for (int v = 0; v < nv; ++v) col[3 + v][at] = tau * j(v);
        if (tilted) {
          for (int v = 0; v < 2; ++v) {
            col[3 + v][at] += tau * slope(v) * j(2);
            col[iS + v][at] = tau * vel(v) * j(2);
          }
        }
      }
      if (size) col[iH][at] = sw * rows[r].dH;
      if (scale) col[iE][at] = -j.dot(arm);
      if (accel) Aw.row(stacked) = (sw * 0.5 * tau * tau) * rows[r].dq;
      rw(stacked) = sw * rows[r].r;
      if (with_info) {
        const auto Jn = Jw.row(stacked).head(n);
        t->info[rows[r].cue].noalias() += Jn.transpose() * Jn;
      }
      ++stacked;
    }
  }
  st.rows = stacked;
  if (accel) *accel = Jw.topLeftCorner(stacked, n).transpose() * Aw.topRows(stacked);
  pseudo_rows(c, th, [&](double r, const RowP& J, Cue cu) {
    t->chi2 += r * r;
    t->cost += 0.5 * r * r;
    t->rows += 1;
    if (with_info) t->info[cu].noalias() += J.transpose() * J;
  });
  t->pending = st.id;
  if (normal) complete_terms(c, th, t);
  return true;
}

// The per-cue information of the latest evaluation, made at th without it (its rows still on the
// row stack), summed as evaluate sums it: row by row, then the pseudo-rows.
void stack_info(const Context& c, const VecP& th, Terms* t) {
  FLYLOC_CHECK(t->pending == row_stack().id && c.raw.valid && same_state(c.raw.th, th),
               "the row stack holds another evaluation's rows");
  const Eigen::MatrixXd& Jw = row_stack().J;
  const int n = c.layout.n();
  t->info.assign(kCueCount, MatP::Zero(n, n));
  Eigen::Index stacked = 0;
  for (std::size_t i = 0; i < c.raw.count.size(); ++i) {
    for (int r = 0; r < c.raw.count[i]; ++r, ++stacked) {
      const auto Jn = Jw.row(stacked).head(n);
      t->info[c.raw.rows[i][r].cue].noalias() += Jn.transpose() * Jn;
    }
  }
  pseudo_rows(c, th, [&](double, const RowP& J, Cue cu) { t->info[cu].noalias() += J.transpose() * J; });
}

struct Fit {
  bool converged = false;
  bool valid = false;  // evaluated at least at the start
  VecP th;
  Terms terms;
  int iterations = 0;
};

constexpr double kStallDecrement = 1e-9;
// Two converged starts agree: costs within a twentieth of a unit (a small fraction of chi-square's
// spread; plus a relative part for badly fitting models), positions within 0.1 % of the range.
constexpr double kAgreeCost = 0.05;
constexpr double kAgreeCostRelative = 1e-5;
constexpr double kAgreePosition = 1e-3;
// A start's solve is repeated with the row sigmas taken at its optimum when they moved more than this.
constexpr double kSettledChange = 1e-3;
// A solve takes the row sigmas again where its position moved more than this fraction of the range.
constexpr double kRefreezeMove = 1e-2;
constexpr int kMaxRefreezes = 4;
// The turning fit's starts: the constant-velocity solution with w = 0 and +-this, rad/s.
constexpr double kTurnStart = 0.3;
constexpr double kConvergedDecrement = 1e-10;
// A profile point needs its cost to a small fraction of one unit of chi-square only, and of its
// rise above the optimum: far out (the floor of the range, chi-square up by hundreds) the fit is
// poor, Gauss-Newton converges slowly, and only where the rise crosses kProfileRoot^2 is used.
constexpr double kProfileDecrement = 1e-6;
constexpr double kProfileRiseFraction = 1e-3;

// Levenberg-Marquardt with IRLS reweighting for the robust losses (as solve_mle).
// at_start: the terms at start with the row sigmas already taken there (c.row_inv_sd) and unit
// weights, which spares the first evaluation (their H and g may be pending, the row stack holding
// their rows).
Fit run_lm(Context& c, const VecP& start, const Terms* at_start = nullptr) {
  Fit f;
  const EstimateOptions& opt = *c.p->options;
  const bool robust = opt.loss != RobustLoss::kNone;
  c.weights.assign(c.p->obs.size(), 1.0);
  auto reweight = [&](const Terms& t) {
    for (std::size_t i = 0; i < t.sq.size(); ++i) c.weights[i] = robust_weight(opt.loss, opt.loss_scale, t.sq[i]);
  };
  VecP th = start;
  Terms t;
  if (at_start) {
    t = *at_start;
    complete_terms(c, th, &t);
  } else {
    std::vector<std::array<double, 3>> frozen;
    if (!evaluate(c, th, &t, false, &frozen)) return f;
    c.row_inv_sd = std::move(frozen);
  }
  if (robust) {
    reweight(t);
    if (!evaluate(c, th, &t, false)) return f;
  }
  f.valid = true;
  double lambda = 1e-4;
  bool converged = false;
  int it = 0;
  // With the range pinned (the profile), steps are taken in the tangent space of the sphere
  // |p - c_ref| = r (basis N: two directions across the line of sight, the other states as they
  // are) and the position is put back on the sphere.
  const bool pinned = c.pin_range > 0;
  const Vec3 c_ref = c.p->ref.camera_position;
  MatP N;
  const auto tangent = [&](const VecP& x) {
    const int n = static_cast<int>(x.size());
    N.setZero(n, n - 1);
    const Vec3 u = (x.head<3>() - c_ref).normalized();
    const Vec3 a = std::abs(u.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    const Vec3 t1 = u.cross(a).normalized(), t2 = u.cross(t1);
    N.block<3, 1>(0, 0) = t1;
    N.block<3, 1>(0, 1) = t2;
    for (int k = 3; k < n; ++k) N(k, k - 1) = 1;
  };
  const auto decrement_of = [&](const Terms& tt) {
    if (!pinned) return tt.g.dot(tt.H.ldlt().solve(tt.g));
    const VecP gr = N.transpose() * tt.g;
    return gr.dot((N.transpose() * tt.H * N).ldlt().solve(gr));
  };
  if (pinned) tangent(th);
  Vec3 frozen_at = th.head<3>();
  int refreezes = 0;
  Terms t_new;  // a trial step's (its buffers kept across steps)
  for (; it < opt.max_iterations && !converged; ++it) {
    bool accepted = false;
    while (!accepted && lambda < 1e12) {
      VecP th_new;
      if (pinned) {
        MatP Hd = N.transpose() * t.H * N;
        Hd.diagonal() *= (1.0 + lambda);
        Hd.diagonal().array() += 1e-30;
        th_new = th + N * Hd.ldlt().solve(-(N.transpose() * t.g));
        const Vec3 d = th_new.head<3>() - c_ref;
        if (d.norm() > 0) th_new.head<3>() = c_ref + c.pin_range / d.norm() * d;
      } else {
        MatP Hd = t.H;
        Hd.diagonal() *= (1.0 + lambda);
        Hd.diagonal().array() += 1e-30;
        th_new = th + Hd.ldlt().solve(-t.g);
      }
      const VecP delta = th_new - th;
      // The cost decides; H and g only for a step that is kept with these row sigmas.
      if (delta.allFinite() && evaluate(c, th_new, &t_new, false, nullptr, nullptr, false) && t_new.cost <= t.cost) {
        if (pinned) tangent(th_new);
        th = th_new;
        std::swap(t, t_new);
        lambda = std::max(lambda / 10, 1e-12);
        accepted = true;
        // Far from where the row sigmas were taken: take them here (the same fixed point, reached
        // without a second solve).
        if (!pinned && refreezes < kMaxRefreezes &&
            (th.head<3>() - frozen_at).norm() > kRefreezeMove * (frozen_at - c_ref).norm()) {
          ++refreezes;
          std::vector<std::array<double, 3>> fr;
          if (!evaluate(c, th, &t, false, &fr)) return f;
          c.row_inv_sd = std::move(fr);
          frozen_at = th.head<3>();
          converged = false;
        } else {
          // Converged when a full Gauss-Newton step from here would lower the cost by rounding
          // only (a tiny damped step is no proof: the likelihood can be long and flat).
          complete_terms(c, th, &t);
          const double decrement = decrement_of(t);
          const double tolerance =
              pinned ? std::max(kProfileDecrement * (1.0 + t.cost), kProfileRiseFraction * (t.cost - c.pin_base_cost))
                     : kConvergedDecrement * (1.0 + t.cost);
          converged = std::isfinite(decrement) && decrement <= tolerance;
        }
      } else {
        lambda *= 10;
      }
    }
    if (!accepted) {
      const double decrement = decrement_of(t);
      converged = std::isfinite(decrement) && decrement <= kStallDecrement * (1.0 + t.cost);
      ++it;
      break;
    }
    if (robust && !converged) {
      reweight(t);
      if (!evaluate(c, th, &t, false)) return f;
    }
  }
  if (robust) {
    reweight(t);
    evaluate(c, th, &t, false);
  }
  f.converged = converged;
  f.th = th;
  f.terms = std::move(t);
  f.iterations = it;
  return f;
}

// The terms at a fit's optimum with the row variances taken there: a solve holds them at its
// start, and a cost compared across starts (or with a profile point) must not depend on where
// that was (without the per-cue information: only the best start's is needed, fit_model). H and g
// are left to complete_terms: only a solve started from here needs them.
// Returns the largest relative change of a row's sigma from the solve's (infinite: no evaluation).
double settle(Context& c, Fit* f) {
  Terms t;
  std::vector<std::array<double, 3>> frozen;
  if (!evaluate(c, f->th, &t, false, &frozen, nullptr, false)) return std::numeric_limits<double>::infinity();
  double change = 0;
  if (c.row_inv_sd.size() != frozen.size()) change = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < frozen.size() && std::isfinite(change); ++i) {
    for (int r = 0; r < 3; ++r) {
      if (frozen[i][r] > 0) change = std::max(change, std::abs(c.row_inv_sd[i][r] / frozen[i][r] - 1));
    }
  }
  c.row_inv_sd = std::move(frozen);
  f->terms = std::move(t);
  return change;
}

// ---- starting points -------------------------------------------------------------------------

// The point nearest all rays (sum of squared perpendicular distances), if well conditioned and
// in front of every camera.
constexpr double kNearestStartM = 0.1;

std::optional<Vec3> nearest_to_rays(const Problem& p) {
  Mat3 A = Mat3::Zero();
  Vec3 y = Vec3::Zero();
  for (const auto& o : p.obs) {
    const Vec3 b = o.b_world();
    const Mat3 P = Mat3::Identity() - b * b.transpose();
    A += P;
    y += P * o.camera_position();
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(A);
  if (!(eig.eigenvalues()(0) > 1e-9 * eig.eigenvalues()(2))) return std::nullopt;
  const Vec3 x = A.ldlt().solve(y);
  // Rays from (nearly) one point meet there: a start at the cameras is no start.
  for (const auto& o : p.obs) {
    if (!(o.b_world().dot(x - o.camera_position()) > kNearestStartM)) return std::nullopt;
  }
  return x;
}

Vec3 world_dir(const Observation& o, double x, double y) { return o.T_world_cam.R * Vec3(x, y, 1); }

// The base where the last frame's bottom-edge ray meets the ground, and the height where the top
// ray passes above it: the centre and H.
std::optional<std::pair<Vec3, double>> ground_start(const Context& c) {
  const auto& obs = c.p->obs;
  for (std::size_t j = obs.size(); j-- > 0;) {
    const Measured& m = c.meas[j];
    if (!m.edges) continue;
    const Observation& o = obs[j];
    const Vec3 db = world_dir(o, m.center.x(), m.bottom), dt = world_dir(o, m.center.x(), m.top);
    const Vec3& cam = o.camera_position();
    if (!(db.z() < 0) || !(cam.z() > c.ground_z)) continue;
    const Vec3 base = cam + (c.ground_z - cam.z()) / db.z() * db;
    const double lt = (base - cam).head<2>().norm() / std::max(1e-9, dt.head<2>().norm());
    const double H = std::max(0.05, cam.z() + lt * dt.z() - c.ground_z);
    return std::pair<Vec3, double>{base + 0.5 * H * kUp, H};
  }
  return std::nullopt;
}

// Along the last frame's centre ray at the depth where the prior height fits the box.
std::optional<Vec3> prior_start(const Context& c) {
  const auto& obs = c.p->obs;
  for (std::size_t j = obs.size(); j-- > 0;) {
    const Measured& m = c.meas[j];
    if (!m.edges) continue;
    const double Z = c.prior_mean / (m.bottom - m.top);
    return obs[j].camera_position() + Z * world_dir(obs[j], m.center.x(), m.center.y());
  }
  return std::nullopt;
}

// H from a centre: the box heights times the depths.
double height_from(const Context& c, const Vec3& centre, const Vec3& vel) {
  std::vector<double> h;
  const auto& obs = c.p->obs;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (!c.meas[i].edges) continue;
    const Vec3 q = centre + (obs[i].time_s - c.p->ref.time_s) * vel;
    const double Z = (obs[i].T_world_cam.R.transpose() * (q - obs[i].camera_position())).z();
    if (Z > 0) h.push_back(Z * (c.meas[i].bottom - c.meas[i].top));
  }
  if (h.empty()) return c.layout.cues.prior ? c.prior_mean : 1.0;
  std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
  return std::max(1e-3, h[h.size() / 2]);
}

VecP make_theta(const Context& c, const Vec3& pos, const Vec3& vel, std::optional<double> H) {
  const Layout& L = c.layout;
  VecP th = VecP::Zero(L.n());
  th.head<3>() = pos;
  for (int k = 0; k < L.nv(); ++k) th(3 + k) = vel(k);
  if (L.cues.size) th(L.iH()) = H ? *H : height_from(c, pos, L.velocity(th));
  if (L.slope) th.segment<2>(L.iS()).setZero();
  if (L.scale) th(L.iE()) = 0;
  return th;
}

// The linear solution's state, a start for the moving fits: solved when a fit first gets to it
// (most stop at an earlier start), with the frames prepared then where p has not.
class LinearStart {
 public:
  explicit LinearStart(const Problem& p) : p_(&p) {}
  const std::vector<VecP>& get() {
    if (!solved_) {
      solved_ = true;
      const auto solve = [&](const Problem& q) {
        if (const Solution lin = solve_linear(q); lin.status == Status::kOk) starts_.push_back(lin.s);
      };
      if (p_->prep.size() == p_->obs.size()) {
        solve(*p_);
      } else {
        Problem q = p_->view();
        q.prep = prepare(q.obs);
        solve(q);
      }
    }
    return starts_;
  }

 private:
  const Problem* p_;
  bool solved_ = false;
  std::vector<VecP> starts_;
};

// ---- one model ------------------------------------------------------------------------------

struct ModelFit {
  Layout layout;
  Status status = Status::kFailed;
  std::string message;
  VecP th;
  MatP cov;       // inverse information (not inflated)
  Terms terms;    // at th, with per-cue information
  int iterations = 0;
  std::vector<double> weights;
  // auto's static answer: the covariance reported instead of cov, in motion_layout's parameters
  // (undetected_motion); empty otherwise.
  MatP motion_cov;
  Layout motion_layout;
  bool accel_cov = false;  // motion_cov is a moving answer's, with an undetected acceleration
  double speed_prior = 0;  // > 0: the velocity states' prior (range_profile of a static answer)
  [[nodiscard]] int dof() const { return terms.rows - layout.n(); }
};

Context make_context(const Problem& p, const Layout& L, const std::vector<Measured>& meas) {
  Context c;
  c.p = &p;
  c.layout = L;
  c.meas = meas;
  c.frames.reserve(p.obs.size());
  for (const auto& o : p.obs) {
    c.frames.push_back({o.T_world_cam.R.transpose(), o.camera_position() - p.ref.camera_position,
                        o.time_s - p.ref.time_s});
  }
  const EstimateOptions& opt = *p.options;
  c.camera_var = opt.camera_sigma_m * opt.camera_sigma_m;
  if (opt.size_prior_m) {
    c.prior_mean = (*opt.size_prior_m)(0);
    c.prior_sigma = (*opt.size_prior_m)(1);
  }
  if (L.cues.ground) {
    double z = 0;
    Vec2 ctr = Vec2::Zero();
    for (const auto& o : p.obs) {
      z += o.camera_position().z() - *o.agl_m;
      ctr += o.camera_position().head<2>();
    }
    c.ground_z = z / static_cast<double>(p.obs.size());
    c.camera_centroid = ctr / static_cast<double>(p.obs.size());
    c.ground_sigma = std::max(1e-3, opt.agl_sigma_m);  // 1 mm floor: exact options
    c.slope_sigma = std::tan(opt.ground_slope_sigma_rad);
  }
  return c;
}

double chi2_upper_tail(double x, double dof) {
  if (!(dof > 0)) return 1.0;
  if (!(x > 0)) return 1.0;
  // In double (boost promotes to long double by default: several times the cost, for digits that
  // a test at 1 % or 1e-8 never reads).
  using InDouble = boost::math::policies::policy<boost::math::policies::promote_double<false>>;
  return boost::math::gamma_q(0.5 * dof, 0.5 * x, InDouble());
}

// extra: position-velocity starts (the linear solution's), or none. every_start: try them all (the
// lowest cost wins), instead of stopping at the first converged fit that the residuals accept or
// at two that agree.
ModelFit fit_model(const Problem& p, const Layout& L, const std::vector<Measured>& meas, LinearStart* extra,
                   const std::vector<VecP>& full_starts = {}, bool every_start = false) {
  ModelFit out;
  out.layout = L;
  Context c = make_context(p, L, meas);
  // The starts in the order tried, each made when the loop gets to it (most fits stop at the
  // first or second): the full states given, the ground's, the prior's, the point nearest the
  // rays, the extra ones, and a range sweep along the last centre ray, the start of last resort
  // (nearest the best fit's range first).
  const Observation& last = p.obs.back();
  std::array<double, 4> sweep{3.0, 10.0, 30.0, 100.0};
  std::optional<Fit> best;
  const std::vector<VecP>* extra_starts = nullptr;
  int stage = 0;
  std::size_t k = 0;
  const auto next_start = [&]() -> std::optional<VecP> {
    for (;; ++stage, k = 0) {
      switch (stage) {
        case 0:
          if (k < full_starts.size()) return full_starts[k++];
          break;
        case 1:
          if (k++ == 0 && L.cues.ground) {
            if (const auto g = ground_start(c)) return make_theta(c, g->first, Vec3::Zero(), g->second);
          }
          break;
        case 2:
          if (k++ == 0 && L.cues.prior) {
            if (const auto x = prior_start(c)) return make_theta(c, *x, Vec3::Zero(), c.prior_mean);
          }
          break;
        case 3:
          if (k++ == 0) {
            if (const auto x = nearest_to_rays(p)) return make_theta(c, *x, Vec3::Zero(), std::nullopt);
          }
          break;
        case 4:
          if (!extra_starts) {
            static const std::vector<VecP> kNone;
            extra_starts = extra ? &extra->get() : &kNone;
          }
          if (k < extra_starts->size()) {
            const VecP& s6 = (*extra_starts)[k++];
            Vec3 v = s6.tail<3>();
            if (L.motion == Motion::kGroundVelocity) v.z() = 0;
            return make_theta(c, s6.head<3>(), v, std::nullopt);
          }
          break;
        case 5:
          if (k == 0 && best) {
            // Nearest the best fit's range first (in ratio): where that is the optimum, the
            // agreement check converges quickest from there.
            const double rb = (best->th.head<3>() - last.camera_position()).norm();
            std::stable_sort(sweep.begin(), sweep.end(), [&](double a, double b) {
              return std::abs(std::log(a / rb)) < std::abs(std::log(b / rb));
            });
          }
          if (k < sweep.size()) {
            return make_theta(c, last.camera_position() + sweep[k++] * last.b_world(), Vec3::Zero(), std::nullopt);
          }
          break;
        default: return std::nullopt;
      }
    }
  };

  while (const std::optional<VecP> s = next_start()) {
    Fit f = run_lm(c, *s);
    if (!f.valid) continue;
    // The row variances depend on the state: refit once with them taken at the optimum, unless
    // they hardly moved there.
    if (settle(c, &f) > kSettledChange) {
      const bool robust = p.options->loss != RobustLoss::kNone;
      Fit g = run_lm(c, f.th, robust ? nullptr : &f.terms);
      if (g.valid) {
        f = std::move(g);
        settle(c, &f);
      }
    }
    const bool better = !best || (f.converged && !best->converged) ||
                        (f.converged == best->converged && f.terms.cost < best->terms.cost);
    // Two starts that converge to the same optimum: the others are not needed. Costs in units of
    // the fit's own noise scale (as the likelihood ratio takes them): a fit its residuals reject
    // by far (a moving target's static fit, chi-square in the thousands) settles each start's row
    // sigmas to a slightly different fixed point, whose cost differences decide nothing.
    const double scale2 =
        best ? std::max(1.0, best->terms.chi2 / std::max(1, best->terms.rows - L.n())) : 1.0;
    const bool agree =
        best && best->converged && f.converged &&
        std::abs(f.terms.cost - best->terms.cost) <= (kAgreeCost + kAgreeCostRelative * best->terms.cost) * scale2 &&
        (f.th.head<3>() - best->th.head<3>()).norm() <=
            kAgreePosition * (best->th.head<3>() - p.ref.camera_position).norm();
    if (better) {
      best = std::move(f);
      out.weights = c.weights;
    }
    if (every_start) continue;
    // Enough: a converged fit that the residuals accept (the fit test's own level).
    if (best && best->converged &&
        chi2_upper_tail(best->terms.chi2, std::max(1, best->terms.rows - L.n())) >= p.options->test_alpha) {
      break;
    }
    if (agree) break;
  }
  if (!best) {
    out.status = Status::kFailed;
    out.message = "no starting point puts the target in front of every camera";
    return out;
  }
  out.th = best->th;
  out.terms = best->terms;
  out.iterations = best->iterations;
  if (out.terms.pending != 0 && out.terms.pending == row_stack().id) {
    // The best fit was settled last: its rows, still on the stack, are those the evaluation below
    // would make.
    stack_info(c, out.th, &out.terms);
    complete_terms(c, out.th, &out.terms);
  } else {
    // The same terms with the per-cue information: the row sigmas taken at the optimum and the
    // weights it was settled with, as settle did.
    c.weights = out.weights;
    Terms t;
    std::vector<std::array<double, 3>> frozen;
    if (evaluate(c, out.th, &t, true, &frozen)) out.terms = std::move(t);
  }
  double rc = 0;
  if (const auto inv = scaled_inverse_above(out.terms.H, p.options->min_rcond, &rc)) out.cov = *inv;
  if (out.cov.size() == 0) {
    out.status = Status::kUnobservable;
    out.message = fmt::format("the {} model's information matrix is singular (reciprocal condition {:.1e})",
                              motion_name(L.motion), rc);
    out.cov.resize(0, 0);
    return out;
  }
  out.status = best->converged ? Status::kOk : Status::kFailed;
  out.message = best->converged
                    ? fmt::format("converged in {} iterations", best->iterations)
                    : fmt::format("maximum likelihood did not converge in {} iterations", best->iterations);
  return out;
}

// Which cues would resolve a depth the bearings and sizes leave open, for messages (by the names
// of the telemetry column and the options, which the CLI and Python share; no flags here).
std::string missing_cues(const Cues& have, bool boxes) {
  std::vector<std::string> cues;
  // With the ground cue in use its range error grows as range / height x the slope's sigma: far
  // targets seen from low cameras stay open unless the ground is known flatter.
  if (have.ground) {
    cues.push_back("a ground known to be flatter than ground_slope_sigma_rad says (the ground cue is in use, but "
                   "from the camera's height the range it gives is only as good as the ground's slope is known, "
                   "less so the farther the target)");
  }
  if (!have.ground && boxes) cues.push_back("the camera's height above the ground (the telemetry's agl_m column, or one agl_m for every frame)");
  if (!have.prior && boxes) cues.push_back("a prior on the object's size (size_prior_m)");
  if (!boxes) cues.push_back("detection boxes (their bottom edge, with the camera's height above ground)");
  cues.push_back("a drone that accelerates");
  std::string s;
  for (std::size_t i = 0; i < cues.size(); ++i) {
    s += (i == 0 ? "" : i + 1 == cues.size() ? " or " : ", ") + cues[i];
  }
  return s;
}

// The covariance an answer reports: the inverse information, inflated by the noise scale when the
// residuals reject the assumed noise (chi-square test). The telemetry's scale error is already in
// it: eps is a state with its prior, marginalized by the inverse.
double noise_inflation(const Problem& p, const ModelFit& m, FitTest* fit) {
  const EstimateOptions& opt = *p.options;
  fit->chi2 = m.terms.chi2;
  fit->dof = m.dof();
  fit->p_value = chi2_upper_tail(fit->chi2, fit->dof);
  fit->loss = std::string(to_string(opt.loss));
  double inflate = 1.0;
  if (fit->dof > 0 && fit->p_value < opt.test_alpha) {
    const double s2 = fit->chi2 / fit->dof;
    if (s2 > 1) {
      inflate = s2;
      fit->noise_scale = std::sqrt(s2);
    }
  }
  return inflate;
}

// A fit's state in a larger layout with the same cues: the velocity it has (none for a static
// fit), the turn rate 0, the nuisances kept. The larger model contains it, so a fit started there
// can only lower the cost.
VecP embed(const ModelFit& st, const Layout& moving) {
  VecP th = VecP::Zero(moving.n());
  th.head<3>() = st.th.head<3>();
  for (int k = 0; k < std::min(st.layout.nv(), moving.nv()); ++k) th(3 + k) = st.th(3 + k);
  if (moving.cues.size) th(moving.iH()) = st.th(st.layout.iH());
  if (moving.slope) th.segment<2>(moving.iS()) = st.th.segment<2>(st.layout.iS());
  if (moving.scale) th(moving.iE()) = st.th(st.layout.iE());
  return th;
}

// A static answer of auto: the test keeps the static model when it cannot see the motion, and a
// motion it cannot see (along the depth ambiguity above all) still moves the answer. The moving
// model's information at the static solution, with the prior v ~ N(0, speed_sigma^2 I), gives
// what such a motion does to the position (math.md §11.13). False: no prior, or singular.
bool undetected_motion(const Problem& p, const Layout& moving, const std::vector<Measured>& meas, ModelFit* st) {
  const double sv = p.options->speed_sigma_mps;
  if (!(sv > 0)) return false;
  Context c = make_context(p, moving, meas);
  const VecP th = embed(*st, moving);
  if (st->weights.size() == p.obs.size()) c.weights = st->weights;
  Terms t;
  std::vector<std::array<double, 3>> frozen;
  if (!evaluate(c, th, &t, false, &frozen)) return false;
  MatP info = t.H;
  for (int k = 0; k < moving.nv(); ++k) info(3 + k, 3 + k) += 1 / (sv * sv);
  double rc = 0;
  const auto inv = scaled_inverse_above(info, p.options->min_rcond, &rc);
  if (!inv) return false;
  st->motion_cov = *inv;
  st->motion_layout = moving;
  return true;
}

// A moving answer of auto: the target's velocity is constant in the model, not in the world (a car
// braking behind a braking camera, a walker's steps). A constant acceleration a ~ N(0, sigma_a^2 I)
// on each axis the model moves along (sigma_a = velocity_change_sigma_mps / T over the frames'
// time span T), which the fit does not have, moves its answer by
// C B a (C the inverse information, B the information's cross term of theta and a at the
// solution): the error covariance is C + sigma_a^2 (C B)(C B)^T (math.md §11.15).
// False: no prior.
bool undetected_acceleration(const Problem& p, const std::vector<Measured>& meas, ModelFit* mv) {
  if (p.obs.empty()) return false;
  // The velocity's change over the frames' time span T (the frames are in time order), sigma_dv,
  // as a constant acceleration sigma_dv / T: a longer window does not let the target drift ever
  // faster.
  const double span = p.obs.back().time_s - p.obs.front().time_s;
  const double sa = span > 0 ? p.options->velocity_change_sigma_mps / span : 0.0;
  if (!(sa > 0) || mv->layout.motion == Motion::kStatic || mv->cov.size() == 0) return false;
  Context c = make_context(p, mv->layout, meas);
  if (mv->weights.size() == p.obs.size()) c.weights = mv->weights;
  // The row sigmas taken at the solution (freeze), as the covariance's.
  Terms t;
  std::vector<std::array<double, 3>> frozen;
  Eigen::MatrixXd B;
  if (!evaluate(c, mv->th, &t, false, &frozen, &B)) return false;
  const int na = mv->layout.nv();  // on the ground a_z follows the plane, as v_z
  if (mv->layout.tilted()) {
    const Vec2 s = mv->layout.slope_of(mv->th);
    for (int k = 0; k < 2; ++k) B.col(k) += s(k) * B.col(2);
  }
  const Eigen::MatrixXd CB = mv->cov * B.leftCols(na);
  mv->motion_cov = mv->cov + MatP(sa * sa * CB * CB.transpose());
  mv->motion_layout = mv->layout;
  mv->accel_cov = true;
  return true;
}

// The box centre lies on the object's visible side, not at its centre (a car seen obliquely, a
// pedestrian's limbs): a constant offset of the aim point, 1-sigma aim_sigma_fraction times the
// object's width (the median over frames of the box width at the estimated depth).
double aim_sigma(const Problem& p, const Vec3& centre, const Vec3& vel) {
  const double k = p.options->aim_sigma_fraction;
  if (!(k > 0)) return 0.0;
  std::vector<double> w;
  for (const auto& o : p.obs) {
    if (!o.box || !o.box_rays || !(o.box->height > 0)) continue;
    const Vec3 q = centre + (o.time_s - p.ref.time_s) * vel;
    const double Z = (o.T_world_cam.R.transpose() * (q - o.camera_position())).z();
    if (Z > 0) w.push_back(Z * (o.box_rays->bottom_y - o.box_rays->top_y) * o.box->width / o.box->height);
  }
  if (w.empty()) return 0.0;
  std::nth_element(w.begin(), w.begin() + w.size() / 2, w.end());
  return k * w[w.size() / 2];
}

// The camera's mean velocity over the frames (least squares), for the scale family's velocity.
Vec3 camera_velocity(const Problem& p) {
  double tm = 0;
  Vec3 cm = Vec3::Zero();
  for (const auto& o : p.obs) {
    tm += o.time_s;
    cm += o.camera_position();
  }
  const double n = static_cast<double>(p.obs.size());
  tm /= n;
  cm /= n;
  double stt = 0;
  Vec3 stc = Vec3::Zero();
  for (const auto& o : p.obs) {
    stt += (o.time_s - tm) * (o.time_s - tm);
    stc += (o.time_s - tm) * (o.camera_position() - cm);
  }
  return stt > 0 ? Vec3(stc / stt) : Vec3::Zero();
}

// The range profile (math.md §11.14): twice the rise of the cost, minimized over every other
// state with the range pinned at r, in units of the noise scale. The start is the optimum moved
// along the scale family of §11.12, which every cue but the ground and the size prior leaves
// invariant. nullopt: no start in front of every camera.
// c: the context of m's layout with its speed prior, shared by the profile's points.
// from: the side's previous point (moved along the family from there, it is the nearer start),
// set to this point's solution; empty: none yet.
std::optional<double> profile_rise(const Problem& p, const ModelFit& m, Context& c, double r, double inflate,
                                   VecP* from) {
  const Layout& L = m.layout;
  const Vec3 c0 = p.ref.camera_position;
  const VecP& base = from->size() == m.th.size() ? *from : m.th;
  const double s = r / (base.head<3>() - c0).norm();
  VecP th = base;
  th.head<3>() = c0 + s * (base.head<3>() - c0);
  if (L.cues.size) th(L.iH()) = s * base(L.iH());
  const Vec3 v = s * L.velocity(base) + (1 - s) * camera_velocity(p);
  for (int k = 0; k < L.nv(); ++k) th(3 + k) = v(k);
  c.pin_range = r;
  c.pin_base_cost = m.terms.cost;
  Fit f = run_lm(c, th);
  if (!f.valid) return std::nullopt;
  settle(c, &f);
  *from = f.th;
  return std::max(0.0, 2 * (f.terms.cost - m.terms.cost)) / inflate;
}

struct RangeProfile {
  double sigma = 0;  // 1-sigma half-width of the likelihood interval (the wider side), m
  double lo = 0, hi = 0;  // that interval, m
  bool determined = true;  // false: flat to near zero range or beyond 100 times it
};

// Where the likelihood along the range is flatter than its curvature at the optimum says (a
// near-degenerate problem), the interval comes from the profile. On each side the point where
// chi-square has risen by kProfileRoot^2, the 95 % contour of a 3-dof ellipsoid (found from just
// beyond a quadratic's crossing outward, interpolated in the square root of the rise), gives the
// half-width:
// that distance / kProfileRoot, never below sigma_q. So the reported ellipsoid reaches
// as far along the range as the likelihood's own 95 % region. A side that stays flat down to
// kProfileFloor of the range reaches zero; one flat beyond kProfileCeiling times it is not
// determined.
RangeProfile range_profile(const Problem& p, const ModelFit& m, const std::vector<Measured>& meas, double r0,
                           double sigma_q, double inflate) {
  RangeProfile out;
  Context c = make_context(p, m.layout, meas);
  c.speed_prior = m.speed_prior;
  out.sigma = sigma_q;
  out.lo = r0 - sigma_q;
  out.hi = r0 + sigma_q;
  for (const int side : {-1, 1}) {
    // First just beyond where a quadratic likelihood crosses: there one solve per side suffices.
    double delta = kProfileFirstStep * kProfileRoot * sigma_q, prev_delta = 0, prev_root = 0;
    double half = sigma_q;
    VecP last;  // the side's previous point
    for (int k = 0;; ++k) {
      const bool floor = side < 0 && delta >= (1 - kProfileFloor) * r0;
      if (floor) delta = (1 - kProfileFloor) * r0;
      const auto rise = profile_rise(p, m, c, r0 + side * delta, inflate, &last);
      if (!rise) {
        // No fit in front of every camera there: the likelihood ends within delta.
        if (side > 0) out.determined = false;
        half = std::max(sigma_q, delta / kProfileRoot);
        break;
      }
      const double root = std::sqrt(*rise);
      if (root >= kProfileRoot) {
        const double at = prev_delta + (kProfileRoot - prev_root) * (delta - prev_delta) / (root - prev_root);
        half = std::max(sigma_q, at / kProfileRoot);
        break;
      }
      if (floor) {
        half = std::max(sigma_q, r0 / kProfileRoot);
        break;
      }
      if (delta > kProfileCeiling * r0 || k >= kProfileSteps) {
        out.determined = false;
        break;
      }
      prev_delta = delta;
      prev_root = root;
      // Out to just beyond where a likelihood quadratic through this point would cross, between
      // 1.2 and 2 times as far: a step far past the crossing costs a long solve.
      const double aim = root > 0 ? kProfileFirstStep * delta * kProfileRoot / root : 2 * delta;
      delta = std::clamp(aim, 1.2 * delta, 2 * delta);
    }
    if (!out.determined) return out;
    out.sigma = std::max(out.sigma, half);
    (side < 0 ? out.lo : out.hi) = r0 + side * half;
  }
  return out;
}

Estimate to_estimate(const Problem& p, const ModelFit& m, const std::vector<Measured>& meas, std::string_view method,
                     const Cues& available, bool boxes) {
  Estimate e;
  const EstimateOptions& opt = *p.options;
  e.method = std::string(method);
  e.model = std::string(motion_name(m.layout.motion));
  for (const auto& o : p.obs) e.frames_used.push_back(o.frame);
  e.state.frame = p.ref.frame;
  e.state.time_s = p.ref.time_s;
  e.iterations = m.iterations;
  e.cost = m.terms.cost;
  e.status = m.status;
  const std::string resolve = "; it would be resolved by " + missing_cues(available, boxes);
  if (m.status == Status::kUnobservable) {
    e.message = m.message + resolve;
    return e;
  }
  if (m.status != Status::kOk) {
    e.message = m.message;
    return e;
  }
  FitTest fit;
  const bool undetected = m.motion_cov.size() > 0;
  const Layout& shown = undetected ? m.motion_layout : m.layout;
  const double inflate = noise_inflation(p, m, &fit);
  const MatP C = inflate * (undetected ? m.motion_cov : m.cov);
  e.fit = fit;
  e.state.position = m.th.head<3>();
  e.state.velocity = m.layout.velocity(m.th);
  const Mat6P G = shown.G(m.layout.slope_of(m.th), e.state.velocity);
  const Mat6 cov6 = G * C * G.transpose();
  e.state.covariance = 0.5 * (cov6 + cov6.transpose());
  // With the ground cue the answer's height is the ground's under it plus H / 2, whose
  // uncertainties the covariance has: a box edge off the object's (a car's near bottom edge) moves
  // the range along the ground, not the height, so the offset is horizontal (math.md §11.9).
  const double aim = aim_sigma(p, e.state.position, e.state.velocity);
  e.state.covariance.topLeftCorner<2, 2>() += aim * aim * Mat2::Identity();
  if (!m.layout.cues.ground) e.state.covariance(2, 2) += aim * aim;
  e.range_m = (e.state.position - p.ref.camera_position).norm();
  // The range's likelihood interval, where it is wider than the curvature's (math.md §11.14). A
  // static answer's is that of the moving model with the speed prior, the motion its test could
  // not see: along the depth ambiguity that likelihood is far from the quadratic of motion_cov.
  const Vec3 los = (e.state.position - p.ref.camera_position) / e.range_m;
  ModelFit along;
  // (motion_cov without an acceleration is undetected_motion's, which needs a speed prior.)
  const bool moving_profile = undetected && !m.accel_cov;
  if (moving_profile) {
    along.layout = m.motion_layout;
    along.th = embed(m, m.motion_layout);
    along.terms.cost = m.terms.cost;  // the prior adds nothing at v = 0
    along.speed_prior = opt.speed_sigma_mps;
  }
  const ModelFit& profiled = moving_profile ? along : m;
  const Mat3 own = moving_profile ? Mat3(m.motion_cov.topLeftCorner<3, 3>()) : Mat3(m.cov.topLeftCorner<3, 3>());
  const double sigma_q = std::sqrt(std::max(0.0, inflate * los.dot(own * los)));
  const RangeProfile prof = range_profile(p, profiled, meas, e.range_m, sigma_q, inflate);
  if (!prof.determined) {
    e.status = Status::kUnobservable;
    e.message = fmt::format("the range is not determined: the {} model's likelihood stays flat from {:.3g} m "
                            "toward zero or beyond {:.3g} times it{}",
                            moving_profile ? fmt::format("{} model with the speed prior, the static answer's",
                                                         motion_name(m.motion_layout.motion))
                                           : e.model,
                            e.range_m, kProfileCeiling, resolve);
    return e;
  }
  const bool flat = prof.sigma > 1.05 * sigma_q;
  if (flat) e.state.covariance.topLeftCorner<3, 3>() += (prof.sigma * prof.sigma - sigma_q * sigma_q) * los * los.transpose();
  if (m.layout.cues.size) e.size_m = SizeEstimate{m.th(m.layout.iH()), std::sqrt(C(shown.iH(), shown.iH()))};
  if (m.layout.turning()) {
    constexpr double kDeg = 180 / std::numbers::pi;
    e.turn_rate = TurnRateEstimate{kDeg * m.th(m.layout.iW()), kDeg * std::sqrt(C(shown.iW(), shown.iW()))};
  }
  // Information shares: tr(C I_cue), normalized over the cues (the telemetry-scale prior, a
  // nuisance, is left out), so that they sum to 1.
  double total = 0;
  for (int k = 0; k < kCueCount; ++k) {
    const bool used = k == kBearings || (k == kSize && m.layout.cues.size) ||
                      (k == kGround && m.layout.cues.ground) || (k == kPrior && m.layout.cues.prior);
    if (!used) continue;
    const auto share = m.terms.info.size() == kCueCount ? (m.cov * m.terms.info[k]).trace() : 0.0;
    e.cues.push_back({kCueNames[k], share});
    total += e.cues.back().share;
  }
  for (auto& cue : e.cues) cue.share = total > 0 ? cue.share / total : 0.0;
  if (!m.weights.empty()) {
    for (std::size_t i = 0; i < p.obs.size(); ++i) {
      if (m.weights[i] < kRejectedWeight) e.rejected_frames.push_back(p.obs[i].frame);
    }
  }
  const double sigma_r = range_sigma(e.state, p.ref.camera_position);
  if (!(sigma_r <= opt.max_range_sigma_ratio * e.range_m)) {
    e.status = Status::kUnobservable;
    e.message = fmt::format("the range is not determined: 1-sigma {:.3g} m at {:.3g} m ({} model){}", sigma_r,
                            e.range_m, e.model, resolve);
    return e;
  }
  e.message = fmt::format("{} frames; range {:.2f} m +- {:.2f} m (1 sigma); {} model; {}", p.obs.size(), e.range_m,
                          sigma_r, e.model, m.message);
  if (flat) {
    e.message += fmt::format("; the range's likelihood is flatter than its curvature: its 1-sigma interval "
                             "{:.3g}-{:.3g} m is the profile's",
                             prof.lo, prof.hi);
  }
  if (undetected && m.accel_cov) {
    e.message += fmt::format("; the covariance allows a change of the velocity by {:.3g} m/s (1 sigma) over the "
                             "frames that the model does not have",
                             opt.velocity_change_sigma_mps);
  } else if (undetected) {
    e.message += fmt::format("; the covariance allows a motion of {:.3g} m/s (1 sigma) the test could not see",
                             opt.speed_sigma_mps);
  }
  if (fit.noise_scale) {
    e.message += fmt::format("; the residuals reject the assumed noise (chi2 {:.1f} on {} dof, p = {:.1e}): "
                             "covariance inflated by the noise scale {:.2f} squared",
                             fit.chi2, fit.dof, fit.p_value, *fit.noise_scale);
  }
  return e;
}

// The cues the observations and options support: boxes in every frame give the size, and with an
// agl in every frame the ground; a size prior needs boxes.
Cues available_cues(const Problem& p, const std::vector<Measured>& meas, bool* boxes, bool* agl) {
  *boxes = std::all_of(meas.begin(), meas.end(), [](const Measured& m) { return m.edges; });
  *agl = std::all_of(p.obs.begin(), p.obs.end(), [](const Observation& o) { return o.agl_m.has_value(); });
  Cues c;
  c.size = *boxes;
  c.ground = *boxes && *agl;
  c.prior = *boxes && p.options->size_prior_m.has_value();
  return c;
}

Layout make_layout(const EstimateOptions& opt, Motion mo, Cues cues) {
  Layout L;
  L.motion = mo;
  L.cues = cues;
  L.scale = opt.baseline_sigma > 0;
  L.slope = cues.ground && opt.ground_slope_sigma_rad > 0;
  return L;
}

}  // namespace

std::optional<Mat6> upright_crlb(Method method, const Problem& p, const Vec3& pos, const Vec3& vel, double height_m,
                                 double turn_rate) {
  std::vector<Measured> meas;
  for (const auto& o : p.obs) {
    const auto m = measured(o);
    if (!m) return std::nullopt;
    meas.push_back(*m);
  }
  bool boxes = false, agl = false;
  const Cues avail = available_cues(p, meas, &boxes, &agl);
  Cues cues = avail;
  Motion mo = Motion::kStatic;
  switch (method) {
    case Method::kStatic: break;
    case Method::kBearingAngle:
      mo = Motion::kConstantVelocity;
      cues.ground = false;
      break;
    case Method::kGround:
      if (!avail.ground) return std::nullopt;
      mo = Motion::kGroundVelocity;
      break;
    case Method::kAuto:
      if (vel.squaredNorm() > 0) mo = boxes ? Motion::kGroundVelocity : Motion::kConstantVelocity;
      if (mo == Motion::kGroundVelocity && turn_rate != 0) mo = Motion::kGroundTurn;
      break;
    default: return std::nullopt;
  }
  const Layout L = make_layout(*p.options, mo, cues);
  const Context c = make_context(p, L, meas);
  VecP th = make_theta(c, pos, vel, height_m);
  if (L.turning()) th(L.iW()) = turn_rate;
  Terms t;
  std::vector<std::array<double, 3>> frozen;
  if (!evaluate(c, th, &t, false, &frozen)) return std::nullopt;
  Context at = c;
  at.row_inv_sd = std::move(frozen);
  if (!evaluate(at, th, &t, false)) return std::nullopt;
  double rc = 0;
  const auto inv = scaled_inverse(t.H, &rc);
  if (!inv || rc < p.options->min_rcond) return std::nullopt;
  const Mat6P G = L.G(L.slope_of(th), L.velocity(th));
  const Mat6 C = G * (*inv) * G.transpose();
  return Mat6(0.5 * (C + C.transpose()));
}

namespace {
Estimate solve_auto(const Problem& p, const std::vector<Measured>& meas, const Cues& avail, bool boxes,
                    LinearStart& extra);
Estimate auto_with_retry(const Problem& p, const std::vector<Measured>& meas, const Cues& avail, bool boxes,
                         LinearStart& extra);
bool rejected(const Estimate& e, const EstimateOptions& opt);
// The shortest recent window the manoeuvre test tries, frames.
constexpr std::size_t kMinWindowFrames = 8;
}  // namespace

Estimate solve_upright(Method method, const Problem& p) {
  const EstimateOptions& opt = *p.options;
  const std::string_view name = to_string(method);
  const auto fail = [&](Status s, std::string why) {
    Estimate e;
    e.method = std::string(name);
    e.status = s;
    e.message = std::move(why);
    for (const auto& o : p.obs) e.frames_used.push_back(o.frame);
    return e;
  };
  std::vector<Measured> meas;
  meas.reserve(p.obs.size());
  for (const auto& o : p.obs) {
    const auto m = measured(o);
    if (!m) {
      return fail(Status::kFailed,
                  fmt::format("frame {}: the bearing is 90 degrees or more off the optical axis", o.frame));
    }
    meas.push_back(*m);
  }
  bool boxes = false, agl = false;
  const Cues avail = available_cues(p, meas, &boxes, &agl);
  if ((method == Method::kBearingAngle || method == Method::kGround) && !boxes) {
    return fail(Status::kInsufficient, fmt::format("{} needs a detection box in every frame (its top and bottom)", name));
  }
  if (method == Method::kGround && !agl) {
    return fail(Status::kInsufficient, "ground needs the camera's height above the ground: the telemetry's "
                                       "agl_m column, or one agl_m for every frame");
  }
  LinearStart extra(p);

  const auto layout = [&](Motion mo, Cues cues) { return make_layout(opt, mo, cues); };
  Cues bearing_angle = avail;
  bearing_angle.ground = false;
  switch (method) {
    case Method::kStatic:
      return to_estimate(p, fit_model(p, layout(Motion::kStatic, avail), meas, nullptr), meas, name, avail, boxes);
    case Method::kBearingAngle:
      return to_estimate(p, fit_model(p, layout(Motion::kConstantVelocity, bearing_angle), meas, &extra), meas, name,
                         bearing_angle, boxes);
    case Method::kGround:
      return to_estimate(p, fit_model(p, layout(Motion::kGroundVelocity, avail), meas, &extra), meas, name, avail, boxes);
    default: break;
  }
  Estimate e = auto_with_retry(p, meas, avail, boxes, extra);
  if (!opt.manoeuvre_windows || !rejected(e, opt) || p.obs.size() < 2 * kMinWindowFrames) return e;
  // The manoeuvre test: the residuals reject one motion over all the frames, and neither the
  // noise nor outliers explain it. The most recent half, quarter, ... of them (at least
  // kMinWindowFrames) is tried, and the longest whose fit passes is the answer.
  const std::string all = fmt::format("the residuals reject one motion over all {} frames (chi2 {:.1f} on {} dof, "
                                      "p = {:.1e})",
                                      p.obs.size(), e.fit->chi2, e.fit->dof, e.fit->p_value);
  for (std::size_t m = p.obs.size() / 2; m >= kMinWindowFrames; m /= 2) {
    Problem w = p.view();
    w.obs = p.obs.last(m);
    w.prep.clear();
    const std::vector<Measured> wmeas(meas.end() - static_cast<std::ptrdiff_t>(m), meas.end());
    bool wboxes = false, wagl = false;
    const Cues wavail = available_cues(w, wmeas, &wboxes, &wagl);
    LinearStart wextra(w);
    Estimate ew = auto_with_retry(w, wmeas, wavail, wboxes, wextra);
    if (ew.ok() && ew.fit && !rejected(ew, opt)) {
      ew.message += fmt::format("; {}: a manoeuvre, and the last {} pass (p = {:.2g})", all, m, ew.fit->p_value);
      return ew;
    }
  }
  e.message += fmt::format("; {}, and no recent window of at least {} frames answers with a fit that passes", all,
                           kMinWindowFrames);
  return e;
}

namespace {

// Whether the answer's residuals reject its model and the assumed noise (the fit test).
bool rejected(const Estimate& e, const EstimateOptions& opt) {
  return e.fit && e.fit->dof > 0 && e.fit->p_value < opt.test_alpha;
}

// auto, then the robust refit of a fit its residuals reject.
Estimate auto_with_retry(const Problem& p, const std::vector<Measured>& meas, const Cues& avail, bool boxes,
                         LinearStart& extra) {
  const EstimateOptions& opt = *p.options;
  Estimate e = solve_auto(p, meas, avail, boxes, extra);
  // A plain fit its residuals reject may be one with outliers (a false box, a mis-association):
  // refit with a Cauchy loss and keep that where it rejects frames and the rest pass the test.
  if (opt.loss != RobustLoss::kNone || !opt.robust_retry || !rejected(e, opt)) return e;
  EstimateOptions robust_options = opt;
  robust_options.loss = RobustLoss::kCauchy;
  Problem rp = p.view();
  rp.options = &robust_options;
  Estimate r = solve_auto(rp, meas, avail, boxes, extra);
  const std::string plain = fmt::format("the plain fit's residuals reject the assumed noise (chi2 {:.1f} on {} dof, "
                                        "p = {:.1e})",
                                        e.fit->chi2, e.fit->dof, e.fit->p_value);
  // Outliers are a minority: a fit that leaves out more than a third of the frames is one of
  // another model, not of this one with a few false boxes.
  const bool few = 3 * r.rejected_frames.size() <= p.obs.size();
  if (r.status != Status::kOk || r.rejected_frames.empty() || !few || !r.fit ||
      !(r.fit->p_value >= opt.test_alpha)) {
    e.message += fmt::format("; a Cauchy loss (scale {:.3g}) does not explain them: {}", opt.loss_scale,
                             r.status != Status::kOk      ? "its fit is " + std::string(to_string(r.status))
                             : r.rejected_frames.empty() ? std::string("it rejects no frame")
                             : !few ? fmt::format("it rejects {} of the {} frames", r.rejected_frames.size(),
                                                  p.obs.size())
                                    : fmt::format("the rest still fail the test (p = {:.1e})",
                                                  r.fit ? r.fit->p_value : 0.0));
    return e;
  }
  r.message += fmt::format("; {}: with a Cauchy loss (scale {:.3g}) {} frame{} rejected as outliers and the rest "
                           "pass the test",
                           plain, opt.loss_scale, r.rejected_frames.size(), r.rejected_frames.size() == 1 ? " is" : "s are");
  return r;
}

}  // namespace

namespace {

// auto: the static model unless the data reject it in favour of the moving one.
Estimate solve_auto(const Problem& p, const std::vector<Measured>& meas, const Cues& avail, bool boxes,
                    LinearStart& extra) {
  const EstimateOptions& opt = *p.options;
  const std::string_view name = to_string(Method::kAuto);
  const auto layout = [&](Motion mo, Cues cues) { return make_layout(opt, mo, cues); };
  const ModelFit st = fit_model(p, layout(Motion::kStatic, avail), meas, nullptr);
  // People and vehicles move on the ground: with boxes, the moving model keeps v_z = 0.
  const Motion moving = boxes ? Motion::kGroundVelocity : Motion::kConstantVelocity;
  std::vector<VecP> from_static;
  if (st.status == Status::kOk) from_static.push_back(embed(st, layout(moving, avail)));
  ModelFit mv = fit_model(p, layout(moving, avail), meas, &extra, from_static);
  ModelFit st_shown = st;
  if (st.status == Status::kOk) undetected_motion(p, layout(moving, avail), meas, &st_shown);
  bool keep_static = st.status == Status::kOk;
  std::string choice;
  if (keep_static && mv.terms.rows > 0 && mv.status != Status::kFailed) {
    // Likelihood ratio: the chi-square drop of the moving model, in units of its own noise
    // scale where the residuals exceed the assumed noise, on the extra velocity parameters.
    const int q = mv.layout.nv();
    const double scale2 = std::max(1.0, mv.dof() > 0 ? mv.terms.chi2 / mv.dof() : 1.0);
    const double lr = std::max(0.0, st.terms.chi2 - mv.terms.chi2) / scale2;
    const double p_lr = chi2_upper_tail(lr, q);
    keep_static = p_lr >= opt.model_alpha;
    choice = fmt::format("static model {} (likelihood ratio {:.1f} on {} dof, p = {:.2g})",
                         keep_static ? "kept" : "rejected", lr, q, p_lr);
  } else if (keep_static) {
    choice = "static model (the moving model has no fit)";
  }
  const bool mv_solved = mv.status == Status::kOk || (mv.status == Status::kUnobservable && mv.th.size() > 0);
  if (!keep_static && mv_solved && moving == Motion::kGroundVelocity && opt.turn_alpha > 0) {
    // A turning target: the constant-velocity fit absorbs a turn at another range, and the fit
    // test does not see it. The turn rate w as one more state (math.md §11.17): its score test at
    // the constant-velocity solution (w = 0) first, one evaluation; where that rejects w = 0, the
    // turning fit, kept where its likelihood ratio rejects w = 0 as well.
    const Layout turn = layout(Motion::kGroundTurn, avail);
    const VecP at_cv = embed(mv, turn);
    const double scale2 = std::max(1.0, mv.dof() > 0 ? mv.terms.chi2 / mv.dof() : 1.0);
    double score = 0;
    {
      Context c = make_context(p, turn, meas);
      if (mv.weights.size() == p.obs.size()) c.weights = mv.weights;
      Terms t;
      std::vector<std::array<double, 3>> frozen;
      double rc = 0;
      if (evaluate(c, at_cv, &t, false, &frozen)) {
        if (const auto inv = scaled_inverse_above(t.H, opt.min_rcond, &rc)) score = t.g.dot(*inv * t.g) / scale2;
      }
    }
    // A constant-velocity answer that cannot range the target (the turn taken for a walk far
    // away) is no place for a local test: there the turning fit is tried as well.
    const Vec3 los = mv.th.head<3>() - p.ref.camera_position;
    const double range = los.norm();
    const double range_var =
        mv.cov.size() > 0 ? los.dot(mv.cov.topLeftCorner<3, 3>() * los) / (range * range) : INFINITY;
    const bool unranged = !(std::sqrt(range_var) <= opt.max_range_sigma_ratio * range);
    if (unranged || chi2_upper_tail(score, 1) < opt.model_alpha) {
      std::vector<VecP> starts;
      for (const double w : {0.0, kTurnStart, -kTurnStart}) {
        starts.push_back(at_cv);
        starts.back()(turn.iW()) = w;
      }
      // And the static solution walking at the linear solution's velocity, turning either way:
      // where the constant-velocity solution is far off (unranged above all), the turning one
      // is not near it. Every start is tried (the likelihood in w has more than one minimum).
      if (st.status == Status::kOk && !extra.get().empty()) {
        for (const double w : {kTurnStart, -kTurnStart}) {
          VecP t = embed(st, turn);
          t.segment<2>(3) = extra.get().front().segment<2>(3);
          t(turn.iW()) = w;
          starts.push_back(t);
        }
      }
      ModelFit ct = fit_model(p, turn, meas, &extra, starts, true);
      if (ct.status == Status::kOk) {
        const double lr = std::max(0.0, mv.terms.chi2 - ct.terms.chi2) / scale2;
        const double p_lr = chi2_upper_tail(lr, 1);
        const bool turns = p_lr < opt.turn_alpha;
        choice += fmt::format("; turn {} (score {:.1f}, likelihood ratio {:.1f} on 1 dof, p = {:.2g}; {:.3g} deg/s)",
                              turns ? "model chosen" : "not confirmed", score, lr, p_lr,
                              ct.th(turn.iW()) * 180 / std::numbers::pi);
        if (turns) mv = std::move(ct);
      }
    }
  }
  if (!keep_static && mv.status == Status::kOk) undetected_acceleration(p, meas, &mv);
  Estimate e = keep_static ? to_estimate(p, st_shown, meas, name, avail, boxes) : to_estimate(p, mv, meas, name, avail, boxes);
  if (!choice.empty()) e.message += "; " + choice;
  return e;
}

}  // namespace

}  // namespace flyloc::detail
