#pragma once
/// @file
/// @brief Joint limits `[-pi, pi]` of a planar arm in a least-squares solve: which joints a step
/// pushes past their limit, and the solve that locks them.
///
/// The environment clamps `q + dq_max a` to `[-pi, pi]`, so a joint at its limit that a step
/// would push further out does not move. A solve that ignores this spreads the end-effector
/// displacement over a joint that will not follow. `solve_with_joint_locking` removes such joints
/// (their Jacobian column set to zero, their `keep` entry to 0) and solves again, until the step
/// pushes no free joint out; every pass locks at least one joint, so it ends within K + 1 solves.
#include <armxfer/core/types.hpp>

#include <Eigen/Core>

namespace armxfer::kinematics {

/// Distance (rad) from a joint limit within which a joint counts as at the limit.
template <class S>
inline constexpr S joint_limit_margin = S(1e-4);

/// True when joint angle `q` (rad) is at its upper limit `pi` (within `joint_limit_margin`).
template <class S>
[[nodiscard]] constexpr bool at_upper_limit(S q) noexcept {
  return q >= pi_v<S> - joint_limit_margin<S>;
}
/// True when joint angle `q` (rad) is at its lower limit `-pi` (within `joint_limit_margin`).
template <class S>
[[nodiscard]] constexpr bool at_lower_limit(S q) noexcept {
  return q <= -pi_v<S> + joint_limit_margin<S>;
}
/// True when the step `dq` pushes joint angle `q` (rad), at a limit, further out.
template <class S>
[[nodiscard]] constexpr bool pushes_past_limit(S q, S dq) noexcept {
  return (at_upper_limit(q) && dq > S(0)) || (at_lower_limit(q) && dq < S(0));
}

/// `solve(J)` (a joint step, K) with the joints it pushes past their limits locked, one pass at
/// a time: each pass sets their column of `J` to zero and their entry of `keep` to 0, then
/// solves again. Joints with `keep` 0 on entry count as locked already. Returns the last
/// solution; `J` and `keep` are left as it used them.
template <class S, int K, class Solve>
[[nodiscard]] Vector<S, K> solve_with_joint_locking(Eigen::Matrix<S, 2, K>& J, Vector<S, K>& keep, const Vector<S, K>& q,
                                                    Solve&& solve) {
  Vector<S, K> dq = solve(J);
  for (int pass = 0; pass < K; ++pass) {
    bool locked = false;
    for (int i = 0; i < K; ++i) {
      if (keep[i] == S(0) || !pushes_past_limit(q[i], dq[i])) continue;
      keep[i] = 0;
      J.col(i).setZero();
      locked = true;
    }
    if (!locked) break;
    dq = solve(J);
  }
  return dq;
}

}  // namespace armxfer::kinematics
