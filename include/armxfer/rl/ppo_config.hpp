#pragma once
/// @file
/// @brief `PPOConfig`: every hyperparameter of `PPO` (rl/ppo.hpp) with its default, its
/// `validate()` (each refusal names the field as `ppo.<field>`) and its Boost.Hana reflection
/// (`to_text`, `to_json`, `set_field`). Step counts are environment steps; `learning_rate` is
/// Adam's step size.
#include <armxfer/core/error.hpp>

#include <boost/hana/adapt_struct.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace armxfer {

/// Every PPO hyperparameter, with its default. The measurements behind the defaults are in
/// docs/results/measurements.md, "PPO".
struct PPOConfig {
  std::int64_t total_timesteps = 2'000'000;  ///< Environment steps of the whole run.
  int num_envs = 64;              ///< Environments stepped together (VecEnv batch).
  int n_steps = 256;              ///< Steps per environment per rollout (batch 64 x 256 = 16384).
  int epochs = 6;                 ///< Passes over each rollout.
  int minibatch_size = 512;       ///< Transitions per gradient step; must divide num_envs * n_steps.
  double learning_rate = 1e-3;    ///< Adam step size at the start.
  bool anneal_lr = true;          ///< Linear decay of the learning rate to 0 over the run.
  double gamma = 0.99;            ///< Discount factor per step.
  double gae_lambda = 0.95;       ///< GAE lambda.
  double clip_coef = 0.2;         ///< Surrogate clipping range epsilon.
  bool clip_vloss = false;        ///< Clip the value loss around the old values (by clip_coef).
  double ent_coef = 0.01;         ///< Weight of the entropy bonus in the loss.
  double vf_coef = 0.5;           ///< Value loss weight.
  double max_grad_norm = 0.5;     ///< Gradient-norm clip, applied to the policy and to the critic separately.
  double target_kl = 0.0;         ///< Stop the epochs early when approx KL exceeds this (<= 0: off).
  bool norm_adv = true;           ///< Normalise advantages per minibatch.
  bool normalize_obs = true;      ///< Running observation normalisation (saved with the policy).
  double init_log_std = -0.5;     ///< Initial log standard deviation of the Gaussian.
  int critic_warmup_iterations = 0;  ///< First iterations that train only the critic (policy and log-std fixed), for fine-tuning under a fresh critic.
  int threads = 2;                ///< Threads (never changes results).
  int grad_chunks = 2;            ///< Fixed split of each minibatch (changes results; keep fixed).
  std::uint64_t seed = 1;         ///< Seed of everything random in the run.

  /// Largest `num_envs` accepted (a loaded checkpoint allocates this many environments).
  static constexpr int max_num_envs = 1 << 16;
  /// Largest `n_steps` accepted.
  static constexpr int max_n_steps = 1 << 20;
  /// Largest rollout, `num_envs * n_steps` transitions, accepted.
  static constexpr std::int64_t max_batch_size = std::int64_t(1) << 24;

  /// Transitions per rollout.
  [[nodiscard]] std::int64_t batch_size() const noexcept { return std::int64_t(num_envs) * n_steps; }
  /// Number of rollout/update iterations of the run.
  [[nodiscard]] std::int64_t num_iterations() const noexcept {
    return std::max<std::int64_t>(1, total_timesteps / batch_size());
  }

  /// Throws `std::invalid_argument` naming the first bad field and its value.
  void validate() const {
    require(total_timesteps > 0, "ppo.total_timesteps", total_timesteps, "must be > 0");
    require(num_envs > 0 && num_envs <= max_num_envs, "ppo.num_envs", num_envs,
            concat("must be in [1, ", max_num_envs, "]"));
    require(n_steps > 0 && n_steps <= max_n_steps, "ppo.n_steps", n_steps, concat("must be in [1, ", max_n_steps, "]"));
    require(batch_size() <= max_batch_size, "ppo.n_steps", n_steps,
            concat("gives num_envs * n_steps = ", batch_size(), ": must be <= ", max_batch_size));
    require(epochs > 0, "ppo.epochs", epochs, "must be > 0");
    require(minibatch_size > 0 && batch_size() % minibatch_size == 0, "ppo.minibatch_size", minibatch_size,
            concat("must be > 0 and divide num_envs * n_steps = ", batch_size()));
    require_positive("ppo.learning_rate", learning_rate);
    require(std::isfinite(gamma) && gamma >= 0 && gamma <= 1, "ppo.gamma", gamma, "must be in [0, 1]");
    require(std::isfinite(gae_lambda) && gae_lambda >= 0 && gae_lambda <= 1, "ppo.gae_lambda", gae_lambda,
            "must be in [0, 1]");
    require_positive("ppo.clip_coef", clip_coef);
    require_non_negative("ppo.ent_coef", ent_coef);
    require_non_negative("ppo.vf_coef", vf_coef);
    require_positive("ppo.max_grad_norm", max_grad_norm);
    require(std::isfinite(target_kl), "ppo.target_kl", target_kl, "must be finite (<= 0 disables)");
    require(std::isfinite(init_log_std) && init_log_std > -10 && init_log_std < 3, "ppo.init_log_std", init_log_std,
            "must be in (-10, 3)");
    require(critic_warmup_iterations >= 0, "ppo.critic_warmup_iterations", critic_warmup_iterations, "must be >= 0");
    require(threads >= 1 && threads <= 256, "ppo.threads", threads, "must be in [1, 256]");
    require(grad_chunks >= 1 && minibatch_size % grad_chunks == 0, "ppo.grad_chunks", grad_chunks,
            concat("must be >= 1 and divide ppo.minibatch_size = ", minibatch_size));
  }
};

}  // namespace armxfer

BOOST_HANA_ADAPT_STRUCT(armxfer::PPOConfig, total_timesteps, num_envs, n_steps, epochs, minibatch_size, learning_rate,
                        anneal_lr, gamma, gae_lambda, clip_coef, clip_vloss, ent_coef, vf_coef, max_grad_norm,
                        target_kl, norm_adv, normalize_obs, init_log_std, critic_warmup_iterations, threads,
                        grad_chunks, seed);
