// The all-frames estimators: pseudo-linear least squares and maximum likelihood (docs/math.md
// §5-6; docs/method.md).
#include <atomic>
#include <cmath>
#include <optional>
#include <span>
#include <vector>
#include <fmt/compile.h>
#include <fmt/format.h>

#include "solvers.hpp"

namespace flyloc::detail {
namespace {

bool in_front(const Problem& p, const Vec6& s, int* bad_frame) {
  for (std::size_t i = 0; i < p.obs.size(); ++i) {
    const Observation& o = p.obs[i];
    const Vec3 d = s.head<3>() + (o.time_s - p.ref.time_s) * s.tail<3>() - o.camera_position();
    if (!(p.prep[i].b.dot(d) > 0)) {
      if (bad_frame) *bad_frame = o.frame;
      return false;
    }
  }
  return true;
}

}  // namespace

namespace {

// The least-squares solution of the normal equations M theta = b, Jacobi-scaled (the systems are
// small and moderately conditioned, so this is accurate and far cheaper than an SVD); empty when
// singular, with *rcond the reciprocal condition number of the rows A (M = A^T A).
template <int K>
std::optional<Eigen::Matrix<double, K, 1>> scaled_normal_solve(const Eigen::Matrix<double, K, K>& M,
                                                               const Eigen::Matrix<double, K, 1>& b,
                                                               double* rcond) {
  using MatK = Eigen::Matrix<double, K, K>;
  using VecK = Eigen::Matrix<double, K, 1>;
  const VecK d = M.diagonal();
  *rcond = 0;
  if ((d.array() <= 0).any() || !d.allFinite()) return std::nullopt;
  const VecK s = d.array().rsqrt();
  const MatK Ms = s.asDiagonal() * M * s.asDiagonal();
  // For speed, the eigenvalues only where the bound from the inverse does not settle the test
  // (rcond_lower_bound); rcond of A = sqrt(rcond of A^T A).
  MatK Ms_inv;
  if (ldlt_inverse(Ms, &Ms_inv) && rcond_lower_bound(Ms_inv) >= kRcondBoundFloor) {
    return VecK(s.asDiagonal() * (Ms_inv * VecK(s.asDiagonal() * b)));
  }
  const Eigen::SelfAdjointEigenSolver<MatK> eig(Ms, Eigen::EigenvaluesOnly);
  *rcond = std::sqrt(std::max(0.0, eig.eigenvalues()(0)) / eig.eigenvalues()(K - 1));
  if (!(*rcond > 1e-13)) return std::nullopt;
  return VecK(s.asDiagonal() * Eigen::LDLT<MatK>(Ms).solve(VecK(s.asDiagonal() * b)));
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

// One frame's two pseudo-linear rows (docs/math.md §5), scaled by their angular noise: the
// horizontal row a_h . (x, y, vx, vy) = y_h, and the vertical row a_v . (z, vz) + b_v . (x, y, vx,
// vy) = y_v.
struct LinearRows {
  Eigen::Vector4d a_h, b_v;
  Vec2 a_v;
  double y_h, y_v;
};

LinearRows linear_rows(const Observation& o, const Prepared& prep, double t_ref) {
  const double w1 = prep.row_w(0), w2 = prep.row_w(1);
  const double tau = o.time_s - t_ref;
  const Vec3 e1 = prep.E.col(0), e2 = prep.E.col(1);
  const Vec3& c = o.camera_position();
  LinearRows r;
  r.a_h << w1 * e1.x(), w1 * e1.y(), w1 * tau * e1.x(), w1 * tau * e1.y();
  r.y_h = w1 * e1.dot(c);
  r.b_v << w2 * e2.x(), w2 * e2.y(), w2 * tau * e2.x(), w2 * tau * e2.y();
  r.a_v << w2 * e2.z(), w2 * tau * e2.z();
  r.y_v = w2 * e2.dot(c);
  return r;
}

// The pseudo-linear estimate, with its first-order covariance when `covariance` (mle's start
// needs only the state).
Solution linear_fit(const Problem& p, bool covariance) {
  Solution sol;
  // The normal equations, summed over the frames (no n-row matrices: fixed-size sums are what
  // makes this cheap). Mh = Ah^T Ah, Mv = Av^T Av, Pv = Av^T Bv.
  Eigen::Matrix4d Mh = Eigen::Matrix4d::Zero();
  Eigen::Vector4d bh = Eigen::Vector4d::Zero();
  Mat2 Mv = Mat2::Zero();
  Vec2 bv = Vec2::Zero();
  Eigen::Matrix<double, 2, 4> Pv = Eigen::Matrix<double, 2, 4>::Zero();
  // The covariance pass needs the rows again: kept, not recomputed (one noise inverse per frame).
  std::vector<LinearRows> kept(covariance ? p.obs.size() : 0);
  for (std::size_t i = 0; i < p.obs.size(); ++i) {
    const LinearRows r = linear_rows(p.obs[i], p.prep[i], p.ref.time_s);
    if (covariance) kept[i] = r;
    Mh += r.a_h * r.a_h.transpose();
    bh += r.y_h * r.a_h;
    Mv += r.a_v * r.a_v.transpose();
    bv += r.y_v * r.a_v;
    Pv += r.a_v * r.b_v.transpose();
  }
  double rc = 0;
  const auto h = scaled_normal_solve<4>(Mh, bh, &rc);
  if (!h) {
    sol.status = Status::kUnobservable;
    sol.message = fmt::format("the linear system is singular (scaled condition number {:.1e})",
                              1.0 / rc);
    return sol;
  }
  const auto v = scaled_normal_solve<2>(Mv, Vec2(bv - Pv * *h), &rc);
  if (!v) {
    sol.status = Status::kUnobservable;
    sol.message = "the bearings' elevations do not determine the height";
    return sol;
  }
  Vec6 s;
  s << (*h)(0), (*h)(1), (*v)(0), (*h)(2), (*h)(3), (*v)(1);
  sol.s = s;
  sol.model = MotionModel::full();
  sol.status = Status::kOk;
  if (!covariance) return sol;

  // First-order covariance: theta_h = Mh^-1 Ah^T n_h, theta_v = Mv^-1 Av^T (n_v - Bv theta_h),
  // with independent row noises of variance |d_i|^2 (regressor noise neglected, as usual for
  // this estimator). With P = Mv^-1 Av^T Bv: C_hh = Mh^-1 Sh Mh^-1, C_vh = -P C_hh,
  // C_vv = Mv^-1 Sv Mv^-1 + P C_hh P^T, where S = A^T diag(|d|^2) A.
  Eigen::Matrix4d Sh = Eigen::Matrix4d::Zero();
  Mat2 Sv = Mat2::Zero();
  for (std::size_t i = 0; i < p.obs.size(); ++i) {
    const Observation& o = p.obs[i];
    const double var = (s.head<3>() + (o.time_s - p.ref.time_s) * s.tail<3>() - o.camera_position())
                           .squaredNorm();
    const LinearRows& r = kept[i];
    Sh += var * r.a_h * r.a_h.transpose();
    Sv += var * r.a_v * r.a_v.transpose();
  }
  const Eigen::Matrix4d Mh_inv = Mh.inverse();
  const Mat2 Mv_inv = Mv.inverse();
  const Eigen::Matrix4d Chh = Mh_inv * Sh * Mh_inv;
  const Eigen::Matrix<double, 2, 4> P = Mv_inv * Pv;
  const Eigen::Matrix<double, 2, 4> Cvh = -P * Chh;
  const Mat2 Cvv = Mv_inv * Sv * Mv_inv + P * Chh * P.transpose();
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
  sol.message = "pseudo-linear least squares";
  return sol;
}

}  // namespace

// Pseudo-linear least squares (docs/math.md §5). Each bearing says the target minus
// the camera is perpendicular to the bearing's tangent vectors e1 (horizontal) and e2:
// e^T (p + v tau - c) = 0, linear in the state. The e1 rows involve only the horizontal state, so
// the horizontal problem is solved first, exactly as the paper's plane problem, then the height
// from the e2 rows. Rows are scaled by their angular noise; the row noise is then |d| x N(0, 1).
Solution solve_linear(const Problem& p) { return linear_fit(p, true); }

// Relative predicted decrease below which a step that cannot lower the cost counts as converged.
constexpr double kStallDecrement = 1e-9;

// Predicted cost decrease below which a step is taken without comparing costs: the cost (~n/2
// for n frames) is computed to ~1e-13 of itself (each whitened residual W E^T u loses eps/sigma
// to rounding), so a smaller decrease cannot be verified (docs/math.md §6.3).
constexpr double kUnresolvedDecrease = 1e-12;

namespace {
// How often mle's `last` prediction failed (mle_failed_predictions: its tests reach that path).
std::atomic<long> failed_predictions{0};
}  // namespace

Solution solve_mle(const Problem& p) {
  Solution start = linear_fit(p, false);
  if (start.status != Status::kOk) return start;
  Solution sol;
  sol.model = MotionModel::full();
  const EstimateOptions& opt = *p.options;
  const int n = static_cast<int>(p.obs.size());
  const bool robust = opt.loss != RobustLoss::kNone;
  const double kscale = opt.loss_scale;
  // Robust weights per frame and the squared residuals they are taken from (robust losses only).
  std::vector<double> weights(robust ? n : 0, 1.0), sq(robust ? n : 0, 0.0);

  // The frames in groups of four, structure of arrays (bearing_term's c, tau, b and Q): each
  // quantity of four frames in one array, so that the per-frame arithmetic below runs on the SIMD
  // lanes (SSE2 or NEON: two packets, whose chains overlap; faster than pairs) at once. A count
  // that is not a multiple of four is padded with frames of zero weight (Q = 0: they add exact
  // zeros) far from any target, their bearings pointing at any point in front of the others.
  constexpr int kLanes = 4;
  using A2 = Eigen::Array<double, kLanes, 1>;
  struct Group {
    Group() {}  // (not zero-filled: every lane is written below)
    A2 cx, cy, cz, tau, bx, by, bz, Q[6];
    A2 ux, uy, uz, inv;  // at the latest evaluation: u = d / |d| and 1 / |d|
  };
  const int np = (n + kLanes - 1) / kLanes;
  std::vector<Group> groups(np);
  for (int i = 0; i < kLanes * np; ++i) {
    Group& G = groups[i / kLanes];
    const int l = i % kLanes;
    const Vec3& c = p.obs[i < n ? i : 0].camera_position();
    G.cx(l) = c.x(), G.cy(l) = c.y();
    if (i < n) {
      const Prepared& f = p.prep[i];
      G.cz(l) = c.z(), G.tau(l) = p.obs[i].time_s - p.ref.time_s;
      G.bx(l) = f.b.x(), G.by(l) = f.b.y(), G.bz(l) = f.b.z();
      for (int k = 0; k < 6; ++k) G.Q[k](l) = f.Q(k);
    } else {
      G.cz(l) = c.z() + 1e9, G.tau(l) = 0.0;
      G.bx(l) = 0.0, G.by(l) = 0.0, G.bz(l) = -1.0;
      for (int k = 0; k < 6; ++k) G.Q[k](l) = 0.0;
    }
  }
  std::vector<A2> wgroup(robust ? np : 0, A2::Ones());  // the robust weights, grouped
  // At s: the robust cost, the gradient g and the curvature matrix H: the Gauss-Newton normal
  // matrix (weighted by the robust weights of the previous iterate) or, `exact`, the Hessian of
  // the plain cost (math.md §6.3), as bearing_terms has them, per lane. J = [A, tau A]
  // per frame, so H is three 3x3 blocks, the sums of A^T A, tau A^T A and tau^2 A^T A. False if a
  // point coincides with a camera, or, `front`, if a frame sees the track at s behind its camera
  // (a pad's looks down at it from 1e9 m). Two passes: the square roots and divisions first,
  // where those of all the frames overlap (a third faster than one pass, whose every frame waits
  // on its own).
  auto evaluate = [&](const Vec6& s, bool exact, Mat6* H, Vec6* g, double* cost, bool front = false) {
    for (Group& G : groups) {
      const A2 dx = s(0) + G.tau * s(3) - G.cx, dy = s(1) + G.tau * s(4) - G.cy, dz = s(2) + G.tau * s(5) - G.cz;
      if (front && !(G.bx * dx + G.by * dy + G.bz * dz > 0).all()) return false;
      const A2 n2 = dx * dx + dy * dy + dz * dz;
      if (!(n2 > 1e-24).all()) return false;
      const A2 inv = n2.rsqrt();
      G.ux = dx * inv, G.uy = dy * inv, G.uz = dz * inv, G.inv = inv;
    }
    A2 H00[6], H01[6], H11[6], g0[3], g1[3];
    for (int j = 0; j < 6; ++j) H00[j] = H01[j] = H11[j] = A2::Zero();
    for (int j = 0; j < 3; ++j) g0[j] = g1[j] = A2::Zero();
    A2 c = A2::Zero();
    for (int k = 0; k < np; ++k) {
      const Group& G = groups[k];
      A2 a, t[3], M[6];
      bearing_terms(G.Q, G.ux, G.uy, G.uz, exact, &a, t, M);
      A2 w = G.inv * G.inv, gw = G.inv;
      if (robust) {
        for (int l = 0; l < kLanes; ++l) {
          const int i = kLanes * k + l;
          if (i < n) {
            sq[i] = a(l);
            c(l) += robust_cost(opt.loss, kscale, a(l));
          }
        }
        w *= wgroup[k];
        gw *= wgroup[k];
      } else {
        c += a;
      }
      const A2 tw = G.tau * w, ttw = G.tau * tw;
      for (int j = 0; j < 6; ++j) {
        H00[j] += w * M[j];
        H01[j] += tw * M[j];
        H11[j] += ttw * M[j];
      }
      const A2 gr[3] = {gw * t[0], gw * t[1], gw * t[2]};
      for (int j = 0; j < 3; ++j) {
        g0[j] += gr[j];
        g1[j] += G.tau * gr[j];
      }
    }
    const auto sum6 = [](const A2* x) { return Sym3(x[0].sum(), x[1].sum(), x[2].sum(), x[3].sum(), x[4].sum(), x[5].sum()); };
    *H = sym_blocks(sum6(H00), sum6(H01), sum6(H11));
    *g << g0[0].sum(), g0[1].sum(), g0[2].sum(), g1[0].sum(), g1[1].sum(), g1[2].sum();
    *cost = 0.5 * c.sum();
    return true;
  };
  auto reweight = [&] {
    for (int i = 0; i < n; ++i) {
      weights[i] = robust_weight(opt.loss, kscale, sq[i]);
      wgroup[i / kLanes](i % kLanes) = weights[i];
    }
  };

  Vec6 s = start.s;
  Mat6 H;
  Vec6 g;
  double cost = 0;
  // Plain least squares steps by Newton's method, which converges quadratically (a third fewer
  // evaluations than Gauss-Newton here), where its Hessian is positive definite; the robust losses
  // by Gauss-Newton on the reweighted problem. `exact`: H at s is the Hessian.
  bool exact = !robust;
  const auto at_camera = [&] {
    sol.status = Status::kFailed;
    sol.message = "the track passes through a camera centre: no bearing is defined there";
    return sol;
  };
  // H at s as the Gauss-Newton matrix, where it is the Hessian.
  const auto gauss_newton_at_s = [&] {
    if (!exact) return true;
    exact = false;
    return evaluate(s, false, &H, &g, &cost);
  };
  // The start's evaluation checks that every frame sees it in front of its camera.
  if (!evaluate(s, exact, &H, &g, &cost, true)) {
    int bad = 0;
    if (in_front(p, s, &bad)) {
      if (!evaluate(s, exact, &H, &g, &cost)) return at_camera();
    } else {
      // The pseudo-linear fit is biased towards the camera and can put the early track behind
      // it. Start instead from the stationary two-view triangulation of the first and last rays.
      const auto mid = midpoint_start(p);
      if (!mid || !in_front(p, *mid, nullptr)) {
        sol.status = Status::kFailed;
        sol.message = fmt::format(
            "no starting point in front of the camera (the linear fit is behind it at frame {})", bad);
        return sol;
      }
      s = *mid;
      if (!evaluate(s, exact, &H, &g, &cost)) return at_camera();
    }
  }
  if (robust) {
    reweight();
    if (!evaluate(s, false, &H, &g, &cost)) return at_camera();
  }
  double lambda = 1e-4;
  bool converged = false;
  std::optional<double> stalled;  // the decrement where no step was accepted away from a minimum
  // Newton's predicted decreases go as pd_{k+1} ~ pd_k^3 / pd_{k-1}^2 (the error squares at each
  // step). Where that puts the next step's far below what the cost resolves, the step's end is
  // evaluated with the Gauss-Newton matrix (the information) instead of the Hessian, and the step
  // from there (`last`) is taken without another evaluation, by the Hessian of the step before
  // (H_newton: within that step, ~1e-4 of the range, of this point's, so that the error it leaves
  // is that fraction of this step's). A prediction that fails costs the Hessian there.
  double pd_before = 0;  // the predicted decrease of the last accepted Newton step
  bool last = false;
  Mat6 H_newton;
  // A step too small to move s at all.
  const auto negligible = [&](const Vec6& delta) {
    return delta.cwiseAbs().maxCoeff() <= 1e-10 * (1.0 + s.cwiseAbs().maxCoeff());
  };
  int it = 0;
  for (; it < opt.max_iterations && !converged; ++it) {
    // Levenberg-Marquardt: retry with more damping until the cost goes down.
    bool accepted = false;
    while (!accepted && lambda < 1e12) {
      if (last) {
        Mat6 Hn = H_newton;
        Hn.diagonal() *= (1.0 + lambda);
        Vec6 delta;
        if (block_solve6(Hn, Vec6(-g), &delta) && delta.allFinite()) {
          const double pd = -g.dot(delta) - 0.5 * delta.dot(H_newton * delta);
          if (negligible(delta) || pd <= kUnresolvedDecrease * (1.0 + cost)) {
            s += delta;  // H, g and cost stay those of the point before (see above)
            converged = accepted = true;
            break;
          }
        }
        // The prediction failed: the Hessian at s, and on as before.
        failed_predictions.fetch_add(1, std::memory_order_relaxed);
        last = false;
        exact = true;
        if (!evaluate(s, true, &H, &g, &cost)) return at_camera();
      }
      Mat6 Hd = H;
      Hd.diagonal() *= (1.0 + lambda);
      Vec6 delta;
      // The Hessian by its 3x3 blocks (block_solve6), which fails where it is not positive
      // definite, away from a minimum; then Gauss-Newton there.
      if (!exact || !block_solve6(Hd, Vec6(-g), &delta)) {
        if (!gauss_newton_at_s()) return at_camera();
        Hd = H;
        Hd.diagonal() *= (1.0 + lambda);
        delta = Hd.ldlt().solve(-g);
      }
      const Vec6 s_new = s + delta;
      // A Newton step whose predicted decrease the cost cannot resolve is taken without the
      // comparison, and is the last: the quadratic model is exact to far below it.
      const double pd = -g.dot(delta) - 0.5 * delta.dot(H * delta);
      const bool unresolved = exact && pd <= kUnresolvedDecrease * (1.0 + cost);
      const bool small = negligible(delta);
      const bool next_unresolved =
          exact && pd_before > 0 && !(small || unresolved) &&
          pd * (pd / pd_before) * (pd / pd_before) <= 1e-3 * kUnresolvedDecrease * (1.0 + cost);
      // The last point needs the Gauss-Newton matrix (the information, for the covariance).
      const bool exact_new = !robust && !(small || unresolved || next_unresolved);
      Mat6 H_new;
      Vec6 g_new;
      double cost_new = 0;
      if (delta.allFinite() && evaluate(s_new, exact_new, &H_new, &g_new, &cost_new, true) &&
          (cost_new <= cost || unresolved)) {
        converged = small || unresolved || (!exact && cost - cost_new <= 1e-14 * cost);
        if (exact) pd_before = pd;
        last = next_unresolved;  // (which implies not converged)
        if (last) H_newton = H;
        s = s_new;
        H = H_new;
        g = g_new;
        cost = cost_new;
        exact = exact_new;
        lambda = std::max(lambda / 10, 1e-12);
        accepted = true;
      } else {
        lambda *= 10;
      }
    }
    if (!accepted) {
      // No step lowered the cost. That is a minimum only if the Gauss-Newton decrement g^T H^-1 g
      // (the cost reduction a full step predicts) is at rounding level; otherwise stop as failed.
      if (!gauss_newton_at_s()) return at_camera();
      const double decrement = g.dot(H.ldlt().solve(g));
      if (std::isfinite(decrement) && decrement <= kStallDecrement * (1.0 + cost)) {
        converged = true;
      } else {
        stalled = decrement;
        ++it;
        break;
      }
    }
    if (robust && !converged) {
      reweight();
      if (!evaluate(s, false, &H, &g, &cost)) return at_camera();
    }
  }
  if (converged && !gauss_newton_at_s()) return at_camera();
  sol.iterations = it;
  sol.cost = cost;
  sol.s = s;
  if (robust) {
    reweight();
    sol.weights = weights;
  } else {
    sol.information = MatS(H);  // information() at s: the last evaluation's Gauss-Newton matrix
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
  sol.message = fmt::format(FMT_COMPILE("maximum likelihood, converged in {} iterations"), it);
  return sol;
}

long mle_failed_predictions() { return failed_predictions.load(std::memory_order_relaxed); }

}  // namespace flyloc::detail
