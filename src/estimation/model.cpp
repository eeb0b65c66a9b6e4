#include "model.hpp"

#include <cmath>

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

Mat32 tangent_basis(const Vec3& b) {
  // e1 = b x up, or b x east looking straight up or down; e2 = b x e1, whose norm is |b| (e1 is
  // a unit vector perpendicular to b): the two square roots are independent.
  double h2 = b.x() * b.x() + b.y() * b.y();
  Vec3 e1(b.y(), -b.x(), 0);
  if (h2 < 1e-18) {
    h2 = b.y() * b.y() + b.z() * b.z();
    e1 = Vec3(0, b.z(), -b.y());
  }
  const double ih = 1 / std::sqrt(h2), ib = 1 / std::sqrt(b.squaredNorm());
  e1 *= ih;
  Mat32 E;
  E.col(0) = e1;
  E.col(1) = ib * b.cross(e1);
  return E;
}

namespace {
// The noise covariance (2x2, symmetric: S00, S01, S11) of E^T b, floored at 1 nrad where it is
// zero (noise-free input would give infinite weights).
Eigen::Vector3d tangent_covariance(const Observation& obs, const Mat32& E) {
  const Mat3& R = obs.T_world_cam.R;
  const Mat3& C = obs.cov_b_cam;
  const Vec3 a = R.transpose() * E.col(0), b = R.transpose() * E.col(1);
  const Vec3 Ca = C * a, Cb = C * b;
  const double s00 = a.dot(Ca), s01 = a.dot(Cb), s11 = b.dot(Cb);
  const double floor = 1e-18;
  if (!(s00 * s11 - s01 * s01 > floor * floor) || !(s00 + s11 > 0)) return {floor, 0, floor};
  return {s00, s01, s11};
}
// W = L^-1 of the Cholesky factor L of S (closed form), with *i00 = 1 / L(0, 0).
Mat2 whitening_of(const Eigen::Vector3d& S) {
  const double l00 = std::sqrt(S(0));
  const double i00 = 1 / l00;
  const double l10 = S(1) * i00;
  const double i11 = 1 / std::sqrt(S(2) - l10 * l10);
  Mat2 W;
  W << i00, 0, -l10 * i00 * i11, i11;
  return W;
}
// Q = E (W^T W) E^T = e1 f1^T + e2 f2^T with (f1, f2) = E W^T W (W lower triangular).
Sym3 quadratic_form(const Mat32& E, const Mat2& W) {
  const double w00 = W(0, 0), w10 = W(1, 0), w11 = W(1, 1);
  const double a00 = w00 * w00 + w10 * w10, a01 = w10 * w11, a11 = w11 * w11;
  const Vec3 e1 = E.col(0), e2 = E.col(1);
  const Vec3 f1 = a00 * e1 + a01 * e2, f2 = a01 * e1 + a11 * e2;
  return Sym3(e1(0) * f1(0) + e2(0) * f2(0), e1(0) * f1(1) + e2(0) * f2(1), e1(0) * f1(2) + e2(0) * f2(2),
              e1(1) * f1(1) + e2(1) * f2(1), e1(1) * f1(2) + e2(1) * f2(2), e1(2) * f1(2) + e2(2) * f2(2));
}
}  // namespace

Mat2 whitening(const Observation& obs, const Mat32& E) { return whitening_of(tangent_covariance(obs, E)); }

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
  // tangent_basis and whitening, restructured so that no square root or division waits on
  // another (their latency, not the arithmetic, set the cost): pass 1 the world bearings and
  // their first tangents, pass 2 the rest.
  std::vector<Prepared> out(obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) {
    Prepared& p = out[i];
    p.b = obs[i].b_world();
    const Vec3& b = p.b;
    double h2 = b.x() * b.x() + b.y() * b.y();
    Vec3 e1(b.y(), -b.x(), 0);
    if (h2 < 1e-18) {
      h2 = b.y() * b.y() + b.z() * b.z();
      e1 = Vec3(0, b.z(), -b.y());
    }
    p.E.col(0) = e1 / std::sqrt(h2);
    p.row_w(0) = 1 / std::sqrt(b.squaredNorm());  // (held here until pass 2)
  }
  for (std::size_t i = 0; i < obs.size(); ++i) {
    Prepared& p = out[i];
    p.E.col(1) = p.row_w(0) * p.b.cross(p.E.col(0));
    const Eigen::Vector3d S = tangent_covariance(obs[i], p.E);
    // W = L^-1 (whitening_of) with L(1, 1) = sqrt(det S / S00): three independent roots.
    const double l00 = std::sqrt(S(0)), rdet = std::sqrt(S(0) * S(2) - S(1) * S(1)), r11 = std::sqrt(S(2));
    const double i00 = 1 / l00, i11 = l00 / rdet;
    p.W << i00, 0, -S(1) * i00 * i00 * i11, i11;
    p.Q = quadratic_form(p.E, p.W);
    p.row_w = Vec2(i00, 1 / r11);
  }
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
      const Mat32 E = tangent_basis(d * inv);
      M = (inv * inv) * quadratic_form(E, whitening(obs[i], E));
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
  if (model.G.cols() == 6 && model.G.isIdentity(0)) return info;
  return model.G.transpose() * info * model.G;
}

namespace {
// Fixed-size kernel: dynamic-size loops cost more than the 6x6 arithmetic itself.
template <int K>
std::optional<MatS> inverse_with_rcond_fixed(const MatS& A, double* rcond) {
  const auto inv = scaled_inverse<CholeskyInverse>(Eigen::Matrix<double, K, K>(A), rcond);
  if (!inv) return std::nullopt;
  return MatS(*inv);
}
template <int K>
std::optional<MatS> inverse_above_fixed(const MatS& A, double min_rcond, double* rcond) {
  const auto inv = scaled_inverse_above<CholeskyInverse>(Eigen::Matrix<double, K, K>(A), min_rcond, rcond);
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
