#pragma once
/// @file
/// @brief The PPO loss (see rl/ppo.hpp for the algorithm): `ppo_chunk_loss`, the clipped
/// surrogate and value loss of one chunk of a minibatch and its gradient (accumulated into the
/// networks' `grads()` and the `log_std` gradient, each term divided by the full minibatch size),
/// `PpoLossTerms` (the chunk's sums), and `ppo_entropy_loss`, the state-independent entropy term.
#include <armxfer/core/types.hpp>
#include <armxfer/rl/gaussian_policy.hpp>
#include <armxfer/rl/ppo_config.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace armxfer {

/// Sums of the loss terms over a chunk (divide by the minibatch size for means).
struct PpoLossTerms {
  double policy_loss = 0;  ///< Sum of clipped-surrogate terms.
  double value_loss = 0;   ///< Sum of 0.5 (V - R)^2 terms (clipped if configured).
  double approx_kl = 0;    ///< Sum of (r - 1) - log r.
  double clipped = 0;      ///< Count of |r - 1| > clip_coef.
};

/// The PPO loss of one chunk of a minibatch and its gradient, accumulated into the networks'
/// `grads()` and `log_std_grad`. Every term is divided by `minibatch` (the full minibatch size),
/// so chunk gradients add up to the minibatch gradient. The entropy term is state-independent and
/// is added by the caller (`ppo_entropy_loss`).
template <class Net, class Critic, class DObs, class DAct>
PpoLossTerms ppo_chunk_loss(Net& actor, const Vector<typename Net::Scalar, Net::out_dim>& log_std,
                            Vector<typename Net::Scalar, Net::out_dim>& log_std_grad, Critic& critic,
                            const Eigen::MatrixBase<DObs>& obs, const Eigen::MatrixBase<DAct>& actions,
                            const Eigen::Ref<const Eigen::Matrix<typename Net::Scalar, 1, Eigen::Dynamic>>& logp_old,
                            const Eigen::Ref<const Eigen::Matrix<typename Net::Scalar, 1, Eigen::Dynamic>>& adv,
                            const Eigen::Ref<const Eigen::Matrix<typename Net::Scalar, 1, Eigen::Dynamic>>& ret,
                            const Eigen::Ref<const Eigen::Matrix<typename Net::Scalar, 1, Eigen::Dynamic>>& value_old,
                            const PPOConfig& cfg, Index minibatch,
                            Eigen::Matrix<typename Net::Scalar, Net::out_dim, Eigen::Dynamic>& d_mean,
                            Eigen::Matrix<typename Net::Scalar, 1, Eigen::Dynamic>& d_value) {
  using S = typename Net::Scalar;
  constexpr int A = Net::out_dim;
  const Index m = obs.cols();
  const S inv_m = S(1) / S(minibatch), eps = S(cfg.clip_coef), vf = S(cfg.vf_coef);
  const S half_log_2pi = S(0.9189385332046727418);
  const auto& mu = actor.forward(obs);
  const auto& v = critic.forward(obs);
  const Vector<S, A> inv_std = (-log_std).array().exp().matrix();
  const S log_std_sum = log_std.sum();
  d_mean.resize(A, m);
  d_value.resize(1, m);
  PpoLossTerms terms;
  for (Index i = 0; i < m; ++i) {
    const Vector<S, A> z = ((actions.col(i) - mu.col(i)).array() * inv_std.array()).matrix();  // (a - mu) / std
    const S logp = -(S(0.5) * z.squaredNorm() + log_std_sum + S(A) * half_log_2pi);
    const S logratio = logp - logp_old[i];
    const S ratio = std::exp(logratio);
    const S pg1 = -adv[i] * ratio;
    const S pg2 = -adv[i] * std::clamp(ratio, S(1) - eps, S(1) + eps);
    terms.policy_loss += std::max(pg1, pg2);
    terms.approx_kl += (ratio - 1) - logratio;
    terms.clipped += std::abs(ratio - 1) > eps;
    // dL/dlogp: the unclipped branch is active when it is the max (ties: inside the clip range).
    const S g = pg1 >= pg2 ? -adv[i] * ratio * inv_m : S(0);
    d_mean.col(i) = g * (z.array() * inv_std.array()).matrix();      // dlogp/dmu = (a - mu) / std^2
    log_std_grad += g * (z.array().square() - S(1)).matrix();         // dlogp/dlog_std = z^2 - 1
    const S err = v(0, i) - ret[i];
    if (cfg.clip_vloss) {
      const S dv = v(0, i) - value_old[i];
      const S vc = value_old[i] + std::clamp(dv, -eps, eps);
      const S errc = vc - ret[i];
      if (err * err >= errc * errc) {
        terms.value_loss += S(0.5) * err * err;
        d_value(0, i) = vf * err * inv_m;
      } else {
        terms.value_loss += S(0.5) * errc * errc;
        d_value(0, i) = std::abs(dv) < eps ? vf * errc * inv_m : S(0);
      }
    } else {
      terms.value_loss += S(0.5) * err * err;
      d_value(0, i) = vf * err * inv_m;
    }
  }
  backward_params(actor, d_mean);
  backward_params(critic, d_value);
  return terms;
}

/// The entropy term of the PPO loss, `-ent_coef * H(log_std)` (`H`: the Gaussian's entropy, the
/// same for every state), returned in double; its gradient, `-ent_coef` per entry
/// (`dH/dlog_std_j = 1`), is added to `log_std_grad`.
template <class Scalar, int A>
double ppo_entropy_loss(const Vector<Scalar, A>& log_std, Vector<Scalar, A>& log_std_grad, double ent_coef) {
  log_std_grad.array() -= Scalar(ent_coef);
  return -ent_coef * double(gaussian_entropy<Scalar, A>(log_std));
}

}  // namespace armxfer
