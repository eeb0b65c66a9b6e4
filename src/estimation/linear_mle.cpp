// The all-frames estimators: pseudo-linear least squares and maximum likelihood (docs/math.md
// §5-6; docs/method.md).
#include <cmath>
#include <optional>
#include <fmt/format.h>

#include "solvers.hpp"

namespace flyloc::detail {
namespace {

bool in_front(const Problem& p, const Vec6& s, int* bad_frame) {
  for (const auto& o : p.obs) {
    const Vec3 d = s.head<3>() + (o.time_s - p.ref.time_s) * s.tail<3>() - o.camera_position();
    if (!(o.b_world().dot(d) > 0)) {
      if (bad_frame) *bad_frame = o.frame;
      return false;
    }
  }
  return true;
}

}  // namespace

namespace {

// Least squares by Jacobi-scaled normal equations (the systems are small and moderately
// conditioned, so this is accurate and far cheaper than an SVD); empty when singular.
template <int K>
std::optional<Eigen::Matrix<double, K, 1>> scaled_lstsq(const Eigen::Matrix<double, Eigen::Dynamic, K>& A,
                                                        const VecX& y, double* rcond) {
  using MatK = Eigen::Matrix<double, K, K>;
  using VecK = Eigen::Matrix<double, K, 1>;
  const MatK M = A.transpose() * A;
  const VecK d = M.diagonal();
  *rcond = 0;
  if ((d.array() <= 0).any() || !d.allFinite()) return std::nullopt;
  const VecK s = d.array().rsqrt();
  const MatK Ms = s.asDiagonal() * M * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<MatK> eig(Ms, Eigen::EigenvaluesOnly);
  // rcond of A = sqrt(rcond of A^T A)
  *rcond = std::sqrt(std::max(0.0, eig.eigenvalues()(0)) / eig.eigenvalues()(K - 1));
  if (!(*rcond > 1e-13)) return std::nullopt;
  const VecK rhs = s.asDiagonal() * (A.transpose() * y);
  return VecK(s.asDiagonal() * Ms.ldlt().solve(rhs));
}

// Stationary start: the point closest to the first and last rays, if in front of both.
std::optional<Vec6> midpoint_start(const Problem& p) {
  const Observation& a = p.obs.front();
  const Observation& b = p.obs.back();
  const Vec3 da = a.b_world(), db = b.b_world(), w = a.camera_position() - b.camera_position();
  const double A = da.dot(da), B = da.dot(db), C = db.dot(db), D = da.dot(w), E = db.dot(w);
  const double den = A * C - B * B;
  if (!(den > 1e-12)) return std::nullopt;
  const double la = (B * E - C * D) / den, lb = (A * E - B * D) / den;
  if (!(la > 0 && lb > 0)) return std::nullopt;
  Vec6 s = Vec6::Zero();
  s.head<3>() = 0.5 * (a.camera_position() + la * da + b.camera_position() + lb * db);
  return s;
}

}  // namespace

// Pseudo-linear least squares (docs/math.md §5). Each bearing says the target minus
// the camera is perpendicular to the bearing's tangent vectors e1 (horizontal) and e2:
// e^T (p + v tau - c) = 0, linear in the state. The e1 rows involve only the horizontal state, so
// the horizontal problem is solved first, exactly as the paper's plane problem, then the height
// from the e2 rows. Rows are scaled by their angular noise; the row noise is then |d| x N(0, 1).
Solution solve_linear(const Problem& p) {
  Solution sol;
  const int n = static_cast<int>(p.obs.size());
  Eigen::Matrix<double, Eigen::Dynamic, 4> Ah(n, 4), Bv(n, 4);
  Eigen::Matrix<double, Eigen::Dynamic, 2> Av(n, 2);
  VecX yh(n), yv(n);
  for (int i = 0; i < n; ++i) {
    const Observation& o = p.obs[i];
    const Mat32& E = p.prep[i].E;
    const Mat2& W = p.prep[i].W;
    const Mat2 S = (W.transpose() * W).inverse();  // tangent-plane noise covariance
    const double w1 = 1 / std::sqrt(S(0, 0)), w2 = 1 / std::sqrt(S(1, 1));
    const double tau = o.time_s - p.ref.time_s;
    const Vec3 e1 = E.col(0), e2 = E.col(1);
    const Vec3& c = o.camera_position();
    Ah.row(i) << w1 * e1.x(), w1 * e1.y(), w1 * tau * e1.x(), w1 * tau * e1.y();
    yh(i) = w1 * e1.dot(c);
    Bv.row(i) << w2 * e2.x(), w2 * e2.y(), w2 * tau * e2.x(), w2 * tau * e2.y();
    Av.row(i) << w2 * e2.z(), w2 * tau * e2.z();
    yv(i) = w2 * e2.dot(c);
  }
  double rc = 0;
  const auto h = scaled_lstsq<4>(Ah, yh, &rc);
  if (!h) {
    sol.status = Status::kUnobservable;
    sol.message = fmt::format("the linear system is singular (scaled condition number {:.1e})",
                              1.0 / rc);
    return sol;
  }
  const auto v = scaled_lstsq<2>(Av, yv - Bv * *h, &rc);
  if (!v) {
    sol.status = Status::kUnobservable;
    sol.message = "the bearings' elevations do not determine the height";
    return sol;
  }
  Vec6 s;
  s << (*h)(0), (*h)(1), (*v)(0), (*h)(2), (*h)(3), (*v)(1);
  sol.s = s;

  // First-order covariance: theta_h = Mh^-1 Ah^T n_h, theta_v = Mv^-1 Av^T (n_v - Bv theta_h),
  // with independent row noises of variance |d_i|^2 (regressor noise neglected, as usual for
  // this estimator). With P = Mv^-1 Av^T Bv: C_hh = Mh^-1 Sh Mh^-1, C_vh = -P C_hh,
  // C_vv = Mv^-1 Sv Mv^-1 + P C_hh P^T, where S = A^T diag(|d|^2) A.
  VecX var(n);
  for (int i = 0; i < n; ++i) {
    const Observation& o = p.obs[i];
    var(i) = (s.head<3>() + (o.time_s - p.ref.time_s) * s.tail<3>() - o.camera_position())
                 .squaredNorm();
  }
  const Eigen::Matrix4d Mh_inv = (Ah.transpose() * Ah).inverse();
  const Mat2 Mv_inv = (Av.transpose() * Av).inverse();
  const Eigen::Matrix4d Chh = Mh_inv * (Ah.transpose() * var.asDiagonal() * Ah) * Mh_inv;
  const Eigen::Matrix<double, 2, 4> P = Mv_inv * (Av.transpose() * Bv);
  const Eigen::Matrix<double, 2, 4> Cvh = -P * Chh;
  const Mat2 Cvv = Mv_inv * (Av.transpose() * var.asDiagonal() * Av) * Mv_inv + P * Chh * P.transpose();
  // Reorder (x, y, vx, vy | z, vz) into (x, y, z, vx, vy, vz).
  const int hi[4] = {0, 1, 3, 4}, vi[2] = {2, 5};
  Mat6 C;
  for (int a = 0; a < 4; ++a) {
    for (int b = 0; b < 4; ++b) C(hi[a], hi[b]) = Chh(a, b);
    for (int b = 0; b < 2; ++b) C(vi[b], hi[a]) = C(hi[a], vi[b]) = Cvh(b, a);
  }
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) C(vi[a], vi[b]) = Cvv(a, b);
  sol.cov_theta = MatS(C);
  sol.model = MotionModel::full();
  sol.status = Status::kOk;
  sol.message = "pseudo-linear least squares";
  return sol;
}

// Relative predicted decrease below which a step that cannot lower the cost counts as converged.
constexpr double kStallDecrement = 1e-9;

Solution solve_mle(const Problem& p) {
  Solution start = solve_linear(p);
  if (start.status != Status::kOk) return start;
  Solution sol;
  sol.model = MotionModel::full();
  const EstimateOptions& opt = *p.options;
  int bad = 0;
  if (!in_front(p, start.s, &bad)) {
    // The pseudo-linear fit is biased towards the camera and can put the early track behind
    // it. Start instead from the stationary two-view triangulation of the first and last rays.
    const auto mid = midpoint_start(p);
    if (!mid || !in_front(p, *mid, nullptr)) {
      sol.status = Status::kFailed;
      sol.message = fmt::format(
          "no starting point in front of the camera (the linear fit is behind it at frame {})", bad);
      return sol;
    }
    start.s = *mid;
  }

  const int n = static_cast<int>(p.obs.size());
  const double kscale = opt.loss_scale;
  std::vector<double> weights(n, 1.0), sq(n, 0.0);

  // Gauss-Newton normal equations (weighted by the robust weights of the previous iterate) and
  // the robust cost at s. False if a point coincides with a camera.
  auto evaluate = [&](const Vec6& s, Mat6* H, Vec6* g, double* cost) {
    // J = [A, tau A] with A = W E^T (I - u u^T) / |d| (2x3): accumulate A^T A once per frame.
    Mat3 H00 = Mat3::Zero(), H01 = Mat3::Zero(), H11 = Mat3::Zero();
    Vec3 g0 = Vec3::Zero(), g1 = Vec3::Zero();
    double c = 0;
    for (int i = 0; i < n; ++i) {
      const Observation& o = p.obs[i];
      const double tau = o.time_s - p.ref.time_s;
      const Vec3 d = s.head<3>() + tau * s.tail<3>() - o.camera_position();
      const double nd = d.norm();
      if (!(nd > 1e-12)) return false;
      const Vec3 u = d / nd;
      const Eigen::Matrix<double, 2, 3> WEt = p.prep[i].W * p.prep[i].E.transpose();
      const Vec2 r = WEt * u;
      const Eigen::Matrix<double, 2, 3> A = (WEt - (WEt * u) * u.transpose()) / nd;
      sq[i] = r.squaredNorm();
      c += robust_cost(opt.loss, kscale, sq[i]);
      const Mat3 AtA = weights[i] * A.transpose() * A;
      const Vec3 Atr = weights[i] * A.transpose() * r;
      H00 += AtA;
      H01 += tau * AtA;
      H11 += tau * tau * AtA;
      g0 += Atr;
      g1 += tau * Atr;
    }
    *H << H00, H01, H01.transpose(), H11;
    *g << g0, g1;
    *cost = 0.5 * c;
    return true;
  };
  auto reweight = [&] {
    for (int i = 0; i < n; ++i) weights[i] = robust_weight(opt.loss, kscale, sq[i]);
  };

  Vec6 s = start.s;
  Mat6 H;
  Vec6 g;
  double cost = 0;
  const auto at_camera = [&] {
    sol.status = Status::kFailed;
    sol.message = "the track passes through a camera centre: no bearing is defined there";
    return sol;
  };
  if (!evaluate(s, &H, &g, &cost)) return at_camera();
  if (opt.loss != RobustLoss::kNone) {
    reweight();
    if (!evaluate(s, &H, &g, &cost)) return at_camera();
  }
  double lambda = 1e-4;
  bool converged = false;
  std::optional<double> stalled;  // the decrement where no step was accepted away from a minimum
  int it = 0;
  for (; it < opt.max_iterations && !converged; ++it) {
    // Levenberg-Marquardt: retry with more damping until the cost goes down.
    bool accepted = false;
    while (!accepted && lambda < 1e12) {
      Mat6 Hd = H;
      Hd.diagonal() *= (1.0 + lambda);
      const Vec6 delta = Hd.ldlt().solve(-g);
      const Vec6 s_new = s + delta;
      Mat6 H_new;
      Vec6 g_new;
      double cost_new = 0;
      if (delta.allFinite() && in_front(p, s_new, nullptr) &&
          evaluate(s_new, &H_new, &g_new, &cost_new) && cost_new <= cost) {
        converged = delta.cwiseAbs().maxCoeff() <= 1e-10 * (1.0 + s.cwiseAbs().maxCoeff()) ||
                    cost - cost_new <= 1e-14 * cost;
        s = s_new;
        H = H_new;
        g = g_new;
        cost = cost_new;
        lambda = std::max(lambda / 10, 1e-12);
        accepted = true;
      } else {
        lambda *= 10;
      }
    }
    if (!accepted) {
      // No step lowered the cost. That is a minimum only if the Gauss-Newton decrement g^T H^-1 g
      // (the cost reduction a full step predicts) is at rounding level; otherwise stop as failed.
      const double decrement = g.dot(H.ldlt().solve(g));
      if (std::isfinite(decrement) && decrement <= kStallDecrement * (1.0 + cost)) {
        converged = true;
      } else {
        stalled = decrement;
        ++it;
        break;
      }
    }
    if (opt.loss != RobustLoss::kNone && !converged) {
      reweight();
      if (!evaluate(s, &H, &g, &cost)) return at_camera();
    }
  }
  sol.iterations = it;
  sol.cost = cost;
  sol.s = s;
  if (opt.loss != RobustLoss::kNone) {
    reweight();
    sol.weights = weights;
  }
  if (stalled) {
    sol.status = Status::kFailed;
    sol.message = fmt::format("maximum likelihood stalled after {} iterations: no step lowers the cost, "
                              "yet the gradient is not zero (predicted decrease {:.2e})",
                              it, *stalled);
    return sol;
  }
  if (!converged) {
    sol.status = Status::kFailed;
    sol.message = fmt::format("maximum likelihood did not converge in {} iterations", it);
    return sol;
  }
  sol.status = Status::kOk;
  sol.message = fmt::format("maximum likelihood, converged in {} iterations", it);
  return sol;
}

}  // namespace flyloc::detail
