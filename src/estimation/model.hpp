#pragma once
// Internal: the bearing likelihood shared by mle, the CRLB and the observability checks, and the
// motion models (full constant velocity, stationary, velocity along one direction).
#include <Eigen/Dense>
#include <cmath>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "flyloc/estimation/estimate.hpp"
#include "flyloc/estimation/estimators.hpp"
#include "flyloc/estimation/observation.hpp"

namespace flyloc::detail {

using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;
/// Matrices in the state space of a motion model: at most 6x6, kept off the heap.
using MatS = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
using VecS = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
using Mat26 = Eigen::Matrix<double, 2, 6>;

/// The common case of observation_problem for two frames at once, each in a lane of SSE2 packets
/// (the test is bound by its multiplications; every estimate checks every frame): true when none
/// of either frame's checks can fail. Any NaN or infinity fails a comparison here, so the full
/// checks then name what is wrong.
[[nodiscard]] inline bool plainly_valid_pair(const Observation& o0, const Observation& o1) {
  if (o0.box_rays || o0.agl_m || o1.box_rays || o1.agl_m) return false;  // checked in full
  using A2 = Eigen::Array2d;
  const double* r0 = o0.T_world_cam.R.data();
  const double* r1 = o1.T_world_cam.R.data();
  A2 r[9];
  for (int k = 0; k < 9; ++k) r[k] = A2(r0[k], r1[k]);
  // R^T R - I by its six entries, summed: NaN propagates through a sum (std::max would drop it);
  // at most 6 x the max. A non-finite R makes it NaN or infinite too.
  const A2 aa = (r[0] * r[0] + r[1] * r[1]) + r[2] * r[2] - 1.0, bb = (r[3] * r[3] + r[4] * r[4]) + r[5] * r[5] - 1.0,
           cc = (r[6] * r[6] + r[7] * r[7]) + r[8] * r[8] - 1.0, ab = (r[0] * r[3] + r[1] * r[4]) + r[2] * r[5],
           ac = (r[0] * r[6] + r[1] * r[7]) + r[2] * r[8], bc = (r[3] * r[6] + r[4] * r[7]) + r[5] * r[8];
  const A2 dev = (aa.abs() + bb.abs()) + (cc.abs() + ab.abs()) + (ac.abs() + bc.abs());
  // |n^2 - 1| < 1.9e-9 implies |n - 1| < 1e-9 (n^2 - 1 = (n - 1)(n + 1)): no square root.
  const A2 b0(o0.b_cam(0), o1.b_cam(0)), b1(o0.b_cam(1), o1.b_cam(1)), b2(o0.b_cam(2), o1.b_cam(2));
  const A2 bn = ((b0 * b0 + b1 * b1) + b2 * b2 - 1.0).abs();
  // One sum for the finiteness of the rest of both: a NaN or an infinity makes it NaN or infinite
  // (a sum of finite values that overflows only sends the frames to the full checks).
  const double sum = ((o0.time_s + o1.time_s) + (o0.T_world_cam.t + o1.T_world_cam.t).sum()) +
                     ((o0.cov_b_cam + o1.cov_b_cam).sum() + (o0.pixel + o1.pixel).sum());
  return (dev < 1e-6).all() && (bn < 1.9e-9).all() && std::isfinite(sum);
}
/// The same for one frame.
[[nodiscard]] inline bool plainly_valid(const Observation& o) { return plainly_valid_pair(o, o); }

/// state (p, v) at t_ref = G * theta. Full: G = I6; stationary: v = 0; along: v = w * dir.
struct MotionModel {
  Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6> G = Mat6::Identity();
  [[nodiscard]] int dof() const { return static_cast<int>(G.cols()); }
  [[nodiscard]] bool identity() const { return G.cols() == 6 && G.isIdentity(0); }
  static MotionModel full() { return {}; }
  static MotionModel stationary();
  static MotionModel along(const Vec3& dir);
};

/// rho(s2) of a robust loss for a whitened residual of squared norm s2, and its IRLS weight
/// rho'(s2); k is the loss scale in sigmas.
[[nodiscard]] double robust_cost(RobustLoss loss, double k, double s2);
[[nodiscard]] double robust_weight(RobustLoss loss, double k, double s2);

/// Orthonormal basis (3x2) of the plane perpendicular to the unit vector b. The first column is
/// horizontal (b x up) unless b is vertical, so the first residual is the azimuth error.
[[nodiscard]] Mat32 tangent_basis(const Vec3& b_world);

/// W (2x2) with W^T W = inverse noise covariance of E^T b for this observation.
[[nodiscard]] Mat2 whitening(const Observation& obs, const Mat32& E_world);

/// Whitened residual W E^T u(s) (u = predicted unit direction) and its Jacobian w.r.t. the state.
/// Returns false if the predicted point coincides with the camera.
bool residual(const Observation& obs, const Mat32& E, const Mat2& W, const Vec6& s, double t_ref,
              Vec2* r, Mat26* J_r_s);

/// A symmetric 3x3 matrix by the six entries of its upper triangle (xx, xy, xz, yy, yz, zz): mle's
/// per-frame sums at the entries that differ (for speed: half the arithmetic of a Mat3).
using Sym3 = Eigen::Matrix<double, 6, 1>;
[[nodiscard]] inline Mat3 to_mat3(const Sym3& a) {
  Mat3 m;
  m << a(0), a(1), a(2), a(1), a(3), a(4), a(2), a(4), a(5);
  return m;
}
/// The upper triangle of x y^T + y x^T.
[[nodiscard]] inline Sym3 sym_outer2(const Vec3& x, const Vec3& y) {
  // The constructor, not the comma initializer: the entries stay in registers.
  return Sym3(2 * x(0) * y(0), x(0) * y(1) + y(0) * x(1), x(0) * y(2) + y(0) * x(2), 2 * x(1) * y(1),
              x(1) * y(2) + y(1) * x(2), 2 * x(2) * y(2));
}

/// Per-observation quantities computed once per solve: the measured bearing's tangent basis and
/// the whitening of its noise there, and the world bearing itself (b_world(), needed by several
/// passes over the frames: one rotation per frame instead of one per pass). Q = (W E^T)^T (W E^T),
/// through which the whitened residual enters every quadratic form (|r|^2 = u^T Q u, J^T J), and
/// `row_w`, the inverse 1-sigma of each tangent component alone (the pseudo-linear rows' scales).
struct Prepared {
  Prepared() {}  // (user-provided: a vector of them is not zero-filled before prepare fills it)
  Mat32 E;
  Mat2 W;
  Vec3 b;
  Sym3 Q;
  Vec2 row_w;
};
[[nodiscard]] std::vector<Prepared> prepare(std::span<const Observation> obs);

/// The 6x6 matrix [[A, B], [B, C]] of three symmetric 3x3 blocks (a constant-velocity fit's
/// normal matrix: the sums of M, tau M and tau^2 M over the frames).
[[nodiscard]] inline Mat6 sym_blocks(const Sym3& A, const Sym3& B, const Sym3& C) {
  const Mat3 b = to_mat3(B);
  Mat6 M;
  M << to_mat3(A), b, b, to_mat3(C);
  return M;
}

/// One frame of the bearing cost (docs/math.md §6.1) laid out for mle's inner loop: the camera
/// centre c, the time tau from the reference, the measured world bearing b (for the in-front
/// test), and Q = (W E^T)^T (W E^T), through which the whitened residual r = W E^T u enters the
/// cost, |r|^2 = u^T Q u, and its derivatives (bearing_derivatives).
struct BearingTerm {
  Vec3 c;
  double tau;
  Vec3 b;
  Sym3 Q;
};
[[nodiscard]] BearingTerm bearing_term(const Observation& obs, const Prepared& prep, double t_ref);

/// Derivatives of f = |r|^2 / 2 with respect to the target position p, at d = p - c (docs/math.md
/// §6.3): with u = d / |d|, q = Q u, a = |r|^2 = u^T q and t = q - a u,
///   grad f = t / |d|                                             (= A^T r)
///   A^T A  = (Q - u m^T - m u^T) / |d|^2,  m = q - a u / 2         (Gauss-Newton, exact = false)
///   hess f = (Q - a I - 2 (u t^T + t u^T)) / |d|^2                 (exact = true)
/// into *curvature. False when d is (nearly) zero: no bearing. (mle runs bearing_terms on groups
/// of four frames; this is its one-frame form, which the derivative tests check.)
/// The arithmetic of bearing_derivatives at u = d / |d| for any scalar type T: double, or an
/// Eigen array holding several frames (mle's inner loop runs on the SIMD lanes): Q and M by the six
/// entries of Sym3, *a = |r|^2, t as above (grad f = t / |d|), M the curvature times |d|^2.
template <class T>
[[gnu::always_inline]] inline void bearing_terms(const T* Q, const T& ux, const T& uy, const T& uz, bool exact,
                                                 T* a, T* t, T* M) {
  const T qx = Q[0] * ux + Q[1] * uy + Q[2] * uz, qy = Q[1] * ux + Q[3] * uy + Q[4] * uz,
          qz = Q[2] * ux + Q[4] * uy + Q[5] * uz;
  *a = ux * qx + uy * qy + uz * qz;
  t[0] = qx - *a * ux, t[1] = qy - *a * uy, t[2] = qz - *a * uz;
  // M = Q - (u y^T + y u^T) - e a I: y = 2 t, e = 1 (exact), or y = q - a u / 2, e = 0.
  T yx, yy, yz, e;
  if (exact) {
    yx = 2 * t[0], yy = 2 * t[1], yz = 2 * t[2], e = *a;
  } else {
    yx = qx - 0.5 * *a * ux, yy = qy - 0.5 * *a * uy, yz = qz - 0.5 * *a * uz, e = 0 * *a;
  }
  M[0] = Q[0] - 2 * ux * yx - e, M[1] = Q[1] - (ux * yy + yx * uy), M[2] = Q[2] - (ux * yz + yx * uz);
  M[3] = Q[3] - 2 * uy * yy - e, M[4] = Q[4] - (uy * yz + yy * uz), M[5] = Q[5] - 2 * uz * yz - e;
}

[[gnu::always_inline]] inline bool bearing_derivatives(const BearingTerm& f, const Vec3& d, bool exact,
                                                       double* r2, Vec3* grad, Sym3* curvature) {
  const double n2 = d.squaredNorm();
  if (!(n2 > 1e-24)) return false;
  const double inv = 1 / std::sqrt(n2);
  double t[3], M[6];
  bearing_terms(f.Q.data(), d(0) * inv, d(1) * inv, d(2) * inv, exact, r2, t, M);
  *grad = inv * Vec3(t[0], t[1], t[2]);
  *curvature = (inv * inv) * Sym3(M[0], M[1], M[2], M[3], M[4], M[5]);
  return true;
}

/// The Gauss-Newton block J^T J = (I - u u^T) Q (I - u u^T) / |d|^2 of one bearing at d = p - c
/// (u = d / |d|), by the six entries (docs/math.md §6.3); false when d is (nearly) zero.
[[gnu::always_inline]] inline bool gauss_newton_block(const Sym3& Q, const Vec3& d, Sym3* M) {
  const double n2 = d.squaredNorm();
  if (!(n2 > 1e-24)) return false;
  const double inv = 1 / std::sqrt(n2);
  const Vec3 u = d * inv;
  const Vec3 q(Q(0) * u(0) + Q(1) * u(1) + Q(2) * u(2), Q(1) * u(0) + Q(3) * u(1) + Q(4) * u(2),
               Q(2) * u(0) + Q(4) * u(1) + Q(5) * u(2));
  const double a = u.dot(q);
  *M = (inv * inv) * (Q - sym_outer2(u, q - 0.5 * a * u));
  return true;
}

/// Fisher information in theta space at state s. With `prepared`, the tangent planes of the
/// measured bearings (cheap, for estimates); without, those of the predicted directions (exact,
/// for the CRLB at a given truth).
[[nodiscard]] MatS information(std::span<const Observation> obs, const Vec6& s, double t_ref,
                               const MotionModel& model, std::span<const double> weights = {},
                               std::span<const Prepared> prepared = {});

/// Inverse of a Jacobi-scaled symmetric matrix by one unpivoted LDL^T factorization, with the scaled
/// matrix's reciprocal condition number (eigenvalues, 2-norm) in *rcond; empty if it is not
/// positive definite.
[[nodiscard]] std::optional<MatS> inverse_with_rcond(const MatS& A, double* rcond);

/// A lower bound on the reciprocal condition (smallest over largest eigenvalue) of a positive
/// definite K x K matrix S with unit diagonal, from its inverse: the largest eigenvalue is at most
/// tr S = K and the smallest at least 1 / tr(S^-1). 0 when S_inv is not finite and positive.
template <class M>
double rcond_lower_bound(const M& S_inv) {
  const double tr = S_inv.trace();
  if (!(tr > 0) || !std::isfinite(tr) || !S_inv.allFinite()) return 0;
  return 1.0 / (static_cast<double>(S_inv.rows()) * tr);
}
/// Below this the bound is not used to accept a matrix: an exactly singular one (a null direction)
/// pivots at rounding level, ~1e-16, and such a bound would be noise.
constexpr double kRcondBoundFloor = 1e-10;
/// Whether an LDLT has every pivot strictly positive, so that its solve is the inverse (a zero
/// pivot passes isPositive(), and the solve zeroes its direction, as a pseudo-inverse). Then
/// tr(S^-1) >= 1 / (smallest pivot), so a bound above kRcondBoundFloor rules out a
/// rounding-level pivot too.
template <class L>
bool positive_pivots(const L& ldlt) {
  return ldlt.info() == Eigen::Success && (ldlt.vectorD().array() > 0).all();
}

/// The inverse of a symmetric positive definite K x K matrix S by an unpivoted LDL^T
/// factorization unrolled at compile time (Eigen's LDLT solve against the identity goes through
/// its general blocked triangular solver, which costs more than the arithmetic at these sizes;
/// and LDL^T has no square root: one division per column is the chain that sets the cost, where a
/// Cholesky factor waits on a root and a division).
/// S = L D L^T with L unit lower triangular (below the diagonal in L) and id[j] = 1 / D(j); false
/// at a pivot <= 0 or NaN (S is not positive definite to rounding).
template <int K>
bool ldlt_factor(const Eigen::Matrix<double, K, K>& S, double (&L)[K][K], double (&id)[K]) {
  double LD[K][K];  // L(i, k) D(k)
  for (int j = 0; j < K; ++j) {
    double d = S(j, j);
    for (int k = 0; k < j; ++k) d -= L[j][k] * LD[j][k];
    if (!(d > 0)) return false;
    id[j] = 1 / d;
    for (int i = j + 1; i < K; ++i) {
      double v = S(i, j);
      for (int k = 0; k < j; ++k) v -= LD[i][k] * L[j][k];
      LD[i][j] = v;
      L[i][j] = v * id[j];
    }
  }
  return true;
}

/// The inverse of a symmetric 3x3 matrix by its cofactors (one division), from its upper
/// triangle; false where it is not positive definite (a leading minor <= 0; a NaN passes, as in
/// Eigen's LLT).
inline bool cofactor_inverse3(const Mat3& m, Mat3* inv) {
  const double c00 = m(1, 1) * m(2, 2) - m(1, 2) * m(1, 2), c01 = m(0, 2) * m(1, 2) - m(0, 1) * m(2, 2),
               c02 = m(0, 1) * m(1, 2) - m(0, 2) * m(1, 1), c11 = m(0, 0) * m(2, 2) - m(0, 2) * m(0, 2),
               c12 = m(0, 1) * m(0, 2) - m(0, 0) * m(1, 2), c22 = m(0, 0) * m(1, 1) - m(0, 1) * m(0, 1);
  const double det = (m(0, 0) * c00 + m(0, 1) * c01) + m(0, 2) * c02;
  if (m(0, 0) <= 0 || c22 <= 0 || det <= 0) return false;
  const double id = 1 / det;
  *inv << c00 * id, c01 * id, c02 * id, c01 * id, c11 * id, c12 * id, c02 * id, c12 * id, c22 * id;
  return true;
}

/// The solution of A x = b for a symmetric 6x6 A by its 3x3 blocks [[P, B], [B^T, R]]: P^-1 and
/// the inverse of the Schur complement R - B^T P^-1 B by cofactors, two divisions waiting on each
/// other where LDL^T has six (their latency is most of a small solve's cost); false where A is
/// not positive definite (a NaN passes and gives a non-finite x, which mle's damping rejects):
/// mle's steps.
inline bool block_solve6(const Mat6& A, const Vec6& b, Vec6* x) {
  const Mat3 P = A.topLeftCorner<3, 3>(), B = A.topRightCorner<3, 3>(), R = A.bottomRightCorner<3, 3>();
  Mat3 Pi, Si;
  if (!cofactor_inverse3(P, &Pi)) return false;
  const Mat3 PiB = Pi * B;
  if (!cofactor_inverse3(Mat3(R - B.transpose() * PiB), &Si)) return false;
  const Vec3 Pia = Pi * b.head<3>();
  const Vec3 y = Si * (b.tail<3>() - B.transpose() * Pia);
  x->head<3>() = Pia - PiB * y;
  x->tail<3>() = y;
  return true;
}

/// The inverse of a symmetric 6x6 A by its 3x3 blocks, as block_solve6: with P^-1 and S^-1 (S
/// the Schur complement R - B^T P^-1 B), A^-1 = [[P^-1 + W S^-1 W^T, -W S^-1], [., S^-1]], W =
/// P^-1 B, exactly symmetric. False where A is not positive definite (NaN passes: the caller
/// tests finiteness).
inline bool block_inverse6(const Mat6& A, Mat6* inv) {
  const Mat3 P = A.topLeftCorner<3, 3>(), B = A.topRightCorner<3, 3>(), R = A.bottomRightCorner<3, 3>();
  Mat3 Pi, Si;
  if (!cofactor_inverse3(P, &Pi)) return false;
  const Mat3 W = Pi * B;
  if (!cofactor_inverse3(Mat3(R - B.transpose() * W), &Si)) return false;
  const Mat3 WS = W * Si;
  Mat3 top = Pi + WS * W.transpose();
  top(1, 0) = top(0, 1), top(2, 0) = top(0, 2), top(2, 1) = top(1, 2);  // exactly symmetric, as LDL^T's
  inv->topLeftCorner<3, 3>() = top;
  inv->topRightCorner<3, 3>() = -WS;
  inv->bottomLeftCorner<3, 3>() = -WS.transpose();
  inv->bottomRightCorner<3, 3>() = Si;
  return true;
}

/// S^-1 = X^T D^-1 X with X = L^-1 (unit lower triangular: no division), by ldlt_factor.
template <int K>
bool ldlt_inverse(const Eigen::Matrix<double, K, K>& S, Eigen::Matrix<double, K, K>* inv) {
  double L[K][K], id[K];
  if (!ldlt_factor<K>(S, L, id)) return false;
  double X[K][K];  // L^-1 below the diagonal (its diagonal is 1)
  for (int j = 0; j < K; ++j) {
    for (int i = j + 1; i < K; ++i) {
      double v = -L[i][j];
      for (int k = j + 1; k < i; ++k) v -= L[i][k] * X[k][j];
      X[i][j] = v;
    }
  }
  for (int a = 0; a < K; ++a) {  // (S^-1)(a, b) = sum_k X(k, a) X(k, b) / D(k), k >= a >= b
    for (int b = 0; b <= a; ++b) {
      double v = (a == b ? 1.0 : X[a][b]) * id[a];
      for (int k = a + 1; k < K; ++k) v += X[k][a] * X[k][b] * id[k];
      (*inv)(a, b) = (*inv)(b, a) = v;
    }
  }
  return true;
}

/// The inverse S^-1 of a Jacobi-scaled matrix by one LDLT (any Eigen matrix type M, fixed or
/// bounded size). `strict`: every pivot strictly positive (positive_pivots), as a bound from the
/// inverse needs; else LDLT's own isPositive(), the eigenvalues having decided already.
struct LdltInverse {
  template <class M>
  static bool invert(const M& S, M* S_inv, bool strict) {
    const Eigen::LDLT<M> ldlt(S);
    if (strict ? !positive_pivots(ldlt) : (ldlt.info() != Eigen::Success || !ldlt.isPositive())) return false;
    *S_inv = ldlt.solve(M::Identity(S.rows(), S.cols()));
    return true;
  }
};
/// The same by ldlt_inverse (fixed sizes: unrolled, cheaper), which fails at any pivot <= 0; 6x6
/// by block_inverse6 (two divisions on the chain where LDL^T has six), which fails where a leading
/// minor of either block is <= 0: a positive definiteness test as strict.
struct UnrolledLdltInverse {
  template <class M>
  static bool invert(const M& S, M* S_inv, bool /*strict*/) {
    if constexpr (M::RowsAtCompileTime == 6) {
      return block_inverse6(S, S_inv);
    } else {
      return ldlt_inverse(S, S_inv);
    }
  }
};

/// The kernel of inverse_with_rcond: the inverse of the Jacobi-scaled A by Kernel (LdltInverse
/// or UnrolledLdltInverse), *rcond the scaled matrix's reciprocal condition (its smallest over its
/// largest eigenvalue); empty when A is not positive definite or the inverse is not finite. The
/// eigenvalues, not a factorization's estimate: an exactly singular A (a null direction, as at
/// constant camera velocity) can pivot a zero or a rounding-level value, which LDLT's
/// isPositive() and rcond() let pass and its solve silently zeroes.
template <class Kernel = LdltInverse, class M>
std::optional<M> scaled_inverse(const M& A, double* rcond) {
  using V = Eigen::Matrix<double, M::RowsAtCompileTime, 1, 0, M::MaxRowsAtCompileTime, 1>;
  *rcond = 0;
  const V d = A.diagonal();
  if ((d.array() <= 0).any() || !d.allFinite()) return std::nullopt;
  const V s = d.array().rsqrt();
  const M S = s.asDiagonal() * A * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<M> eig(S, Eigen::EigenvaluesOnly);
  if (eig.info() != Eigen::Success) return std::nullopt;
  const double lo = eig.eigenvalues().minCoeff(), hi = eig.eigenvalues().maxCoeff();
  if (!(lo > 0 && hi > 0)) return std::nullopt;
  M S_inv;
  if (!Kernel::invert(S, &S_inv, false)) return std::nullopt;
  *rcond = lo / hi;
  const M inv = s.asDiagonal() * S_inv * s.asDiagonal();
  if (!inv.allFinite()) return std::nullopt;
  return inv;
}

/// scaled_inverse(A) when its rcond is at least min_rcond, else empty (with *rcond set, for the
/// message). The same inverse and verdict as scaled_inverse, for speed without its eigenvalues
/// where rcond_lower_bound of the inverse (which the factorization gives anyway) already passes
/// the test; *rcond is then that bound.
template <class Kernel = LdltInverse, class M>
std::optional<M> scaled_inverse_above(const M& A, double min_rcond, double* rcond) {
  using V = Eigen::Matrix<double, M::RowsAtCompileTime, 1, 0, M::MaxRowsAtCompileTime, 1>;
  *rcond = 0;
  const V d = A.diagonal();
  if ((d.array() <= 0).any() || !d.allFinite()) return std::nullopt;
  const V s = d.array().rsqrt();
  const M S = s.asDiagonal() * A * s.asDiagonal();
  M S_inv;
  if (Kernel::invert(S, &S_inv, true)) {
    const double bound = rcond_lower_bound(S_inv);
    if (bound >= kRcondBoundFloor && bound >= min_rcond) {
      *rcond = bound;
      return M(s.asDiagonal() * S_inv * s.asDiagonal());
    }
  }
  auto inv = scaled_inverse<Kernel>(A, rcond);
  if (!inv || *rcond < min_rcond) return std::nullopt;
  return inv;
}
/// scaled_inverse_above for the motion models' 3, 4 or 6 parameters (fixed-size kernels: UnrolledLdltInverse).
[[nodiscard]] std::optional<MatS> inverse_above(const MatS& A, double min_rcond, double* rcond);

}  // namespace flyloc::detail
