#include "model.hpp"

#include <cmath>
#include <type_traits>

#include "flyloc/core/check.hpp"

namespace flyloc::detail {

double robust_cost(RobustLoss loss, double k, double s2) {
  switch (loss) {
    case RobustLoss::kNone: return s2;
    case RobustLoss::kHuber: {
      const double s = std::sqrt(s2);
      return s <= k ? s2 : 2 * k * s - k * k;
    }
    case RobustLoss::kCauchy: return k * k * std::log1p(s2 / (k * k));
  }
  return s2;
}
double robust_weight(RobustLoss loss, double k, double s2) {
  switch (loss) {
    case RobustLoss::kNone: return 1.0;
    case RobustLoss::kHuber: {
      const double s = std::sqrt(s2);
      return s <= k ? 1.0 : k / s;
    }
    case RobustLoss::kCauchy: return 1.0 / (1.0 + s2 / (k * k));
  }
  return 1.0;
}

MotionModel MotionModel::stationary() {
  MotionModel m;
  m.G.setZero(6, 3);
  m.G.topRows(3).setIdentity();
  return m;
}

MotionModel MotionModel::along(const Vec3& dir) {
  MotionModel m;
  m.G.setZero(6, 4);
  m.G.topLeftCorner(3, 3).setIdentity();
  m.G.block<3, 1>(3, 3) = dir.normalized();
  return m;
}

namespace {
using std::sqrt;  // (Eigen's, for its arrays, by argument-dependent lookup)

// c ? a : b, for a double or per lane of an Eigen array; whether c holds anywhere.
inline double pick(bool c, double a, double b) { return c ? a : b; }
inline Eigen::Array2d pick(const Eigen::Array<bool, 2, 1>& c, const Eigen::Array2d& a, const Eigen::Array2d& b) {
  return c.select(a, b);
}
inline bool any(bool c) { return c; }
inline bool any(const Eigen::Array<bool, 2, 1>& c) { return c.any(); }
template <class T>
using MaskOf = std::conditional_t<std::is_same_v<T, double>, bool, Eigen::Array<bool, 2, 1>>;

// A frame's terms for one frame (T = double) or two (T = Eigen::Array2d, a frame per SIMD lane):
// prepare runs them in pairs, tangent_basis, whitening and the CRLB's information one at a time.
// Written with as few square roots and divisions waiting on one another as the formulas allow
// (their latency, not the arithmetic, sets the cost).

// The tangent basis of the world direction b: e1 = b x up, or b x east looking straight up or
// down; e2 = b x e1 / |b|.
template <class T>
void basis_terms(const T* b, T* e1, T* e2) {
  using Mask = MaskOf<T>;
  const T zero = 0 * b[0];
  T h2 = b[0] * b[0] + b[1] * b[1], x = b[1], y = -b[0], z = zero;
  if (const Mask vertical = h2 < 1e-18; any(vertical)) {  // (rare: the selects only then)
    h2 = pick(vertical, T(b[1] * b[1] + b[2] * b[2]), h2);
    x = pick(vertical, zero, x), y = pick(vertical, b[2], y), z = pick(vertical, T(-b[1]), z);
  }
  const T rh = sqrt(h2), ib = 1 / sqrt(T((b[0] * b[0] + b[1] * b[1]) + b[2] * b[2]));
  e1[0] = x / rh, e1[1] = y / rh, e1[2] = z / rh;
  e2[0] = ib * (b[1] * e1[2] - b[2] * e1[1]);
  e2[1] = ib * (b[2] * e1[0] - b[0] * e1[2]);
  e2[2] = ib * (b[0] * e1[1] - b[1] * e1[0]);
}

// The noise of E^T b for the basis (e1, e2): S = E^T R C R^T E (R, the camera rotation, and C,
// the bearing covariance, by rows), floored at 1 nrad where it is zero (noise-free input would
// give infinite weights); out W = L^-1 of its Cholesky factor (w00, w10, w11), Q = E W^T W E^T
// by its six entries and the rows' scales 1 / sqrt(S00), 1 / sqrt(S11).
template <class T>
void noise_terms(const T* R, const T* C, const T* e1, const T* e2, T* w, T* Q, T* rw) {
  using Mask = MaskOf<T>;
  T a[3], c[3], Ca[3], Cc[3];
  for (int j = 0; j < 3; ++j) {
    a[j] = (R[j] * e1[0] + R[3 + j] * e1[1]) + R[6 + j] * e1[2];
    c[j] = (R[j] * e2[0] + R[3 + j] * e2[1]) + R[6 + j] * e2[2];
  }
  for (int i = 0; i < 3; ++i) {
    Ca[i] = (C[3 * i] * a[0] + C[3 * i + 1] * a[1]) + C[3 * i + 2] * a[2];
    Cc[i] = (C[3 * i] * c[0] + C[3 * i + 1] * c[1]) + C[3 * i + 2] * c[2];
  }
  T s00 = (a[0] * Ca[0] + a[1] * Ca[1]) + a[2] * Ca[2];
  T s01 = (a[0] * Cc[0] + a[1] * Cc[1]) + a[2] * Cc[2];
  T s11 = (c[0] * Cc[0] + c[1] * Cc[1]) + c[2] * Cc[2];
  constexpr double kFloor = 1e-18;
  const T zero = 0 * s00;
  // (Not regular: a NaN as well as a zero or negative determinant.)
  if (const Mask regular = (s00 * s11 - s01 * s01 > kFloor * kFloor) && (s00 + s11 > 0); any(!regular)) {
    s00 = pick(regular, s00, T(zero + kFloor)), s01 = pick(regular, s01, zero);
    s11 = pick(regular, s11, T(zero + kFloor));
  }
  // L(1, 1) = sqrt(det S / S00): three independent roots.
  const T l00 = sqrt(s00), rdet = sqrt(T(s00 * s11 - s01 * s01)), r11 = sqrt(s11);
  const T i00 = 1 / l00, i11 = l00 / rdet;
  w[0] = i00, w[1] = -s01 * i00 * i00 * i11, w[2] = i11;
  // Q = E (W^T W) E^T = e1 f1^T + e2 f2^T with (f1, f2) = E W^T W.
  const T a00 = w[0] * w[0] + w[1] * w[1], a01 = w[1] * w[2], a11 = w[2] * w[2];
  T f1[3], f2[3];
  for (int i = 0; i < 3; ++i) f1[i] = a00 * e1[i] + a01 * e2[i], f2[i] = a01 * e1[i] + a11 * e2[i];
  Q[0] = e1[0] * f1[0] + e2[0] * f2[0], Q[1] = e1[0] * f1[1] + e2[0] * f2[1], Q[2] = e1[0] * f1[2] + e2[0] * f2[2];
  Q[3] = e1[1] * f1[1] + e2[1] * f2[1], Q[4] = e1[1] * f1[2] + e2[1] * f2[2], Q[5] = e1[2] * f1[2] + e2[2] * f2[2];
  rw[0] = i00, rw[1] = 1 / r11;
}

// One observation's R and C by rows, as noise_terms takes them.
void rows_of(const Observation& o, double* R, double* C) {
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) R[3 * r + k] = o.T_world_cam.R(r, k), C[3 * r + k] = o.cov_b_cam(r, k);
  }
}

// noise_terms for one observation and the basis E.
void noise_of(const Observation& o, const Mat32& E, Mat2* W, Sym3* Q) {
  double R[9], C[9], e1[3], e2[3], w[3], q[6], rw[2];
  rows_of(o, R, C);
  for (int i = 0; i < 3; ++i) e1[i] = E(i, 0), e2[i] = E(i, 1);
  noise_terms(R, C, e1, e2, w, q, rw);
  if (W) *W << w[0], 0, w[1], w[2];
  if (Q) *Q = Sym3(q[0], q[1], q[2], q[3], q[4], q[5]);
}
}  // namespace

Mat32 tangent_basis(const Vec3& b) {
  double e1[3], e2[3];
  basis_terms(b.data(), e1, e2);
  Mat32 E;
  E << e1[0], e2[0], e1[1], e2[1], e1[2], e2[2];
  return E;
}

Mat2 whitening(const Observation& obs, const Mat32& E) {
  Mat2 W;
  noise_of(obs, E, &W, nullptr);
  return W;
}

bool residual(const Observation& obs, const Mat32& E, const Mat2& W, const Vec6& s, double t_ref,
              Vec2* r, Mat26* J) {
  const double tau = obs.time_s - t_ref;
  const Vec3 d = s.head<3>() + tau * s.tail<3>() - obs.camera_position();
  const double n = d.norm();
  if (!(n > 1e-12)) return false;
  const Vec3 u = d / n;
  if (r) *r = W * (E.transpose() * u);
  if (J) {
    const Mat23 J_r_d = W * E.transpose() * (Mat3::Identity() - u * u.transpose()) / n;
    J->leftCols<3>() = J_r_d;
    J->rightCols<3>() = tau * J_r_d;
  }
  return true;
}

BearingTerm bearing_term(const Observation& obs, const Prepared& prep, double t_ref) {
  BearingTerm f;
  f.c = obs.camera_position();
  f.tau = obs.time_s - t_ref;
  f.b = prep.b;
  f.Q = prep.Q;
  return f;
}

std::vector<Prepared> prepare(std::span<const Observation> obs) {
  std::vector<Prepared> out(obs.size());
  // One frame's terms (T = double), or two frames' (T = Eigen::Array2d, lane l for frame i + l).
  const auto run = [&](std::size_t i, auto one) {
    using T = decltype(one);
    constexpr int lanes = std::is_same_v<T, double> ? 1 : 2;
    T R[9], bc[3], C[9], b[3], e1[3], e2[3], w[3], Q[6], rw[2];
    const auto lane = [](auto& v, int l) -> double& {
      if constexpr (lanes == 1) return v; else return v(l);
    };
    for (int l = 0; l < lanes; ++l) {
      double r[9], c[9];
      rows_of(obs[i + l], r, c);
      for (int k = 0; k < 9; ++k) lane(R[k], l) = r[k], lane(C[k], l) = c[k];
      for (int k = 0; k < 3; ++k) lane(bc[k], l) = obs[i + l].b_cam(k);
    }
    for (int k = 0; k < 3; ++k) b[k] = (R[3 * k] * bc[0] + R[3 * k + 1] * bc[1]) + R[3 * k + 2] * bc[2];
    basis_terms(b, e1, e2);
    noise_terms(R, C, e1, e2, w, Q, rw);
    for (int l = 0; l < lanes; ++l) {
      Prepared& p = out[i + l];
      for (int k = 0; k < 3; ++k) p.b(k) = lane(b[k], l), p.E(k, 0) = lane(e1[k], l), p.E(k, 1) = lane(e2[k], l);
      p.W << lane(w[0], l), 0, lane(w[1], l), lane(w[2], l);
      p.Q = Sym3(lane(Q[0], l), lane(Q[1], l), lane(Q[2], l), lane(Q[3], l), lane(Q[4], l), lane(Q[5], l));
      p.row_w = Vec2(lane(rw[0], l), lane(rw[1], l));
    }
  };
  std::size_t i = 0;
  for (; i + 1 < obs.size(); i += 2) run(i, Eigen::Array2d());
  if (i < obs.size()) run(i, 0.0);
  return out;
}

MatS information(std::span<const Observation> obs, const Vec6& s, double t_ref,
                 const MotionModel& model, std::span<const double> weights,
                 std::span<const Prepared> prepared) {
  // J = [A, tau A] per frame, so the information is three symmetric 3x3 sums (of A^T A, tau A^T A
  // and tau^2 A^T A) instead of a 6x6 update per frame.
  Sym3 H00 = Sym3::Zero(), H01 = Sym3::Zero(), H11 = Sym3::Zero();
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const double tau = obs[i].time_s - t_ref;
    const Vec3 d = s.head<3>() + tau * s.tail<3>() - obs[i].camera_position();
    Sym3 M;
    if (prepared.empty()) {
      // The predicted direction's own tangent plane: E^T u = 0, so A^T A = Q(E) / |d|^2.
      const double n2 = d.squaredNorm();
      if (!(n2 > 1e-24)) continue;
      const double inv = 1 / std::sqrt(n2);
      Sym3 Q;
      noise_of(obs[i], tangent_basis(d * inv), nullptr, &Q);
      M = (inv * inv) * Q;
    } else if (!gauss_newton_block(prepared[i].Q, d, &M)) {
      continue;
    }
    if (!weights.empty()) M *= weights[i];
    H00 += M;
    H01 += tau * M;
    H11 += (tau * tau) * M;
  }
  const Mat6 info = sym_blocks(H00, H01, H11);
  // The full model's G is the identity: skip the (dynamic-size, costly) product, same values.
  if (model.identity()) return info;
  return model.G.transpose() * info * model.G;
}

namespace {
// Fixed-size kernel: dynamic-size loops cost more than the 6x6 arithmetic itself.
template <int K>
std::optional<MatS> inverse_with_rcond_fixed(const MatS& A, double* rcond) {
  const auto inv = scaled_inverse<UnrolledLdltInverse>(Eigen::Matrix<double, K, K>(A), rcond);
  if (!inv) return std::nullopt;
  return MatS(*inv);
}
template <int K>
std::optional<MatS> inverse_above_fixed(const MatS& A, double min_rcond, double* rcond) {
  const auto inv = scaled_inverse_above<UnrolledLdltInverse>(Eigen::Matrix<double, K, K>(A), min_rcond, rcond);
  if (!inv) return std::nullopt;
  return MatS(*inv);
}
}  // namespace

std::optional<MatS> inverse_above(const MatS& A, double min_rcond, double* rcond) {
  *rcond = 0;
  switch (A.rows()) {
    case 3: return inverse_above_fixed<3>(A, min_rcond, rcond);
    case 4: return inverse_above_fixed<4>(A, min_rcond, rcond);
    case 6: return inverse_above_fixed<6>(A, min_rcond, rcond);
    default: break;
  }
  FLYLOC_CHECK(false, "motion models have 3, 4 or 6 parameters");
  return std::nullopt;
}

std::optional<MatS> inverse_with_rcond(const MatS& A, double* rcond) {
  *rcond = 0;
  switch (A.rows()) {
    case 3: return inverse_with_rcond_fixed<3>(A, rcond);
    case 4: return inverse_with_rcond_fixed<4>(A, rcond);
    case 6: return inverse_with_rcond_fixed<6>(A, rcond);
    default: break;
  }
  FLYLOC_CHECK(false, "motion models have 3, 4 or 6 parameters");
  return std::nullopt;
}

}  // namespace flyloc::detail
