#pragma once
/// @file
/// @brief `GaussianPolicy<Net>`: a diagonal Gaussian over actions whose mean is a network.
#include <armxfer/core/random.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/rl/normalizer.hpp>

#include <Eigen/Core>
#include <cmath>
#include <concepts>
#include <numbers>

namespace armxfer {

/// A differentiable network with compile-time input/output sizes: what PPO can train.
///
/// Batched `forward(x)` (in_dim x B -> out_dim x B, cached for `backward`), `backward(d_out)`
/// accumulating into `grads()` and returning the input gradient, single-sample `forward(x) const`,
/// and flat `params()` / `grads()` buffers. `BasicMlp` models it; so can compositions of networks
/// (a mapping chain, a modular UNN policy).
template <class N>
concept DifferentiableNet = requires(N& net, const N& cnet,
                                     const Eigen::Matrix<typename N::Scalar, N::in_dim, Eigen::Dynamic>& x,
                                     const Eigen::Matrix<typename N::Scalar, N::out_dim, Eigen::Dynamic>& g,
                                     const Vector<typename N::Scalar, N::in_dim>& x1) {
  typename N::Scalar;
  requires N::in_dim > 0 && N::out_dim > 0;
  { net.forward(x) } -> std::convertible_to<Eigen::Matrix<typename N::Scalar, N::out_dim, Eigen::Dynamic>>;
  net.backward(g);
  { cnet.forward(x1) } -> std::convertible_to<Vector<typename N::Scalar, N::out_dim>>;
  net.params();
  net.grads();
  net.zero_grad();
};

/// The parameter gradients of `net` for the output gradient `g`, after `forward` on the same
/// batch: `net.backward_params(g)` where the network has it (`BasicMlp`, `UnnNet`: the same
/// gradients as `backward`, without the input gradient nobody reads), `net.backward(g)`
/// otherwise. What PPO calls on its actor and critic.
template <DifferentiableNet N, class Derived>
void backward_params(N& net, const Eigen::MatrixBase<Derived>& g) {
  if constexpr (requires { net.backward_params(g); }) net.backward_params(g);
  else net.backward(g);
}

/// The input gradient of `net` for the output gradient `g`, for a network whose parameters do
/// not train: `net.backward_input(g)` where the network has it (`grads()` untouched), otherwise
/// `net.backward(g)`, which also accumulates into `grads()`.
template <DifferentiableNet N, class Derived>
decltype(auto) backward_input(N& net, const Eigen::MatrixBase<Derived>& g) {
  if constexpr (requires { net.backward_input(g); }) return net.backward_input(g);
  else return net.backward(g);
}

/// Log-density of `a` under N(mean, diag(exp(log_std))^2), per column.
template <class Scalar, int A>
Scalar gaussian_log_prob(const Vector<Scalar, A>& a, const Vector<Scalar, A>& mean, const Vector<Scalar, A>& log_std) {
  const Scalar half_log_2pi = Scalar(0.9189385332046727418);
  return -(Scalar(0.5) * ((a - mean).array() * (-log_std).array().exp()).square().sum() + log_std.sum() +
           Scalar(A) * half_log_2pi);
}

/// Entropy of N(., diag(exp(log_std))^2).
template <class Scalar, int A>
Scalar gaussian_entropy(const Vector<Scalar, A>& log_std) {
  return log_std.sum() + Scalar(A) * Scalar(1.4189385332046727418);  // 0.5 * log(2 pi e)
}

/// A Gaussian policy: `a ~ N(net(normalize(obs)), diag(exp(log_std))^2)`, state-independent std.
///
/// `act(obs)` is the deterministic mode (the mean, clipped to the action box [-1, 1]) with the
/// normaliser frozen, used for evaluation and transfer; it models `PolicyFor<GaussianPolicy, E>`
/// for every `E` with matching sizes.
template <DifferentiableNet Net>
class GaussianPolicy {
 public:
  using net_type = Net;                                  ///< The mean network.
  using Scalar = typename Net::Scalar;                   ///< Scalar type.
  static constexpr int obs_dim = Net::in_dim;            ///< Observation size.
  static constexpr int act_dim = Net::out_dim;           ///< Action size.
  using Observation = Vector<Scalar, obs_dim>;           ///< One observation.
  using Action = Vector<Scalar, act_dim>;                ///< One action.

  Net net;                                               ///< Mean network over normalised observations.
  Vector<Scalar, act_dim> log_std = Vector<Scalar, act_dim>::Constant(Scalar(-0.5));  ///< Log standard deviation.
  RunningNormalizer<obs_dim, Scalar> normalizer;        ///< Observation normaliser (identity until updated).
  bool normalize_input = true;                           ///< Whether `normalizer` is applied to observations.

  /// The network input for raw observation(s) `obs`.
  template <class Derived>
  [[nodiscard]] auto input(const Eigen::MatrixBase<Derived>& obs) const {
    using R = Eigen::Matrix<Scalar, obs_dim, Derived::ColsAtCompileTime>;
    return normalize_input ? R(normalizer.normalize(obs)) : R(obs);
  }

  /// Deterministic action: the mean, clipped to [-1, 1].
  [[nodiscard]] Action act(const Observation& obs) const {
    return net.forward(input(obs)).cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
  }
};

}  // namespace armxfer
