#pragma once
/// @file
/// @brief The damped pseudo-inverse `J^+ = J^T (J J^T + lambda^2 I)^-1` of a planar arm's
/// Jacobian (2 x K), with the adaptive damping rule of damped least squares.
///
/// `lambda` is 0 while the smallest singular value `w` of `J / R` (R: the arm's reach) is at
/// least `threshold`, and grows as the pose nears a singularity:
/// `lambda^2 = (1 - (w / threshold)^2) (damping R)^2` for `w < threshold`. `w^2` is the smallest
/// eigenvalue of the symmetric 2 x 2 `J J^T`. Where `J J^T + lambda^2 I` is singular (e.g. `J` = 0
/// with no damping) the result is zero: no motion rather than a division by zero.
#include <armxfer/core/types.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

namespace armxfer::kinematics {

/// Settings of the adaptive damping rule; both in units of the reach.
struct DampingRule {
  double threshold = 0.05;  ///< Smallest singular value of `J / R` below which the solve is damped.
  double damping = 0.05;    ///< Largest `lambda / R`, reached at a singular pose.
};

/// `J J^T + lambda^2 I` (symmetric 2 x 2, entries `a00`, `a01`, `a11`) with the rule's `lambda`,
/// and its determinant.
template <class S>
struct DampedNormal {
  S a00 = 0;  ///< Entry (0, 0).
  S a01 = 0;  ///< Entries (0, 1) and (1, 0).
  S a11 = 0;  ///< Entry (1, 1).
  S det = 0;  ///< Determinant.

  /// False where the matrix is singular to working precision; `solve` and `inverse` are zero then.
  [[nodiscard]] bool invertible() const noexcept { return det > std::numeric_limits<S>::min() * S(1e6); }
  /// `(J J^T + lambda^2 I)^-1 v`.
  [[nodiscard]] Vector<S, 2> solve(const Vector<S, 2>& v) const noexcept {
    Vector<S, 2> x = Vector<S, 2>::Zero();
    if (invertible()) x << (a11 * v[0] - a01 * v[1]) / det, (-a01 * v[0] + a00 * v[1]) / det;
    return x;
  }
  /// `(J J^T + lambda^2 I)^-1`.
  [[nodiscard]] Eigen::Matrix<S, 2, 2> inverse() const noexcept {
    Eigen::Matrix<S, 2, 2> inv = Eigen::Matrix<S, 2, 2>::Zero();
    if (invertible()) inv << a11 / det, -a01 / det, -a01 / det, a00 / det;
    return inv;
  }
};

/// `J J^T + lambda^2 I` for Jacobian `J` (2 x K) of an arm of reach `R`, damped by `rule`.
template <class S, int K>
[[nodiscard]] DampedNormal<S> damped_normal(const Eigen::Matrix<S, 2, K>& J, S R, const DampingRule& rule = {}) noexcept {
  const Eigen::Matrix<S, 2, 2> A = J * J.transpose();
  const S half_tr = S(0.5) * (A(0, 0) + A(1, 1));
  const S h = S(0.5) * (A(0, 0) - A(1, 1));
  const S lmin = std::max(S(0), half_tr - std::sqrt(h * h + A(0, 1) * A(0, 1)));  // w^2 R^2
  const S w = std::sqrt(lmin) / R, thr = S(rule.threshold);
  S lambda2 = 0;
  if (w < thr) {
    const S f = w / thr;
    lambda2 = (S(1) - f * f) * S(rule.damping * rule.damping) * R * R;
  }
  DampedNormal<S> n;
  n.a00 = A(0, 0) + lambda2;
  n.a11 = A(1, 1) + lambda2;
  n.a01 = A(0, 1);
  n.det = n.a00 * n.a11 - n.a01 * n.a01;
  return n;
}

/// `J^+ v = J^T (J J^T + lambda^2 I)^-1 v` (K): the damped least-squares joint step for the
/// end-effector displacement `v`.
template <class S, int K>
[[nodiscard]] Vector<S, K> damped_solve(const Eigen::Matrix<S, 2, K>& J, const Vector<S, 2>& v, S R,
                                        const DampingRule& rule = {}) noexcept {
  return J.transpose() * damped_normal<S, K>(J, R, rule).solve(v);
}

/// `J^+ = J^T (J J^T + lambda^2 I)^-1` (K x 2).
template <class S, int K>
[[nodiscard]] Eigen::Matrix<S, K, 2> damped_pseudo_inverse(const Eigen::Matrix<S, 2, K>& J, S R,
                                                           const DampingRule& rule = {}) noexcept {
  return J.transpose() * damped_normal<S, K>(J, R, rule).inverse();
}

}  // namespace armxfer::kinematics
