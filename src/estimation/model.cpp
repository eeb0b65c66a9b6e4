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
  Vec3 e1 = b.cross(Vec3::UnitZ());
  if (e1.norm() < 1e-9) e1 = b.cross(Vec3::UnitX());  // looking straight up or down
  e1.normalize();
  Mat32 E;
  E.col(0) = e1;
  E.col(1) = b.cross(e1).normalized();
  return E;
}

Mat2 whitening(const Observation& obs, const Mat32& E) {
  const Mat32 E_cam = obs.T_world_cam.R.transpose() * E;
  Mat2 S = E_cam.transpose() * obs.cov_b_cam * E_cam;
  // A zero covariance (noise-free input) would give infinite weights: floor it at 1 nrad.
  const double floor = 1e-18;
  if (!(S.determinant() > floor * floor) || !(S.trace() > 0)) S = Mat2::Identity() * floor;
  // Closed-form inverse of the 2x2 Cholesky factor L (S = L L^T): W = L^-1.
  const double l00 = std::sqrt(S(0, 0));
  const double l10 = S(1, 0) / l00;
  const double l11 = std::sqrt(S(1, 1) - l10 * l10);
  Mat2 W;
  W << 1 / l00, 0, -l10 / (l00 * l11), 1 / l11;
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
  const Mat23 WEt = prep.W * prep.E.transpose();
  const Mat3 Q = WEt.transpose() * WEt;
  BearingTerm f;
  f.c = obs.camera_position();
  f.tau = obs.time_s - t_ref;
  f.b = prep.b;
  f.Q << Q(0, 0), Q(0, 1), Q(0, 2), Q(1, 1), Q(1, 2), Q(2, 2);
  return f;
}

std::vector<Prepared> prepare(std::span<const Observation> obs) {
  std::vector<Prepared> out(obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) {
    out[i].b = obs[i].b_world();
    out[i].E = tangent_basis(out[i].b);
    out[i].W = whitening(obs[i], out[i].E);
  }
  return out;
}

MatS information(std::span<const Observation> obs, const Vec6& s, double t_ref,
                 const MotionModel& model, std::span<const double> weights,
                 std::span<const Prepared> prepared) {
  Mat6 info = Mat6::Zero();
  for (std::size_t i = 0; i < obs.size(); ++i) {
    Mat26 J;
    if (prepared.empty()) {
      const double tau = obs[i].time_s - t_ref;
      const Vec3 d = s.head<3>() + tau * s.tail<3>() - obs[i].camera_position();
      if (!(d.norm() > 1e-12)) continue;
      const Mat32 E = tangent_basis(d.normalized());
      if (!residual(obs[i], E, whitening(obs[i], E), s, t_ref, nullptr, &J)) continue;
    } else if (!residual(obs[i], prepared[i].E, prepared[i].W, s, t_ref, nullptr, &J)) {
      continue;
    }
    const double w = weights.empty() ? 1.0 : weights[i];
    info += w * J.transpose() * J;
  }
  // The full model's G is the identity: skip the (dynamic-size, costly) product, same values.
  if (model.G.cols() == 6 && model.G.isIdentity(0)) return info;
  return model.G.transpose() * info * model.G;
}

namespace {
// Fixed-size kernel: dynamic-size loops cost more than the 6x6 arithmetic itself.
template <int K>
std::optional<MatS> inverse_with_rcond_fixed(const MatS& A, double* rcond) {
  const auto inv = scaled_inverse(Eigen::Matrix<double, K, K>(A), rcond);
  if (!inv) return std::nullopt;
  return MatS(*inv);
}
template <int K>
std::optional<MatS> inverse_above_fixed(const MatS& A, double min_rcond, double* rcond) {
  const auto inv = scaled_inverse_above(Eigen::Matrix<double, K, K>(A), min_rcond, rcond);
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
