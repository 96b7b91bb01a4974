#pragma once
/// @file
/// @brief Angle wrapping, in radians (`wrap_angle`) and in the observation's normalised joint
/// units `q / pi` (`wrap_joints`): one formula, `x - 2h floor((x + h) / 2h)` with half-period h.
#include <armxfer/core/types.hpp>

#include <Eigen/Core>
#include <cmath>

namespace armxfer {

namespace kinematics {

/// `x` wrapped to [-h, h) for the half-period `h` > 0: `x - 2h floor((x + h) / 2h)`.
template <class Scalar>
[[nodiscard]] inline Scalar wrap_periodic(Scalar x, Scalar half_period) noexcept {
  const Scalar period = Scalar(2) * half_period;
  return x - period * std::floor((x + half_period) / period);
}

/// Every entry of `x` (normalised joints or joint differences, `q / pi`) wrapped to [-1, 1): the
/// same angles modulo 2 pi.
template <class Derived>
[[nodiscard]] typename Derived::PlainObject wrap_normalized(const Eigen::MatrixBase<Derived>& x) {
  using S = typename Derived::Scalar;
  return x.unaryExpr([](S v) { return wrap_periodic(v, S(1)); });
}

}  // namespace kinematics

/// Wraps an angle (rad) to [-pi, pi).
template <class Scalar>
[[nodiscard]] inline Scalar wrap_angle(Scalar x) noexcept {
  return kinematics::wrap_periodic(x, Scalar(3.141592653589793238463));
}

/// `q` (normalised joints, `q / pi`) with every entry wrapped to [-1, 1): the same angles modulo
/// 2 pi.
template <class Scalar, int K>
[[nodiscard]] Vector<Scalar, K> wrap_joints(const Vector<Scalar, K>& q) noexcept {
  return kinematics::wrap_normalized(q);
}

}  // namespace armxfer
