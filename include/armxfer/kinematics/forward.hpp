#pragma once
/// @file
/// @brief Forward kinematics of a planar serial arm and its derivatives, as free functions over
/// the link lengths (the model) and the joint angles.
///
/// Frames and units: joint angle `q_i` (rad) is relative to the previous link, the first relative
/// to the world x axis; `theta_i = q_1 + ... + q_i` is link i's absolute angle; lengths and points
/// are in the world's length unit and frame, base at the origin.
/// - end effector: `x = sum_i l_i [cos theta_i, sin theta_i]`;
/// - Jacobian `J = dx / dq` (2 x N): column j is `sum_{i >= j} l_i [-sin theta_i, cos theta_i]`;
/// - `d(J a) / dq` (2 x N) for a fixed joint-space vector `a`: column k is
///   `sum_{i >= k} l_i A_i [-cos theta_i, -sin theta_i]` with `A_i = a_1 + ... + a_i`.
///
/// Every function here runs the same recursion, `fk_link`, so that all code paths (the arm's
/// members, the batched Reach step, the mappings' losses) give the same bits.
#include <armxfer/core/math.hpp>
#include <armxfer/core/types.hpp>

#include <Eigen/Core>
#include <array>

namespace armxfer::kinematics {

/// One link of the forward-kinematics recursion: `theta += q`, then `(x, y) += l [cos, sin](theta)`.
/// `s`, `c` receive the link's `sin theta`, `cos theta`.
template <class S>
[[gnu::always_inline]] inline void fk_link(S q, S l, S& theta, S& x, S& y, S& s, S& c) noexcept {
  theta += q;
  sincos(theta, s, c);
  x += l * c;
  y += l * s;
}

/// The sines and cosines of the absolute link angles `theta_i = q_1 + ... + q_i`.
template <class S, int N>
[[gnu::always_inline]] inline void link_directions(const Vector<S, N>& q, Vector<S, N>& s, Vector<S, N>& c) noexcept {
  S theta = 0;
  for (int i = 0; i < N; ++i) {
    theta += q[i];
    sincos(theta, s[i], c[i]);
  }
}

/// End-effector position of an arm with link lengths `l` at joint angles `q` (rad).
template <class S, int N>
[[nodiscard, gnu::always_inline]] inline Vector<S, 2> end_effector(const std::array<S, N>& l,
                                                                  const Vector<S, N>& q) noexcept {
  S theta = 0, x = 0, y = 0, s, c;
  for (int i = 0; i < N; ++i) fk_link(q[i], l[std::size_t(i)], theta, x, y, s, c);
  return Vector<S, 2>(x, y);
}

/// The N + 1 joint points from the base (column 0, the origin) to the end effector (column N).
template <class S, int N>
[[nodiscard]] Eigen::Matrix<S, 2, N + 1> joint_positions(const std::array<S, N>& l, const Vector<S, N>& q) noexcept {
  Eigen::Matrix<S, 2, N + 1> p;
  p.col(0).setZero();
  S theta = 0, x = 0, y = 0, s, c;
  for (int i = 0; i < N; ++i) {
    fk_link(q[i], l[std::size_t(i)], theta, x, y, s, c);
    p(0, i + 1) = x;
    p(1, i + 1) = y;
  }
  return p;
}

/// The Jacobian `d(end effector) / dq` (2 x N) at `q` (rad).
template <class S, int N>
[[nodiscard]] Eigen::Matrix<S, 2, N> jacobian(const std::array<S, N>& l, const Vector<S, N>& q) noexcept {
  Vector<S, N> s, c;
  link_directions<S, N>(q, s, c);
  Eigen::Matrix<S, 2, N> J;
  S jx = 0, jy = 0;
  for (int j = N - 1; j >= 0; --j) {
    jx -= l[std::size_t(j)] * s[j];
    jy += l[std::size_t(j)] * c[j];
    J(0, j) = jx;
    J(1, j) = jy;
  }
  return J;
}

/// `d(J(q) a) / dq` (2 x N) at `q` (rad) for the joint-space vector `a`: how the end-effector
/// velocity of joint velocity `a` changes with the pose.
template <class S, int N>
[[nodiscard]] Eigen::Matrix<S, 2, N> jacobian_action_derivative(const std::array<S, N>& l, const Vector<S, N>& q,
                                                                const Vector<S, N>& a) noexcept {
  Vector<S, N> s, c;
  link_directions<S, N>(q, s, c);
  Eigen::Matrix<S, 2, N> t;
  S acc = 0;
  for (int i = 0; i < N; ++i) {
    acc += a[i];
    t(0, i) = -l[std::size_t(i)] * acc * c[i];
    t(1, i) = -l[std::size_t(i)] * acc * s[i];
  }
  Eigen::Matrix<S, 2, N> D;
  Vector<S, 2> suffix = Vector<S, 2>::Zero();
  for (int k = N - 1; k >= 0; --k) {
    suffix += t.col(k);
    D.col(k) = suffix;
  }
  return D;
}

}  // namespace armxfer::kinematics
