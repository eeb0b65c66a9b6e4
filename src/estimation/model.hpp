#pragma once
// Internal: the bearing likelihood shared by mle, the CRLB and the observability checks, and the
// motion models (full constant velocity, stationary, velocity along one direction).
#include <Eigen/Dense>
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

/// state (p, v) at t_ref = G * theta. Full: G = I6; stationary: v = 0; along: v = w * dir.
struct MotionModel {
  Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6> G = Mat6::Identity();
  [[nodiscard]] int dof() const { return static_cast<int>(G.cols()); }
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

/// Per-observation quantities computed once per solve: the measured bearing's tangent basis and
/// the whitening of its noise there.
struct Prepared {
  Mat32 E;
  Mat2 W;
};
[[nodiscard]] std::vector<Prepared> prepare(std::span<const Observation> obs);

/// Fisher information in theta space at state s. With `prepared`, the tangent planes of the
/// measured bearings (cheap, for estimates); without, those of the predicted directions (exact,
/// for the CRLB at a given truth).
[[nodiscard]] MatS information(std::span<const Observation> obs, const Vec6& s, double t_ref,
                               const MotionModel& model, std::span<const double> weights = {},
                               std::span<const Prepared> prepared = {});

/// The kernel of inverse_with_rcond for any Eigen matrix type M (fixed or bounded size): the
/// inverse of the Jacobi-scaled A by one LDLT, *rcond the scaled matrix's reciprocal condition
/// (its smallest over its largest eigenvalue); empty when A is not positive definite or the
/// inverse is not finite. The eigenvalues, not LDLT's estimate: an exactly singular A (a null
/// direction, as at constant camera velocity) can pivot a zero or a rounding-level value, which
/// LDLT's isPositive() and rcond() let pass and its solve silently zeroes.
template <class M>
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
  const Eigen::LDLT<M> ldlt(S);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return std::nullopt;
  *rcond = lo / hi;
  const M inv = s.asDiagonal() * ldlt.solve(M::Identity(A.rows(), A.cols())) * s.asDiagonal();
  if (!inv.allFinite()) return std::nullopt;
  return inv;
}

/// Inverse of a Jacobi-scaled symmetric matrix by one LDLT, with the scaled matrix's reciprocal
/// condition number (eigenvalues, 2-norm) in *rcond; empty if it is not positive definite.
[[nodiscard]] std::optional<MatS> inverse_with_rcond(const MatS& A, double* rcond);

}  // namespace flyloc::detail
