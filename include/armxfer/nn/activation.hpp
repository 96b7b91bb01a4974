#pragma once
/// @file
/// @brief Elementwise activation functions: `Tanh`, `Relu`, `Identity`.
///
/// Each activation is a tag type with two static functions:
/// - `forward(x)` overwrites `x` (any writable Eigen matrix or array expression) with `f(x)`;
/// - `backward(y, dy)` overwrites the upstream gradient `dy` with `dy * f'(x)`, where `f'(x)` is
///   computed from the activation's OUTPUT `y = f(x)` (so no pre-activation values are kept).
///
/// Both work in place and never allocate.
#include <Eigen/Core>
#include <type_traits>

namespace armxfer {

namespace detail {

/// The array view of a matrix or array expression (arrays are returned as they are).
template <class Derived>
decltype(auto) as_array(Eigen::MatrixBase<Derived>& x) {
  return x.array();
}
template <class Derived>
Derived& as_array(Eigen::ArrayBase<Derived>& x) {
  return x.derived();
}
template <class Derived>
decltype(auto) as_array(const Eigen::MatrixBase<Derived>& x) {
  return x.array();
}
template <class Derived>
const Derived& as_array(const Eigen::ArrayBase<Derived>& x) {
  return x.derived();
}

/// Writable access to an Eigen expression passed by const reference (Eigen's documented idiom
/// for functions that write into blocks and other temporaries).
template <class Derived>
Derived& writable(const Eigen::DenseBase<Derived>& x) {
  return const_cast<Derived&>(x.derived());
}

}  // namespace detail

/// @brief Hyperbolic tangent, `f(x) = tanh(x)`, `f'(x) = 1 - y^2`.
struct Tanh {
  /// @brief Overwrites `x` with `tanh(x)`, elementwise.
  /// @param x a writable Eigen matrix or array expression.
  template <class Derived>
  static void forward(const Eigen::DenseBase<Derived>& x) {
    decltype(auto) a = detail::as_array(detail::writable(x));
    a = a.tanh();
  }

  /// @brief Overwrites the upstream gradient `dy` with `dy * (1 - y^2)`, elementwise.
  /// @param y the activation's output `tanh(x)`.
  /// @param dy the gradient with respect to `y` on input, with respect to `x` on output.
  template <class DerivedY, class DerivedG>
  static void backward(const Eigen::DenseBase<DerivedY>& y, const Eigen::DenseBase<DerivedG>& dy) {
    decltype(auto) g = detail::as_array(detail::writable(dy));
    decltype(auto) a = detail::as_array(y.derived());
    using Scalar = typename DerivedG::Scalar;
    g *= (Scalar(1) - a.square());
  }
};

/// @brief Rectified linear unit, `f(x) = max(x, 0)`, `f'(x) = [y > 0]`.
struct Relu {
  /// @brief Overwrites `x` with `max(x, 0)`, elementwise.
  /// @param x a writable Eigen matrix or array expression.
  template <class Derived>
  static void forward(const Eigen::DenseBase<Derived>& x) {
    decltype(auto) a = detail::as_array(detail::writable(x));
    using Scalar = typename Derived::Scalar;
    a = a.max(Scalar(0));
  }

  /// @brief Overwrites the upstream gradient `dy` with `dy` where `y > 0` and 0 elsewhere.
  /// @param y the activation's output `max(x, 0)`.
  /// @param dy the gradient with respect to `y` on input, with respect to `x` on output.
  template <class DerivedY, class DerivedG>
  static void backward(const Eigen::DenseBase<DerivedY>& y, const Eigen::DenseBase<DerivedG>& dy) {
    decltype(auto) g = detail::as_array(detail::writable(dy));
    decltype(auto) a = detail::as_array(y.derived());
    using Scalar = typename DerivedG::Scalar;
    g = (a > Scalar(0)).select(g, Scalar(0));
  }
};

/// @brief The identity, `f(x) = x`, `f'(x) = 1` (the linear output layer).
struct Identity {
  /// @brief Leaves `x` unchanged.
  /// @param x a writable Eigen matrix or array expression.
  template <class Derived>
  static void forward(const Eigen::DenseBase<Derived>& x) {
    static_cast<void>(x);
  }

  /// @brief Leaves the upstream gradient unchanged (`f'(x) = 1`).
  /// @param y the activation's output (unused).
  /// @param dy the gradient, unchanged.
  template <class DerivedY, class DerivedG>
  static void backward(const Eigen::DenseBase<DerivedY>& y, const Eigen::DenseBase<DerivedG>& dy) {
    static_cast<void>(y);
    static_cast<void>(dy);
  }
};

/// @brief An activation tag: a type with static elementwise `forward` and `backward`.
template <class A>
concept ActivationFunction = requires(Eigen::Matrix<float, 2, 2> m) {
  A::forward(m);
  A::backward(m, m);
};

}  // namespace armxfer
